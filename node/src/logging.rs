//! The node's log (tracing-subscriber).
//!
//! With `RUST_LOG` set, it is honoured as it is: one `fmt` layer under that `EnvFilter`.
//!
//! Without it, the log shows the node's own messages (the crates of [`OWN_CRATES`], at info
//! and above) and summarises everyone else's: DDS discovery on loopback makes RustDDS warn
//! hundreds of times a run ("No locators for RtpsReaderProxy ..."), and ros2-client reports an
//! error while its node is torn down. [`SummaryLayer`] counts the third-party warnings and
//! errors per crate, prints the first of each crate as it comes, and
//! [`ThirdPartySummary::lines`] gives one line per crate for the end of the run. Events that
//! third-party crates send through the `log` crate (RustDDS does) arrive through tracing-log
//! and are attributed to their real target.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::sync::{Arc, Mutex, PoisonError};

use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_log::NormalizeEvent;
use tracing_subscriber::filter::{filter_fn, LevelFilter};
use tracing_subscriber::fmt::MakeWriter;
use tracing_subscriber::layer::{Context, Layer, SubscriberExt};
use tracing_subscriber::registry::LookupSpan;
use tracing_subscriber::util::SubscriberInitExt;
use tracing_subscriber::EnvFilter;

/// The crates whose messages are the node's own: shown at info and above by default.
pub const OWN_CRATES: [&str; 8] = ["pumpsph", "pumpsph_node", "pumpsph_core", "pumpsph_geometry", "pumpsph_pump", "pumpsph_scene", "pumpsph_validation", "pumpsph_msgs"];

/// The crate of a tracing target (`rustdds::rtps::writer` -> `rustdds`).
pub fn crate_of(target: &str) -> &str {
    target.split("::").next().unwrap_or(target)
}

/// Whether `target` belongs to one of [`OWN_CRATES`].
pub fn is_own(target: &str) -> bool {
    OWN_CRATES.contains(&crate_of(target))
}

/// What [`SummaryLayer`] counted for one third-party crate.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CrateCount {
    /// Warnings seen.
    pub warnings: u64,
    /// Errors seen.
    pub errors: u64,
    /// The first one: `LEVEL target: message`.
    pub first: String,
}

impl CrateCount {
    /// Warnings and errors together.
    pub fn total(&self) -> u64 {
        self.warnings + self.errors
    }
}

/// The shared counts of a [`SummaryLayer`], readable while and after it runs.
#[derive(Clone, Debug, Default)]
pub struct ThirdPartySummary {
    counts: Arc<Mutex<BTreeMap<String, CrateCount>>>,
}

impl ThirdPartySummary {
    /// The counts so far, by crate.
    pub fn counts(&self) -> BTreeMap<String, CrateCount> {
        self.counts.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// One line per crate with more than the one message already shown, for the end of the
    /// run, e.g. `rustdds: 614 more warnings suppressed (first: WARN rustdds::rtps::writer:
    /// ...); set RUST_LOG=rustdds=warn to see them`, or with both kinds `ros2_client: 1 more
    /// message suppressed (1 warning and 1 error in all; first: ...); ...`.
    pub fn lines(&self) -> Vec<String> {
        self.counts()
            .iter()
            .filter(|(_, c)| c.total() > 1)
            .map(|(krate, c)| {
                let more = c.total() - 1;
                let (what, all) = match (c.warnings, c.errors) {
                    (_, 0) => (format!("{more} more warning{}", plural(more)), String::new()),
                    (0, _) => (format!("{more} more error{}", plural(more)), String::new()),
                    (w, e) => (
                        format!("{more} more message{}", plural(more)),
                        format!("{w} warning{} and {e} error{} in all; ", plural(w), plural(e)),
                    ),
                };
                format!("{krate}: {what} suppressed ({all}first: {}); set RUST_LOG={krate}=warn to see them", c.first)
            })
            .collect()
    }
}

fn plural(n: u64) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// Collects an event's `message` field (and the others after it, `name=value`).
#[derive(Default)]
struct MessageVisitor {
    message: String,
    rest: String,
}

impl Visit for MessageVisitor {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        match field.name() {
            "message" => {
                let _ = write!(self.message, "{value:?}");
            }
            // tracing-log's bookkeeping fields: the real target is used instead.
            name if name.starts_with("log.") => {}
            name => {
                let _ = write!(self.rest, " {name}={value:?}");
            }
        }
    }

    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" {
            self.message.push_str(value);
        } else {
            self.record_debug(field, &value);
        }
    }
}

