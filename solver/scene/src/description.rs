//! The scene schema and its validation.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use pumpsph_core::error::{Result, SolverError};
use pumpsph_core::validate::range_violation;
use pumpsph_geometry::shapes::Shape;
use pumpsph_core::kernels::KernelKind;
use pumpsph_core::measure::{Section, SectionShape};
use pumpsph_core::params::{Checks, DensityDiffusion, Integrator, Shifting, ShiftingMode, TimeStep, Viscosity};

/// A whole scene file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Identity.
    pub scene: SceneMeta,
    /// Numerical settings.
    pub numerics: NumericsSpec,
    /// Physical settings.
    pub physics: PhysicsSpec,
    /// Domain box and periodicity.
    pub domain: DomainSpec,
    /// Failure detection.
    #[serde(default)]
    pub checks: ChecksSpec,
    /// Initial conditions.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Boundary bodies, generated in order.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Fluid regions, filled after the bodies on the free lattice nodes.
    #[serde(default)]
    pub fluid: Vec<FluidSpec>,
    /// Point probes.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Flow sections.
    #[serde(default)]
    pub sections: Vec<Section>,
    /// Inlet and outlet zones.
    #[serde(default)]
    pub open_boundaries: Vec<pumpsph_core::open_boundary::OpenBoundarySpec>,
    /// Design parameters of a parametric 3D pump, used by `impeller3d` and `casing3d` parts.
    #[serde(default)]
    pub pump3d: Option<pumpsph_pump::pump3d::Pump3d>,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSpec,
    /// Run length.
    #[serde(default)]
    pub run: RunSpec,
    /// Directory of the scene file (for relative mesh paths); not part of the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// Name of the scene file for error messages; not part of the file.
    #[serde(skip)]
    pub file: String,
}

/// `[scene]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneMeta {
    /// Short name (used for output file names).
    pub name: String,
    /// 2 or 3.
    pub dimensions: usize,
    /// Free text: what the scene is for and why its resolution was chosen.
    #[serde(default)]
    pub description: String,
}

/// `[numerics]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Particle spacing (m), > 0.
    pub dp: f64,
    /// h = coefh sqrt(D) dp, in [0.5, 3]; default 1.
    #[serde(default = "one")]
    pub coefh: f64,
    /// `cubic_spline` or `wendland_c2`; default cubic_spline.
    #[serde(default = "default_kernel")]
    pub kernel: KernelKind,
    /// `{ scheme = "verlet", euler_every = 40 }` or `{ scheme = "symplectic" }`.
    #[serde(default = "default_integrator")]
    pub integrator: Integrator,
    /// `{ mode = "variable", cfl = 0.2 }` or `{ mode = "fixed", dt = ... }`.
    #[serde(default = "default_time_step")]
    pub time_step: TimeStep,
    /// Smallest acceptable step (s); default 1e-9.
    #[serde(default = "default_dt_min")]
    pub dt_min: f64,
    /// eta^2 / h^2 of the singularity guard, in [1e-6, 0.1]; default 0.01.
    #[serde(default = "default_eta2")]
    pub eta2_coef: f64,
}

fn default_eta2() -> f64 {
    0.01
}

fn one() -> f64 {
    1.0
}
fn default_kernel() -> KernelKind {
    KernelKind::CubicSpline
}
fn default_integrator() -> Integrator {
    Integrator::Verlet { euler_every: 40 }
}
fn default_time_step() -> TimeStep {
    TimeStep::Variable { cfl: 0.2 }
}
fn default_dt_min() -> f64 {
    1e-9
}

/// `[physics]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSpec {
    /// Reference density (kg/m^3); default 1000.
    #[serde(default = "default_rho0")]
    pub rho0: f64,
    /// Tait exponent; default 7.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Gravity (m/s^2); in 2D the y axis is vertical by convention.
    pub gravity: [f64; 3],
    /// Reference flow speed (m/s): sqrt(g H) for a dam break, blade tip speed for a pump.
    pub speed_ref: f64,
    /// c0 = coefsound * speed_ref; default 10.
    #[serde(default = "default_coefsound")]
    pub coefsound: f64,
    /// Explicit sound speed (m/s), overriding coefsound.
    #[serde(default)]
    pub c0: Option<f64>,
    /// Viscosity model.
    pub viscosity: Viscosity,
    /// Density diffusion; default none.
    #[serde(default = "default_dd")]
    pub density_diffusion: DensityDiffusion,
    /// Shifting; default none.
    #[serde(default)]
    pub shifting: Shifting,
    /// Background pressure (Pa); default 0.
    #[serde(default)]
    pub background_pressure: f64,
    /// Monaghan's tensile correction in the pressure term (DualSPHysics applies it with the
    /// cubic spline kernel); default off. See `params::Physics::tensile_correction`.
    #[serde(default)]
    pub tensile_correction: bool,
}

fn default_rho0() -> f64 {
    1000.0
}
fn default_gamma() -> f64 {
    7.0
}
fn default_coefsound() -> f64 {
    10.0
}
fn default_dd() -> DensityDiffusion {
    DensityDiffusion::None
}

/// `[domain]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Lower corner (m): fluid below is removed and counted.
    pub lo: [f64; 3],
    /// Upper corner (m).
    pub hi: [f64; 3],
    /// Periodic in x over `[lo, hi]`.
    #[serde(default)]
    pub periodic_x: Option<[f64; 2]>,
    /// Periodic in y.
    #[serde(default)]
    pub periodic_y: Option<[f64; 2]>,
    /// Periodic in z.
    #[serde(default)]
    pub periodic_z: Option<[f64; 2]>,
    /// Lattice origin (m); default the domain's lower corner... rounded: default [0, 0, 0].
    #[serde(default)]
    pub lattice_origin: [f64; 3],
}

