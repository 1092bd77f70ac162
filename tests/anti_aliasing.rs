//! Published samples are the mean over their period of every solver step in it, as a
//! data-acquisition system's anti-aliasing filter takes them (`[plant] sampling = "mean"`).
//!
//! The default plant (the 2D pump at 7 mm, zeta 3), warm at 1450 rpm from the committed state
//! `launch_configs/pump/states/pump_2d_7mm_z3_1450rpm.ckpt` (its own start-up, written at
//! 0.3 s), runs twice on the same trajectory over 0.30-0.34 s (the sampling does not touch
//! the physics): once publishing every step's instantaneous state, once publishing period
//! means every 2 ms. Each published mean must be the step-length-weighted
//! mean of the steps of its period (to rounding), its mean over the window that of every step
//! (within 2 %: the limit of instantaneous sampling, whose own few samples' mean is off by
//! several per cent), and its scatter about the window's trend well below
//! that of the same plant sampled instantaneously every 2 ms (the solver's acoustic ringing
//! and the blade passing, aliased). Removing the averaging fails all three.
//!
//! At the default plant's publish period (10 ms) the window holds only four samples, so the
//! 10 ms comparison is drawn from the every-step run: for twenty phases of the 10 ms grid
//! (0.5 ms apart), each period's step-weighted mean (what the node publishes, as checked at
//! 2 ms) against its last step (instantaneous sampling). The means must scatter at most a
//! third as much, their mean within 2 % of the time-weighted mean of every step (the limit of
//! instantaneous sampling: the mean of 61 correlated instantaneous samples is itself off by
//! several per cent).
//!
//! The companion `/pump/state/stats` of the 2 ms run must hold each period's statistics of
//! its steps: mean (the published torque), standard deviation, minimum and maximum, the
//! number of steps, and a positive real-time factor.

use pumpsph_integration_tests::{config, run_with, runtime, scratch};
use pumpsph_msgs::pumpsph_msgs::{PumpState, PumpStateStats};
use pumpsph_node::config::Sampling;
use pumpsph_node::reading::Recording;

const WINDOW: (f64, f64) = (0.30, 0.34);
const PERIOD: f64 = 0.002;