/// A layer that counts third-party warnings and errors per crate, writes the first of each
/// crate to `writer`, and ignores everything else (the node's own events, and third-party
/// events below warning level). Give it a `LevelFilter::WARN` per-layer filter so that it is
/// not called for the rest.
pub struct SummaryLayer<W> {
    summary: ThirdPartySummary,
    writer: W,
}

impl<W> SummaryLayer<W> {
    /// A layer writing first occurrences to `writer`; read its counts through `summary`.
    pub fn new(summary: ThirdPartySummary, writer: W) -> Self {
        Self { summary, writer }
    }
}

impl<S, W> Layer<S> for SummaryLayer<W>
where
    S: Subscriber,
    W: for<'w> MakeWriter<'w> + 'static,
{
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        let normalized = event.normalized_metadata();
        let meta = normalized.as_ref().unwrap_or_else(|| event.metadata());
        let level = *meta.level();
        if is_own(meta.target()) || level > Level::WARN {
            return;
        }
        let mut v = MessageVisitor::default();
        event.record(&mut v);
        let krate = crate_of(meta.target()).to_string();
        let line = format!("{level} {}: {}{}", meta.target(), v.message, v.rest);
        let first = {
            let mut counts = self.summary.counts.lock().unwrap_or_else(PoisonError::into_inner);
            let c = counts.entry(krate.clone()).or_default();
            if level == Level::ERROR {
                c.errors += 1;
            } else {
                c.warnings += 1;
            }
            let first = c.first.is_empty();
            if first {
                c.first.clone_from(&line);
            }
            first
        };
        if first {
            // A log line that cannot be written has nowhere else to go.
            let _ = writeln!(
                self.writer.make_writer(),
                "{line}\n  (first {krate} message: further {krate} warnings and errors are counted and summarised at exit; RUST_LOG={krate}=warn shows them)"
            );
        }
    }
}