/// `[checks]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChecksSpec {
    /// Density band as a ratio of rho0; default [0.5, 2.0].
    #[serde(default = "default_band")]
    pub density_band: [f64; 2],
    /// Penetration threshold as a fraction of dp; default 0.1 (0 disables).
    #[serde(default = "default_pen")]
    pub penetration_fraction: f64,
    /// Largest fraction of fluid that may leave the domain; default 0.05.
    #[serde(default = "default_lost")]
    pub max_lost_fraction: f64,
    /// Largest particle count the scene may build, checked against an estimate before anything
    /// is allocated (see [`Scene::particle_estimate`]); default 20 million (about 8 GB while
    /// building).
    #[serde(default = "default_max_particles")]
    pub max_particles: u64,
}

fn default_band() -> [f64; 2] {
    [0.5, 2.0]
}
fn default_pen() -> f64 {
    0.1
}
fn default_lost() -> f64 {
    0.05
}
fn default_max_particles() -> u64 {
    20_000_000
}

/// Bytes per particle a build and its first steps take at most (particle state, the lattice's
/// occupancy set, the cell grid and the interaction outputs), for the estimate in errors.
pub const BUILD_BYTES_PER_PARTICLE: f64 = 400.0;

/// Wall layers a scene may place beyond its domain box on each side, for the estimate.
const ESTIMATE_MARGIN_LAYERS: f64 = 8.0;

impl Default for ChecksSpec {
    fn default() -> Self {
        Self {
            density_band: default_band(),
            penetration_fraction: default_pen(),
            max_lost_fraction: default_lost(),
            max_particles: default_max_particles(),
        }
    }
}

impl From<&ChecksSpec> for Checks {
    fn from(c: &ChecksSpec) -> Self {
        Checks {
            density_band: c.density_band,
            penetration_fraction: c.penetration_fraction,
            max_lost_fraction: c.max_lost_fraction,
        }
    }
}

/// `[initial]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Start with the hydrostatic density of a free surface at this height (m, along -g).
    #[serde(default)]
    pub hydrostatic_surface: Option<f64>,
    /// Start every fluid and boundary particle at this pressure (Pa; added to the hydrostatic
    /// pressure when both are given). A closed loop between pressure zones should start at the
    /// zones' pressure, so that the inlet does not first have to fill it from rest density
    /// (with the density coupling the buffers would hold that jump instead of relaxing it).
    #[serde(default)]
    pub pressure: Option<f64>,
}

/// One part of a body's boundary particles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PartSpec {
    /// Walls of a box tank, `layers` thick inside `[lo, hi]` (or, with `outside`, beyond its
    /// faces), faces in `open` left out.
    TankWalls {
        /// Lower corner (m).
        lo: [f64; 3],
        /// Upper corner (m).
        hi: [f64; 3],
        /// Wall thickness in particles (1-10); default 1.
        #[serde(default = "pumpsph_core::validate::defaults::one_usize")]
        layers: usize,
        /// Open faces: "-x", "+x", "-y", "+y", "-z", "+z".
        #[serde(default)]
        open: Vec<String>,
        /// Put the layers beyond the box's faces, so that the box is the fluid's space at every
        /// spacing and layer count; default false: inside the box, where the walls take the
        /// tank's inner `layers` dp of every closed face (and of the fluid shapes that reach it).
        #[serde(default)]
        outside: bool,
    },
    /// A solid region (all lattice nodes inside).
    Solid {
        /// Union of shapes.
        shapes: Vec<Shape>,
        /// Shapes removed.
        #[serde(default)]
        minus: Vec<Shape>,
    },
    /// A shell `layers` thick just inside the region's surface.
    Shell {
        /// Union of shapes.
        shapes: Vec<Shape>,
        /// Shapes removed.
        #[serde(default)]
        minus: Vec<Shape>,
        /// Thickness in particles (1-10); default 1.
        #[serde(default = "pumpsph_core::validate::defaults::one_usize")]
        layers: usize,
    },
    /// 2D only: the blades of a parametric impeller (see `geometry::pump2d`).
    Impeller2d(pumpsph_pump::pump2d::Impeller2d),
    /// 2D only: a parametric spiral volute with tongue and discharge channel.
    Volute2d(pumpsph_pump::pump2d::Volute2d),
    /// 3D only: the blades and shrouds of the scene's `[pump3d]` impeller (see
    /// `geometry::pump3d`). The body's axis must be +z.
    Impeller3d {},
    /// 3D only: the casing (volute, diffuser, discharge and suction pipes) of the scene's
    /// `[pump3d]`, `layers` particles thick.
    Casing3d {
        /// Wall thickness in particles (1-10); default 2.
        #[serde(default = "pumpsph_core::validate::defaults::two_usize")]
        layers: usize,
    },
    /// 2D only: particles on concentric rings filling an annulus (or, with `r_in = 0`, a
    /// disc), spaced `dp` (see `geometry::lattice::ring_points`): circular walls and turning
    /// cylinders without lattice staircases. The annulus's lattice nodes are taken (no fluid or
    /// later body fills them), and the body's particles from its other parts inside the
    /// annulus are replaced by the rings.
    Rings(RingFill),
    /// A flat wall one particle thick, wetted on both sides (see
    /// `pumpsph_core::simulation::Simulation::add_sheet`): a segment (2D) or rectangle (3D)
    /// of particles at most `dp` apart, off the lattice, whose lattice nodes within half a
    /// spacing are taken (no fluid or later body fills them). A thin plate keeps its place and
    /// the water on each side its own pressure at any spacing. WCSPH only.
    Sheet {
        /// One corner (m).
        corner: [f64; 3],
        /// The edges from the corner (m): one in 2D, two perpendicular ones in 3D, each at least
        /// one spacing long.
        edges: Vec<[f64; 3]>,
    },
    /// A closed triangle mesh (binary/ASCII STL or legacy VTK polydata).
    Mesh {
        /// Path, relative to the scene file.
        path: PathBuf,
        /// Scale factor applied first; default 1.
        #[serde(default = "one")]
        scale: f64,
        /// Rotation about x, then y, then z (degrees).
        #[serde(default)]
        rotate_deg: [f64; 3],
        /// Translation applied last (m).
        #[serde(default)]
        translate: [f64; 3],
        /// Wall thickness in particles (1-10); default 1.
        #[serde(default = "pumpsph_core::validate::defaults::one_usize")]
        layers: usize,
        /// In 2D: the mesh is sliced by the plane through this point with normal
        /// `slice_normal`, `slice_x` giving the 2D x direction.
        #[serde(default)]
        slice_point: Option<[f64; 3]>,
        /// Normal of the slicing plane (2D only).
        #[serde(default)]
        slice_normal: Option<[f64; 3]>,
        /// In-plane x direction of the slice (2D only).
        #[serde(default)]
        slice_x: Option<[f64; 3]>,
    },
}


