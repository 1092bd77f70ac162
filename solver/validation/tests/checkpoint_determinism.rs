//! Checkpoint and restart continue bit for bit; runs are deterministic, whatever the thread
//! count.

mod common;

use pumpsph_scene::build;

fn run_steps(sim: &mut Box<dyn pumpsph_core::DynSimulation>, scene: &pumpsph_scene::Scene, n: usize) {
    for _ in 0..n {
        let t = sim.time();
        for b in &scene.bodies {
            if let (Some(p), Some(id)) = (&b.profile, sim.body_id(&b.name)) {
                sim.set_body_motion(id, p.omega_at(t), p.velocity).expect("motion");
            }
        }
        sim.step().expect("step");
    }
}

#[test]
fn restart_from_checkpoint_equals_uninterrupted_run() {
    let scene = common::scene("validation/paddle_torque_2d.toml");
    let mut a = build(&scene).expect("build");
    run_steps(&mut a, &scene, 150);
    let mut ckpt = Vec::new();
    a.write_checkpoint(&mut ckpt).expect("checkpoint");
    run_steps(&mut a, &scene, 120);

    let mut b = build(&scene).expect("build");
    b.read_checkpoint(&ckpt, std::path::Path::new("mem.ckpt")).expect("restore");
    assert_eq!(b.step_count(), 150);
    run_steps(&mut b, &scene, 120);
    assert_eq!(a.time().to_bits(), b.time().to_bits());
    assert_eq!(a.state_hash(), b.state_hash(), "restarted run diverged");
    let (ta, tb) = (a.bodies()[1].torque, b.bodies()[1].torque);
    assert_eq!(ta, tb);
}

#[test]
fn corrupt_or_foreign_checkpoints_are_rejected() {
    let scene = common::scene("validation/paddle_torque_2d.toml");
    let mut a = build(&scene).expect("build");
    run_steps(&mut a, &scene, 3);
    let mut ckpt = Vec::new();
    a.write_checkpoint(&mut ckpt).expect("checkpoint");
    let p = std::path::Path::new("x.ckpt");
    let mut flipped = ckpt.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x40;
    let e = build(&scene).expect("build").read_checkpoint(&flipped, p).expect_err("corrupt");
    assert!(e.to_string().contains("checksum"), "{e}");
    let e = build(&scene).expect("build").read_checkpoint(&ckpt[..ckpt.len() / 3], p).expect_err("truncated");
    assert!(e.to_string().contains("x.ckpt"), "{e}");
    let other = common::scene("validation/still_water_2d.toml");
    let e = build(&other).expect("build").read_checkpoint(&ckpt, p).expect_err("foreign");
    assert!(e.to_string().contains("different"), "{e}");
}

#[test]
fn results_are_identical_with_one_and_two_threads() {
    let scene = common::scene("validation/paddle_torque_2d.toml");
    let hash_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| {
            let mut s = build(&scene).expect("build");
            run_steps(&mut s, &scene, 200);
            (s.state_hash(), s.bodies()[1].torque)
        })
    };
    let one = hash_with(1);
    let two = hash_with(2);
    let two_again = hash_with(2);
    assert_eq!(two, two_again, "same thread count must reproduce bit for bit");
    assert_eq!(one, two, "thread count must not change the result");
}
