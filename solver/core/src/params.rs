//! Every physical and numerical setting, in SI units, with its default and its source.
//!
//! Scene files (`crate::scene`) deserialise into these; the solver never reads a number that
//! is not here. Derived values are methods of [`Constants`].

use serde::{Deserialize, Serialize};

use crate::kernels::KernelKind;

/// Viscosity model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Viscosity {
    /// Artificial viscosity, Monaghan (1992): `Pi_ab = -alpha cbar mu_ab / rhobar` for
    /// approaching pairs, `mu_ab = h v_ab.r_ab / (r_ab^2 + eta^2)`.
    Artificial {
        /// alpha (-), typically 0.01-0.1.
        alpha: f64,
    },
    /// Laminar viscosity (Lo & Shao 2002) plus, optionally, the Sub-Particle-Scale turbulence
    /// model of Dalrymple & Rogers (2006): "real viscosity" in the paper.
    Laminar {
        /// Kinematic viscosity nu0 (m^2/s); water 1e-6.
        nu: f64,
        /// Add the SPS eddy viscosity and stress.
        #[serde(default)]
        sps: bool,
        /// Smagorinsky constant C_s (-), default 0.12.
        #[serde(default = "default_cs")]
        smagorinsky: f64,
        /// Blin constant C_I (-), default 0.0066.
        #[serde(default = "default_ci")]
        blin: f64,
        /// No-slip walls for the viscous term (Adami, Hu & Adams 2012): a boundary particle
        /// enters the viscous sums with the ghost velocity `2 v_wall - v~`, where `v~` is the
        /// Shepard average of the fluid velocity around it, instead of its own velocity
        /// (plain DBC, the default, lets the fluid slip by about one spacing).
        #[serde(default)]
        no_slip: bool,
    },
}

fn default_cs() -> f64 {
    0.12
}
fn default_ci() -> f64 {
    0.0066
}

/// Density diffusion ("delta-SPH") added to the continuity equation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum DensityDiffusion {
    /// No diffusion.
    None,
    /// Molteni & Colagrossi (2009), fluid-fluid pairs:
    /// `D_a += 2 delta h c0 sum_b (rho_a - rho_b)(r_ab.grad_a W_ab)/(r_ab^2+eta^2) m_b/rho_b`
    /// (with r_ab = r_a - r_b, this is delta h c0 times an SPH Laplacian of density: it smooths).
    Molteni2009 {
        /// delta (-), typically 0.1.
        delta: f64,
    },
    /// Fourtakas et al. (2019): as Molteni but with the hydrostatic part of the density
    /// difference removed, `rho_ab^H = rho0 ((1 + rho0 g.r_ab / B)^(1/gamma) - 1)`, and applied
    /// to fluid-boundary pairs too (DualSPHysics "DDT type 2").
    Fourtakas2019 {
        /// delta (-), typically 0.1.
        delta: f64,
    },
}

/// Which neighbours take part in the shifting sums (the paper's modes 0-3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShiftingMode {
    /// 0: no shifting.
    None,
    /// 1: ignore all boundary particles.
    IgnoreBoundaries,
    /// 2: ignore fixed boundary particles only.
    IgnoreFixed,
    /// 3: full.
    Full,
}

/// Particle shifting, Lind et al. (2012) with the free-surface correction of Mokos (2014).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shifting {
    /// Which neighbours count.
    pub mode: ShiftingMode,
    /// A in `dr_s = -A h |u| dt grad C` (-), in [1, 6], default 2.
    #[serde(default = "default_shift_a")]
    pub coefficient: f64,
    /// Free-surface threshold A_FST on div r (-); default 2.75 in 3D, 1.5 in 2D.
    #[serde(default)]
    pub free_surface_threshold: Option<f64>,
    /// Bulk value A_FSM of div r (-); default 3 in 3D, 2 in 2D.
    #[serde(default)]
    pub free_surface_bulk: Option<f64>,
    /// Let the shifting displacement enter the continuity equation (default false, as in
    /// DualSPHysics). Particles carry fixed masses, so a shift transports mass: with this on,
    /// each step adds `sum_b m_b (dr_a - dr_b) . grad_a W_ab` to the density of fluid particle
    /// `a` (boundary neighbours have `dr_b = 0`, and their densities take the matching share),
    /// so that the density follows the particles' spacing. Without it, shifting that counts
    /// walls (`full`, `ignore_fixed`) pumps density into a closed domain (solver test
    /// `shifting_drift`). It costs one extra neighbour pass per step.
    #[serde(default)]
    pub continuity: bool,
}

