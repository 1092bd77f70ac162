//! Recordings: written, finished and read back by our reader (profile, schemas with
//! dependencies, metadata); a solver blow-up and a full disk (quota) leave valid files;
//! a file cut short like after `kill -9` is recovered.

use pumpsph_integration_tests::{default_config, root, run_with, runtime, scratch};
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_msgs::sensor_msgs::FluidPressure;
use pumpsph_msgs::RosMessage;
use pumpsph_node::plant::StopReason;
use pumpsph_node::reading::{recover, Recording};

#[test]
fn recording_is_finished_and_reads_back_with_schemas_and_metadata() {
    let dir = scratch("rec");
    let file = dir.join("r.mcap");
    let mut cfg = default_config(Some(&file));
    cfg.run.end_time = Some(0.2);
    let rep = runtime().block_on(run_with(cfg, |_| {}));
    assert!(matches!(rep.stop, StopReason::EndTime));
    let r = rep.recording.expect("recording report");
    assert!(r.has_summary && r.fault.is_none());
    let rec = Recording::read(&file).expect("read");
    assert_eq!(rec.profile, "ros2");
    assert!(rec.has_summary);
    assert_eq!(rec.messages.len() as u64, r.messages);
    let state = &rec.channels["/pump/state"];
    assert_eq!(state.schema_encoding, "ros2msg");
    assert_eq!(state.message_encoding, "cdr");
    assert_eq!(state.schema_text, PumpState::schema_text().into_bytes());
    assert!(String::from_utf8_lossy(&state.schema_text).contains("MSG: std_msgs/Header"));
    assert!(rec.channels.contains_key("/clock") && rec.channels.contains_key("/pump/cmd/speed_rpm"));
    // The scene's pressure tap, published by default, wet and at the loop's few-kPa pressure.
    let taps: Vec<FluidPressure> = rec.on("/pump/probes/upper_leg/pressure").map(|m| pumpsph_msgs::decode(&m.data).expect("tap")).collect();
    assert_eq!(taps.len(), 21);
    assert!(taps.iter().all(|t| t.header.frame_id == "upper_leg" && t.fluid_pressure.abs() < 2.0e4), "{:?}", taps.last());
    let md = &rec.metadata["pumpsph"];
    assert!(md["scene_toml"].contains("paddle_loop_2d"));
    assert!(md["solver_version"].starts_with("pumpsph-core"));
    // 0 .. 0.2 s at 0.01 s: 21 samples, each on every outgoing topic with the same stamp.
    assert_eq!(rec.on("/clock").count(), 21);
    assert_eq!(rec.on("/pump/state").count(), 21);
    for m in rec.on("/pump/state") {
        let s: PumpState = pumpsph_msgs::decode(&m.data).expect("decode");
        assert_eq!(m.log_time, (s.header.stamp.as_secs_f64() * 1e9).round() as u64);
    }
}

#[test]
fn solver_blowup_is_reported_and_leaves_a_finished_recording() {
    let dir = scratch("blowup");
    let file = dir.join("b.mcap");
    let mut cfg = default_config(Some(&file));
    cfg.scene = root().join("tests/scenes/blowup_2d.toml");
    cfg.plant = Default::default();
    let rep = runtime().block_on(run_with(cfg, |_| {}));
    let StopReason::Failed(e) = &rep.stop else { panic!("expected a blow-up, got {:?}", rep.stop) };
    assert!(e.to_string().contains("density"), "{e}");
    let rec = Recording::read(&file).expect("finished despite the blow-up");
    let last: PumpState = pumpsph_msgs::decode(&rec.on("/pump/state").last().expect("states").data).expect("decode");
    assert_eq!(last.health, PumpState::HEALTH_FAILED);
    assert!(last.health_message.contains("simulation failed"), "{}", last.health_message);
    // The FAILED sample repeats the readings of the last valid state, not the blown-up one.
    let states: Vec<_> = rec.on("/pump/state").collect();
    assert!(states.len() >= 2, "a valid sample precedes the failure");
    let prev: PumpState = pumpsph_msgs::decode(&states[states.len() - 2].data).expect("decode");
    assert_eq!((last.step, last.header.stamp.sec, last.header.stamp.nanosec), (prev.step, prev.header.stamp.sec, prev.header.stamp.nanosec));
}

