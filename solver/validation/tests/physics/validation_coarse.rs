//! Coarse versions of the validation cases (minutes in CI): tolerances that a wrong
//! implementation fails. The full studies are separate commands (see VALIDATION.md). The two
//! longest (Yeh & Petroff, Stoker's wet bed: 2-3 minutes each alone) are `#[ignore]`d so that
//! the test command fits its 25 minutes; `scripts/test.sh --long` runs them too.

use crate::common;

use pumpsph_validation::study::{run_variant, Outcome, StudySpec};

fn study(rel: &str) -> StudySpec {
    StudySpec::load(&common::config(rel)).unwrap_or_else(|e| panic!("{e}"))
}

/// Run one variant of a shipped study file, named by its label on every axis it needs
/// (`"a/20 & alpha 0.1 & WCSPH"`: the first variant with all of them).
pub(crate) fn run_row(rel: &str, label: &str, end_time: Option<f64>) -> pumpsph_validation::study::RunRecord {
    let mut spec = study(rel);
    if end_time.is_some() {
        spec.study.end_time = end_time;
    }
    let scene_path = spec.base_dir.join(&spec.study.scene);
    let text = std::fs::read_to_string(&scene_path).expect("scene");
    let (labels, set, dp) = spec
        .variants()
        .into_iter()
        .find(|(l, _, _)| label.split(" & ").all(|part| l.iter().any(|x| x == part)))
        .unwrap_or_else(|| panic!("no variant {label}"));
    let mut table: toml::Table = toml::from_str(&text).expect("toml");
    pumpsph_validation::study::apply_overrides(&mut table, &set, "test").expect("overrides");
    let scene = pumpsph_scene::Scene::from_toml(
        &toml::to_string(&table).expect("toml"),
        label,
        scene_path.parent().expect("dir"),
    )
    .expect("scene");
    let r = run_variant(&spec, &scene, labels, dp, &mut |_| {}).expect("run");
    println!("{label}: {} ({}) {:?}", r.outcome.class(), r.outcome.detail(), r.metrics);
    r
}

#[test]
fn dambreak_2d_coarse_front_follows_martin_moyce() {
    // a/20 (2 700 particles): mean |Z_sim - Z_exp| / Z_exp over all 15 Martin & Moyce points.
    let r = run_row("studies/dambreak_2d.toml", "a/20 & alpha 0.1 & WCSPH", None);
    assert_eq!(r.outcome, Outcome::Completed);
    let mm = r.metric("front_mm_mean_rel").expect("metric");
    let ko = r.metric("front_ko_mean_rel").expect("metric");
    assert_eq!(r.metric("front_mm_samples"), Some(15.0), "the run must cover the whole measured range");
    assert!(mm < 0.10, "front vs Martin & Moyce: mean relative error {mm:.3} (tolerance 0.10)");
    assert!(ko < 0.12, "front vs Koshizuka & Oka: mean relative error {ko:.3} (tolerance 0.12)");
    // The run keeps its time series (written to <study>_series.csv): the front starts at the
    // column's toe (a = 57.15 mm, plus half a spacing) and ends downstream of it.
    // Beside it, Martin & Moyce's front in metres at the same times (NaN outside the record),
    // which the series chart draws over it.
    assert_eq!(r.series_columns, ["front_m", "martin_moyce_front_m"]);
    let (first, last) = (r.series.first().expect("series").1[0], r.series.last().expect("series").1[0]);
    assert!((first - 0.05715).abs() < 0.003 && last > 2.0 * first, "front series {first:.4} -> {last:.4} m");
    let both: Vec<(f64, f64)> = r.series.iter().map(|s| (s.1[0], s.1[1])).filter(|p| p.1.is_finite()).collect();
    assert!(both.len() > 10, "{} samples inside the experiment's record", both.len());
    let rel = both.iter().map(|(s, e)| (s - e).abs() / e).sum::<f64>() / both.len() as f64;
    assert!(rel < 0.10, "series against the experiment column: mean relative difference {rel:.3}");
}