impl PartSpec {
    /// A `mesh` part's triangles as the scene places them: the file at `path` relative to
    /// `base_dir` (the scene's directory), scaled, rotated and translated. `None` for other
    /// kinds of part.
    ///
    /// # Errors
    /// The mesh file's read or parse error.
    pub fn placed_mesh(&self, base_dir: &Path) -> Option<Result<pumpsph_geometry::mesh::TriMesh>> {
        let PartSpec::Mesh { path, scale, rotate_deg, translate, .. } = self else { return None };
        Some(pumpsph_geometry::mesh::TriMesh::load(&base_dir.join(path)).map(|m| m.transformed(*scale, *rotate_deg, *translate)))
    }
}

/// An annulus filled with particles on concentric rings (2D): `rings` of a body part or of a
/// `[[fluid]]` region.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingFill {
    /// Centre (m).
    pub center: [f64; 3],
    /// Inner radius (m, >= 0; 0 fills a disc).
    #[serde(default)]
    pub r_in: f64,
    /// Outer radius (m): at least one spacing beyond `r_in`.
    pub r_out: f64,
}

impl RingFill {
    /// Whether a point lies in the annulus (on the plane of the rings).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let r = ((p[0] - self.center[0]).powi(2) + (p[1] - self.center[1]).powi(2)).sqrt();
        r >= self.r_in && r <= self.r_out
    }

    /// Check against the scene: 2D, finite, `0 <= r_in`, `r_out - r_in >= dp`, inside the
    /// domain box.
    fn check(&self, c: &Checker, f: &str, dim: usize, dp: f64, domain: &DomainSpec) -> Result<()> {
        if dim != 2 {
            return Err(c.err(&format!("{f}.kind"), "rings", "is a 2D part or fill: use an annulus shape or a mesh in 3D"));
        }
        c.finite3(&format!("{f}.center"), self.center)?;
        c.range(&format!("{f}.r_in"), self.r_in, 0.0, 100.0, false)?;
        c.range(&format!("{f}.r_out"), self.r_out, self.r_in + dp, 100.0, false)?;
        for k in 0..2 {
            if self.center[k] - self.r_out < domain.lo[k] || self.center[k] + self.r_out > domain.hi[k] {
                return Err(c.err(&format!("{f}.r_out"), self.r_out, "must keep the rings inside the domain box"));
            }
        }
        Ok(())
    }
}

/// Check a `sheet` part: as many edges as the sheet has dimensions, finite, each at least
/// `dp`, perpendicular in 3D and in the plane in 2D, the sheet inside the domain box; WCSPH.
#[allow(clippy::too_many_arguments)]
fn check_sheet(c: &Checker, f: &str, dim: usize, dp: f64, integrator: Integrator, domain: &DomainSpec, corner: [f64; 3], edges: &[[f64; 3]]) -> Result<()> {
    if matches!(integrator, Integrator::Dfsph(_)) {
        return Err(c.err(&format!("{f}.kind"), "sheet", "is not available under DFSPH (its walls are lattices a kernel support deep): use a shell or solid part"));
    }
    if edges.len() != dim - 1 {
        return Err(c.err(&format!("{f}.edges"), edges.len(), &format!("must hold {} edge(s) in {dim}D", dim - 1)));
    }
    c.finite3(&format!("{f}.corner"), corner)?;
    if dim == 2 && corner[2] != 0.0 {
        return Err(c.err(&format!("{f}.corner[2]"), corner[2], "must be 0 in 2D"));
    }
    for (k, e) in edges.iter().enumerate() {
        c.finite3(&format!("{f}.edges[{k}]"), *e)?;
        if dim == 2 && e[2] != 0.0 {
            return Err(c.err(&format!("{f}.edges[{k}][2]"), e[2], "must be 0 in 2D"));
        }
        let len = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        c.range(&format!("{f}.edges[{k}]"), len, dp, 1e3, false)?;
    }
    if dim == 3 {
        let (a, b) = (edges[0], edges[1]);
        let cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / ((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2])).sqrt();
        if cos.abs() > 1e-6 {
            return Err(c.err(&format!("{f}.edges"), format!("{edges:?}"), "must be perpendicular (a rectangle)"));
        }
    }
    let corners: Vec<[f64; 3]> = match edges {
        [a] => vec![corner, [corner[0] + a[0], corner[1] + a[1], corner[2] + a[2]]],
        [a, b, ..] => (0..4)
            .map(|m| {
                let (s, t) = ((m & 1) as f64, (m >> 1) as f64);
                [0, 1, 2].map(|k| corner[k] + s * a[k] + t * b[k])
            })
            .collect(),
        [] => vec![corner],
    };
    for q in corners {
        for k in 0..dim {
            if q[k] < domain.lo[k] || q[k] > domain.hi[k] {
                return Err(c.err(&format!("{f}.corner"), format!("{corner:?}"), "must keep the sheet inside the domain box"));
            }
        }
    }
    Ok(())
}

/// `[[bodies]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name.
    pub name: String,
    /// `fixed` or `moving`.
    pub motion: pumpsph_core::bodies::BodyMotionKind,
    /// Rotation centre / torque reference point (m).
    #[serde(default)]
    pub center: [f64; 3],
    /// Rotation axis (3D); 2D always +z.
    #[serde(default = "z_axis")]
    pub axis: [f64; 3],
    /// The particles.
    pub parts: Vec<PartSpec>,
    /// Scripted motion (moving bodies).
    #[serde(default)]
    pub profile: Option<MotionProfile>,
}

