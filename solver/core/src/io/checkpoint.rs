//! Checkpoints: the full state, so that a restarted run continues bit for bit.
//!
//! Layout: magic `PUMPSPH-CKPT`, format version (u32 LE), dimension (u32), then a
//! length-prefixed JSON block (setup, bodies, run state) and length-prefixed little-endian arrays
//! of both particle sets, then an FNV-1a 64 checksum of everything before it. Floats in the JSON
//! are written in shortest round-trip form, so they read back exactly.

use std::io::{self, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::bodies::Body;
use crate::error::{Result, SolverError};
use crate::math::{Dim, Real, SymTensor, VectorOps};
use crate::particles::ParticleSet;
use crate::simulation::{RunState, Setup, Simulation};

const MAGIC: &[u8; 12] = b"PUMPSPH-CKPT";
const VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Meta {
    setup: Setup,
    bodies: Vec<Body>,
    #[serde(rename = "clock")]
    run: RunState,
    #[serde(default)]
    open: Vec<crate::open_boundary::OpenBoundaryState>,
}

/// FNV-1a 64 of `bytes`.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn put_block(buf: &mut Vec<u8>, data: &[u8]) {
    buf.extend_from_slice(&(data.len() as u64).to_le_bytes());
    buf.extend_from_slice(data);
}

fn put_set<D: Dim>(buf: &mut Vec<u8>, s: &ParticleSet<D>) {
    let mut a = Vec::new();
    for p in &s.pos64 {
        for x in &p.to3()[..D::D] {
            a.extend_from_slice(&x.to_le_bytes());
        }
    }
    put_block(buf, &a);
    for vs in [&s.pos, &s.vel, &s.vel_prev] {
        let mut a = Vec::new();
        for v in vs.iter() {
            for x in &v.to3()[..D::D] {
                a.extend_from_slice(&x.to_le_bytes());
            }
        }
        put_block(buf, &a);
    }
    for rs in [&s.rho, &s.rho_prev] {
        let a: Vec<u8> = rs.iter().flat_map(|r| r.to_le_bytes()).collect();
        put_block(buf, &a);
    }
    put_block(buf, &s.id.iter().flat_map(|r| r.to_le_bytes()).collect::<Vec<u8>>());
    put_block(buf, &s.body.iter().flat_map(|r| r.to_le_bytes()).collect::<Vec<u8>>());
    let mut a = Vec::new();
    for t in &s.tau {
        for x in t.components() {
            a.extend_from_slice(&x.to_le_bytes());
        }
    }
    put_block(buf, &a);
}

fn arrays<D: Dim>(sim: &Simulation<D>) -> Vec<u8> {
    let mut buf = Vec::new();
    put_set(&mut buf, &sim.fluid);
    put_set(&mut buf, &sim.bound);
    if sim.is_incompressible() {
        // The DFSPH warm starts, one per fluid particle (empty before the first step).
        for v in [&sim.dfsph.kappa, &sim.dfsph.kappa_v] {
            put_block(&mut buf, &v.iter().flat_map(|r| r.to_le_bytes()).collect::<Vec<u8>>());
        }
    }
    buf
}

/// Serialise the full state.
pub fn write<D: Dim>(sim: &Simulation<D>, w: &mut dyn Write) -> io::Result<()> {
    let meta = Meta { setup: sim.setup().clone(), bodies: sim.bodies.clone(), run: sim.run.clone(), open: sim.open.clone() };
    let text = serde_json::to_string(&meta).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e.to_string()))?;
    let mut buf = Vec::new();
    buf.extend_from_slice(MAGIC);
    buf.extend_from_slice(&VERSION.to_le_bytes());
    buf.extend_from_slice(&(D::D as u32).to_le_bytes());
    put_block(&mut buf, text.as_bytes());
    buf.extend_from_slice(&arrays(sim));
    let h = fnv1a(&buf);
    buf.extend_from_slice(&h.to_le_bytes());
    w.write_all(&buf)
}

/// A fingerprint of the particle state, time and step (FNV-1a over the checkpoint arrays).
pub fn state_hash<D: Dim>(sim: &Simulation<D>) -> u64 {
    let mut a = arrays(sim);
    a.extend_from_slice(&sim.run.time.to_le_bytes());
    a.extend_from_slice(&sim.run.step.to_le_bytes());
    fnv1a(&a)
}