fn default_shift_a() -> f64 {
    2.0
}

impl Default for Shifting {
    fn default() -> Self {
        Self {
            mode: ShiftingMode::None,
            coefficient: 2.0,
            free_surface_threshold: None,
            free_surface_bulk: None,
            continuity: false,
        }
    }
}

/// Time integration scheme.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "scheme", rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Verlet (1967) leapfrog with an Euler step every `euler_every` steps (default 40).
    Verlet {
        /// Steps between Euler steps.
        #[serde(default = "default_euler_every")]
        euler_every: u32,
    },
    /// Symplectic position-Verlet (predictor-corrector, two interactions per step).
    Symplectic,
    /// Divergence-free SPH (Bender & Koschier 2015, 2017): an incompressible pressure scheme.
    /// Pressure is not a function of density: each step solves for the pressure that keeps
    /// the density at rho0 (the constant-density solver) and the velocity field divergence
    /// free (the divergence solver), both warm-started from the last step, so the time step
    /// follows the flow (`cfl` on the particle speed), not the sound speed. Walls are the
    /// boundary particles with the fluid's pressure extrapolated to them (Adami et al. 2012).
    /// 2D and 3D, Wendland C2 kernel, no shifting, SPS or open boundaries so far (the
    /// scene validation refuses the rest by name). See `simulation::dfsph`.
    Dfsph(DfsphParams),
}

/// Settings of the DFSPH scheme ([`Integrator::Dfsph`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DfsphParams {
    /// Largest average density error the constant-density solver accepts, as a fraction of
    /// rho0 (-), in (0, 0.05], default 0.001 (0.1 %, Bender & Koschier 2017).
    #[serde(default = "default_density_tolerance")]
    pub density_tolerance: f64,
    /// Largest average density change per step the divergence solver accepts,
    /// `mean(drho/dt) dt / rho0` (-), in (0, 0.1], default 0.001.
    #[serde(default = "default_divergence_tolerance")]
    pub divergence_tolerance: f64,
    /// Iteration cap of each solver (-), in [2, 10000], default 100. A solve that reaches it
    /// above its tolerance is reported (`Simulation::solver_report`); one whose error is still
    /// above `fail_factor` times the tolerance fails the run.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: u32,
    /// A solve left above this many times its tolerance at the iteration cap fails the run
    /// (-), in [1, 1000], default 10.
    #[serde(default = "default_fail_factor")]
    pub fail_factor: f64,
    /// Run the divergence solver (default true). Off, the scheme is the constant-density
    /// solver alone (as IISPH and PCISPH), with more density noise.
    #[serde(default = "default_true")]
    pub divergence: bool,
    /// Courant number on the particle speed: `dt <= cfl dp / max|v|` (-), in (0, 1], default
    /// 0.4; the force limit `dt <= cfl sqrt(h / max|a|)` and the viscous limit also apply.
    #[serde(default = "default_dfsph_cfl")]
    pub cfl: f64,
    /// Largest step (s), in (0, 1], default 0.005.
    #[serde(default = "default_max_dt")]
    pub max_dt: f64,
}

