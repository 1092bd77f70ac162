//! Everything that depends on the spatial dimension lives here.
//!
//! The solver is generic over a [`Dim`] (2 or 3); hot loops are monomorphised for each, so a
//! 2D scene pays nothing for the third component. Particle data is `f32` (see
//! ARCHITECTURE.md: density varies by < 1 %, velocities are resolved to ~1e-7 relative, and
//! halving the bytes per particle roughly halves the memory traffic of the neighbour loop,
//! which is what bounds speed on CPU). Positions are also *kept* in `f64` ("master"
//! positions, updated only by the integrator and by prescribed motion) so that long runs with
//! tiny steps do not accumulate f32 rounding: at |x| ~ 1 m the f32 ulp is 6e-8 m, and
//! 600 000 steps would random-walk ~5e-5 m, 1.5 % of a 3 mm spacing. The interaction loops
//! read an f32 copy.

use serde::{Deserialize, Serialize};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use crate::error::Result;
use crate::simulation::{Simulation, StepInfo};

/// The floating-point type of particle data.
pub type Real = f32;

/// A small fixed-size vector (f32 or f64), implemented for glam's types.
pub trait VectorOps<S>:
    Copy
    + Send
    + Sync
    + Debug
    + PartialEq
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<S, Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + Serialize
    + for<'de> Deserialize<'de>
    + 'static
{
    /// Number of components.
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;
    /// Dot product.
    fn dot(self, o: Self) -> S;
    /// Squared Euclidean length.
    fn length_squared(self) -> S;
    /// Component `i` (0-based, `i < DIM`).
    fn get(self, i: usize) -> S;
    /// Set component `i`.
    fn set(&mut self, i: usize, v: S);
    /// Build from the first `DIM` components of a 3-array.
    fn from3(a: [S; 3]) -> Self;
    /// Widen to a 3-array (missing components are zero).
    fn to3(self) -> [S; 3];
}

macro_rules! impl_vector {
    ($t:ty, $s:ty, $dim:expr, [$($i:expr => $f:ident),*]) => {
        impl VectorOps<$s> for $t {
            const DIM: usize = $dim;
            const ZERO: Self = <$t>::ZERO;
            #[inline(always)]
            fn dot(self, o: Self) -> $s { <$t>::dot(self, o) }
            #[inline(always)]
            fn length_squared(self) -> $s { <$t>::length_squared(self) }
            #[inline(always)]
            fn get(self, i: usize) -> $s { self[i] }
            #[inline(always)]
            fn set(&mut self, i: usize, v: $s) { self[i] = v; }
            #[inline(always)]
            fn from3(a: [$s; 3]) -> Self { Self { $($f: a[$i]),* } }
            #[inline(always)]
            fn to3(self) -> [$s; 3] {
                let mut out = [0.0; 3];
                $(out[$i] = self.$f;)*
                out
            }
        }
    };
}

impl_vector!(glam::Vec2, f32, 2, [0 => x, 1 => y]);
impl_vector!(glam::Vec3, f32, 3, [0 => x, 1 => y, 2 => z]);
impl_vector!(glam::DVec2, f64, 2, [0 => x, 1 => y]);
impl_vector!(glam::DVec3, f64, 3, [0 => x, 1 => y, 2 => z]);

/// A symmetric rank-2 tensor (the SPS stress and the strain rate).
pub trait SymTensor:
    Copy + Send + Sync + Debug + Default + PartialEq + Serialize + for<'de> Deserialize<'de> + 'static
{
    /// The f32 vector type it acts on.
    type V;
    /// Number of independent components (3 in 2D, 6 in 3D).
    const N: usize;
    /// Tensor-vector product `T . v`.
    fn dot_vec(&self, v: Self::V) -> Self::V;
    /// `self + s * other`.
    fn add_scaled(&self, other: &Self, s: Real) -> Self;
    /// Flat components, for I/O: 2D `[xx, xy, yy]`, 3D `[xx, xy, xz, yy, yz, zz]`.
    fn components(&self) -> &[Real];
    /// Mutable flat components.
    fn components_mut(&mut self) -> &mut [Real];
}

