//! Published samples are the mean over their period of every solver step in it, as a
//! data-acquisition system's anti-aliasing filter takes them: at steady speed the published
//! torque's sample-to-sample scatter falls at least threefold against instantaneous sampling
//! (one step's value every period, aliasing the solver's acoustic ringing), and its mean stays
//! within 2 %.

use pumpsph_integration_tests::{default_config, run_with, runtime, scratch};
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_node::config::Sampling;
use pumpsph_node::reading::Recording;

/// The published shaft torque over the default plant's steady window (2-3 s: the wheel holds
/// 120 rpm from 1.5 s on), sampled as `sampling`.
fn steady_torque(sampling: Sampling) -> Vec<f64> {
    let file = scratch(&format!("aa-{sampling:?}")).join("r.mcap");
    let mut cfg = default_config(Some(&file));
    cfg.plant.sampling = sampling;
    cfg.run.end_time = Some(3.0);
    runtime().block_on(run_with(cfg, |_| {}));
    let rec = Recording::read(&file).expect("recording");
    rec.on("/pump/state")
        .map(|m| pumpsph_msgs::decode::<PumpState>(&m.data).expect("state"))
        .filter(|s| s.header.stamp.as_secs_f64() >= 2.0 && (s.shaft_speed_rpm - 120.0).abs() < 1e-6)
        .map(|s| s.shaft_torque)
        .collect()
}

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
}

#[test]
fn period_means_cut_the_torques_scatter_threefold_and_keep_its_mean() {
    let inst = steady_torque(Sampling::Instantaneous);
    let mean = steady_torque(Sampling::Mean);
    assert!(inst.len() >= 90 && mean.len() == inst.len(), "{} and {} steady samples", inst.len(), mean.len());
    let (mi, si) = mean_sd(&inst);
    let (mm, sm) = mean_sd(&mean);
    println!("steady torque over 2-3 s: instantaneous {mi:.4e} +- {si:.3e} N m, period means {mm:.4e} +- {sm:.3e} N m ({} samples)", inst.len());
    assert!(mi < 0.0, "the fluid torque opposes the wheel: {mi}");
    assert!(sm * 3.0 <= si, "the period mean must cut the scatter at least threefold: sd {sm:.3e} against {si:.3e} N m");
    assert!((mm - mi).abs() <= 0.02 * mi.abs(), "the period mean must keep the mean torque within 2 %: {mm:.4e} against {mi:.4e} N m");
}