fn z_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// A scripted motion: piecewise-linear speed in rpm about the body's axis, and a constant
/// translation velocity.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionProfile {
    /// `[[t (s), rpm], ...]`, times increasing; held constant after the last point.
    #[serde(default)]
    pub rpm: Vec<[f64; 2]>,
    /// Translation velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
}

impl MotionProfile {
    /// Angular velocity (rad/s) at time `t`.
    pub fn omega_at(&self, t: f64) -> f64 {
        rpm_to_rad_s(piecewise_linear(&self.rpm, t))
    }
}

/// rpm to rad/s.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * 2.0 * std::f64::consts::PI / 60.0
}

/// Linear interpolation in a table of `[x, y]` rows (constant beyond the ends; 0 if empty).
pub fn piecewise_linear(table: &[[f64; 2]], t: f64) -> f64 {
    let Some(first) = table.first() else { return 0.0 };
    if t <= first[0] {
        return first[1];
    }
    for w in table.windows(2) {
        let ([t0, y0], [t1, y1]) = (w[0], w[1]);
        if t <= t1 {
            return if t1 > t0 { y0 + (y1 - y0) * (t - t0) / (t1 - t0) } else { y1 };
        }
    }
    table.last().map(|r| r[1]).unwrap_or(0.0)
}

/// `[[fluid]]`: a region filled with fluid on the free lattice nodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Union of shapes (omit with `flood`).
    #[serde(default)]
    pub shapes: Vec<Shape>,
    /// Shapes removed.
    #[serde(default)]
    pub minus: Vec<Shape>,
    /// Flood fill from a seed point over free lattice nodes, limited to a box (for regions
    /// bounded by meshes).
    #[serde(default)]
    pub flood: Option<FloodSpec>,
    /// 2D: fill an annulus with particles on concentric rings instead of the lattice (with
    /// ring walls beside it, so that the fluid meets them without a staircase); excludes
    /// `shapes` and `flood`. The rings do not avoid other bodies' particles: keep the annulus
    /// clear of lattice bodies (ring walls that end at its radii are what it is for).
    #[serde(default)]
    pub rings: Option<RingFill>,
    /// Initial velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// The region may hold no lattice node at coarse resolutions (a film thinner than dp,
    /// like a wet bed): then it is left out instead of being an error.
    #[serde(default)]
    pub optional: bool,
    /// This region's free surface for the initial hydrostatic pressure (m, along -g), where
    /// it differs from `[initial] hydrostatic_surface`: a thin bed in front of a reservoir
    /// starts at its own depth's pressure, not the reservoir's. The walls beside it take the
    /// surface of the water nearest them.
    #[serde(default)]
    pub hydrostatic_surface: Option<f64>,
}

/// Flood-fill settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloodSpec {
    /// Seed point (m): must be in free space.
    pub seed: [f64; 3],
    /// Limiting box lower corner (m).
    pub lo: [f64; 3],
    /// Limiting box upper corner (m).
    pub hi: [f64; 3],
}

/// `[[probes]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Name.
    pub name: String,
    /// Point (m).
    pub point: [f64; 3],
    /// `"fluid"` (default: a point in the flow) or `"wall"` (a tap or gauge on a wall: the
    /// fluid's pressure extrapolated to the point, `pumpsph_core::measure::probes`).
    #[serde(default)]
    pub mode: pumpsph_core::measure::ProbeMode,
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output directory, relative to the working directory; default `out/<scene name>`.
    #[serde(default)]
    pub dir: Option<PathBuf>,
    /// Particle snapshot (VTK) interval (s); 0 = none (default).
    #[serde(default)]
    pub snapshot_every: f64,
    /// Measurement time-series (CSV) interval (s); default 0.001.
    #[serde(default = "default_series")]
    pub series_every: f64,
    /// Checkpoint interval (s); 0 = none (default).
    #[serde(default)]
    pub checkpoint_every: f64,
}

fn default_series() -> f64 {
    1e-3
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { dir: None, snapshot_every: 0.0, series_every: default_series(), checkpoint_every: 0.0 }
    }
}

/// `[run]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated end time (s); default 1.
    #[serde(default = "one")]
    pub end_time: f64,
}

impl Default for RunSpec {
    fn default() -> Self {
        Self { end_time: 1.0 }
    }
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn err(&self, field: &str, value: impl std::fmt::Display, allowed: &str) -> SolverError {
        SolverError::SceneValue {
            file: self.file.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// `lo < v <= hi` (open below) or `lo <= v <= hi`.
    fn range(&self, field: &str, v: f64, lo: f64, hi: f64, open_lo: bool) -> Result<()> {
        match range_violation(v, lo, hi, open_lo) {
            None => Ok(()),
            Some(allowed) => Err(self.err(field, v, &allowed)),
        }
    }

    fn finite3(&self, field: &str, v: [f64; 3]) -> Result<()> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(self.err(field, format!("{v:?}"), "must be finite"))
        }
    }
}

impl Scene {
    /// Parse a scene from TOML text. `file` names it in errors; `base_dir` resolves mesh paths.
    pub fn from_toml(text: &str, file: &str, base_dir: &Path) -> Result<Scene> {
        let mut s: Scene =
            toml::from_str(text).map_err(|e| SolverError::SceneSyntax { file: file.to_string(), message: e.to_string() })?;
        s.base_dir = base_dir.to_path_buf();
        s.file = file.to_string();
        s.validate()?;
        Ok(s)
    }

    /// Build a scene from an already parsed (and perhaps overridden) TOML table, checked like
    /// a file. `file` names it in errors; `base_dir` resolves mesh paths.
    pub fn from_table(table: &toml::Table, file: &str, base_dir: &Path) -> Result<Scene> {
        let body = toml::to_string(table).map_err(|e| SolverError::InvalidArgument(e.to_string()))?;
        Scene::from_toml(&body, file, base_dir)
    }