/// A little-endian reader over a file's bytes whose errors name the file (also the study's
/// resume files).
pub struct Reader<'a> {
    pub(crate) bytes: &'a [u8],
    pub(crate) at: usize,
    pub(crate) path: &'a Path,
}

impl<'a> Reader<'a> {
    /// A reader over `bytes`, read from `path` (named in its errors).
    pub fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Reader { bytes, at: 0, path }
    }

    /// Bytes read so far.
    pub fn position(&self) -> usize {
        self.at
    }

    /// Bytes left to read.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }

    /// A checkpoint error at this file.
    pub fn err(&self, reason: impl Into<String>) -> SolverError {
        SolverError::Checkpoint { path: self.path.to_path_buf(), reason: reason.into() }
    }
    /// The next `n` bytes, or an error naming the file when it is shorter.
    pub fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.bytes.len() - self.at < n {
            return Err(self.err(format!("truncated at byte {}", self.at)));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    /// The next little-endian u32.
    pub fn u32(&mut self) -> Result<u32> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    /// The next length-prefixed block.
    pub fn block(&mut self) -> Result<&'a [u8]> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        let n = u64::from_le_bytes(a);
        if n > (self.bytes.len() - self.at) as u64 {
            return Err(self.err(format!("block of {n} bytes at {} overruns the file", self.at)));
        }
        self.take(n as usize)
    }
    fn f64s(&mut self, per: usize) -> Result<Vec<[f64; 3]>> {
        let b = self.block()?;
        if b.len() % (8 * per) != 0 {
            return Err(self.err("f64 array length is not a multiple of its element size"));
        }
        Ok(b.chunks_exact(8 * per)
            .map(|c| {
                let mut out = [0.0; 3];
                for k in 0..per {
                    let mut a = [0u8; 8];
                    a.copy_from_slice(&c[8 * k..8 * k + 8]);
                    out[k] = f64::from_le_bytes(a);
                }
                out
            })
            .collect())
    }
    fn f32s(&mut self, per: usize) -> Result<Vec<Vec<f32>>> {
        let b = self.block()?;
        if b.len() % (4 * per) != 0 {
            return Err(self.err("f32 array length is not a multiple of its element size"));
        }
        Ok(b.chunks_exact(4 * per)
            .map(|c| c.chunks_exact(4).map(|x| f32::from_le_bytes([x[0], x[1], x[2], x[3]])).collect())
            .collect())
    }
}

fn read_set<D: Dim>(r: &mut Reader<'_>) -> Result<ParticleSet<D>> {
    let d = D::D;
    let to_v = |v: &Vec<f32>| D::V::from3([v[0], v[1], if d == 3 { v[2] } else { 0.0 }]);
    let pos64: Vec<D::P> = r.f64s(d)?.into_iter().map(D::P::from3).collect();
    let pos: Vec<D::V> = r.f32s(d)?.iter().map(to_v).collect();
    let vel: Vec<D::V> = r.f32s(d)?.iter().map(to_v).collect();
    let vel_prev: Vec<D::V> = r.f32s(d)?.iter().map(to_v).collect();
    let rho: Vec<Real> = r.f32s(1)?.iter().map(|v| v[0]).collect();
    let rho_prev: Vec<Real> = r.f32s(1)?.iter().map(|v| v[0]).collect();
    let idb = r.block()?;
    let id: Vec<u32> = idb.chunks_exact(4).map(|x| u32::from_le_bytes([x[0], x[1], x[2], x[3]])).collect();
    let bb = r.block()?;
    let body: Vec<u16> = bb.chunks_exact(2).map(|x| u16::from_le_bytes([x[0], x[1]])).collect();
    let tau: Vec<D::T> = r
        .f32s(<D::T as SymTensor>::N)?
        .iter()
        .map(|c| {
            let mut t = D::T::default();
            t.components_mut().copy_from_slice(c);
            t
        })
        .collect();
    let n = pos64.len();
    if [pos.len(), vel.len(), vel_prev.len(), rho.len(), rho_prev.len(), id.len(), body.len(), tau.len()]
        .iter()
        .any(|&l| l != n)
    {
        return Err(r.err("particle arrays have different lengths"));
    }
    Ok(ParticleSet { pos64, pos, vel, rho, vel_prev, rho_prev, id, body, tau, sheet: Vec::new() })
}