#[test]
fn a_full_disk_stops_recording_but_keeps_a_valid_file() {
    let dir = scratch("quota");
    let file = dir.join("q.mcap");
    let mut cfg = default_config(Some(&file));
    cfg.run.end_time = Some(1.0);
    cfg.record.compression = pumpsph_node::config::Compression::None;
    cfg.record.flush_every_s = 0.1;
    cfg.record.max_bytes = Some(60_000);
    let rep = runtime().block_on(run_with(cfg, |_| {}));
    assert!(matches!(rep.stop, StopReason::EndTime), "the plant runs on: {:?}", rep.stop);
    let r = rep.recording.expect("report");
    assert!(r.fault.as_deref().is_some_and(|f| f.contains("quota")), "{:?}", r.fault);
    assert!(!r.has_summary && r.bytes <= 60_000 + 64);
    let rec = Recording::read(&file).expect("valid file up to the fault");
    assert_eq!(rec.messages.len() as u64, r.messages);
    assert!(r.messages > 100 && r.dropped_after_fault > 0);
    // Complete samples only: each kept sample has all its topics.
    assert_eq!(rec.on("/clock").count(), rec.on("/pump/state").count());
}

#[test]
fn a_file_cut_short_is_rejected_then_recovered() {
    let dir = scratch("kill9");
    let file = dir.join("k.mcap");
    let mut cfg = default_config(Some(&file));
    cfg.run.end_time = Some(0.5);
    cfg.record.flush_every_s = 0.1;
    let rep = runtime().block_on(run_with(cfg, |_| {}));
    let total = rep.recording.expect("report").messages as usize;
    // What kill -9 leaves: the data section up to some point, no summary, no footer.
    let bytes = std::fs::read(&file).expect("read");
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    assert!(Recording::read(&cut).is_err(), "an unfinished file must not pass as finished");
    let out = dir.join("cut.recovered.mcap");
    let (n, damage) = recover(&cut, &out).expect("recover");
    assert!(damage.is_some());
    assert!(n > total / 5 && n < total, "{n} of {total}");
    let rec = Recording::read(&out).expect("recovered file is finished");
    assert_eq!(rec.messages.len(), n);
    assert!(rec.metadata.contains_key("pumpsph"));
}

/// `record.rosbag2`: a directory with `<dir>_0.mcap` and a `metadata.yaml` whose topics are
/// the file's channels, each with its message count and the channel's offered QoS as a YAML
/// list (readers such as rosbags match the two by QoS and read nothing when they differ).
#[test]
fn rosbag2_directory_lists_every_channel_with_its_count_and_qos() {
    let dir = scratch("bag").join("plant_bag");
    let mut cfg = default_config(Some(&dir));
    cfg.record.rosbag2 = true;
    cfg.run.end_time = Some(0.05);
    let rep = runtime().block_on(run_with(cfg, |_| {}));
    let r = rep.recording.expect("recording report");
    assert_eq!(r.path, dir.join("plant_bag_0.mcap"));
    let rec = Recording::read(&r.path).expect("read the bag's mcap");
    let yaml = std::fs::read_to_string(dir.join("metadata.yaml")).expect("metadata.yaml");
    assert!(yaml.starts_with("rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n"), "{yaml}");
    assert!(yaml.contains(&format!("\n  message_count: {}\n", rec.messages.len())));
    assert!(yaml.contains("\n  relative_file_paths:\n    - plant_bag_0.mcap\n"));
    // One block per topic, from "- topic_metadata:" to its message count.
    let blocks: Vec<&str> = yaml.split("    - topic_metadata:\n").skip(1).collect();
    assert_eq!(blocks.len(), rec.channels.len());
    for ch in rec.channels.values() {
        let b = blocks
            .iter()
            .find(|b| b.starts_with(&format!("        name: {}\n", ch.topic)))
            .unwrap_or_else(|| panic!("no metadata for {}", ch.topic));
        assert!(b.contains(&format!("        type: {}\n", ch.schema_name)), "{b}");
        assert!(b.contains(&format!("      message_count: {}\n", rec.on(&ch.topic).count())), "{b}");
        // The QoS list, indented under its key, line for line the channel's.
        let qos = &ch.metadata["offered_qos_profiles"];
        let listed: String = qos.lines().map(|l| format!("          {l}\n")).collect();
        assert!(b.contains(&format!("        offered_qos_profiles:\n{listed}")), "{}: {b}", ch.topic);
        assert!(qos.starts_with("- history: 1\n  depth: ") && qos.contains("\n  reliability: "), "{qos}");
    }
}
