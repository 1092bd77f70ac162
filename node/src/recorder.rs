//! MCAP recording: profile `ros2`, `ros2msg` schemas with dependencies, `cdr` messages,
//! zstd-compressed chunks, one metadata record (`pumpsph`: scene and config text, versions).
//!
//! Robustness:
//! - [`Recorder::checkpoint`] closes the current chunk and notes the file offset of the end of
//!   the last complete record (`good_end`). The run loop calls it every `flush_every_s`
//!   simulated seconds, so a hard kill (`kill -9`) loses at most that much: the file then has
//!   every complete chunk but no summary or footer (`pumpsph recover` rewrites it finished).
//! - A write error (disk full, or the configured `max_bytes` quota) stops recording: the file
//!   is truncated to `good_end` and closed with a data-end record and a footer without a
//!   summary section (valid MCAP: the summary is optional), so it holds every message up to
//!   the last checkpoint. `pumpsph recover` can add the summary later.
//! - [`Recorder::finish`] is called on every exit path (end, signal, solver failure) and its
//!   error is reported, never swallowed by `Drop`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::config::Compression;
use crate::error::{NodeError, Result};
use crate::topics::Topic;

/// A file that fails like a full disk when it would grow past a quota.
pub struct QuotaFile {
    file: File,
    pos: u64,
    quota: Option<u64>,
}

impl QuotaFile {
    fn new(file: File, quota: Option<u64>) -> Self {
        Self { file, pos: 0, quota }
    }
}

impl Write for QuotaFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if let Some(q) = self.quota {
            if self.pos + buf.len() as u64 > q {
                return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, format!("recording quota of {q} bytes reached")));
            }
        }
        let n = self.file.write(buf)?;
        self.pos += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Seek for QuotaFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.pos = self.file.seek(pos)?;
        Ok(self.pos)
    }
}

/// How to record.
#[derive(Clone, Debug)]
pub struct RecorderOptions {
    /// Chunk compression.
    pub compression: Compression,
    /// Quota (bytes).
    pub max_bytes: Option<u64>,
    /// Entries of the `pumpsph` metadata record.
    pub metadata: BTreeMap<String, String>,
}

/// What a finished recording holds.
#[derive(Clone, Debug, Default)]
pub struct RecordingReport {
    /// The `.mcap` file.
    pub path: PathBuf,
    /// Messages written (and kept).
    pub messages: u64,
    /// Messages that arrived after recording stopped on a fault (not in the file).
    pub dropped_after_fault: u64,
    /// The write fault that stopped recording, if any.
    pub fault: Option<String>,
    /// Whether the file has a summary section (false after a fault).
    pub has_summary: bool,
    /// File size (bytes).
    pub bytes: u64,
}

/// An MCAP recorder (synchronous; runs on its own thread, see [`spawn`]).
pub struct Recorder {
    path: PathBuf,
    writer: Option<mcap::Writer<QuotaFile>>,
    channels: BTreeMap<String, u16>,
    sequence: BTreeMap<u16, u32>,
    messages: u64,
    messages_at_good_end: u64,
    good_end: u64,
    dropped: u64,
    fault: Option<String>,
    summary_written: bool,
}

/// The `MSG` schema name `pkg/msg/Type`.
fn register(w: &mut mcap::Writer<QuotaFile>, topic: &Topic) -> mcap::McapResult<u16> {
    let schema = w.add_schema(topic.ty.full_name, "ros2msg", (topic.ty.schema_text)().as_bytes())?;
    let mut meta = BTreeMap::new();
    // rosbag2's offered-QoS YAML (enum values as integers: history 1 = keep_last,
    // reliability 1 = reliable / 2 = best_effort, durability 2 = volatile, liveliness 1 =
    // automatic; durations "infinite").
    // durability 1 = transient_local.
    let (reliability, depth, durability) = match topic.qos {
        crate::topics::Reliability::BestEffort => (2, 1, 2),
        crate::topics::Reliability::Reliable { depth } => (1, depth, 2),
        crate::topics::Reliability::Latched => (1, 1, 1),
    };
    let inf = "\n    sec: 2147483647\n    nsec: 4294967295";
    meta.insert(
        "offered_qos_profiles".to_string(),
        format!(
            "- history: 1\n  depth: {depth}\n  reliability: {reliability}\n  durability: {durability}\n  deadline:{inf}\n  lifespan:{inf}\n  liveliness: 1\n  liveliness_lease_duration:{inf}\n  avoid_ros_namespace_conventions: false"
        ),
    );
    w.add_channel(schema, &topic.name, "cdr", &meta)
}