/// Symmetric 2x2 tensor stored as `[xx, xy, yy]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sym2(pub [Real; 3]);

/// Symmetric 3x3 tensor stored as `[xx, xy, xz, yy, yz, zz]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sym3(pub [Real; 6]);

impl SymTensor for Sym2 {
    type V = glam::Vec2;
    const N: usize = 3;
    #[inline(always)]
    fn dot_vec(&self, v: glam::Vec2) -> glam::Vec2 {
        let [xx, xy, yy] = self.0;
        glam::Vec2::new(xx * v.x + xy * v.y, xy * v.x + yy * v.y)
    }
    #[inline(always)]
    fn add_scaled(&self, o: &Self, s: Real) -> Self {
        let mut r = *self;
        for (a, b) in r.0.iter_mut().zip(o.0) {
            *a += s * b;
        }
        r
    }
    fn components(&self) -> &[Real] {
        &self.0
    }
    fn components_mut(&mut self) -> &mut [Real] {
        &mut self.0
    }
}

impl SymTensor for Sym3 {
    type V = glam::Vec3;
    const N: usize = 6;
    #[inline(always)]
    fn dot_vec(&self, v: glam::Vec3) -> glam::Vec3 {
        let [xx, xy, xz, yy, yz, zz] = self.0;
        glam::Vec3::new(
            xx * v.x + xy * v.y + xz * v.z,
            xy * v.x + yy * v.y + yz * v.z,
            xz * v.x + yz * v.y + zz * v.z,
        )
    }
    #[inline(always)]
    fn add_scaled(&self, o: &Self, s: Real) -> Self {
        let mut r = *self;
        for (a, b) in r.0.iter_mut().zip(o.0) {
            *a += s * b;
        }
        r
    }
    fn components(&self) -> &[Real] {
        &self.0
    }
    fn components_mut(&mut self) -> &mut [Real] {
        &mut self.0
    }
}

/// The spatial dimension: all dimension-specific types and constants.
pub trait Dim: Copy + Clone + Send + Sync + Debug + Default + 'static {
    /// 2 or 3.
    const D: usize;
    /// f32 vector (interaction data, velocities, forces).
    type V: VectorOps<Real>;
    /// f64 vector (master positions).
    type P: VectorOps<f64>;
    /// Symmetric tensor (SPS stress).
    type T: SymTensor<V = Self::V>;
    /// Outer-product-symmetrised velocity gradient contribution: returns the symmetric part of
    /// `dv (x) g` (i.e. `0.5 (dv_i g_j + dv_j g_i)`) as a tensor.
    fn sym_outer(dv: Self::V, g: Self::V) -> Self::T;
    /// Narrow a master position to the f32 interaction copy.
    #[inline(always)]
    fn narrow(p: Self::P) -> Self::V {
        let a = p.to3();
        Self::V::from3([a[0] as Real, a[1] as Real, a[2] as Real])
    }
    /// Widen an f32 vector.
    #[inline(always)]
    fn widen(v: Self::V) -> Self::P {
        let a = v.to3();
        Self::P::from3([a[0] as f64, a[1] as f64, a[2] as f64])
    }
    /// [`Simulation::step`] in this dimension. The two impls are plain functions, so the
    /// time-step pipeline is compiled once, here, per dimension: a crate that calls
    /// `Simulation::<D2>::step` links to it. Generic, it was instantiated again in every such
    /// crate (optimised builds share no generics), which made the physics tests' binary
    /// take as long to compile as the library.
    fn step_sim(sim: &mut Simulation<Self>) -> Result<StepInfo>;
    /// The force and rate evaluation of one step (what [`Simulation::evaluate_rates`] runs
    /// alone), compiled once per dimension for the same reason.
    fn interact_sim(sim: &mut Simulation<Self>) -> Result<()>;
}

/// Two dimensions (x, y); gravity and everything else lives in the x-y plane.
#[derive(Clone, Copy, Debug, Default)]
pub struct D2;

