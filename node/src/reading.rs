//! Reading recordings back: our own reader (used by `inspect`, `replay`, `recover` and the
//! tests), tolerant of files cut short.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{NodeError, Result};

/// One recorded message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordedMessage {
    /// Topic.
    pub topic: String,
    /// Schema name, e.g. `sensor_msgs/msg/FluidPressure`.
    pub schema: String,
    /// Log time (ns, simulated time).
    pub log_time: u64,
    /// Publish time (ns).
    pub publish_time: u64,
    /// Channel sequence number.
    pub sequence: u32,
    /// CDR payload.
    pub data: Vec<u8>,
}

/// A channel of a recording.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordedChannel {
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema_name: String,
    /// Schema encoding (`ros2msg`).
    pub schema_encoding: String,
    /// Schema text.
    pub schema_text: Vec<u8>,
    /// Message encoding (`cdr`).
    pub message_encoding: String,
    /// Channel metadata.
    pub metadata: BTreeMap<String, String>,
}

/// A recording read into memory.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// The file.
    pub path: PathBuf,
    /// Profile from the header.
    pub profile: String,
    /// Channels by topic.
    pub channels: BTreeMap<String, RecordedChannel>,
    /// Messages in file order.
    pub messages: Vec<RecordedMessage>,
    /// Metadata records: name -> entries.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Whether the file has a summary section (written by a normal finish).
    pub has_summary: bool,
    /// The error that ended reading early (a damaged or unfinished file), if any.
    pub damage: Option<String>,
}

impl Recording {
    /// Read a complete, finished file; any damage is an error.
    ///
    /// # Errors
    /// [`NodeError::Io`], [`NodeError::Mcap`], or [`NodeError::Recording`] for a file that is
    /// not finished.
    pub fn read(path: &Path) -> Result<Recording> {
        let r = Self::read_lenient(path)?;
        match &r.damage {
            Some(d) => Err(NodeError::Recording {
                path: path.to_path_buf(),
                reason: format!("damaged or unfinished recording ({d}); `pumpsph recover` rewrites what is intact"),
            }),
            None => Ok(r),
        }
    }

    /// Read everything intact, stopping at the first damaged record; the damage (e.g. no
    /// footer after a `kill -9`) is in [`Recording::damage`].
    ///
    /// # Errors
    /// [`NodeError::Io`], or [`NodeError::Recording`] when the file does not even start like
    /// an MCAP file.
    pub fn read_lenient(path: &Path) -> Result<Recording> {
        let buf = std::fs::read(path).map_err(|e| NodeError::io(path, e))?;
        if !buf.starts_with(mcap::MAGIC) {
            return Err(NodeError::Recording { path: path.to_path_buf(), reason: "not an MCAP file (bad magic)".into() });
        }
        let mut rec = Recording { path: path.to_path_buf(), ..Default::default() };
        // Pass 1: top-level records (header, metadata), leniently.
        if let Ok(lin) = mcap::read::LinearReader::new_with_options(&buf, mcap::read::Options::IgnoreEndMagic.into()) {
            for r in lin {
                match r {
                    Ok(mcap::records::Record::Header(h)) => rec.profile = h.profile,
                    Ok(mcap::records::Record::Metadata(m)) => {
                        rec.metadata.insert(m.name, m.metadata);
                    }
                    Ok(mcap::records::Record::DataEnd(_)) => break,
                    Ok(_) => {}
                    Err(_) => break,
                }
            }
        }
        rec.has_summary = matches!(mcap::read::Summary::read(&buf), Ok(Some(_)));
        // Pass 2: messages. A finished file must read cleanly to its end magic.
        let stream = mcap::MessageStream::new(&buf).map_err(|e| NodeError::mcap(path, e))?;
        for m in stream {
            match m {
                Ok(m) => {
                    let ch = &m.channel;
                    let schema = ch.schema.as_ref();
                    rec.channels.entry(ch.topic.clone()).or_insert_with(|| recorded_channel(ch));
                    rec.messages.push(RecordedMessage {
                        topic: ch.topic.clone(),
                        schema: schema.map(|s| s.name.clone()).unwrap_or_default(),
                        log_time: m.log_time,
                        publish_time: m.publish_time,
                        sequence: m.sequence,
                        data: m.data.into_owned(),
                    });
                }
                Err(e) => {
                    rec.damage = Some(e.to_string());
                    break;
                }
            }
        }
        // Channels without messages are still listed when there is a summary.
        if let Ok(Some(s)) = mcap::read::Summary::read(&buf) {
            for ch in s.channels.values() {
                rec.channels.entry(ch.topic.clone()).or_insert_with(|| recorded_channel(ch));
            }
        }
        Ok(rec)
    }

    /// Messages on `topic`.
    pub fn on<'a>(&'a self, topic: &'a str) -> impl Iterator<Item = &'a RecordedMessage> + 'a {
        self.messages.iter().filter(move |m| m.topic == topic)
    }
}

/// Rewrite what is intact in `input` (e.g. after `kill -9`: complete chunks, no summary) as
/// a finished file `output`. Returns the number of messages kept.
///
/// # Errors
/// Reading or writing errors.
pub fn recover(input: &Path, output: &Path) -> Result<(usize, Option<String>)> {
    let rec = Recording::read_lenient(input)?;
    let file = std::fs::File::create(output).map_err(|e| NodeError::io(output, e))?;
    let mut w = mcap::WriteOptions::new()
        .profile(if rec.profile.is_empty() { "ros2".to_string() } else { rec.profile.clone() })
        .library(format!("pumpsph {} recover", env!("CARGO_PKG_VERSION")))
        .compression(Some(mcap::Compression::Zstd))
        .create(std::io::BufWriter::new(file))
        .map_err(|e| NodeError::mcap(output, e))?;
    let mut ids = BTreeMap::new();
    for ch in rec.channels.values() {
        let sid = w.add_schema(&ch.schema_name, &ch.schema_encoding, &ch.schema_text).map_err(|e| NodeError::mcap(output, e))?;
        let cid = w.add_channel(sid, &ch.topic, &ch.message_encoding, &ch.metadata).map_err(|e| NodeError::mcap(output, e))?;
        ids.insert(ch.topic.clone(), cid);
    }
    for (name, md) in &rec.metadata {
        w.write_metadata(&mcap::records::Metadata { name: name.clone(), metadata: md.clone() }).map_err(|e| NodeError::mcap(output, e))?;
    }
    for m in &rec.messages {
        let Some(&channel_id) = ids.get(&m.topic) else { continue };
        let h = mcap::records::MessageHeader { channel_id, sequence: m.sequence, log_time: m.log_time, publish_time: m.publish_time };
        w.write_to_known_channel(&h, &m.data).map_err(|e| NodeError::mcap(output, e))?;
    }
    w.finish().map_err(|e| NodeError::mcap(output, e))?;
    let inner = w.into_inner();
    inner.into_inner().map_err(|e| NodeError::io(output, e.into_error()))?.sync_all().map_err(|e| NodeError::io(output, e))?;
    Ok((rec.messages.len(), rec.damage))
}

/// Our description of an MCAP channel (used for channels met in messages and in the summary).
fn recorded_channel(ch: &mcap::Channel<'_>) -> RecordedChannel {
    let schema = ch.schema.as_ref();
    RecordedChannel {
        topic: ch.topic.clone(),
        schema_name: schema.map(|s| s.name.clone()).unwrap_or_default(),
        schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
        schema_text: schema.map(|s| s.data.to_vec()).unwrap_or_default(),
        message_encoding: ch.message_encoding.clone(),
        metadata: ch.metadata.clone(),
    }
}
