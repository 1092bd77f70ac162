//! Bad speed commands (NaN, infinity, negative, 1e9 rpm, wrong type, garbage bytes) are
//! rejected with a reason, published on the diagnostics topic, and the node keeps running;
//! a good command afterwards still takes effect (clamped and slew-limited).

use pumpsph_integration_tests::{lockstep_config, rpm, run_with, runtime, scratch};
use pumpsph_msgs::diagnostic_msgs::DiagnosticArray;
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_node::plant::StopReason;
use pumpsph_node::reading::Recording;

#[test]
fn bad_commands_are_rejected_reported_and_the_node_keeps_running() {
    let dir = scratch("commands");
    let file = dir.join("c.mcap");
    // Lockstep: each well-formed value is the answer for one control period, so the
    // sequence below is applied one value per period, in order.
    let cfg = lockstep_config(Some(&file), 0.3, 0.05);
    let wrong_type = pumpsph_msgs::encode(&pumpsph_msgs::sensor_msgs::FluidPressure::default());
    let rep = runtime().block_on(run_with(cfg, |ctl| {
        ctl.command_payload(vec![0xde, 0xad, 0xbe, 0xef, 1, 2, 3]); // garbage
        ctl.command_payload(Vec::new()); // empty
        ctl.command_payload(wrong_type); // a FluidPressure, not a Float64
        ctl.command_payload(rpm(f64::NAN)); // t = 0
        ctl.command_payload(rpm(-50.0)); // 0.05
        ctl.command_payload(rpm(1e9)); // 0.10
        ctl.command_payload(rpm(f64::INFINITY)); // 0.15
        ctl.command_payload(rpm(500.0)); // 0.20: clamped to 200
        ctl.command_payload(rpm(500.0)); // 0.25
        ctl.command_payload(rpm(500.0));
    }));
    assert!(matches!(rep.stop, StopReason::EndTime), "{:?}", rep.stop);
    assert_eq!(rep.commands.1, 7, "3 malformed + NaN, negative, 1e9, inf rejected");
    let rec = Recording::read(&file).expect("finished recording");
    let diags: Vec<String> = rec
        .on("/pump/diagnostics")
        .flat_map(|m| pumpsph_msgs::decode::<DiagnosticArray>(&m.data).expect("diag").status)
        .map(|s| s.message)
        .collect();
    let all = diags.join("\n");
    for needle in ["malformed payload", "not finite", "negative", "plausibility limit", "clamped to 200"] {
        assert!(all.contains(needle), "no diagnostic with {needle:?} in:\n{all}");
    }
    let states: Vec<PumpState> = rec.on("/pump/state").map(|m| pumpsph_msgs::decode(&m.data).expect("state")).collect();
    assert!(states.iter().any(|s| s.health == PumpState::HEALTH_DEGRADED && s.health_message.contains("rejected")));
    let last = states.last().expect("states");
    assert_eq!(last.health, PumpState::HEALTH_STOPPED);
    assert_eq!(last.commanded_speed_rpm, 200.0);
    // Slew limit 240 rpm/s from t = 0.20: at most ~0.1 s * 240 = 24 rpm (+ one step).
    assert!(last.shaft_speed_rpm > 10.0 && last.shaft_speed_rpm <= 26.0, "speed {}", last.shaft_speed_rpm);
    // Recorded commands: the decodable ones consumed before the end (NaN, -50, 1e9, inf,
    // 500 at 0.20 and 0.25; the last 500 was still queued at t = 0.3).
    assert_eq!(rec.on("/pump/cmd/speed_rpm").count(), 6);
}
