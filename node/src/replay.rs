//! `pumpsph replay`: republish a recording on ROS 2 and/or Zenoh in recorded (log time)
//! order, paced at `rate` times the recorded simulated time, `/clock` included. The speed
//! command channel is not republished (it would drive a live plant).

use std::time::{Duration, Instant};

use crate::config::{Ros2Config, ZenohConfig};
use crate::error::{NodeError, Result};
use crate::reading::Recording;
use crate::topics::{self, Direction, Topic};
use crate::transport::{CommandSink, Ros2Transport, ZenohTransport};

/// What a replay did.
#[derive(Clone, Copy, Debug, Default)]
pub struct ReplayReport {
    /// Messages published.
    pub published: u64,
    /// Messages skipped (unknown topics, commands).
    pub skipped: u64,
    /// Wall time (s).
    pub wall_s: f64,
}

/// The node topics present in `rec` (matched by name against the node's topic table of the
/// recording's namespace).
pub fn replay_topics(rec: &Recording) -> Vec<Topic> {
    let ns = rec.metadata.get("pumpsph").and_then(|m| m.get("topics_namespace")).cloned().unwrap_or_else(|| "/pump".into());
    let probes = topics::probe_names(&ns, rec.channels.keys().map(String::as_str));
    topics::topics(&ns, true, true, true, &probes)
        .into_iter()
        .filter(|t| t.direction == Direction::Out && rec.channels.contains_key(&t.name))
        .collect()
}

/// Replay `rec` at `rate` (> 0; `f64::INFINITY` = as fast as possible).
///
/// # Errors
/// Transport setup errors.
///
/// `wait_for_subscriber`: wait up to this long for a subscriber of `/clock` on every enabled
/// transport before the first message (messages published before a match are lost).
pub async fn replay(
    rec: &Recording,
    rate: f64,
    ros2: Option<&Ros2Config>,
    zenoh: Option<&ZenohConfig>,
    wait_for_subscriber: Option<Duration>,
) -> Result<ReplayReport> {
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must be rejected too
    if !(rate > 0.0) {
        return Err(NodeError::ConfigValue { file: "command line".into(), field: "--rate".into(), value: rate.to_string(), allowed: "must be > 0".into() });
    }
    let topics = replay_topics(rec);
    // Replay has no plant: commands arriving on the (unused) subscription go nowhere.
    let (tx, _rx) = std::sync::mpsc::sync_channel(1);
    let sink = CommandSink::new(tx);
    let z = match zenoh {
        Some(c) => Some(ZenohTransport::start(c, &topics, sink.clone()).await?),
        None => None,
    };
    let r = match ros2 {
        Some(c) => Some(Ros2Transport::start(c, &topics, sink)?),
        None => None,
    };
    if let Some(limit) = wait_for_subscriber {
        let wait = async {
            if let Some(z) = &z {
                z.wait_for_subscriber("/clock").await?;
            }
            if let Some(r) = &r {
                r.wait_for_subscriber("/clock").await?;
            }
            Ok::<(), NodeError>(())
        };
        match tokio::time::timeout(limit, wait).await {
            Ok(r) => r?,
            Err(_) => tracing::warn!("replay: no /clock subscriber after {limit:?}; replaying anyway"),
        }
    }
    let mut order: Vec<&crate::reading::RecordedMessage> = rec.messages.iter().collect();
    order.sort_by_key(|m| m.log_time);
    let t0 = order.first().map_or(0, |m| m.log_time);
    let wall0 = Instant::now();
    let mut rep = ReplayReport::default();
    for m in order {
        if !topics.iter().any(|t| t.name == m.topic) {
            rep.skipped += 1;
            continue;
        }
        if rate.is_finite() {
            let due = Duration::from_secs_f64((m.log_time - t0) as f64 * 1e-9 / rate);
            let el = wall0.elapsed();
            if due > el {
                tokio::time::sleep(due - el).await;
            }
        }
        if let Some(z) = &z {
            z.publish(&m.topic, &m.data).await;
        }
        if let Some(r) = &r {
            r.publish(&m.topic, &m.data).await;
        }
        rep.published += 1;
    }
    // The replay's own duration: closing the transports lingers (see `Ros2Transport::close`).
    rep.wall_s = wall0.elapsed().as_secs_f64();
    if let Some(z) = z {
        z.close().await;
    }
    if let Some(r) = r {
        r.close().await;
    }
    Ok(rep)
}