#[test]
fn stability_classifier_flags_unstable_settings() {
    let stable = run_row("studies/stability_2d.toml", "reference (AV 0.1, Fourtakas)", Some(0.3));
    assert_eq!(stable.outcome, Outcome::Completed, "{}", stable.outcome.detail());
    let noisy = run_row("studies/stability_2d.toml", "no viscosity, no delta", Some(0.3));
    assert!(matches!(noisy.outcome, Outcome::Degraded(_)), "no diffusion must be flagged: {:?}", noisy.outcome);
    let blowup = run_row("studies/stability_2d.toml", "CFL 1.0", Some(0.3));
    match blowup.outcome {
        Outcome::Failed { time, step, ref reason } => {
            assert!(time < 0.3 && step > 0 && !reason.is_empty());
            assert!(blowup.metrics.iter().all(|(_, v)| v.is_finite()), "a failed run must not report garbage");
        }
        ref o => panic!("CFL 1 must fail, got {o:?}"),
    }
    let slow = run_row("studies/stability_2d.toml", "sound speed 3 x", Some(0.3));
    assert!(matches!(slow.outcome, Outcome::Degraded(_)), "c0 = 3 sqrt(gH) must be flagged: {:?}", slow.outcome);
}

#[test]
#[ignore = "long (2-3 min): a CI budget cut, run with `scripts/test.sh --long`"]
fn yeh_petroff_coarse_impact_time_and_peak_force_magnitude() {
    // dp = 2 cm (35 870 particles, walls outside the tank: the wet bed is one layer, 2 cm thick
    // at this spacing against the experiment's 1 cm). The experiment's force rises at 0.335 s
    // and peaks at 33 N near 0.40 s; at this spacing the surge arrives early and hits harder,
    // so this checks the impact time window and the order of magnitude only.
    let r = run_row("studies/yeh_petroff_methods.toml", "dp 0.02 & 5 delta+shift 1", Some(0.6));
    let r = if r.particles > 0 { r } else { panic!("no run") };
    assert!(matches!(r.outcome, Outcome::Completed | Outcome::Degraded(_)), "{}: {}", r.outcome.class(), r.outcome.detail());
    let t_impact = r.metric("impact_time_s").expect("the water must reach the column");
    let peak = r.metric("force_peak_n").expect("peak");
    assert!((0.2..0.4).contains(&t_impact), "impact at {t_impact:.3} s");
    assert!((33.0 / 10.0..33.0 * 10.0).contains(&peak), "peak force {peak:.1} N is not within an order of magnitude of 33 N");
    // The timing diagnostic: the rise (a quarter of the experiment's 33 N peak) within 0.15 s
    // of the experiment's, and N recomputed after aligning it.
    let lag = r.metric("impact_lag_s").expect("impact lag");
    assert!(lag.abs() < 0.15, "impact lag {lag:.3} s");
    assert!(r.metric("force_n_aligned").is_some_and(f64::is_finite));
    // Up to 0.6 s the record is all surge (SURGE_END_S): the surge's N is the whole N.
    let (n, n_surge) = (r.metric("force_n").expect("N"), r.metric("force_n_surge").expect("surge N"));
    assert!((n - n_surge).abs() < 0.05, "surge N {n_surge:.3} against N {n:.3} over a run that ends with the surge");
}

#[test]
#[ignore = "long (2-3 min): a CI budget cut, run with `scripts/test.sh --long`"]
fn stoker_wet_bed_bore_runs_at_the_shallow_water_speed() {
    // dp = 5 mm (6 128 particles, 2 layers in the 1 cm bed), the paper's run-5 physics,
    // 0.5-1.5 s (t sqrt(g/h0) = 5-15). Stoker: bore 0.982 m/s, plateau 39.6 mm. Measured at
    // 5 mm: front 2.1 % off on average, bore 4 % slow, plateau 10 % shallow.
    let r = run_row("studies/stoker_2d.toml", "dp 5 mm (2 bed layers) & run 5 (laminar+SPS, delta, shifting 1)", None);
    assert_eq!(r.outcome, Outcome::Completed, "{}", r.outcome.detail());
    let [front, speed, depth] = stoker_errors(&r);
    assert!(front < 0.05, "bore front: mean relative error {front:.3} against Stoker (tolerance 0.05)");
    assert!(speed < 0.08, "bore speed: relative error {speed:.3} against Stoker's 0.982 m/s (tolerance 0.08)");
    assert!(depth < 0.15, "plateau depth: mean relative error {depth:.3} against Stoker's 39.6 mm (tolerance 0.15)");
}

/// A wet-bed run's errors against Stoker: `[front mean, bore speed, plateau depth]`, relative;
/// the run must have covered the whole window.
pub(crate) fn stoker_errors(r: &pumpsph_validation::study::RunRecord) -> [f64; 3] {
    assert_eq!(r.metric("window_samples"), Some(100.0), "the run must cover the whole window ({})", r.outcome.detail());
    ["bore_front_mean_rel", "bore_speed_error", "plateau_depth_error"].map(|m| r.metric(m).unwrap_or_else(|| panic!("metric {m}")))
}