/// Three dimensions.
#[derive(Clone, Copy, Debug, Default)]
pub struct D3;

/// The bodies of [`Dim::step_sim`] and [`Dim::interact_sim`], written into each dimension's
/// impl: a default method would be generic again.
macro_rules! compiled_here {
    () => {
        #[inline(never)]
        fn step_sim(sim: &mut Simulation<Self>) -> Result<StepInfo> {
            sim.step_impl()
        }
        #[inline(never)]
        fn interact_sim(sim: &mut Simulation<Self>) -> Result<()> {
            sim.interact_impl()
        }
    };
}

impl Dim for D2 {
    const D: usize = 2;
    type V = glam::Vec2;
    type P = glam::DVec2;
    type T = Sym2;
    compiled_here!();
    #[inline(always)]
    fn sym_outer(dv: glam::Vec2, g: glam::Vec2) -> Sym2 {
        Sym2([dv.x * g.x, 0.5 * (dv.x * g.y + dv.y * g.x), dv.y * g.y])
    }
}

impl Dim for D3 {
    const D: usize = 3;
    type V = glam::Vec3;
    type P = glam::DVec3;
    type T = Sym3;
    compiled_here!();
    #[inline(always)]
    fn sym_outer(dv: glam::Vec3, g: glam::Vec3) -> Sym3 {
        Sym3([
            dv.x * g.x,
            0.5 * (dv.x * g.y + dv.y * g.x),
            0.5 * (dv.x * g.z + dv.z * g.x),
            dv.y * g.y,
            0.5 * (dv.y * g.z + dv.z * g.y),
            dv.z * g.z,
        ])
    }
}

/// Rotate the 3-vector `v` about the unit axis `k` by `angle` radians (Rodrigues), in f64.
pub fn rotate3(v: [f64; 3], k: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    let cross = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
    [
        v[0] * c + cross[0] * s + k[0] * kv * (1.0 - c),
        v[1] * c + cross[1] * s + k[1] * kv * (1.0 - c),
        v[2] * c + cross[2] * s + k[2] * kv * (1.0 - c),
    ]
}

/// Cross product of 3-vectors.
pub fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Dot product of 3-vectors.
pub fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Difference of 3-vectors.
pub fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Sum of 3-vectors.
pub fn add3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A 3-vector times a scalar.
pub fn scale3(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Euclidean length of a 3-vector.
pub fn norm3(a: [f64; 3]) -> f64 {
    dot3(a, a).sqrt()
}

/// Deterministic parallel reduction over `0..n`: fixed chunks of `CHUNK` indices are folded in
/// parallel, then the chunk results are combined sequentially in index order, so a floating-point
/// sum is bit-for-bit the same whatever the number of threads.
pub fn det_fold<T: Send + Sync + Copy>(
    n: usize,
    zero: T,
    fold: impl Fn(T, usize) -> T + Sync + Send,
    combine: impl Fn(T, T) -> T,
) -> T {
    use rayon::prelude::*;
    const CHUNK: usize = 4096;
    let parts: Vec<T> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).fold(zero, &fold))
        .collect();
    parts.into_iter().fold(zero, combine)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_quarter_turn_about_z() {
        let r = rotate3([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        assert!((r[0]).abs() < 1e-15 && (r[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn sym_tensor_dot_matches_full_matrix() {
        let t = D3::sym_outer(glam::Vec3::new(1.0, 2.0, 3.0), glam::Vec3::new(-1.0, 0.5, 2.0));
        let v = glam::Vec3::new(0.3, -0.7, 1.1);
        // Full symmetric matrix 0.5 (a b^T + b a^T) applied to v.
        let a = glam::Vec3::new(1.0, 2.0, 3.0);
        let b = glam::Vec3::new(-1.0, 0.5, 2.0);
        let expect = (a * b.dot(v) + b * a.dot(v)) * 0.5;
        assert!((t.dot_vec(v) - expect).length() < 1e-6);
    }
}
