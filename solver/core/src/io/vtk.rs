//! Particle snapshots as legacy VTK binary polydata (ParaView, VisIt open them directly).
//!
//! One vertex per particle with point data `velocity`, `density`, `pressure`, `kind`
//! (0 fluid, 1 fixed boundary, 2 moving boundary), `body`, `id`, and `force`: the fluid's load
//! on each boundary particle in the last step (N, N/m in 2D; what the body loads sum), zero for
//! fluid particles. Binary legacy VTK is big-endian.

use std::io::{self, Write};

use crate::bodies::BodyMotionKind;
use crate::math::{Dim, VectorOps};
use crate::simulation::Simulation;

/// Write all particles of `sim`.
pub fn write_particles<D: Dim>(sim: &Simulation<D>, w: &mut dyn Write) -> io::Result<()> {
    let f = &sim.fluid;
    let b = &sim.bound;
    let n = f.len() + b.len();
    let mut buf: Vec<u8> = Vec::with_capacity(n * 48 + 1024);
    buf.extend_from_slice(b"# vtk DataFile Version 3.0\n");
    buf.extend_from_slice(
        format!("pumpsph particles t={:.9} step={}\nBINARY\nDATASET POLYDATA\n", sim.time(), sim.step_count()).as_bytes(),
    );
    buf.extend_from_slice(format!("POINTS {n} float\n").as_bytes());
    for p in f.pos64.iter().chain(&b.pos64) {
        for x in p.to3() {
            buf.extend_from_slice(&(x as f32).to_be_bytes());
        }
    }
    buf.extend_from_slice(format!("\nVERTICES {n} {}\n", 2 * n).as_bytes());
    for i in 0..n as i32 {
        buf.extend_from_slice(&1i32.to_be_bytes());
        buf.extend_from_slice(&i.to_be_bytes());
    }
    buf.extend_from_slice(format!("\nPOINT_DATA {n}\nVECTORS velocity float\n").as_bytes());
    for v in f.vel.iter().chain(&b.vel) {
        for x in v.to3() {
            buf.extend_from_slice(&x.to_be_bytes());
        }
    }
    buf.extend_from_slice(b"\nSCALARS density float 1\nLOOKUP_TABLE default\n");
    for r in f.rho.iter().chain(&b.rho) {
        buf.extend_from_slice(&r.to_be_bytes());
    }
    buf.extend_from_slice(b"\nSCALARS pressure float 1\nLOOKUP_TABLE default\n");
    for i in 0..f.len() {
        buf.extend_from_slice(&sim.fluid_pressure(i).to_be_bytes());
    }
    for r in &b.rho {
        buf.extend_from_slice(&sim.pressure_of(*r).to_be_bytes());
    }
    buf.extend_from_slice(b"\nSCALARS kind int 1\nLOOKUP_TABLE default\n");
    for _ in 0..f.len() {
        buf.extend_from_slice(&0i32.to_be_bytes());
    }
    for body in &b.body {
        let k = match sim.bodies[*body as usize].kind {
            BodyMotionKind::Fixed => 1i32,
            BodyMotionKind::Moving => 2,
        };
        buf.extend_from_slice(&k.to_be_bytes());
    }
    buf.extend_from_slice(b"\nSCALARS body int 1\nLOOKUP_TABLE default\n");
    for _ in 0..f.len() {
        buf.extend_from_slice(&(-1i32).to_be_bytes());
    }
    for body in &b.body {
        buf.extend_from_slice(&(*body as i32).to_be_bytes());
    }
    buf.extend_from_slice(b"\nSCALARS id int 1\nLOOKUP_TABLE default\n");
    for id in f.id.iter().chain(&b.id) {
        buf.extend_from_slice(&(*id as i32).to_be_bytes());
    }
    buf.extend_from_slice(b"\nVECTORS force float\n");
    for _ in 0..f.len() * 3 {
        buf.extend_from_slice(&0f32.to_be_bytes());
    }
    for i in 0..b.len() {
        for x in sim.boundary_load(i) {
            buf.extend_from_slice(&(x as f32).to_be_bytes());
        }
    }
    buf.push(b'\n');
    w.write_all(&buf)
}