    /// Read and parse a scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| SolverError::io(path, e))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scene::from_toml(&text, &path.display().to_string(), &base)
    }

    /// The same scene at spacing `dp` (m), checked again: the spacing decides what a scene
    /// accepts (gaps, slits, wall layers).
    pub fn with_dp(mut self, dp: f64) -> Result<Scene> {
        self.numerics.dp = dp;
        self.validate()?;
        Ok(self)
    }

    /// Serialise back to TOML (what the node stores as MCAP metadata).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// An upper bound of the particles the scene builds, computed from the domain box and the
    /// spacing alone, before anything is allocated: the lattice nodes of the domain grown by
    /// the wall layers a scene may put beyond it (fluid fills lattice nodes, walls take about
    /// one particle per node they cover). Bodies placed far outside the domain are not counted.
    pub fn particle_estimate(&self) -> f64 {
        let (dm, dp) = (&self.domain, self.numerics.dp);
        (0..self.scene.dimensions.min(3))
            .map(|k| ((dm.hi[k] - dm.lo[k]) / dp).max(0.0).ceil() + 1.0 + 2.0 * ESTIMATE_MARGIN_LAYERS)
            .product()
    }

    /// Check every value against its allowed range.
    pub fn validate(&self) -> Result<()> {
        let c = Checker { file: &self.file };
        let d = self.scene.dimensions;
        if d != 2 && d != 3 {
            return Err(c.err("scene.dimensions", d, "must be 2 or 3"));
        }
        let n = &self.numerics;
        c.range("numerics.dp", n.dp, 0.0, 10.0, true)?;
        if let Some(p) = self.initial.pressure {
            c.range("initial.pressure", p, 0.0, 1.0e8, false)?;
        }
        c.range("numerics.coefh", n.coefh, 0.5, 3.0, false)?;
        match n.time_step {
            TimeStep::Variable { cfl } => c.range("numerics.time_step.cfl", cfl, 0.0, 1.0, true)?,
            TimeStep::Fixed { dt } => c.range("numerics.time_step.dt", dt, 0.0, 1.0, true)?,
        }
        if let Integrator::Verlet { euler_every } = n.integrator {
            if euler_every == 0 {
                return Err(c.err("numerics.integrator.euler_every", 0, "must be >= 1"));
            }
        }
        if let Integrator::Dfsph(q) = n.integrator {
            c.range("numerics.integrator.density_tolerance", q.density_tolerance, 0.0, 0.05, true)?;
            c.range("numerics.integrator.divergence_tolerance", q.divergence_tolerance, 0.0, 0.1, true)?;
            c.range("numerics.integrator.max_iterations", q.max_iterations as f64, 2.0, 10000.0, false)?;
            c.range("numerics.integrator.fail_factor", q.fail_factor, 1.0, 1000.0, false)?;
            c.range("numerics.integrator.cfl", q.cfl, 0.0, 1.0, true)?;
            c.range("numerics.integrator.max_dt", q.max_dt, 0.0, 1.0, true)?;
            // What the incompressible scheme does not (yet) carry: refused by name rather than
            // ignored.
            if n.kernel != KernelKind::WendlandC2 {
                return Err(c.err(
                    "numerics.kernel",
                    format!("{:?}", n.kernel),
                    "must be \"wendland_c2\" with scheme = \"dfsph\" (under its positive pressure the cubic spline's pairing instability blows up still water within a second)",
                ));
            }
            let p = &self.physics;
            if p.shifting.mode != ShiftingMode::None {
                return Err(c.err("physics.shifting.mode", format!("{:?}", p.shifting.mode), "must be \"none\" with scheme = \"dfsph\" (DFSPH keeps its particles ordered without shifting)"));
            }
            if let Viscosity::Laminar { sps: true, .. } = p.viscosity {
                return Err(c.err("physics.viscosity.sps", true, "must be false with scheme = \"dfsph\" (the SPS model is WCSPH-only so far)"));
            }
            if p.tensile_correction {
                return Err(c.err("physics.tensile_correction", true, "must be false with scheme = \"dfsph\" (its pressure is never negative)"));
            }
            if !self.open_boundaries.is_empty() {
                return Err(c.err("open_boundaries", self.open_boundaries.len(), "must be empty with scheme = \"dfsph\" (inlets and outlets are WCSPH-only so far)"));
            }
        }
        c.range("numerics.dt_min", n.dt_min, 0.0, 1.0, false)?;
        c.range("numerics.eta2_coef", n.eta2_coef, 1e-6, 0.1, false)?;
        let p = &self.physics;
        c.range("physics.rho0", p.rho0, 0.0, 1e5, true)?;
        c.range("physics.gamma", p.gamma, 1.0, 10.0, false)?;
        c.finite3("physics.gravity", p.gravity)?;
        c.range("physics.speed_ref", p.speed_ref, 0.0, 1e4, true)?;
        c.range("physics.coefsound", p.coefsound, 1.0, 1000.0, false)?;
        if let Some(c0) = p.c0 {
            c.range("physics.c0", c0, 0.0, 1e5, true)?;
        }
        c.range("physics.background_pressure", p.background_pressure, 0.0, 1e9, false)?;
        match p.viscosity {
            Viscosity::Artificial { alpha } => c.range("physics.viscosity.alpha", alpha, 0.0, 10.0, false)?,
            Viscosity::Laminar { nu, smagorinsky, blin, .. } => {
                c.range("physics.viscosity.nu", nu, 0.0, 10.0, false)?;
                c.range("physics.viscosity.smagorinsky", smagorinsky, 0.0, 1.0, false)?;
                c.range("physics.viscosity.blin", blin, 0.0, 1.0, false)?;
            }
        }
        match p.density_diffusion {
            DensityDiffusion::None => {}
            DensityDiffusion::Molteni2009 { delta } | DensityDiffusion::Fourtakas2019 { delta } => {
                c.range("physics.density_diffusion.delta", delta, 0.0, 1.0, false)?
            }
        }
        c.range("physics.shifting.coefficient", p.shifting.coefficient, 1.0, 6.0, false)?;
        if let Some(v) = p.shifting.free_surface_threshold {
            c.range("physics.shifting.free_surface_threshold", v, 0.0, 3.0, false)?;
        }
        if let Some(v) = p.shifting.free_surface_bulk {
            c.range("physics.shifting.free_surface_bulk", v, 0.0, 3.0, true)?;
        }
        let dm = &self.domain;
        c.finite3("domain.lo", dm.lo)?;
        c.finite3("domain.hi", dm.hi)?;
        for k in 0..d {
            if dm.lo[k] >= dm.hi[k] {
                return Err(c.err(&format!("domain.hi[{k}]"), dm.hi[k], &format!("must exceed domain.lo[{k}] = {}", dm.lo[k])));
            }
        }
        for (name, per) in [("periodic_x", dm.periodic_x), ("periodic_y", dm.periodic_y), ("periodic_z", dm.periodic_z)] {
            if let Some([a, b]) = per {
                if !(a.is_finite() && b.is_finite() && a < b) {
                    return Err(c.err(&format!("domain.{name}"), format!("[{a}, {b}]"), "must be [lo, hi] with lo < hi"));
                }
            }
        }
        let ch = &self.checks;
        let [blo, bhi] = ch.density_band;
        if !(blo > 0.0 && blo < 1.0 && bhi > 1.0 && bhi.is_finite()) {
            return Err(c.err("checks.density_band", format!("[{blo}, {bhi}]"), "must be [min, max] with 0 < min < 1 < max"));
        }
        c.range("checks.penetration_fraction", ch.penetration_fraction, 0.0, 1.0, false)?;
        c.range("checks.max_lost_fraction", ch.max_lost_fraction, 0.0, 1.0, false)?;
        c.range("checks.max_particles", ch.max_particles as f64, 0.0, 1e10, true)?;
        let estimate = self.particle_estimate();
        if estimate > ch.max_particles as f64 {
            let ext: Vec<String> = (0..d).map(|k| format!("{}", dm.hi[k] - dm.lo[k])).collect();
            return Err(c.err(
                "numerics.dp",
                n.dp,
                &format!(
                    "the lattice of the domain ({} m) at this spacing holds up to {estimate:.3e} particles (about {:.3e} GB to build), \
                     above checks.max_particles = {}: check the spacing's unit, or raise checks.max_particles",
                    ext.join(" x "),
                    estimate * BUILD_BYTES_PER_PARTICLE / 1e9,
                    ch.max_particles
                ),
            ));
        }
        let mut names = std::collections::HashSet::new();
        for (i, b) in self.bodies.iter().enumerate() {
            if !names.insert(b.name.as_str()) {
                return Err(c.err(&format!("bodies[{i}].name"), &b.name, "must be unique"));
            }
            c.finite3(&format!("bodies[{i}].center"), b.center)?;
            for (j, part) in b.parts.iter().enumerate() {
                let f = format!("bodies[{i}].parts[{j}]");
                match part {
                    PartSpec::TankWalls { layers, open, lo, hi, .. } => {
                        c.range(&format!("{f}.layers"), *layers as f64, 1.0, 10.0, false)?;
                        for o in open {
                            if !["-x", "+x", "-y", "+y", "-z", "+z"].contains(&o.as_str()) {
                                return Err(c.err(&format!("{f}.open"), o, "faces are \"-x\", \"+x\", \"-y\", \"+y\", \"-z\", \"+z\""));
                            }
                        }
                        for k in 0..d {
                            if lo[k] >= hi[k] {
                                return Err(c.err(&format!("{f}.hi[{k}]"), hi[k], "must exceed lo"));
                            }
                        }
                    }
                    PartSpec::Shell { layers, .. } => c.range(&format!("{f}.layers"), *layers as f64, 1.0, 10.0, false)?,
                    PartSpec::Solid { .. } => {}
                    PartSpec::Rings(rf) => rf.check(&c, &f, d, n.dp, &self.domain)?,
                    PartSpec::Sheet { corner, edges } => check_sheet(&c, &f, d, n.dp, n.integrator, &self.domain, *corner, edges)?,
                    PartSpec::Impeller2d(im) => {
                        if d != 2 {
                            return Err(c.err(&format!("{f}.kind"), "impeller2d", "is a 2D part: use a mesh in 3D"));
                        }
                        c.range(&format!("{f}.blades"), im.blades as f64, 1.0, 40.0, false)?;
                        c.range(&format!("{f}.d2"), im.d2, 0.0, 100.0, true)?;
                        c.range(&format!("{f}.d1"), im.d1, 0.0, im.d2, true)?;
                        c.range(&format!("{f}.beta1_deg"), im.beta1_deg, 1.0, 90.0, false)?;
                        c.range(&format!("{f}.beta2_deg"), im.beta2_deg, 1.0, 90.0, false)?;
                        c.range(&format!("{f}.layers"), im.layers as f64, 1.0, 10.0, false)?;
                        c.finite3(&format!("{f}.center"), im.center)?;
                    }
                    PartSpec::Volute2d(v) => {
                        if d != 2 {
                            return Err(c.err(&format!("{f}.kind"), "volute2d", "is a 2D part: use a mesh in 3D"));
                        }
                        c.range(&format!("{f}.d3"), v.d3, 0.0, 100.0, true)?;
                        c.range(&format!("{f}.throat_width"), v.throat_width, 0.0, 100.0, true)?;
                        c.range(&format!("{f}.discharge_length"), v.discharge_length, 0.0, 100.0, true)?;
                        c.range(&format!("{f}.layers"), v.layers as f64, 1.0, 10.0, false)?;
                        if !v.tongue_deg.is_finite() {
                            return Err(c.err(&format!("{f}.tongue_deg"), v.tongue_deg, "must be finite"));
                        }
                        c.finite3(&format!("{f}.center"), v.center)?;
                    }
                    PartSpec::Impeller3d {} | PartSpec::Casing3d { .. } => {
                        let kind = if matches!(part, PartSpec::Impeller3d {}) { "impeller3d" } else { "casing3d" };
                        if d != 3 {
                            return Err(c.err(&format!("{f}.kind"), kind, "is a 3D part: use impeller2d / volute2d in 2D"));
                        }
                        if self.pump3d.is_none() {
                            return Err(c.err(&format!("{f}.kind"), kind, "needs the scene's [pump3d] table of design parameters"));
                        }
                        if let PartSpec::Casing3d { layers } = part {
                            c.range(&format!("{f}.layers"), *layers as f64, 1.0, 10.0, false)?;
                        }
                        let a = b.axis;
                        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                        if kind == "impeller3d" && !(n > 0.0 && a[2] / n > 1.0 - 1e-9) {
                            return Err(c.err(
                                &format!("bodies[{i}].axis"),
                                format!("{a:?}"),
                                "must be [0, 0, 1] for an impeller3d body: the generator's blades are backward-curved for counter-clockwise rotation seen from +z",
                            ));
                        }
                    }
                    PartSpec::Mesh { path, layers, scale, .. } => {
                        c.range(&format!("{f}.layers"), *layers as f64, 1.0, 10.0, false)?;
                        c.range(&format!("{f}.scale"), *scale, 0.0, 1e6, true)?;
                        let full = self.base_dir.join(path);
                        if !full.is_file() {
                            return Err(c.err(&format!("{f}.path"), full.display(), "file not found"));
                        }
                    }
                }
                if let PartSpec::Solid { shapes, minus } | PartSpec::Shell { shapes, minus, .. } = part {
                    for (k, s) in shapes.iter().chain(minus).enumerate() {
                        check_shape(&c, &format!("{f}.shapes[{k}]"), s)?;
                    }
                }
            }
            if let Some(pr) = &b.profile {
                if b.motion == pumpsph_core::bodies::BodyMotionKind::Fixed {
                    return Err(c.err(&format!("bodies[{i}].profile"), "set", "only moving bodies take a profile"));
                }
                for (k, w) in pr.rpm.windows(2).enumerate() {
                    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail too
                    if !(w[1][0] >= w[0][0]) {
                        return Err(c.err(&format!("bodies[{i}].profile.rpm[{}]", k + 1), w[1][0], "times must increase"));
                    }
                }
                for (k, r) in pr.rpm.iter().enumerate() {
                    if !(r[0].is_finite() && r[1].is_finite() && r[1].abs() <= 1e6) {
                        return Err(c.err(&format!("bodies[{i}].profile.rpm[{k}]"), format!("{r:?}"), "must be finite, |rpm| <= 1e6"));
                    }
                }
                c.finite3(&format!("bodies[{i}].profile.velocity"), pr.velocity)?;
            }
        }
        if let Some(pm) = &self.pump3d {
            if d != 3 {
                return Err(c.err("pump3d", "set", "is the 3D pump generator: a 2D scene uses impeller2d / volute2d parts"));
            }
            if let Some((field, v, allowed)) = pm.violation().or_else(|| pm.dp_violation(self.numerics.dp)) {
                return Err(c.err(&format!("pump3d.{field}"), v, &allowed));
            }
            if pm.blade_sheets && matches!(self.numerics.integrator, Integrator::Dfsph(_)) {
                return Err(c.err("pump3d.blade_sheets", true, "is not available under DFSPH (its walls are lattices a kernel support deep)"));
            }
            for (i, b) in self.bodies.iter().enumerate() {
                let off = (0..3).map(|k| (b.center[k] - pm.center[k]).powi(2)).sum::<f64>().sqrt();
                if b.parts.iter().any(|p| matches!(p, PartSpec::Impeller3d {})) && off > 1e-9 {
                    return Err(c.err(
                        &format!("bodies[{i}].center"),
                        format!("{:?}", b.center),
                        &format!("must equal pump3d.center = {:?}: the impeller turns about its body's centre", pm.center),
                    ));
                }
            }
        }
        if self.fluid.is_empty() {
            return Err(c.err("fluid", "[]", "a scene needs at least one [[fluid]] region"));
        }
        for (i, f) in self.fluid.iter().enumerate() {
            if let Some(rf) = &f.rings {
                if !f.shapes.is_empty() || f.flood.is_some() {
                    return Err(c.err(&format!("fluid[{i}].rings"), "rings", "excludes `shapes` and `flood`"));
                }
                rf.check(&c, &format!("fluid[{i}].rings"), d, n.dp, &self.domain)?;
            } else if f.shapes.is_empty() && f.flood.is_none() {
                return Err(c.err(&format!("fluid[{i}]"), "{}", "needs `shapes`, `flood` or `rings`"));
            }
            for (k, s) in f.shapes.iter().chain(&f.minus).enumerate() {
                check_shape(&c, &format!("fluid[{i}].shapes[{k}]"), s)?;
            }
            c.finite3(&format!("fluid[{i}].velocity"), f.velocity)?;
            if let Some(z) = f.hydrostatic_surface {
                c.range(&format!("fluid[{i}].hydrostatic_surface"), z, -1e4, 1e4, false)?;
            }
        }
        if let Some(z) = self.initial.hydrostatic_surface {
            c.range("initial.hydrostatic_surface", z, -1e4, 1e4, false)?;
        }
        for (i, s) in self.sections.iter().enumerate() {
            let nn = s.normal.iter().map(|x| x * x).sum::<f64>();
            if !(nn > 0.0 && nn.is_finite()) {
                return Err(c.err(&format!("sections[{i}].normal"), format!("{:?}", s.normal), "must be a non-zero vector"));
            }
            match s.outline {
                SectionShape::Disc { radius } => c.range(&format!("sections[{i}].radius"), radius, 0.0, 1e3, true)?,
                SectionShape::Ring { radius } => {
                    if d != 2 {
                        return Err(c.err(&format!("sections[{i}].outline.shape"), "ring", "ring sections are 2D only"));
                    }
                    c.range(&format!("sections[{i}].radius"), radius, 0.0, 1e3, true)?
                }
                SectionShape::Rectangle { half_u, half_v, .. } => {
                    c.range(&format!("sections[{i}].half_u"), half_u, 0.0, 1e3, true)?;
                    if d == 3 {
                        c.range(&format!("sections[{i}].half_v"), half_v, 0.0, 1e3, true)?;
                    }
                }
            }
            if let Some(t) = s.thickness {
                c.range(&format!("sections[{i}].thickness"), t, 0.0, 1e3, true)?;
            }
        }
        self.validate_open_boundaries(&c, &names)?;
        let o = &self.output;
        c.range("output.snapshot_every", o.snapshot_every, 0.0, 1e6, false)?;
        c.range("output.series_every", o.series_every, 0.0, 1e6, false)?;
        c.range("output.checkpoint_every", o.checkpoint_every, 0.0, 1e6, false)?;
        c.range("run.end_time", self.run.end_time, 0.0, 1e6, false)?;
        Ok(())
    }
}

