//! rosbag2 directory output: `<dir>/metadata.yaml` (version 9, storage `mcap`) next to
//! `<dir>/<name>_0.mcap`, so that `ros2 bag info/play` and `rosbags` open the directory.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{NodeError, Result};
use crate::reading::Recording;

/// Write `metadata.yaml` for the bag directory `dir` holding the finished `mcap` file.
///
/// # Errors
/// [`NodeError::Io`] and reading errors.
pub fn write_metadata(dir: &Path, mcap: &Path) -> Result<()> {
    let rec = Recording::read_lenient(mcap)?;
    let start = rec.messages.iter().map(|m| m.log_time).min().unwrap_or(0);
    let end = rec.messages.iter().map(|m| m.log_time).max().unwrap_or(0);
    let file = mcap.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    let mut y = String::new();
    let _ = writeln!(y, "rosbag2_bagfile_information:");
    let _ = writeln!(y, "  version: 9");
    let _ = writeln!(y, "  storage_identifier: mcap");
    let _ = writeln!(y, "  duration:\n    nanoseconds: {}", end - start);
    let _ = writeln!(y, "  starting_time:\n    nanoseconds_since_epoch: {start}");
    let _ = writeln!(y, "  message_count: {}", rec.messages.len());
    let _ = writeln!(y, "  topics_with_message_count:");
    for ch in rec.channels.values() {
        let n = rec.on(&ch.topic).count();
        let _ = writeln!(y, "    - topic_metadata:");
        let _ = writeln!(y, "        name: {}", ch.topic);
        let _ = writeln!(y, "        type: {}", ch.schema_name);
        let _ = writeln!(y, "        serialization_format: cdr");
        // The channel's offered QoS (the recorder writes rosbag2's YAML list into its
        // metadata), as a YAML list here: readers match a topic of metadata.yaml to the file's
        // channel by name, type, format and QoS (rosbags reads no message when they differ).
        match ch.metadata.get("offered_qos_profiles").filter(|q| !q.trim().is_empty()) {
            Some(q) => {
                let _ = writeln!(y, "        offered_qos_profiles:");
                for line in q.lines() {
                    let _ = writeln!(y, "          {line}");
                }
            }
            None => {
                let _ = writeln!(y, "        offered_qos_profiles: []");
            }
        }
        let _ = writeln!(y, "        type_description_hash: \"\"");
        let _ = writeln!(y, "      message_count: {n}");
    }
    let _ = writeln!(y, "  compression_format: \"\"");
    let _ = writeln!(y, "  compression_mode: \"\"");
    let _ = writeln!(y, "  relative_file_paths:\n    - {file}");
    let _ = writeln!(y, "  files:\n    - path: {file}");
    let _ = writeln!(y, "      starting_time:\n        nanoseconds_since_epoch: {start}");
    let _ = writeln!(y, "      duration:\n        nanoseconds: {}", end - start);
    let _ = writeln!(y, "      message_count: {}", rec.messages.len());
    let _ = writeln!(y, "  custom_data: ~");
    let _ = writeln!(y, "  ros_distro: kilted");
    let p = dir.join("metadata.yaml");
    std::fs::write(&p, y).map_err(|e| NodeError::io(&p, e))
}