/// The simulated time a checkpoint was written at, read from its header block alone (the
/// file is not checked against a scene).
///
/// # Errors
/// [`SolverError`] naming `path` when the file is not a checkpoint of this format.
pub fn time_of(bytes: &[u8], path: &Path) -> Result<f64> {
    let mut r = Reader { bytes, at: 0, path };
    if bytes.len() < MAGIC.len() + 16 || &bytes[..MAGIC.len()] != MAGIC {
        return Err(r.err("not a pumpsph checkpoint (bad magic)"));
    }
    r.take(MAGIC.len())?;
    let version = r.u32()?;
    if version != VERSION {
        return Err(r.err(format!("format version {version}, this build reads {VERSION}")));
    }
    let _dim = r.u32()?;
    let text = std::str::from_utf8(r.block()?).map_err(|_| r.err("metadata is not UTF-8"))?;
    let meta: Meta = serde_json::from_str(text).map_err(|e| r.err(format!("metadata: {e}")))?;
    Ok(meta.run.time)
}

/// Restore `sim` (built from the same scene) from checkpoint bytes.
pub fn read_into<D: Dim>(sim: &mut Simulation<D>, bytes: &[u8], path: &Path) -> Result<()> {
    let mut r = Reader { bytes, at: 0, path };
    if bytes.len() < MAGIC.len() + 16 || &bytes[..MAGIC.len()] != MAGIC {
        return Err(r.err("not a pumpsph checkpoint (bad magic)"));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let mut h = [0u8; 8];
    h.copy_from_slice(tail);
    if fnv1a(body) != u64::from_le_bytes(h) {
        return Err(r.err("checksum mismatch: the file is corrupt or truncated"));
    }
    r.bytes = body;
    r.take(MAGIC.len())?;
    let version = r.u32()?;
    if version != VERSION {
        return Err(r.err(format!("format version {version}, this build reads {VERSION}")));
    }
    let dim = r.u32()?;
    if dim as usize != D::D {
        return Err(r.err(format!("checkpoint is {dim}D, the scene is {}D", D::D)));
    }
    let text = std::str::from_utf8(r.block()?).map_err(|_| r.err("metadata is not UTF-8"))?;
    let meta: Meta = serde_json::from_str(text).map_err(|e| r.err(format!("metadata: {e}")))?;
    if !same_physics(&meta.setup, sim.setup()) {
        return Err(r.err("written by a scene with different physics or numerics"));
    }
    let fluid = read_set::<D>(&mut r)?;
    let bound = read_set::<D>(&mut r)?;
    let mut dfsph = crate::simulation::DfsphCheckpoint::default();
    if sim.is_incompressible() {
        let kappa: Vec<Real> = r.f32s(1)?.iter().map(|v| v[0]).collect();
        let kappa_v: Vec<Real> = r.f32s(1)?.iter().map(|v| v[0]).collect();
        if kappa.len() != kappa_v.len() || !(kappa.is_empty() || kappa.len() == fluid.len()) {
            return Err(r.err("DFSPH warm-start arrays do not match the fluid particles"));
        }
        dfsph = crate::simulation::DfsphCheckpoint { kappa, kappa_v };
    }
    if r.at != r.bytes.len() {
        return Err(r.err("trailing bytes after the particle arrays"));
    }
    if meta.bodies.len() != sim.bodies.len() {
        return Err(r.err(format!("{} bodies in the checkpoint, {} in the scene", meta.bodies.len(), sim.bodies.len())));
    }
    sim.fluid = fluid;
    let fresh = std::mem::replace(&mut sim.bound, bound);
    sim.restore_sheets(&fresh);
    sim.restore_dfsph(dfsph);
    sim.bodies = meta.bodies;
    sim.run = meta.run;
    sim.open = meta.open;
    Ok(())
}

/// Whether a checkpoint written with `saved` may continue under `now`: the same physics and
/// numerics, except the open boundaries' control settings (pressure, velocity mode, throttle,
/// relaxation, integral time), which a restart may change, as a test rig moves its valve
/// from a settled operating point to the next. The zones' names, kinds, surfaces and depths
/// must agree: they place the buffer particles.
fn same_physics(saved: &Setup, now: &Setup) -> bool {
    if saved.open_boundaries.len() != now.open_boundaries.len() {
        return false;
    }
    let mut saved = saved.clone();
    for (s, n) in saved.open_boundaries.iter_mut().zip(&now.open_boundaries) {
        s.pressure = n.pressure;
        s.velocity = n.velocity.clone();
        s.throttle_zeta = n.throttle_zeta;
        s.relaxation = n.relaxation;
        s.integral_time = n.integral_time;
    }
    saved == *now
}