impl Recorder {
    /// Create `path` (parent directories too) with a channel for every topic.
    ///
    /// # Errors
    /// [`NodeError::Io`] / [`NodeError::Mcap`].
    pub fn create(path: &Path, topics: &[Topic], opts: &RecorderOptions) -> Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| NodeError::io(dir, e))?;
        }
        let file = File::create(path).map_err(|e| NodeError::io(path, e))?;
        let compression = match opts.compression {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::None => None,
        };
        let mut w = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!("pumpsph {}", env!("CARGO_PKG_VERSION")))
            .compression(compression)
            .chunk_size(Some(256 * 1024))
            .create(QuotaFile::new(file, opts.max_bytes))
            .map_err(|e| NodeError::mcap(path, e))?;
        let mut channels = BTreeMap::new();
        for t in topics {
            let id = register(&mut w, t).map_err(|e| NodeError::mcap(path, e))?;
            channels.insert(t.name.clone(), id);
        }
        w.write_metadata(&mcap::records::Metadata { name: "pumpsph".into(), metadata: opts.metadata.clone() })
            .map_err(|e| NodeError::mcap(path, e))?;
        let mut r = Self {
            path: path.to_path_buf(),
            writer: Some(w),
            channels,
            sequence: BTreeMap::new(),
            messages: 0,
            messages_at_good_end: 0,
            good_end: 0,
            dropped: 0,
            fault: None,
            summary_written: false,
        };
        r.checkpoint();
        if let Some(f) = &r.fault {
            return Err(NodeError::Recording { path: path.to_path_buf(), reason: f.clone() });
        }
        Ok(r)
    }

    /// The recording's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether a fault stopped recording.
    pub fn faulted(&self) -> Option<&str> {
        self.fault.as_deref()
    }

    /// Write one message (`log_time` and `publish_time` = simulated time in ns).
    pub fn write(&mut self, topic: &str, time_ns: u64, payload: &[u8]) {
        let Some(w) = self.writer.as_mut() else {
            self.dropped += 1;
            return;
        };
        let Some(&channel_id) = self.channels.get(topic) else {
            tracing::warn!("recorder: no channel for topic {topic}; message not recorded");
            return;
        };
        let seq = self.sequence.entry(channel_id).or_insert(0);
        *seq = seq.wrapping_add(1);
        let header = mcap::records::MessageHeader { channel_id, sequence: *seq, log_time: time_ns, publish_time: time_ns };
        match w.write_to_known_channel(&header, payload) {
            Ok(()) => self.messages += 1,
            Err(e) => {
                self.dropped += 1;
                self.on_fault(chain(&e));
            }
        }
    }

    /// Write a metadata record and close the chunk, so that a hard kill keeps it.
    pub fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) {
        let Some(w) = self.writer.as_mut() else { return };
        match w.write_metadata(&mcap::records::Metadata { name: name.to_string(), metadata: entries }) {
            Ok(()) => self.checkpoint(),
            Err(e) => self.on_fault(chain(&e)),
        }
    }

    /// Close the current chunk and note the end of the last complete record.
    pub fn checkpoint(&mut self) {
        let Some(w) = self.writer.as_mut() else { return };
        let r = w.flush().map_err(|e| chain(&e));
        match r {
            Ok(()) => {
                // `into_inner` would consume the writer; the position is tracked by QuotaFile
                // and reachable only through it, so re-derive it from the file's metadata.
                match std::fs::metadata(&self.path) {
                    Ok(m) => {
                        self.good_end = m.len();
                        self.messages_at_good_end = self.messages;
                    }
                    Err(e) => self.on_fault(format!("cannot stat the recording: {e}")),
                }
            }
            Err(e) => self.on_fault(e),
        }
    }

    /// Stop recording after a write error, keeping a valid file up to `good_end`.
    fn on_fault(&mut self, reason: String) {
        tracing::error!(
            "recording {}: write failed ({reason}); recording stopped, keeping the {} messages up to the last checkpoint",
            self.path.display(),
            self.messages_at_good_end
        );
        self.fault = Some(reason);
        if let Some(w) = self.writer.take() {
            // Peel the writer off without letting its Drop try to finish (it would fail
            // again and could write a half summary).
            let qf = w.into_inner();
            drop(qf);
        }
        self.messages = self.messages_at_good_end;
        if let Err(e) = close_without_summary(&self.path, self.good_end) {
            tracing::error!("recording {}: could not close the file after the fault: {e}", self.path.display());
        }
    }

    /// Finish the file (summary, footer). Returns what it holds.
    ///
    /// # Errors
    /// [`NodeError::Mcap`] when the summary cannot be written (the file is then closed
    /// without a summary, as after a write fault, and the error says so).
    pub fn finish(mut self) -> Result<RecordingReport> {
        if let Some(mut w) = self.writer.take() {
            match w.finish() {
                Ok(_) => {
                    self.summary_written = true;
                    let f = w.into_inner();
                    f.file.sync_all().map_err(|e| NodeError::io(&self.path, e))?;
                }
                Err(e) => {
                    let _ = w.into_inner();
                    self.writer = None;
                    self.on_fault(chain(&e));
                }
            }
        }
        let bytes = std::fs::metadata(&self.path).map(|m| m.len()).unwrap_or(0);
        Ok(RecordingReport {
            path: self.path.clone(),
            messages: self.messages,
            dropped_after_fault: self.dropped,
            fault: self.fault.clone(),
            has_summary: self.summary_written,
            bytes,
        })
    }
}