impl Scene {
    fn validate_open_boundaries(&self, c: &Checker<'_>, bodies: &std::collections::HashSet<&str>) -> Result<()> {
        use pumpsph_core::open_boundary::{ZoneKind, ZoneSurface, ZoneVelocity};
        let d = self.scene.dimensions;
        let h = self.numerics.coefh * (d as f64).sqrt() * self.numerics.dp;
        let min_layers = (2.0 * h / self.numerics.dp - 1e-9).ceil();
        let mut names = std::collections::HashSet::new();
        for (i, z) in self.open_boundaries.iter().enumerate() {
            let f = format!("open_boundaries[{i}]");
            if bodies.contains(z.name.as_str()) || !names.insert(z.name.as_str()) {
                return Err(c.err(&format!("{f}.name"), &z.name, "must be unique among bodies and open boundaries"));
            }
            c.range(&format!("{f}.layers"), z.layers as f64, min_layers, 20.0, false)?;
            if let Some(p) = z.pressure {
                if !p.is_finite() {
                    return Err(c.err(&format!("{f}.pressure"), p, "must be finite (Pa)"));
                }
            } else if z.kind == ZoneKind::Outlet && z.throttle_zeta > 0.0 {
                return Err(c.err(&format!("{f}.pressure"), "missing", "a throttled outlet needs the back pressure (Pa)"));
            }
            c.range(&format!("{f}.throttle_zeta"), z.throttle_zeta, 0.0, 1e6, false)?;
            if z.throttle_zeta > 0.0 && z.kind == ZoneKind::Inlet {
                return Err(c.err(&format!("{f}.throttle_zeta"), z.throttle_zeta, "a throttle belongs on an outlet"));
            }
            c.range(&format!("{f}.relaxation"), z.relaxation, 0.0, 1e3, false)?;
            c.range(&format!("{f}.integral_time"), z.integral_time, 0.0, 1e3, true)?;
            match &z.velocity {
                ZoneVelocity::Fixed { speed } => c.range(&format!("{f}.velocity.speed"), *speed, 0.0, 1e4, false)?,
                ZoneVelocity::Matched { zone } => {
                    let ok = z.kind == ZoneKind::Inlet
                        && self.open_boundaries.iter().any(|o| &o.name == zone && o.kind == ZoneKind::Outlet);
                    if !ok {
                        return Err(c.err(&format!("{f}.velocity.zone"), zone, "a matched inlet must name an outlet zone of this scene"));
                    }
                }
                ZoneVelocity::Throughput => {
                    if z.kind != ZoneKind::Outlet {
                        return Err(c.err(&format!("{f}.velocity.mode"), "throughput", "only an outlet measures the flux it absorbs"));
                    }
                }
                ZoneVelocity::Extrapolated => {}
            }
            let center = match &z.surface {
                ZoneSurface::Plane { point, normal, half_width } => {
                    c.finite3(&format!("{f}.surface.point"), *point)?;
                    let nn = normal.iter().map(|x| x * x).sum::<f64>();
                    if !(nn > 0.0 && nn.is_finite()) {
                        return Err(c.err(&format!("{f}.surface.normal"), format!("{normal:?}"), "must be a non-zero vector"));
                    }
                    c.range(&format!("{f}.surface.half_width"), *half_width, 0.0, 1e3, true)?;
                    *point
                }
                ZoneSurface::Ring { center, radius } => {
                    if d != 2 {
                        return Err(c.err(&format!("{f}.surface.shape"), "ring", "ring zones are 2D only"));
                    }
                    c.finite3(&format!("{f}.surface.center"), *center)?;
                    let depth = z.layers as f64 * self.numerics.dp;
                    c.range(&format!("{f}.surface.radius"), *radius, depth, 1e3, true)?;
                    *center
                }
            };
            for k in 0..d {
                if center[k] < self.domain.lo[k] || center[k] > self.domain.hi[k] {
                    return Err(c.err(&format!("{f}.surface"), format!("{center:?}"), "must lie inside the domain box"));
                }
            }
        }
        Ok(())
    }
}

fn check_shape(c: &Checker<'_>, f: &str, s: &Shape) -> Result<()> {
    match *s {
        Shape::Box { lo, hi } => {
            c.finite3(&format!("{f}.lo"), lo)?;
            c.finite3(&format!("{f}.hi"), hi)?;
            for k in 0..3 {
                if lo[k] > hi[k] {
                    return Err(c.err(&format!("{f}.hi[{k}]"), hi[k], "must not be below lo"));
                }
            }
        }
        Shape::Cylinder { radius, length, .. } => {
            c.range(&format!("{f}.radius"), radius, 0.0, 1e3, true)?;
            c.range(&format!("{f}.length"), length, 0.0, 1e3, false)?;
        }
        Shape::Annulus { inner, outer, length, .. } => {
            c.range(&format!("{f}.inner"), inner, 0.0, 1e3, false)?;
            c.range(&format!("{f}.outer"), outer, inner, 1e3, true)?;
            c.range(&format!("{f}.length"), length, 0.0, 1e3, false)?;
        }
        Shape::Sphere { radius, .. } => c.range(&format!("{f}.radius"), radius, 0.0, 1e3, true)?,
    }
    Ok(())
}