fn default_density_tolerance() -> f64 {
    0.001
}
fn default_divergence_tolerance() -> f64 {
    0.001
}
fn default_max_iterations() -> u32 {
    100
}
fn default_fail_factor() -> f64 {
    10.0
}
fn default_true() -> bool {
    true
}
fn default_dfsph_cfl() -> f64 {
    0.4
}
fn default_max_dt() -> f64 {
    0.005
}

impl Default for DfsphParams {
    fn default() -> Self {
        Self {
            density_tolerance: default_density_tolerance(),
            divergence_tolerance: default_divergence_tolerance(),
            max_iterations: default_max_iterations(),
            fail_factor: default_fail_factor(),
            divergence: true,
            cfl: default_dfsph_cfl(),
            max_dt: default_max_dt(),
        }
    }
}

fn default_euler_every() -> u32 {
    40
}

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeStep {
    /// Monaghan et al. (1999): `dt = CFL min(dt_f, dt_cv)`.
    Variable {
        /// Courant number (-), in (0, 1], default 0.2.
        #[serde(default = "default_cfl")]
        cfl: f64,
    },
    /// A fixed step (s).
    Fixed {
        /// The step (s).
        dt: f64,
    },
}

fn default_cfl() -> f64 {
    0.2
}

/// Physical parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Physics {
    /// Reference density rho0 (kg/m^3), default 1000.
    pub rho0: f64,
    /// Tait exponent gamma (-), default 7.
    pub gamma: f64,
    /// Gravity (m/s^2); only the first D components are used.
    pub gravity: [f64; 3],
    /// The scene's reference flow speed (m/s): sqrt(g H) for a dam break, the blade tip speed
    /// for a pump. c0 = coefsound * speed_ref unless `c0` is given.
    pub speed_ref: f64,
    /// c0 / speed_ref (-), default 10 (so that density varies by < 1 %).
    pub coefsound: f64,
    /// Explicit artificial sound speed (m/s); overrides coefsound * speed_ref.
    pub c0: Option<f64>,
    /// Viscosity model.
    pub viscosity: Viscosity,
    /// Density diffusion.
    pub density_diffusion: DensityDiffusion,
    /// Shifting.
    pub shifting: Shifting,
    /// Background pressure added to the equation of state (Pa), default 0.
    pub background_pressure: f64,
    /// Monaghan's (2000) tensile correction in the pressure term, as DualSPHysics applies it
    /// with the cubic spline: each pair adds `(W_ab / W(dp))^4 (R_a + R_b)` to
    /// `(P_a + P_b)/(rho_a rho_b)`, with `R = 0.01 P/rho^2` for `P > 0` and `-0.2 P/rho^2`
    /// below, so that particles in tension repel at close range instead of clumping (or, by
    /// the wall pair, sinking into a wall). Default off.
    pub tensile_correction: bool,
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            rho0: 1000.0,
            gamma: 7.0,
            gravity: [0.0, 0.0, -9.81],
            speed_ref: 1.0,
            coefsound: 10.0,
            c0: None,
            viscosity: Viscosity::Artificial { alpha: 0.1 },
            density_diffusion: DensityDiffusion::Molteni2009 { delta: 0.1 },
            shifting: Shifting::default(),
            background_pressure: 0.0,
            tensile_correction: false,
        }
    }
}

/// Numerical parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Numerics {
    /// Initial particle spacing dp (m).
    pub dp: f64,
    /// h = coefh sqrt(D dp^2) (-), default 1.0 (DualSPHysics's convention).
    pub coefh: f64,
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// Time integration.
    pub integrator: Integrator,
    /// Time step selection.
    pub time_step: TimeStep,
    /// Smallest acceptable step (s): below it the run fails (default 1e-9).
    pub dt_min: f64,
    /// eta^2 / h^2 in the singularity guard `r^2 + eta^2` of the viscous and diffusive terms
    /// (-), default 0.01 (the paper, DualSPHysics). It lowers the laminar viscous Laplacian by
    /// about `eta2_coef * |int F dV| / D` (1.75 % for Wendland in 2D); Morris et al. (1997)
    /// used 1e-4.
    pub eta2_coef: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Self {
            dp: 0.01,
            coefh: 1.0,
            kernel: KernelKind::CubicSpline,
            integrator: Integrator::Verlet { euler_every: 40 },
            time_step: TimeStep::Variable { cfl: 0.2 },
            dt_min: 1e-9,
            eta2_coef: 0.01,
        }
    }
}

