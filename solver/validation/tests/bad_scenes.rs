//! Bad scene values give a clear error naming the file, the field and the allowed range.

mod common;

use pumpsph_solver::scene::{build, Scene};

fn load_edited(from: &str, to: &str) -> String {
    let path = common::config("validation/still_water_2d.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    assert!(text.contains(from), "fixture lacks `{from}`");
    let edited = text.replacen(from, to, 1);
    match Scene::from_toml(&edited, "bad.toml", path.parent().expect("dir")).and_then(|s| build(&s).map(|_| ())) {
        Ok(()) => panic!("`{to}` was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn negative_dp_names_field_and_range() {
    let e = load_edited("dp = 0.01", "dp = -0.01");
    assert!(e.contains("bad.toml") && e.contains("numerics.dp") && e.contains("(0, 10]"), "{e}");
}

#[test]
fn cfl_of_three_is_rejected() {
    let e = load_edited("cfl = 0.2", "cfl = 3.0");
    assert!(e.contains("numerics.time_step.cfl") && e.contains("(0, 1]"), "{e}");
}

#[test]
fn unknown_method_tag_is_rejected_with_the_choices() {
    let e = load_edited("model = \"fourtakas2019\"", "model = \"fourtakas2020\"");
    assert!(e.contains("bad.toml") && e.contains("fourtakas2020") && e.contains("molteni2009"), "{e}");
}

#[test]
fn unknown_field_is_rejected() {
    let e = load_edited("coefsound = 10.0", "coefsound = 10.0\ncoefsuond = 3.0");
    assert!(e.contains("coefsuond"), "{e}");
}

#[test]
fn missing_stl_names_the_path() {
    let e = load_edited(
        "parts = [{ kind = \"tank_walls\"",
        "parts = [{ kind = \"mesh\", path = \"no_such_tank.stl\" }, { kind = \"tank_walls\"",
    );
    assert!(e.contains("no_such_tank.stl") && e.contains("not found") && e.contains("bodies[0].parts[0].path"), "{e}");
}

#[test]
fn garbage_mesh_is_an_error_not_a_panic() {
    let dir = std::env::temp_dir().join(format!("pumpsph-bad-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    std::fs::write(dir.join("junk.stl"), b"solid junk\nfacet normal 0 0 1\nouter loop\nvertex 1 2\n").expect("write");
    let path = common::config("validation/still_water_3d.toml");
    let text = std::fs::read_to_string(&path).expect("read").replacen(
        "parts = [{ kind = \"tank_walls\"",
        "parts = [{ kind = \"mesh\", path = \"junk.stl\" }, { kind = \"tank_walls\"",
        1,
    );
    let scene = Scene::from_toml(&text, "bad.toml", &dir).expect("parses: the mesh is read at build time");
    let e = build(&scene).map(|_| ()).expect_err("junk mesh");
    assert!(e.to_string().contains("junk.stl"), "{e}");
}

#[test]
fn inverted_domain_and_band_are_rejected() {
    let e = load_edited("hi = [0.5, 0.7, 0.0]", "hi = [-0.5, 0.7, 0.0]");
    assert!(e.contains("domain.hi[0]"), "{e}");
    let e = load_edited("[initial]", "[checks]\ndensity_band = [1.2, 0.8]\n\n[initial]");
    assert!(e.contains("checks.density_band"), "{e}");
}
