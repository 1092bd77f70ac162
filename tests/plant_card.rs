//! The plant card: every shipped plant's stated fidelity is its committed study's, and a run
//! publishes the card (latched topic and metadata record) with the plant as built.

use std::collections::BTreeMap;

use pumpsph_integration_tests::{config, default_config, root, run_with, runtime, scratch};
use pumpsph_node::config::NodeConfig;
use pumpsph_node::plant_card::{PLANT_INFO_RECORD, RUN_SUMMARY_RECORD};
use pumpsph_node::reading::Recording;

/// The row of `csv` whose axis labels (the columns before `dp_m`) joined by " / " are `run`.
fn study_row(csv: &std::path::Path, run: &str) -> BTreeMap<String, String> {
    let mut r = csv::Reader::from_path(csv).unwrap_or_else(|e| panic!("{}: {e}", csv.display()));
    let headers: Vec<String> = r.headers().expect("header").iter().map(str::to_string).collect();
    let axes = headers.iter().position(|h| h == "dp_m").expect("a dp_m column");
    let mut labels = Vec::new();
    for rec in r.records() {
        let rec = rec.expect("record");
        let label = rec.iter().take(axes).collect::<Vec<_>>().join(" / ");
        if label == run {
            return headers.iter().cloned().zip(rec.iter().map(str::to_string)).collect();
        }
        labels.push(label);
    }
    panic!("{}: no run `{run}` (runs: {labels:?})", csv.display());
}