/// Failure detection thresholds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    /// Allowed density band as a ratio of rho0: [min, max] (default [0.5, 2.0]; DualSPHysics
    /// clamps at 700/1300 kg/m^3 silently, we report instead).
    pub density_band: [f64; 2],
    /// A fluid particle closer than this fraction of dp to a boundary particle counts as a
    /// penetration of the body (default 0.1; 0 disables).
    pub penetration_fraction: f64,
    /// Largest fraction of the initial fluid particles that may leave the domain before the
    /// run fails (default 0.05).
    pub max_lost_fraction: f64,
}

impl Default for Checks {
    fn default() -> Self {
        Self { density_band: [0.5, 2.0], penetration_fraction: 0.1, max_lost_fraction: 0.05 }
    }
}

/// Values derived once from [`Physics`] and [`Numerics`] (f32 for the hot loops).
#[derive(Clone, Copy, Debug)]
pub struct Constants {
    /// Dimension (2 or 3).
    pub dim: usize,
    /// Spacing dp (m).
    pub dp: f32,
    /// Smoothing length h (m).
    pub h: f32,
    /// Support radius 2h (m).
    pub support: f32,
    /// Particle mass rho0 dp^D (kg, per unit depth in 2D).
    pub mass: f32,
    /// Reference density (kg/m^3).
    pub rho0: f32,
    /// Sound speed c0 (m/s).
    pub c0: f32,
    /// Tait B = c0^2 rho0 / gamma (Pa).
    pub b: f32,
    /// gamma.
    pub gamma: f32,
    /// eta^2 = eta2_coef h^2 (m^2).
    pub eta2: f32,
    /// Background pressure (Pa).
    pub p_background: f32,
}

impl Constants {
    /// Derive the constants for a `dim`-dimensional run.
    pub fn new(dim: usize, physics: &Physics, numerics: &Numerics) -> Self {
        let dp = numerics.dp;
        let h = numerics.coefh * (dim as f64 * dp * dp).sqrt();
        let c0 = physics.c0.unwrap_or(physics.coefsound * physics.speed_ref);
        let rho0 = physics.rho0;
        Self {
            dim,
            dp: dp as f32,
            h: h as f32,
            support: (2.0 * h) as f32,
            mass: (rho0 * dp.powi(dim as i32)) as f32,
            rho0: rho0 as f32,
            c0: c0 as f32,
            b: (c0 * c0 * rho0 / physics.gamma) as f32,
            gamma: physics.gamma as f32,
            eta2: (numerics.eta2_coef * h * h) as f32,
            p_background: physics.background_pressure as f32,
        }
    }

    /// Tait equation of state: `P = B [(rho/rho0)^gamma - 1] + P_background` (Pa).
    #[inline(always)]
    pub fn pressure(&self, rho: f32) -> f32 {
        let r = rho / self.rho0;
        // gamma = 7 is by far the common case: an exact integer power is ~10x cheaper than powf.
        let pw = if self.gamma == 7.0 {
            let r2 = r * r;
            let r3 = r2 * r;
            r3 * r3 * r
        } else {
            r.powf(self.gamma)
        };
        self.b * (pw - 1.0) + self.p_background
    }

    /// Inverse of [`Constants::pressure`]: the density giving pressure `p` (kg/m^3).
    pub fn density_for_pressure(&self, p: f64) -> f64 {
        let x = (p - self.p_background as f64) / self.b as f64 + 1.0;
        self.rho0 as f64 * x.max(0.0).powf(1.0 / self.gamma as f64)
    }
}
