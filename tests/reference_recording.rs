//! The committed reference recording (recordings/reference/) reads back, inspects, exports
//! CSV and plots, and replays over Zenoh to a listener.

use pumpsph_integration_tests::{root, runtime, scratch};
use pumpsph_node::config::ZenohConfig;
use pumpsph_node::reading::Recording;

fn reference() -> std::path::PathBuf {
    root().join("recordings/reference/paddle_loop_2d.mcap")
}

#[test]
fn reference_recording_inspects_with_csv_and_plot() {
    let rec = Recording::read(&reference()).expect("reference recording");
    let text = pumpsph_node::inspect::report(&rec, Some((2.0, 3.0)));
    assert!(text.contains("/pump/state") && text.contains("head") && text.contains("efficiency"), "{text}");
    let (rows, bad) = pumpsph_node::inspect::state_rows(&rec);
    assert_eq!(bad, 0);
    let p = pumpsph_node::inspect::performance(&rows, Some((2.0, 3.0)));
    assert!(p.samples > 50 && (p.speed.mean - 120.0).abs() < 1.0, "{:?}", p.speed);
    assert!(p.torque.mean < 0.0 && p.shaft_power.mean > 0.0 && p.flow.mean > 0.0);
    let dir = scratch("reference");
    pumpsph_node::inspect::write_csv(&rows, None, &dir.join("r.csv")).expect("csv");
    let csv = std::fs::read_to_string(dir.join("r.csv")).expect("read csv");
    assert_eq!(csv.lines().count(), rows.len() + 1);
    for ext in ["png", "svg"] {
        let out = dir.join(format!("r.{ext}"));
        pumpsph_node::inspect::plot(&rows, None, &out).expect("plot");
        assert!(std::fs::metadata(&out).expect("plot file").len() > 1000);
    }
    // Every panel has its title with the unit, the time axis its label, and both axes tick values.
    let svg = std::fs::read_to_string(dir.join("r.svg")).expect("svg");
    let texts: Vec<&str> = svg.split("</text>").filter_map(|t| t.rsplit('>').next()).map(str::trim).collect();
    assert!(texts.iter().any(|t| t.starts_with("pumpsph plant state")), "no title: {texts:?}");
    for text in ["shaft speed (rpm)", "shaft torque (fluid on impeller) (N m)", "discharge flow (m^3/s)", "head (m)", "simulated time (s)", "N m", "2.5", "100", "-0.1"] {
        assert!(texts.contains(&text), "the state plot lacks the text {text:?}: {texts:?}");
    }
}

#[test]
fn reference_recording_replays_over_zenoh_in_order() {
    let rec = Recording::read(&reference()).expect("reference recording");
    let endpoint = "tcp/127.0.0.1:17449".to_string();
    let rt = runtime();
    rt.block_on(async {
        let listener = pumpsph_node::transport::zenoh::open(&ZenohConfig { enabled: true, listen: vec![endpoint.clone()], ..Default::default() })
            .await
            .expect("listener session");
        let sub = listener.declare_subscriber("clock").await.expect("sub");
        let zc = ZenohConfig { enabled: true, connect: vec![endpoint], ..Default::default() };
        let wait = Some(std::time::Duration::from_secs(30));
        let rep = pumpsph_node::replay::replay(&rec, 50.0, None, Some(&zc), wait).await.expect("replay");
        assert_eq!(rep.published as usize + rep.skipped as usize, rec.messages.len());
        let expected = rec.on("/clock").count();
        let mut last = 0.0;
        let mut n = 0;
        while n < expected {
            let s = tokio::time::timeout(std::time::Duration::from_secs(10), sub.recv_async()).await.expect("all /clock samples").expect("sample");
            let c: pumpsph_msgs::rosgraph_msgs::Clock = pumpsph_msgs::decode(&s.payload().to_bytes()).expect("clock");
            assert!(c.clock.as_secs_f64() >= last, "in order");
            last = c.clock.as_secs_f64();
            n += 1;
        }
        assert_eq!(n, expected);
        listener.close().await.ok();
    });
}