/// Every node config in launch_configs/ that states a fidelity states its study's numbers
/// (to the 0.1 % a config rounds them to), and the study ran at the plant's spacing.
#[test]
fn shipped_fidelity_is_the_committed_studys() {
    let dir = root().join("launch_configs");
    let mut checked = 0;
    for e in std::fs::read_dir(&dir).expect("launch_configs") {
        let path = e.expect("entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("").to_string();
        if !(name.starts_with("node_") && name.ends_with(".toml")) {
            continue;
        }
        let cfg = NodeConfig::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let Some(f) = &cfg.plant.fidelity else { continue };
        let row = study_row(&root().join(&f.study), &f.run);
        let num = |k: &str| row.get(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or_else(|| panic!("{name}: {} has no {k}", f.study));
        for (k, stated) in [("flow_m3h", f.flow_m3h), ("head_m", f.head_m), ("shaft_power_kw", f.shaft_power_kw), ("efficiency", f.efficiency)] {
            let study = num(k);
            assert!((stated - study).abs() <= 1e-3 * study.abs(), "{name}: plant.fidelity.{k} = {stated}, the study's {} has {study}", f.study);
        }
        let outcome = match row.get("detail").map(String::as_str) {
            Some("") | None => row.get("outcome").cloned().unwrap_or_default(),
            Some(d) => format!("{} ({d})", row.get("outcome").map_or("", String::as_str)),
        };
        assert_eq!(outcome, f.outcome, "{name}: plant.fidelity.outcome against the study's");
        let scene_dp = cfg.scene_set.get("numerics.dp").and_then(toml::Value::as_float);
        if let Some(dp) = scene_dp {
            assert!((num("dp_m") - dp).abs() < 1e-9, "{name}: the plant runs dp {dp}, its study {}", num("dp_m"));
        }
        checked += 1;
    }
    assert!(checked >= 1, "no shipped plant states its fidelity");
    // The default plant must be one of them.
    assert!(default_config(None).plant.fidelity.is_none(), "default_config is the paddle loop");
    assert!(config("node_default.toml", None).plant.fidelity.is_some(), "the default plant states its fidelity");
}

/// A short run of the paddle loop: the card is in the recording twice (metadata record and
/// the latched topic's one message, the same JSON), describes the plant as built, and the run
/// summary gives the real-time factor; `inspect` prints both.
#[test]
fn a_run_publishes_and_records_its_card() {
    let file = scratch("card").join("card.mcap");
    let mut cfg = default_config(Some(&file));
    cfg.run.end_time = Some(0.05);
    let rep = runtime().block_on(run_with(cfg, |_| {}));
    assert!(rep.ok(), "{:?}", rep.stop);
    let rec = Recording::read(&file).expect("recording");
    let md = rec.metadata.get(PLANT_INFO_RECORD).expect("the plant_info record");
    let card: serde_json::Value = serde_json::from_str(&md["json"]).expect("card JSON");
    let topic: Vec<_> = rec.on("/pump/plant_info").collect();
    assert_eq!(topic.len(), 1, "one latched card message");
    let msg: pumpsph_msgs::std_msgs::String = pumpsph_msgs::decode(&topic[0].data).expect("std_msgs/String");
    assert_eq!(serde_json::from_str::<serde_json::Value>(&msg.data).expect("JSON"), card, "the topic and the record carry the same card");
    assert_eq!(card["format"], "pumpsph.plant_info/1");
    assert_eq!(card["particles"]["fluid"].as_u64(), Some(rep.fluid as u64), "fluid count as built");
    assert!(card["particles"]["boundary"].as_u64().unwrap_or(0) > 0);
    assert_eq!(card["scene"]["name"], "paddle_loop_2d");
    assert_eq!(card["scheme"]["pressure"], "wcsph");
    let dp = card["spacing_m"].as_f64().expect("dp");
    let h = card["smoothing_length_m"].as_f64().expect("h");
    assert!(dp > 0.0 && (h / dp - 2f64.sqrt()).abs() < 1e-5, "2D, coefh 1: h = sqrt(2) dp ({h} against {dp})");
    let c0 = card["sound_speed_m_s"].as_f64().unwrap_or(0.0);
    let dt = card["acoustic_time_step_s"].as_f64().unwrap_or(0.0);
    assert!(c0 > 0.0 && (dt - 0.2 * h / c0).abs() < 1e-6 * dt, "CFL 0.2: dt {dt} against h {h}, c0 {c0}");
    let first_dt = pumpsph_msgs::decode::<pumpsph_msgs::pumpsph_msgs::PumpState>(&rec.on("/pump/state").nth(1).expect("a state").data).expect("state").dt;
    assert!(first_dt > 0.0 && first_dt <= dt * (1.0 + 1e-6), "the steps taken ({first_dt} s) stay within the card's bound {dt} s");
    assert_eq!(md["particles_fluid"], rep.fluid.to_string());
    assert_eq!(card["fidelity"]["study"], serde_json::Value::Null, "the paddle loop has no committed study");
    let channel = &rec.channels["/pump/plant_info"];
    assert!(channel.metadata["offered_qos_profiles"].contains("durability: 1"), "transient local in the recording's QoS");
    let summary = rec.metadata.get(RUN_SUMMARY_RECORD).expect("run summary");
    let rtf: f64 = summary["real_time_factor"].parse().expect("rtf");
    let sim: f64 = summary["sim_time_s"].parse().expect("sim time");
    assert!(rtf > 0.0 && (sim - 0.05).abs() < 1e-3, "{summary:?}");
    let text = pumpsph_node::inspect::report(&rec, None);
    assert!(text.contains("plant card: scene paddle_loop_2d") && text.contains("real-time factor"), "{text}");
}

/// The card's errors are the stated operating point's against the catalogue.
#[test]
fn card_errors_follow_the_catalogue() {
    let cfg = config("node_default.toml", None);
    let (f, cat) = (cfg.plant.fidelity.as_ref().expect("fidelity"), cfg.plant.catalogue.expect("catalogue"));
    let e = pumpsph_node::plant_card::errors(f, &cat);
    let rel = |a: f64, b: f64| (a - b) / b;
    assert!((e["flow"].as_f64().unwrap_or(f64::NAN) - rel(f.flow_m3h, cat.flow_m3h)).abs() < 1e-12);
    assert!((e["head"].as_f64().unwrap_or(f64::NAN) - rel(f.head_m, cat.head_m)).abs() < 1e-12);
    assert!((e["efficiency_points"].as_f64().unwrap_or(f64::NAN) - 100.0 * (f.efficiency - cat.efficiency)).abs() < 1e-9);
}