/// An error with its sources, `outer: inner: ...`.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(x) = src {
        s.push_str(": ");
        s.push_str(&x.to_string());
        src = x.source();
    }
    s
}

/// Truncate `path` to `good_end` (the end of the last complete record) and append a data end
/// record, a footer without summary and the closing magic.
pub fn close_without_summary(path: &Path, good_end: u64) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
    f.set_len(good_end)?;
    f.seek(SeekFrom::Start(good_end))?;
    let mut tail = Vec::with_capacity(64);
    // DataEnd: opcode 0x0F, length 4, data_section_crc 0 (not computed).
    tail.push(0x0F);
    tail.extend_from_slice(&4u64.to_le_bytes());
    tail.extend_from_slice(&0u32.to_le_bytes());
    // Footer: opcode 0x02, length 20, summary_start 0, summary_offset_start 0, summary_crc 0.
    tail.push(0x02);
    tail.extend_from_slice(&20u64.to_le_bytes());
    tail.extend_from_slice(&0u64.to_le_bytes());
    tail.extend_from_slice(&0u64.to_le_bytes());
    tail.extend_from_slice(&0u32.to_le_bytes());
    tail.extend_from_slice(mcap::MAGIC);
    f.write_all(&tail)?;
    f.sync_all()
}

/// An item for the recorder thread.
#[derive(Debug)]
pub enum RecordItem {
    /// A message.
    Message {
        /// Topic name.
        topic: String,
        /// Simulated time (ns).
        time_ns: u64,
        /// CDR payload.
        payload: Vec<u8>,
    },
    /// Close the current chunk (see [`Recorder::checkpoint`]).
    Checkpoint,
    /// A metadata record (`name`, entries), written at once and made durable.
    Metadata {
        /// Record name.
        name: String,
        /// Entries.
        entries: BTreeMap<String, String>,
    },
}

/// Run `recorder` on its own thread until the sender closes; returns its report.
pub fn spawn(
    mut recorder: Recorder,
    mut rx: tokio::sync::mpsc::Receiver<RecordItem>,
) -> Result<std::thread::JoinHandle<Result<RecordingReport>>> {
    std::thread::Builder::new()
        .name("pumpsph-recorder".into())
        .spawn(move || {
            while let Some(item) = rx.blocking_recv() {
                match item {
                    RecordItem::Message { topic, time_ns, payload } => recorder.write(&topic, time_ns, &payload),
                    RecordItem::Checkpoint => recorder.checkpoint(),
                    RecordItem::Metadata { name, entries } => recorder.metadata(&name, entries),
                }
            }
            recorder.finish()
        })
        .map_err(|e| NodeError::Internal(format!("cannot start the recorder thread: {e}")))
}

/// Simulated seconds to MCAP nanoseconds (negative and NaN map to 0).
pub fn to_ns(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        // Rounded; u64 covers 584 years of simulated time.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let ns = (t * 1e9).round() as u64;
        ns
    } else {
        0
    }
}
