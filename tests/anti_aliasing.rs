//! Published samples are the mean over their period of every solver step in it, as a
//! data-acquisition system's anti-aliasing filter takes them (`[plant] sampling = "mean"`).
//!
//! The default plant (the 2D pump at 7 mm) runs twice on the same trajectory (the sampling
//! does not touch the physics): once publishing every step's instantaneous state, once
//! publishing period means every 2 ms. Each published mean must be the step-length-weighted
//! mean of the steps of its period (to rounding), its mean over the window that of the
//! instantaneous samples (within 2 %), and its scatter about the window's trend well below
//! that of the same plant sampled instantaneously every 2 ms (the solver's acoustic ringing
//! and the blade passing, aliased). Removing the averaging fails all three.

use pumpsph_integration_tests::{config, run_with, runtime, scratch};
use pumpsph_msgs::pumpsph_msgs::PumpState;
use pumpsph_node::config::Sampling;
use pumpsph_node::reading::Recording;

const WINDOW: (f64, f64) = (0.05, 0.09);
const PERIOD: f64 = 0.002;

/// (time, last step's dt, torque) of every published state up to the window's end.
fn states(sampling: Sampling, period: f64) -> Vec<(f64, f64, f64)> {
    let file = scratch(&format!("aa-{sampling:?}")).join("r.mcap");
    let mut c = config("node_default.toml", Some(&file));
    c.plant.sampling = sampling;
    c.run.end_time = Some(WINDOW.1 + 1e-4);
    c.run.publish_period = period;
    // A quick start: the window is at constant speed, 0.02 s after it.
    c.scene_set.insert("bodies.1.profile.rpm".into(), toml::Value::try_from(vec![[0.0, 0.0], [0.03, 1450.0]]).expect("toml"));
    c.command.slew_rpm_per_s = 1.0e5;
    runtime().block_on(run_with(c, |_| {}));
    let rec = Recording::read(&file).expect("recording");
    rec.on("/pump/state")
        .map(|m| pumpsph_msgs::decode::<PumpState>(&m.data).expect("state"))
        .map(|s| (s.header.stamp.as_secs_f64(), s.dt, s.shaft_torque))
        .collect()
}

/// Mean, and standard deviation about the least-squares line through `(t, y)`.
fn mean_and_scatter(x: &[(f64, f64)]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mt, my) = (x.iter().map(|p| p.0).sum::<f64>() / n, x.iter().map(|p| p.1).sum::<f64>() / n);
    let slope = x.iter().map(|(t, y)| (t - mt) * (y - my)).sum::<f64>() / x.iter().map(|(t, _)| (t - mt).powi(2)).sum::<f64>();
    let res = x.iter().map(|(t, y)| (y - my - slope * (t - mt)).powi(2)).sum::<f64>();
    (my, (res / (n - 2.0)).sqrt())
}

#[test]
fn published_samples_are_period_means_of_every_step() {
    let steps = states(Sampling::Instantaneous, 1e-9);
    let means = states(Sampling::Mean, PERIOD);
    let in_window = |t: f64| t > WINDOW.0 + 1e-9 && t <= WINDOW.1 + 1e-9;
    let mut published = Vec::new();
    let mut expected = Vec::new();
    let mut instantaneous = Vec::new();
    for pair in means.windows(2) {
        let ((t0, _, _), (t1, _, m)) = (pair[0], pair[1]);
        if !in_window(t1) {
            continue;
        }
        // The steps that ended in (t0, t1], each weighted by its length.
        let period: Vec<&(f64, f64, f64)> = steps.iter().filter(|s| s.0 > t0 + 1e-12 && s.0 <= t1 + 1e-12).collect();
        assert!(period.len() >= 5, "{} steps in ({t0}, {t1}]", period.len());
        let w: f64 = period.iter().map(|s| s.1).sum();
        expected.push(period.iter().map(|s| s.1 * s.2).sum::<f64>() / w);
        published.push((t1, m));
        instantaneous.push((t1, period.last().map_or(f64::NAN, |s| s.2)));
    }
    assert!(published.len() >= 18, "{} periods in the window", published.len());
    for ((t, m), e) in published.iter().zip(&expected) {
        assert!((m - e).abs() <= 1e-9 * e.abs().max(1.0), "t = {t}: published {m}, the mean of its steps is {e}");
    }
    let (mi, si) = mean_and_scatter(&instantaneous);
    let (mm, sm) = mean_and_scatter(&published);
    println!("torque at 1450 rpm over {WINDOW:?} s, every {PERIOD} s: instantaneous {mi:.2} +- {si:.2} N m, period means {mm:.2} +- {sm:.2} N m ({} samples)", published.len());
    assert!(mi < 0.0, "the fluid torque opposes the impeller: {mi}");
    assert!((mm - mi).abs() <= 0.02 * mi.abs(), "the period means must keep the mean torque within 2 %: {mm:.3} against {mi:.3} N m");
    assert!(sm * 1.5 <= si, "the period means must scatter well below instantaneous samples: sd {sm:.3} against {si:.3} N m");
}