/// The default layers (no `RUST_LOG`): `fmt` for the node's own events at info and above,
/// written to `out`, and a [`SummaryLayer`] for third-party warnings and errors, writing the
/// first of each crate to `first_out`. Returns the layers and the summary's handle.
pub fn default_layers<S, W1, W2>(out: W1, first_out: W2) -> (Vec<Box<dyn Layer<S> + Send + Sync + 'static>>, ThirdPartySummary)
where
    S: Subscriber + for<'a> LookupSpan<'a>,
    W1: for<'w> MakeWriter<'w> + Send + Sync + 'static,
    W2: for<'w> MakeWriter<'w> + Send + Sync + 'static,
{
    let own = filter_fn(|m| is_own(m.target()) && *m.level() <= Level::INFO).with_max_level_hint(LevelFilter::INFO);
    let summary = ThirdPartySummary::default();
    let fmt = tracing_subscriber::fmt::layer().with_writer(out).with_filter(own);
    let counting = SummaryLayer::new(summary.clone(), first_out).with_filter(LevelFilter::WARN);
    // A `Vec` of boxed layers, not `fmt.and_then(counting)`: with `and_then` the node's info
    // events never reached the fmt layer (the stack's level hint came out as warn); a `Vec`
    // combines the per-layer filters' hints as intended (checked by the test below).
    (vec![fmt.boxed(), counting.boxed()], summary)
}

/// Installs the process's log on stderr: `RUST_LOG` when set (returns `None`), else the
/// default layers (returns the summary to print at exit with [`ThirdPartySummary::lines`]).
/// Events of the `log` crate are forwarded to tracing.
pub fn init() -> Option<ThirdPartySummary> {
    match EnvFilter::try_from_default_env() {
        Ok(filter) => {
            let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).finish().try_init();
            None
        }
        Err(_) => {
            let (layers, summary) = default_layers(std::io::stderr, std::io::stderr);
            let _ = tracing_subscriber::registry().with(layers).try_init();
            Some(summary)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shared in-memory writer.
    #[derive(Clone, Default)]
    struct Buffer(Arc<Mutex<Vec<u8>>>);

    impl Buffer {
        fn text(&self) -> String {
            String::from_utf8_lossy(&self.0.lock().unwrap_or_else(PoisonError::into_inner)).into_owned()
        }
    }

    impl std::io::Write for Buffer {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap_or_else(PoisonError::into_inner).extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl<'w> MakeWriter<'w> for Buffer {
        type Writer = Buffer;
        fn make_writer(&'w self) -> Buffer {
            self.clone()
        }
    }

    #[test]
    fn third_party_warnings_are_counted_and_the_nodes_own_messages_pass() {
        let (out, first) = (Buffer::default(), Buffer::default());
        let (layers, summary) = default_layers(out.clone(), first.clone());
        let subscriber = tracing_subscriber::registry().with(layers);
        // The `log` crate's records (RustDDS logs through it) reach tracing through
        // tracing-log; the global logger is installed once per test binary.
        let _ = tracing_log::LogTracer::init();
        tracing::subscriber::with_default(subscriber, || {
            tracing::info!(target: "pumpsph_node::run", "plant ready: 42 particles");
            tracing::warn!(target: "pumpsph_node::plant", "speed command rejected");
            tracing::debug!(target: "pumpsph_node::run", "a debug line");
            for i in 0..5 {
                tracing::warn!(target: "rustdds::rtps::writer", "No locators for RtpsReaderProxy {i}");
            }
            tracing_log::log::warn!(target: "rustdds::discovery", "through the log crate");
            tracing::error!(target: "ros2_client::node", "could not remove the node");
            tracing::info!(target: "zenoh::net::runtime", "zenoh chatter");
        });
        let out = out.text();
        assert!(out.contains("plant ready: 42 particles"), "{out}");
        assert!(out.contains("speed command rejected"), "{out}");
        assert!(!out.contains("a debug line"), "{out}");
        for third in ["RtpsReaderProxy", "through the log crate", "could not remove", "zenoh chatter"] {
            assert!(!out.contains(third), "{third} in the node's log:\n{out}");
        }
        let first = first.text();
        assert_eq!(first.matches("No locators").count(), 1, "{first}");
        assert!(first.contains("WARN rustdds::rtps::writer: No locators for RtpsReaderProxy 0"), "{first}");
        assert!(first.contains("ERROR ros2_client::node: could not remove the node"), "{first}");
        assert!(!first.contains("zenoh"), "{first}");
        let counts = summary.counts();
        assert_eq!(counts.keys().collect::<Vec<_>>(), ["ros2_client", "rustdds"]);
        assert_eq!((counts["rustdds"].warnings, counts["rustdds"].errors), (6, 0));
        assert_eq!((counts["ros2_client"].warnings, counts["ros2_client"].errors), (0, 1));
        let lines = summary.lines();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].starts_with("rustdds: 5 more warnings suppressed (first: WARN rustdds::rtps::writer: No locators")
                && lines[0].ends_with("set RUST_LOG=rustdds=warn to see them"),
            "{}",
            lines[0]
        );
    }

    #[test]
    fn summary_lines_name_what_was_suppressed() {
        let summary = ThirdPartySummary::default();
        {
            let mut counts = summary.counts.lock().unwrap_or_else(PoisonError::into_inner);
            counts.insert("ros2_client".into(), CrateCount { warnings: 1, errors: 1, first: "WARN ros2_client::a: x".into() });
            counts.insert("zenoh".into(), CrateCount { warnings: 1, errors: 0, first: "WARN zenoh::b: shown already".into() });
            counts.insert("rustdds".into(), CrateCount { warnings: 0, errors: 2, first: "ERROR rustdds::c: y".into() });
        }
        assert_eq!(
            summary.lines(),
            [
                "ros2_client: 1 more message suppressed (1 warning and 1 error in all; first: WARN ros2_client::a: x); set RUST_LOG=ros2_client=warn to see them",
                "rustdds: 1 more error suppressed (first: ERROR rustdds::c: y); set RUST_LOG=rustdds=warn to see them",
            ]
        );
    }

    #[test]
    fn targets_are_attributed_to_their_crate() {
        assert_eq!(crate_of("rustdds::rtps::writer"), "rustdds");
        assert_eq!(crate_of("pumpsph"), "pumpsph");
        assert!(is_own("pumpsph_node::transport::ros2"));
        assert!(is_own("pumpsph"));
        assert!(!is_own("pumpsphx"));
        assert!(!is_own("log"));
    }
}
