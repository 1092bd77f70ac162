//! Config errors name the file, the field and the allowed range; every node config in
//! launch_configs/ loads, prepares, steps and publishes (its t = 0 and final samples).

use std::path::Path;

use pumpsph_integration_tests::{default_config, root, run_with, runtime};
use pumpsph_node::config::NodeConfig;
use pumpsph_node::plant::StopReason;

fn err(text: &str) -> String {
    match NodeConfig::from_toml(text, Path::new("bad.toml")) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e.to_string(),
    }
}

const BASE: &str = "scene = \"plants/paddle_loop_2d.toml\"\n[plant]\nshaft = \"wheel\"\n[command]\nmax_rpm = 200\nslew_rpm_per_s = 100\n";

#[test]
fn unknown_fields_and_bad_types_are_syntax_errors_with_file_and_field() {
    let e = err(&format!("{BASE}[run]\nspeed = 3\n"));
    assert!(e.contains("bad.toml") && e.contains("speed"), "{e}");
    let e = err(&BASE.replace("max_rpm = 200", "max_rpm = \"fast\""));
    assert!(e.contains("bad.toml") && e.contains("max_rpm"), "{e}");
    let e = err(&format!("{BASE}[run]\nmode = \"turbo\"\n"));
    assert!(e.contains("turbo") || e.contains("mode"), "{e}");
}

#[test]
fn out_of_range_values_name_field_and_range() {
    for (patch, field) in [
        ("[run]\npublish_period = -1\n", "run.publish_period"),
        ("[run]\nreal_time_factor = 0\n", "run.real_time_factor"),
        ("[record]\nmax_bytes = 10\n", "record.max_bytes"),
        ("[topics]\nnamespace = \"pump\"\n", "topics.namespace"),
        ("[zenoh]\nlisten = [\"localhost\"]\n", "zenoh.listen"),
    ] {
        let e = err(&format!("{BASE}{patch}"));
        assert!(e.contains(field) && e.contains("bad.toml"), "{patch}: {e}");
    }
    let e = err(&BASE.replace("slew_rpm_per_s = 100", "slew_rpm_per_s = 0"));
    assert!(e.contains("command.slew_rpm_per_s") && e.contains("(0,"), "{e}");
    let e = err(&format!("{}min_rpm = 300\n", BASE));
    assert!(e.contains("command.min_rpm"), "{e}");
    for (euler, field) in [("d2 = 0.319, b = 0.0, beta2_deg = 22.0", "plant.euler.b"), ("d2 = 0.319, b = 0.019, beta2_deg = 200.0", "plant.euler.beta2_deg")] {
        let e = err(&BASE.replace("shaft = \"wheel\"\n", &format!("shaft = \"wheel\"\neuler = {{ {euler} }}\n")));
        assert!(e.contains(field) && e.contains("bad.toml"), "{euler}: {e}");
    }
}

#[test]
fn mapping_must_name_scene_objects() {
    let mut c = default_config(None);
    c.plant.shaft = Some("propeller".into());
    let e = pumpsph_node::run_loop::prepare(c).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("plant.shaft") && e.contains("propeller") && e.contains("wheel"), "{e}");
    let mut c = default_config(None);
    c.plant.shaft = Some("casing".into());
    let e = pumpsph_node::run_loop::prepare(c).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("moving"), "{e}");
    let mut c = default_config(None);
    c.plant.discharge = Some("outlet".into());
    let e = pumpsph_node::run_loop::prepare(c).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("plant.discharge") && e.contains("outlet"), "{e}");
    let mut c = default_config(None);
    c.plant.probes = Some(vec!["upper_leg".into(), "lower_leg".into()]);
    let e = pumpsph_node::run_loop::prepare(c).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("plant.probes") && e.contains("lower_leg") && e.contains("upper_leg"), "{e}");
    let mut c = default_config(None);
    c.scene = "plants/missing.toml".into();
    let e = pumpsph_node::run_loop::prepare(c).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("missing.toml"), "{e}");
}

#[test]
fn every_node_config_in_launch_configs_loads_prepares_steps_and_publishes() {
    let dir = root().join("launch_configs");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("launch_configs") {
        let p = entry.expect("entry").path();
        if p.extension().is_some_and(|e| e == "toml") {
            let mut c = NodeConfig::load(&p).unwrap_or_else(|e| panic!("{e}"));
            c.ros2.enabled = false;
            c.zenoh.enabled = false;
            c.record.enabled = false;
            c.run.mode = pumpsph_node::config::RunMode::Free;
            // One publish period, at most 0.2 ms: the plant samples at its start and at the
            // end, and the 3D pump (5 mm, 1 ms period) runs about 30 steps instead of 150. A
            // warm start begins at its checkpoint's time.
            let start = c.initial_state_path().map_or(0.0, |ck| {
                let bytes = std::fs::read(&ck).unwrap_or_else(|e| panic!("{}: {e}", ck.display()));
                pumpsph_core::io::checkpoint::time_of(&bytes, &ck).unwrap_or_else(|e| panic!("{e}"))
            });
            c.run.end_time = Some(start + c.run.publish_period.min(2.0e-4));
            let rep = runtime().block_on(run_with(c, |_| {}));
            assert!(matches!(rep.stop, StopReason::EndTime), "{}: {:?}", p.display(), rep.stop);
            assert!(rep.samples >= 2, "{}", p.display());
            n += 1;
        }
    }
    assert!(n >= 2, "expected node_default.toml and node_lockstep.toml");
}
