//! Bad input, table-driven: every bad scene or node configuration below is refused with an
//! error that names the file, the field (or the path) and what is allowed, quickly, without a
//! panic and without allocating what it asks for.

use std::path::Path;
use std::time::{Duration, Instant};

use pumpsph_integration_tests::root;
use pumpsph_node::config::NodeConfig;
use pumpsph_scene::{build, Scene};

/// What is edited: a line of a shipped scene, or the text of a node configuration.
enum Input {
    /// In `launch_configs/<fixture>`, replace the first `from` with `to`.
    Scene { fixture: &'static str, from: &'static str, to: &'static str },
    /// A node configuration's whole text.
    Node(&'static str),
}

struct Case {
    what: &'static str,
    input: Input,
    /// Every one of these must appear in the error.
    names: &'static [&'static str],
}

/// A valid node configuration of the paddle plant with `$extra` appended.
macro_rules! node_with {
    ($extra:literal) => {
        concat!("scene = \"plants/paddle_loop_2d.toml\"\n[plant]\nshaft = \"wheel\"\n[command]\nmax_rpm = 200\nslew_rpm_per_s = 100\n", $extra)
    };
}

const W2: &str = "validation/still_water_2d.toml";
const W3: &str = "validation/still_water_3d.toml";

const CASES: &[Case] = &[
    Case {
        what: "a unit slip in the spacing (1e-9 m): refused by the estimate, nothing allocated",
        input: Input::Scene { fixture: W2, from: "dp = 0.01", to: "dp = 1e-9" },
        names: &["bad.toml", "numerics.dp", "checks.max_particles", "particles"],
    },
    Case {
        what: "the 3D tank at 0.1 mm: 1e11 particles",
        input: Input::Scene { fixture: W3, from: "dp = 0.01\n", to: "dp = 0.0001\n" },
        names: &["bad.toml", "numerics.dp", "checks.max_particles"],
    },
    Case { what: "a negative spacing", input: Input::Scene { fixture: W2, from: "dp = 0.01", to: "dp = -0.01" }, names: &["bad.toml", "numerics.dp", "(0, 10]"] },
    Case { what: "a CFL number of 3", input: Input::Scene { fixture: W2, from: "cfl = 0.2", to: "cfl = 3.0" }, names: &["numerics.time_step.cfl", "(0, 1]"] },
    Case {
        what: "an unknown method tag",
        input: Input::Scene { fixture: W2, from: "model = \"fourtakas2019\"", to: "model = \"fourtakas2020\"" },
        names: &["bad.toml", "fourtakas2020", "molteni2009"],
    },
    Case {
        what: "a misspelt field",
        input: Input::Scene { fixture: W2, from: "coefsound = 10.0", to: "coefsound = 10.0\ncoefsuond = 3.0" },
        names: &["bad.toml", "coefsuond"],
    },
    Case {
        what: "a domain turned inside out",
        input: Input::Scene { fixture: W2, from: "hi = [0.5, 0.7, 0.0]", to: "hi = [-0.5, 0.7, 0.0]" },
        names: &["domain.hi[0]"],
    },
    Case {
        what: "a density band below rest density",
        input: Input::Scene { fixture: W2, from: "[initial]", to: "[checks]\ndensity_band = [1.2, 0.8]\n\n[initial]" },
        names: &["checks.density_band"],
    },
    Case {
        what: "a particle limit of zero",
        input: Input::Scene { fixture: W2, from: "[initial]", to: "[checks]\nmax_particles = 0\n\n[initial]" },
        names: &["checks.max_particles", "(0, 10000000000]"],
    },
    Case {
        what: "a mesh file that is not there",
        input: Input::Scene { fixture: W2, from: "parts = [{ kind = \"tank_walls\"", to: "parts = [{ kind = \"mesh\", path = \"no_such_tank.stl\" }, { kind = \"tank_walls\"" },
        names: &["no_such_tank.stl", "not found", "bodies[0].parts[0].path"],
    },
    Case {
        what: "a 2D scene asked for 4 dimensions",
        input: Input::Scene { fixture: W2, from: "dimensions = 2", to: "dimensions = 4" },
        names: &["scene.dimensions", "2 or 3"],
    },
    Case { what: "negative rest density", input: Input::Scene { fixture: W2, from: "[physics]", to: "[physics]\nrho0 = -1000.0" }, names: &["physics.rho0"] },
    Case {
        what: "a viscosity of 100 (a unit slip from mm^2/s)",
        input: Input::Scene { fixture: W2, from: "alpha = 0.1", to: "alpha = 100.0" },
        names: &["physics.viscosity.alpha", "[0, 10]"],
    },
    Case { what: "gravity that is not a number", input: Input::Scene { fixture: W2, from: "gravity = [0.0, -9.81, 0.0]", to: "gravity = [0.0, nan, 0.0]" }, names: &["physics.gravity"] },
    Case {
        what: "two bodies of one name",
        input: Input::Scene {
            fixture: W2,
            from: "[[fluid]]",
            to: "[[bodies]]\nname = \"tank\"\nmotion = \"fixed\"\nparts = [{ kind = \"tank_walls\", lo = [-0.03, -0.03, 0.0], hi = [0.43, 0.5, 0.0], layers = 3 }]\n\n[[fluid]]",
        },
        names: &["bodies[1].name", "tank", "unique"],
    },
    Case {
        what: "a ring fill thinner than one spacing",
        input: Input::Scene {
            fixture: W2,
            from: "shapes = [{ type = \"box\", lo = [0.0, 0.0, 0.0], hi = [0.40, 0.30, 0.0] }]",
            to: "rings = { center = [0.2, 0.15, 0.0], r_in = 0.1, r_out = 0.105 }",
        },
        names: &["bad.toml", "fluid[0].rings.r_out", "[0.11, 100]"],
    },
    Case {
        what: "a ring fill in 3D",
        input: Input::Scene {
            fixture: W3,
            from: "shapes = [{ type = \"box\", lo = [0.0, 0.0, 0.0], hi = [0.19, 0.19, 0.19] }]",
            to: "rings = { center = [0.1, 0.1, 0.1], r_out = 0.05 }",
        },
        names: &["bad.toml", "fluid[0].rings.kind", "2D"],
    },
    Case {
        what: "a sheet wall with no edge",
        input: Input::Scene {
            fixture: W2,
            from: "{ kind = \"tank_walls\", lo = [-0.03, -0.03, 0.0], hi = [0.43, 0.5, 0.0], layers = 3, open = [\"+y\"] }",
            to: "{ kind = \"sheet\", corner = [0.2, 0.0, 0.0], edges = [] }",
        },
        names: &["bad.toml", "bodies[0].parts[0].edges", "1 edge"],
    },
    Case {
        what: "a sheet wall shorter than the spacing",
        input: Input::Scene {
            fixture: W2,
            from: "{ kind = \"tank_walls\", lo = [-0.03, -0.03, 0.0], hi = [0.43, 0.5, 0.0], layers = 3, open = [\"+y\"] }",
            to: "{ kind = \"sheet\", corner = [0.2, 0.0, 0.0], edges = [[0.0, 0.001, 0.0]] }",
        },
        names: &["bad.toml", "bodies[0].parts[0].edges[0]", "[0.01, 1000]"],
    },
    Case { what: "an Euler step every 0 steps", input: Input::Scene { fixture: W2, from: "euler_every = 40", to: "euler_every = 0" }, names: &["numerics.integrator.euler_every"] },
    Case { what: "a node config with an unknown section field", input: Input::Node("scene = \"plants/paddle_loop_2d.toml\"\n[run]\nspeed = 3\n"), names: &["bad.toml", "speed"] },
    Case {
        what: "an unknown sampling mode",
        input: Input::Node("scene = \"plants/paddle_loop_2d.toml\"\n[plant]\nsampling = \"sometimes\"\n"),
        names: &["bad.toml", "sometimes", "mean", "instantaneous"],
    },
    Case { what: "a speed limit that is a word", input: Input::Node("scene = \"x.toml\"\n[command]\nmax_rpm = \"fast\"\n"), names: &["bad.toml", "max_rpm"] },
    Case { what: "a negative publish period", input: Input::Node(node_with!("[run]\npublish_period = -1\n")), names: &["bad.toml", "run.publish_period"] },
    Case { what: "a zero slew limit", input: Input::Node("scene = \"plants/paddle_loop_2d.toml\"\n[plant]\nshaft = \"wheel\"\n[command]\nmax_rpm = 200\nslew_rpm_per_s = 0\n"), names: &["command.slew_rpm_per_s", "(0,"] },
    Case { what: "a recording cap of 10 bytes", input: Input::Node(node_with!("[record]\nmax_bytes = 10\n")), names: &["bad.toml", "record.max_bytes"] },
    Case { what: "a Zenoh endpoint without a protocol", input: Input::Node(node_with!("[zenoh]\nlisten = [\"localhost\"]\n")), names: &["bad.toml", "zenoh.listen"] },
    Case { what: "a warm start from a missing checkpoint", input: Input::Node(node_with!("[run]\ninitial_state = \"no/such.ckpt\"\n")), names: &["bad.toml", "run.initial_state", "does not exist"] },
    Case { what: "a topic namespace without its slash", input: Input::Node(node_with!("[topics]\nnamespace = \"pump\"\n")), names: &["bad.toml", "topics.namespace"] },
];

/// The error `input` gives, and how long it took to give it.
fn error_of(input: &Input) -> (Option<String>, Duration) {
    let t0 = Instant::now();
    let e = match input {
        Input::Scene { fixture, from, to } => {
            let path = root().join("launch_configs").join(fixture);
            let text = std::fs::read_to_string(&path).expect("fixture");
            assert!(text.contains(from), "{fixture} lacks `{from}`");
            let edited = text.replacen(from, to, 1);
            Scene::from_toml(&edited, "bad.toml", path.parent().expect("dir")).and_then(|s| build(&s).map(|_| ())).err().map(|e| e.to_string())
        }
        Input::Node(text) => NodeConfig::from_toml(text, Path::new("bad.toml")).err().map(|e| e.to_string()),
    };
    (e, t0.elapsed())
}

#[test]
fn every_bad_input_is_refused_quickly_naming_file_field_and_range() {
    assert!(CASES.len() >= 16, "the table is the test: keep at least 16 kinds of bad input");
    let mut failures = Vec::new();
    for c in CASES {
        let (e, took) = error_of(&c.input);
        match e {
            None => failures.push(format!("{}: accepted", c.what)),
            Some(e) => {
                let missing: Vec<&str> = c.names.iter().copied().filter(|n| !e.contains(n)).collect();
                if !missing.is_empty() {
                    failures.push(format!("{}: the error lacks {missing:?}: {e}", c.what));
                }
            }
        }
        // An estimate refuses at once; a build of the asked-for particles would take minutes.
        if took > Duration::from_secs(5) {
            failures.push(format!("{}: took {took:?} to refuse", c.what));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_estimate_bounds_what_the_shipped_scenes_build() {
    for rel in [W2, W3, "pump/pump_2d.toml", "benchmark/dambreak_dualsphysics.toml"] {
        let s = Scene::load(&root().join("launch_configs").join(rel)).expect("scene");
        let sim = build(&s).expect("build");
        let n = (sim.fluid_count() + sim.boundary_count()) as f64;
        let est = s.particle_estimate();
        assert!(est >= n, "{rel}: estimate {est} below the {n} particles built");
        // Shipped scenes stay far below the default limit; the bound is loose where a 3D
        // domain is mostly air (CaseDambreak: 5.1 million nodes for 171 665 particles).
        assert!(est < 2.0e7, "{rel}: estimate {est} above the default checks.max_particles");
        assert!(est <= 50.0 * n, "{rel}: estimate {est} is no bound worth having for {n} particles");
    }
}

#[test]
fn garbage_mesh_is_an_error_not_a_panic() {
    let dir = pumpsph_integration_tests::scratch("bad-mesh");
    std::fs::write(dir.join("junk.stl"), b"solid junk\nfacet normal 0 0 1\nouter loop\nvertex 1 2\n").expect("write");
    let text = std::fs::read_to_string(root().join("launch_configs").join(W3)).expect("read").replacen(
        "parts = [{ kind = \"tank_walls\"",
        "parts = [{ kind = \"mesh\", path = \"junk.stl\" }, { kind = \"tank_walls\"",
        1,
    );
    let scene = Scene::from_toml(&text, "bad.toml", &dir).expect("parses: the mesh is read at build time");
    let e = build(&scene).map(|_| ()).expect_err("junk mesh");
    assert!(e.to_string().contains("junk.stl"), "{e}");
}