/// (time, last step's dt, torque) of every published state up to the window's end, and the
/// statistics messages.
fn states(sampling: Sampling, period: f64) -> (Vec<(f64, f64, f64)>, Vec<PumpStateStats>) {
    let file = scratch(&format!("aa-{sampling:?}")).join("r.mcap");
    let mut c = config("node_default.toml", Some(&file));
    c.plant.sampling = sampling;
    c.run.end_time = Some(WINDOW.1 + 1e-4);
    c.run.publish_period = period;
    c.run.initial_state = Some(pumpsph_integration_tests::root().join("launch_configs/pump/states/pump_2d_7mm_z3_1450rpm.ckpt"));
    runtime().block_on(run_with(c, |_| {}));
    let rec = Recording::read(&file).expect("recording");
    let states = rec
        .on("/pump/state")
        .map(|m| pumpsph_msgs::decode::<PumpState>(&m.data).expect("state"))
        .map(|s| (s.header.stamp.as_secs_f64(), s.dt, s.shaft_torque))
        .collect();
    let stats = rec.on("/pump/state/stats").map(|m| pumpsph_msgs::decode::<PumpStateStats>(&m.data).expect("stats")).collect();
    (states, stats)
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
    let (steps, _) = states(Sampling::Instantaneous, 1e-9);
    let (means, stats) = states(Sampling::Mean, PERIOD);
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
        let mean = period.iter().map(|s| s.1 * s.2).sum::<f64>() / w;
        expected.push(mean);
        published.push((t1, m));
        // Its statistics message: the same mean, the spread and extremes of its steps.
        let st = stats.iter().find(|s| (s.header.stamp.as_secs_f64() - t1).abs() < 1e-9).unwrap_or_else(|| panic!("no statistics at {t1}"));
        let sd = (period.iter().map(|s| s.1 * (s.2 - mean).powi(2)).sum::<f64>() / w).sqrt();
        let (lo, hi) = period.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| (a.min(s.2), b.max(s.2)));
        let q = &st.shaft_torque;
        assert_eq!(st.steps as usize, period.len(), "steps at {t1}");
        assert!((q.mean - m).abs() <= 1e-9 * m.abs().max(1.0), "t = {t1}: statistics mean {} against the published {m}", q.mean);
        assert!((q.stddev - sd).abs() <= 1e-6 * sd.max(1e-3), "t = {t1}: statistics sd {} against {sd}", q.stddev);
        assert!(q.min == lo && q.max == hi, "t = {t1}: extremes {} {} against {lo} {hi}", q.min, q.max);
        assert!((st.period - (t1 - t0)).abs() < 2e-9 && st.real_time_factor > 0.0 && st.wall_time > 0.0, "{st:?}");
        instantaneous.push((t1, period.last().map_or(f64::NAN, |s| s.2)));
    }
    assert!(published.len() >= 18, "{} periods in the window", published.len());
    for ((t, m), e) in published.iter().zip(&expected) {
        assert!((m - e).abs() <= 1e-9 * e.abs().max(1.0), "t = {t}: published {m}, the mean of its steps is {e}");
    }
    let (mi, si) = mean_and_scatter(&instantaneous);
    let (mm, sm) = mean_and_scatter(&published);
    // The mean of a few instantaneous samples is a noisy estimate of the signal's mean (20
    // samples of a signal with a 30 N m spread: about +-7 N m); its limit, the time-weighted
    // mean of every step of the covered periods, is the reference for the means' bias.
    let first = published.first().map_or(WINDOW.0, |p| p.0 - PERIOD);
    let last = published.last().map_or(WINDOW.1, |p| p.0);
    let covered: Vec<&(f64, f64, f64)> = steps.iter().filter(|s| s.0 > first + 1e-12 && s.0 <= last + 1e-12).collect();
    let true_mean = covered.iter().map(|s| s.1 * s.2).sum::<f64>() / covered.iter().map(|s| s.1).sum::<f64>();
    println!(
        "torque at 1450 rpm over {WINDOW:?} s, every {PERIOD} s: instantaneous {mi:.2} +- {si:.2} N m, period means {mm:.2} +- {sm:.2} N m ({} samples); every step's mean {true_mean:.2} N m",
        published.len()
    );
    assert!(mi < 0.0, "the fluid torque opposes the impeller: {mi}");
    assert!((mm - true_mean).abs() <= 0.02 * true_mean.abs(), "the period means must keep the mean torque within 2 %: {mm:.3} against every step's {true_mean:.3} N m");
    assert!(sm * 1.5 <= si, "the period means must scatter well below instantaneous samples: sd {sm:.3} against {si:.3} N m");

    // The default plant's 10 ms, over twenty phases of its grid.
    let mut means10 = Vec::new();
    let mut last10 = Vec::new();
    for k in 0..20 {
        let mut t0 = WINDOW.0 + 0.0005 * k as f64;
        while t0 + 0.010 <= WINDOW.1 + 1e-9 {
            let t1 = t0 + 0.010;
            let period: Vec<&(f64, f64, f64)> = steps.iter().filter(|s| s.0 > t0 + 1e-12 && s.0 <= t1 + 1e-12).collect();
            let w: f64 = period.iter().map(|s| s.1).sum();
            means10.push((t1, period.iter().map(|s| s.1 * s.2).sum::<f64>() / w));
            last10.push((t1, period.last().map_or(f64::NAN, |s| s.2)));
            t0 = t1;
        }
    }
    let (mi, si) = mean_and_scatter(&last10);
    let (mm, sm) = mean_and_scatter(&means10);
    // The mean of instantaneous samples is a noisy estimate of the signal's mean (61
    // correlated samples of a signal with a 29 N m spread: about +-6 N m); its limit, the
    // time-weighted mean of every step over the same periods, is the reference.
    let covered: Vec<&(f64, f64, f64)> = steps.iter().filter(|s| s.0 > WINDOW.0 + 1e-12 && s.0 <= WINDOW.1 + 1e-12).collect();
    let true_mean = covered.iter().map(|s| s.1 * s.2).sum::<f64>() / covered.iter().map(|s| s.1).sum::<f64>();
    println!(
        "every 10 ms ({} samples over 20 phases): instantaneous {mi:.2} +- {si:.2} N m, period means {mm:.2} +- {sm:.2} N m (scatter ratio {:.2}); every step's mean {true_mean:.2} N m",
        means10.len(),
        si / sm
    );
    assert!((mm - true_mean).abs() <= 0.02 * true_mean.abs(), "10 ms: the period means' mean torque within 2 % of every step's: {mm:.3} against {true_mean:.3} N m");
    assert!(sm * 3.0 <= si, "10 ms: the period means must scatter at most a third of instantaneous samples: sd {sm:.3} against {si:.3} N m");
}
