//! Lockstep makes the co-simulation deterministic: the same command sequence gives
//! byte-identical recorded payloads (and log times), except the two wall-clock fields of
//! `/pump/state/stats` (`wall_time`, `real_time_factor`), which are compared with those
//! fields cleared.

use pumpsph_integration_tests::{lockstep_config, rpm, run_with, runtime, scratch};
use pumpsph_node::plant::StopReason;
use pumpsph_node::reading::Recording;
use pumpsph_msgs::pumpsph_msgs::PumpStateStats;

fn run_once(file: &std::path::Path) -> Recording {
    let cfg = lockstep_config(Some(file), 0.4, 0.05);
    let rep = runtime().block_on(run_with(cfg, |ctl| {
        for k in 0..12 {
            ctl.command_payload(rpm(20.0 * k as f64));
        }
    }));
    assert!(matches!(rep.stop, StopReason::EndTime), "{:?}", rep.stop);
    Recording::read(file).expect("read")
}

#[test]
fn same_command_script_gives_byte_identical_recordings() {
    let dir = scratch("lockstep");
    let a = run_once(&dir.join("a.mcap"));
    let b = run_once(&dir.join("b.mcap"));
    assert!(a.messages.len() > 50);
    assert_eq!(a.messages.len(), b.messages.len());
    let without_wall = |data: &[u8]| {
        let mut m: PumpStateStats = pumpsph_msgs::decode(data).expect("decode stats");
        assert!(m.steps == 0 || m.real_time_factor > 0.0, "a live real-time factor: {m:?}");
        m.wall_time = 0.0;
        m.real_time_factor = 0.0;
        pumpsph_msgs::encode(&m)
    };
    let mut stats = 0;
    for (x, y) in a.messages.iter().zip(&b.messages) {
        assert_eq!((&x.topic, x.log_time), (&y.topic, y.log_time));
        if x.topic == "/pump/state/stats" {
            stats += 1;
            assert!(without_wall(&x.data) == without_wall(&y.data), "statistics differ at {} ns", x.log_time);
        } else {
            assert!(x.data == y.data, "payload differs on {} at {} ns", x.topic, x.log_time);
        }
    }
    assert!(stats > 5, "{stats} statistics messages");
    assert_eq!(a.on("/pump/plant_info").count(), 1, "one plant card");
    // The commands took effect: the speed rose.
    let last: pumpsph_msgs::pumpsph_msgs::PumpState = pumpsph_msgs::decode(&a.on("/pump/state").last().expect("state").data).expect("decode");
    assert!(last.shaft_speed_rpm > 40.0, "{}", last.shaft_speed_rpm);
}
