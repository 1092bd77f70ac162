//! Validation cases: what each measures during a run and the error measures it reports.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::reference::dambreak::{load_surge_front_from, SurgeFrontSource};
use crate::reference::timeseries::ReadError;
use crate::reference::error_measures::{first_crossing_time, interp_series, n_m_measures, rise_aligned_n_m, shift_time, windowed_n_m};
use crate::reference::poiseuille_couette::{couette_startup_converged, poiseuille_startup_converged};
use crate::reference::yeh_petroff::YehPetroffSource;
use crate::reference::Stoker;
use pumpsph_core::measure::pump::{mean_sd, EulerGeometry, PumpReading};
use super::resume::{Dec, Enc};
use pumpsph_core::error::{Result, SolverError};
use pumpsph_core::measure::Section;
use pumpsph_core::DynSimulation;
use pumpsph_scene::Scene;

/// The validation case of a study, with its reference parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Case {
    /// Cost and stability only.
    None,
    /// Start-up Poiseuille flow (Morris et al. 1997): L2 error of the row-averaged velocity.
    Poiseuille {
        /// Channel width (m).
        width: f64,
        /// Kinematic viscosity (m^2/s).
        nu: f64,
        /// Body force (m/s^2).
        force: f64,
        /// Extra times (s) at which the L2 error is also reported.
        #[serde(default)]
        times: Vec<f64>,
    },
    /// Start-up Couette flow (Morris et al. 1997).
    Couette {
        /// Channel width (m).
        width: f64,
        /// Kinematic viscosity (m^2/s).
        nu: f64,
        /// Plate speed (m/s).
        v0: f64,
        /// Extra times (s) at which the L2 error is also reported.
        #[serde(default)]
        times: Vec<f64>,
    },
    /// Still water: pressure at the first probe against rho g (H - z), rms speed.
    StillWater {
        /// Free-surface height (m).
        surface: f64,
    },
    /// 2D dam break: surge front against Martin & Moyce (primary) and Koshizuka & Oka.
    Dambreak2d {
        /// Column width a (m).
        a: f64,
        /// Validation data folder; default the repository's solver/validation/data.
        #[serde(default)]
        data_dir: Option<PathBuf>,
    },
    /// 2D dam break onto a wet bed: the bore's front and the depth of the plateau behind it
    /// against Stoker's shallow-water solution ([`crate::reference::Stoker`]). Gravity is
    /// along -y; the gate is the plane `x = gate_x`.
    WetDambreak2d {
        /// Gate position (m).
        gate_x: f64,
        /// Reservoir and bed depths (m).
        h0: f64,
        h1: f64,
        /// Times `[t0, t1]` (s) over which the front and plateau are compared; the front must
        /// stay inside the tank and ahead of any reflection.
        window: [f64; 2],
        /// Also report when the front first reaches this distance from the gate (m), and when
        /// Stoker's bore does, and when the toe does.
        #[serde(default)]
        arrival_at: Option<f64>,
        /// The toe is the downstream edge of the last column deeper than this (m); default
        /// twice the bed depth `h1`. A bore shallower than Stoker's (behind a gate lifted at
        /// a finite speed) reaches the front's depth, half-way to Stoker's plateau, late or
        /// never: the toe times its arrival instead.
        #[serde(default)]
        toe_depth: Option<f64>,
    },
    /// 3D dam break on a column (Yeh & Petroff): horizontal force on `body` and horizontal
    /// velocity at the first probe, with the paper's N and M.
    YehPetroff {
        /// The obstacle body.
        body: String,
        /// Validation data folder; default the repository's solver/validation/data.
        #[serde(default)]
        data_dir: Option<PathBuf>,
    },
    /// A pump plant: flow, head, torque, powers and efficiency averaged over a settled window,
    /// against a catalogue point (see `pumpsph_core::measure::pump` for the definitions).
    Pump {
        /// Suction and discharge section names.
        suction: String,
        discharge: String,
        /// The impeller body.
        shaft: String,
        /// Depth (m) that 2D flows, torques and powers are multiplied by (ignored in 3D).
        #[serde(default = "default_depth")]
        depth_2d: f64,
        /// Averaging window `[t0, t1]` (s, simulated).
        window: [f64; 2],
        /// Elevation of the discharge flange above the suction flange (m).
        #[serde(default)]
        dz: f64,
        /// Impeller outlet for the Euler estimate.
        #[serde(default)]
        euler: Option<EulerGeometry>,
        /// The reference point.
        #[serde(default)]
        catalogue: Option<PumpCatalogue>,
    },
}

/// Fraction of the experiment's peak force at which the impact is timed (Yeh & Petroff).
pub const IMPACT_FRACTION: f64 = 0.25;

/// End of the impact surge in the Yeh & Petroff record (s): 0.2 s after the experiment's
/// 33 N peak at 0.40 s, by when its force has settled to the 17-19 N of the run-down that
/// follows. N and M are also reported for the surge (`t` below this) and for the rest, to say
/// which part of the record the error sits in.
pub const SURGE_END_S: f64 = 0.6;

fn default_depth() -> f64 {
    1.0
}

/// A pump's catalogue (or measured) operating point.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PumpCatalogue {
    /// Flow rate (m^3/h).
    pub flow_m3h: f64,
    /// Head (m).
    pub head_m: f64,
    /// Shaft power (kW).
    pub shaft_power_kw: f64,
    /// Efficiency (-, 0-1).
    pub efficiency: f64,
}

/// The bore front (m downstream of the gate), the mean depth of the middle half of the
/// plateau that Stoker's solution puts at time `t`, and the toe (m downstream of the gate),
/// from 2D fluid positions: the depth of a column one spacing wide is its particle count
/// times `dp`, the front is the downstream edge of the last column deeper than half-way
/// between the bed and the plateau, and the toe that of the last column deeper than
/// `toe_depth`.
pub fn wet_bed_front_and_plateau(pos: &[[f64; 3]], dp: f64, gate_x: f64, st: &Stoker, t: f64, toe_depth: f64) -> (f64, f64, f64) {
    let x_max = pos.iter().map(|p| p[0]).fold(gate_x, f64::max);
    let n = ((x_max - gate_x) / dp).floor() as usize + 1;
    let mut count = vec![0usize; n];
    for p in pos.iter().filter(|p| p[0] >= gate_x) {
        count[(((p[0] - gate_x) / dp) as usize).min(n - 1)] += 1;
    }
    let depth = |i: usize| count[i] as f64 * dp;
    let edge = |threshold: f64| (0..n).rev().find(|&i| depth(i) > threshold).map_or(0.0, |i| (i + 1) as f64 * dp);
    let (front, toe) = (edge(0.5 * (st.h1 + st.h2)), edge(toe_depth));
    let (tail, bore) = st.plateau(t);
    let tail = tail.max(0.0);
    let quarter = 0.25 * (bore - tail);
    let (a, b) = (tail + quarter, bore - quarter);
    let cols: Vec<usize> = (0..n).filter(|&i| ((i as f64 + 0.5) * dp) >= a && ((i as f64 + 0.5) * dp) <= b).collect();
    let plateau = if cols.is_empty() { f64::NAN } else { cols.iter().map(|&i| depth(i)).sum::<f64>() / cols.len() as f64 };
    (front, plateau, toe)
}

/// A reference table that cannot be read or parsed: the study cannot be scored, so it stops
/// before any run rather than scoring against nothing.
fn reference_error(e: ReadError) -> SolverError {
    let path = match &e {
        ReadError::Io { source, .. } | ReadError::BadRow { source, .. } | ReadError::NoData { source } => PathBuf::from(source),
    };
    SolverError::Io { path, source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()) }
}

/// Columns of a case's sampled series (the widest case's count).
pub const SERIES_WIDTH: usize = 6;

/// Reference columns of the series (analytic solutions, experiments) and the column each is
/// drawn over in the series chart: (reference, simulated).
pub const SERIES_OVERLAYS: &[(&str, &str)] = &[
    ("stoker_front_m", "bore_front_m"),
    ("stoker_plateau_m", "plateau_depth_m"),
    ("martin_moyce_front_m", "front_m"),
    ("experiment_force_x_n", "force_x_n"),
];

/// A series row from the case's filled columns, zero after them.
fn row(v: &[f64]) -> [f64; SERIES_WIDTH] {
    let mut r = [0.0; SERIES_WIDTH];
    r[..v.len()].copy_from_slice(v);
    r
}

/// Collects a case's time series during a run and computes its error measures at the end.
pub struct Evaluator {
    case: Case,
    dp: f64,
    series: Vec<(f64, [f64; SERIES_WIDTH])>,
    extra: Vec<(String, f64)>,
    pending_times: Vec<f64>,
    probe: Option<[f64; 3]>,
    probe_pressure: Vec<f64>,
    p_scale: f64,
    /// Pump case: the two sections and the readings inside the window.
    pump_sections: Option<(Section, Section)>,
    pump_window: Vec<PumpReading>,
    /// Pump case: per open-boundary zone, its name and its (zone pressure, pressure of the
    /// fluid in front) at each sample inside the window (Pa).
    pump_zones: Vec<(String, Vec<(f64, f64)>)>,
    /// Wet-bed case: Stoker's solution for the scene's depths and gravity.
    stoker: Option<Stoker>,
    /// The experiment the series is compared with, in the series' own units, as (t, value):
    /// the surge front of Martin & Moyce (2D dam break) or the force on the column (Yeh &
    /// Petroff); empty when the case has none or its data file cannot be read.
    experiment: Vec<(f64, f64)>,
    /// The metric the charts use as "the error" of this case.
    pub primary: &'static str,
}

impl Evaluator {
    /// Prepare for a scene.
    ///
    /// # Errors
    /// A reference table the case scores against that cannot be read or parsed.
    pub fn new(case: &Case, scene: &Scene) -> Result<Self> {
        let primary = match case {
            Case::None => "",
            Case::Poiseuille { .. } | Case::Couette { .. } => "l2_final",
            Case::StillWater { .. } => "pressure_error",
            Case::Dambreak2d { .. } => "front_mm_mean_rel",
            Case::WetDambreak2d { .. } => "bore_front_mean_rel",
            Case::YehPetroff { .. } => "force_n",
            Case::Pump { .. } => "head_error",
        };
        let pump_sections = match case {
            Case::Pump { suction, discharge, .. } => {
                let find = |n: &str| scene.sections.iter().find(|s| s.name == n).cloned();
                find(suction).zip(find(discharge))
            }
            _ => None,
        };
        let pending_times = match case {
            Case::Poiseuille { times, .. } | Case::Couette { times, .. } => {
                let mut t = times.clone();
                t.sort_by(|a, b| b.total_cmp(a));
                t
            }
            _ => Vec::new(),
        };
        let g = scene.physics.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
        let stoker = match case {
            Case::WetDambreak2d { h0, h1, .. } => Stoker::new(*h0, *h1, g),
            _ => None,
        };
        let experiment = match case {
            Case::Dambreak2d { a, data_dir } => {
                // Martin & Moyce's front Z = x / a at T = t sqrt(2 g / a) (g = 9.81, as in finish).
                let scale = (2.0 * 9.81 / a).sqrt();
                load_surge_front_from(data_dir.as_deref(), SurgeFrontSource::MartinMoyceA225)
                    .map_err(reference_error)?
                    .into_iter()
                    .map(|(tt, z)| (tt / scale, z * a))
                    .collect()
            }
            Case::YehPetroff { data_dir, .. } => YehPetroffSource::PysphForce.load_from(data_dir.as_deref()).map_err(reference_error)?,
            _ => Vec::new(),
        };
        Ok(Evaluator {
            case: case.clone(),
            dp: scene.numerics.dp,
            series: Vec::new(),
            extra: Vec::new(),
            pending_times,
            probe: scene.probes.first().map(|p| p.point),
            probe_pressure: Vec::new(),
            p_scale: scene.physics.rho0 * scene.physics.speed_ref * scene.physics.speed_ref.max(if g > 0.0 { 0.0 } else { 1.0 }),
            pump_sections,
            pump_window: Vec::new(),
            pump_zones: Vec::new(),
            stoker,
            experiment,
            primary,
        })
    }

    /// The state that sampling has built up, for a study's resume file (the rest is derived
    /// from the case and the scene by [`Evaluator::new`]).
    pub(crate) fn save_state(&self, e: &mut Enc) {
        e.series(&self.series);
        e.named(&self.extra);
        e.f64s(&self.pending_times);
        e.f64s(&self.probe_pressure);
        e.u64(self.pump_window.len() as u64);
        for r in &self.pump_window {
            for x in [r.p_suction, r.p_discharge, r.v_suction, r.v_discharge, r.q_discharge, r.torque, r.omega, r.dz] {
                e.f64(x);
            }
        }
        e.u64(self.pump_zones.len() as u64);
        for (name, samples) in &self.pump_zones {
            e.str(name);
            e.u64(samples.len() as u64);
            for (a, b) in samples {
                e.f64(*a);
                e.f64(*b);
            }
        }
    }

    /// Restore what [`Evaluator::save_state`] wrote (into an evaluator made by `new` for the
    /// same case and scene).
    pub(crate) fn load_state(&mut self, d: &mut Dec<'_>) -> Result<()> {
        self.series = d.series()?;
        self.extra = d.named()?;
        self.pending_times = d.f64s()?;
        self.probe_pressure = d.f64s()?;
        let n = d.len(64)?;
        self.pump_window = (0..n)
            .map(|_| {
                Ok(PumpReading {
                    p_suction: d.f64()?,
                    p_discharge: d.f64()?,
                    v_suction: d.f64()?,
                    v_discharge: d.f64()?,
                    q_discharge: d.f64()?,
                    torque: d.f64()?,
                    omega: d.f64()?,
                    dz: d.f64()?,
                })
            })
            .collect::<Result<_>>()?;
        let n = d.len(16)?;
        self.pump_zones = (0..n)
            .map(|_| {
                let name = d.str()?;
                let m = d.len(16)?;
                let samples = (0..m).map(|_| Ok((d.f64()?, d.f64()?))).collect::<Result<_>>()?;
                Ok((name, samples))
            })
            .collect::<Result<_>>()?;
        Ok(())
    }

    /// What the case needs but the scene lacks (a named section or body, a probe), or a
    /// window that the run, ending at `end_time` (s), would not cover, if anything. A study
    /// checks every variant with it before it runs any, so that a case that would score
    /// nothing fails at the start, not after hours.
    pub fn missing_inputs(&self, scene: &Scene, end_time: f64) -> Option<String> {
        let window = |w: &[f64; 2], field: &str| {
            (!(w[0].is_finite() && w[1].is_finite() && 0.0 <= w[0] && w[0] < w[1] && w[1] <= end_time)).then(|| {
                format!("case.{field} = [{}, {}] must satisfy 0 <= t0 < t1 <= the run's end time ({end_time} s)", w[0], w[1])
            })
        };
        let body = |name: &str, field: &str| {
            (!scene.bodies.iter().any(|b| b.name == name)).then(|| format!("the scene has no body named \"{name}\" (case.{field})"))
        };
        let probe = |what: &str| scene.probes.is_empty().then(|| format!("the case reads {what} at the scene's first probe, and the scene has no [[probes]]"));
        match &self.case {
            Case::Pump { suction, discharge, shaft, window: w, .. } => {
                for s in [suction, discharge] {
                    if !scene.sections.iter().any(|x| &x.name == s) {
                        return Some(format!("the scene has no section named \"{s}\" (case.suction / case.discharge)"));
                    }
                }
                body(shaft, "shaft").or_else(|| window(w, "window"))
            }
            Case::YehPetroff { body: b, .. } => body(b, "body").or_else(|| probe("the horizontal velocity")),
            Case::StillWater { .. } => probe("the pressure"),
            Case::WetDambreak2d { window: w, .. } => window(w, "window"),
            _ => None,
        }
    }

    fn profile_l2(&self, sim: &dyn DynSimulation) -> f64 {
        let snap = sim.fluid_snapshot();
        let (width, exact): (f64, Box<dyn Fn(f64, f64) -> f64>) = match self.case {
            Case::Poiseuille { width, nu, force, .. } => (width, Box::new(move |y, t| poiseuille_startup_converged(y, t, width, nu, force))),
            Case::Couette { width, nu, v0, .. } => (width, Box::new(move |y, t| couette_startup_converged(y, t, width, nu, v0))),
            _ => return f64::NAN,
        };
        let n = (width / self.dp).round().max(1.0) as usize;
        let mut sum = vec![0.0; n];
        let mut cnt = vec![0usize; n];
        for (p, v) in snap.pos.iter().zip(&snap.vel) {
            let j = ((p[1] / self.dp).floor().max(0.0) as usize).min(n - 1);
            sum[j] += v[0];
            cnt[j] += 1;
        }
        let t = sim.time();
        let (mut num, mut den) = (0.0, 0.0);
        for j in 0..n {
            if cnt[j] > 0 {
                let ue = exact((j as f64 + 0.5) * self.dp, t);
                num += (sum[j] / cnt[j] as f64 - ue).powi(2);
                den += ue * ue;
            }
        }
        if den > 0.0 {
            (num / den).sqrt()
        } else {
            f64::NAN
        }
    }

    /// Record a sample of the running simulation.
    pub fn sample(&mut self, sim: &dyn DynSimulation) {
        let t = sim.time();
        if let Some(p) = self.probe {
            self.probe_pressure.push(sim.probe(p).pressure);
        }
        match &self.case {
            Case::None | Case::StillWater { .. } => {}
            Case::Poiseuille { .. } | Case::Couette { .. } => {
                while let Some(&next) = self.pending_times.last() {
                    if t + 1e-12 < next {
                        break;
                    }
                    self.pending_times.pop();
                    let e = self.profile_l2(sim);
                    self.extra.push((format!("l2_t{next}"), e));
                }
            }
            Case::Dambreak2d { .. } => {
                let snap = sim.fluid_snapshot();
                let xf = snap.pos.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max) + 0.5 * self.dp;
                self.series.push((t, row(&[xf, self.experiment_at(t)])));
            }
            Case::Pump { shaft, depth_2d, window, dz, euler, .. } => {
                let Some((ss, sd)) = &self.pump_sections else { return };
                let depth = if sim.dim() == 2 { *depth_2d } else { 1.0 };
                let (vs, vd) = (sim.section(ss), sim.section(sd));
                let (torque, omega) = sim.body_id(shaft).map_or((f64::NAN, f64::NAN), |i| {
                    let b = &sim.bodies()[i];
                    (b.axial_torque() * depth, b.omega)
                });
                let r = PumpReading {
                    p_suction: vs.pressure,
                    p_discharge: vd.pressure,
                    v_suction: vs.mean_velocity,
                    v_discharge: vd.mean_velocity,
                    q_discharge: vd.flow_rate * depth,
                    torque,
                    omega,
                    dz: *dz,
                };
                let p = r.point(sim.setup().physics.rho0, euler.as_ref());
                let kpa = |p: f64| p / 1000.0;
                self.series.push((t, row(&[r.q_discharge * 3600.0, p.head, torque, p.shaft_power, kpa(vs.pressure), kpa(vd.pressure)])));
                if t >= window[0] && t <= window[1] {
                    self.pump_window.push(r);
                    let zones = sim.open_boundary_states();
                    if self.pump_zones.is_empty() {
                        self.pump_zones = zones.iter().map(|(n, _, _)| (n.clone(), Vec::new())).collect();
                    }
                    for ((_, samples), (_, _, st)) in self.pump_zones.iter_mut().zip(&zones) {
                        samples.push((st.pressure, st.front_pressure));
                    }
                }
            }
            Case::WetDambreak2d { gate_x, h1, toe_depth, .. } => {
                let (Some(st), true) = (self.stoker, t > 0.0) else { return };
                let toe_depth = toe_depth.unwrap_or(2.0 * h1);
                let (front, plateau, toe) = wet_bed_front_and_plateau(&sim.fluid_snapshot().pos, self.dp, *gate_x, &st, t, toe_depth);
                self.series.push((t, row(&[front, plateau, st.bore_speed * t, st.h2, toe])));
            }
            Case::YehPetroff { body, .. } => {
                let fx = sim.body_id(body).map(|i| sim.bodies()[i].force[0]).unwrap_or(f64::NAN);
                let u = self.probe.map(|p| sim.probe(p).velocity[0]).unwrap_or(f64::NAN);
                self.series.push((t, row(&[fx, if u.is_finite() { u } else { 0.0 }, self.experiment_at(t)])));
            }
        }
    }

    /// The experiment interpolated at `t`; NaN outside its record or without one.
    fn experiment_at(&self, t: f64) -> f64 {
        interp_series(&self.experiment, t).unwrap_or(f64::NAN)
    }

    /// Pressure noise at the first probe: rms of the second difference over `p_scale`
    /// (None without a probe or with fewer than 3 wet samples).
    pub fn pressure_noise(&self) -> Option<f64> {
        let p: Vec<f64> = self.probe_pressure.iter().copied().filter(|x| x.is_finite()).collect();
        if p.len() < 3 || self.p_scale <= 0.0 {
            return None;
        }
        let s: f64 = p.windows(3).map(|w| (w[1] - 0.5 * (w[0] + w[2])).powi(2)).sum::<f64>() / (p.len() - 2) as f64;
        Some(s.sqrt() / self.p_scale)
    }

    /// Error measures at the end of a run (name, value).
    pub fn finish(&self, sim: &dyn DynSimulation) -> Vec<(String, f64)> {
        let mut out = self.extra.clone();
        match &self.case {
            Case::None => {}
            Case::Poiseuille { .. } | Case::Couette { .. } => out.push(("l2_final".into(), self.profile_l2(sim))),
            Case::StillWater { surface } => {
                if let Some(p) = self.probe {
                    let g = sim.setup().physics.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
                    let d = sim.dim();
                    let expect = sim.setup().physics.rho0 * g * (surface - p[d - 1]);
                    let got = sim.probe(p).pressure;
                    out.push(("pressure_error".into(), (got - expect).abs() / expect));
                }
                let snap = sim.fluid_snapshot();
                let v2: f64 = snap.vel.iter().map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sum::<f64>();
                out.push(("rms_speed".into(), (v2 / snap.vel.len().max(1) as f64).sqrt()));
            }
            Case::Dambreak2d { a, data_dir } => {
                let g = 9.81;
                let sim_z: Vec<(f64, f64)> = self.series.iter().map(|(t, v)| (t * (2.0 * g / a).sqrt(), v[0] / a)).collect();
                for (name, src) in [("mm", SurgeFrontSource::MartinMoyceA225), ("ko", SurgeFrontSource::KoshizukaOkaExperiment)] {
                    let Ok(exp) = load_surge_front_from(data_dir.as_deref(), src) else { continue };
                    let mut errs = Vec::new();
                    let mut abs_mm = Vec::new();
                    for (ts, z) in exp {
                        if let Some(zs) = interp_series(&sim_z, ts) {
                            errs.push((zs - z) / z);
                            abs_mm.push((zs - z).abs() * a * 1000.0);
                        }
                    }
                    if !errs.is_empty() {
                        let mean = errs.iter().map(|e| e.abs()).sum::<f64>() / errs.len() as f64;
                        let max = errs.iter().map(|e| e.abs()).fold(0.0, f64::max);
                        let bias = errs.iter().sum::<f64>() / errs.len() as f64;
                        out.push((format!("front_{name}_mean_rel"), mean));
                        out.push((format!("front_{name}_max_rel"), max));
                        out.push((format!("front_{name}_bias"), bias));
                        out.push((format!("front_{name}_samples"), errs.len() as f64));
                        if name == "mm" {
                            out.push(("front_error_mm".into(), abs_mm.iter().sum::<f64>() / abs_mm.len() as f64));
                        }
                    }
                }
            }
            Case::WetDambreak2d { window, arrival_at, .. } => {
                let Some(st) = self.stoker else { return out };
                if let Some(x) = arrival_at {
                    let crossing = |col: usize| first_crossing_time(&self.series.iter().map(|(t, v)| (*t, v[col])).collect::<Vec<_>>(), *x);
                    if let Some(t) = crossing(0) {
                        out.push(("arrival_time_s".into(), t));
                    }
                    out.push(("stoker_arrival_time_s".into(), x / st.bore_speed));
                    if let Some(t) = crossing(4) {
                        out.push(("toe_arrival_time_s".into(), t));
                    }
                }
                let w: Vec<&(f64, [f64; SERIES_WIDTH])> = self.series.iter().filter(|(t, _)| *t >= window[0] && *t <= window[1]).collect();
                if w.len() >= 2 {
                    let n = w.len() as f64;
                    let front_rel = w.iter().map(|(t, v)| (v[0] - st.bore_speed * t).abs() / (st.bore_speed * t)).sum::<f64>() / n;
                    let depth_rel = w.iter().map(|(_, v)| (v[1] - st.h2).abs() / st.h2).sum::<f64>() / n;
                    // Least-squares slope of the front against time.
                    let (tm, xm) = (w.iter().map(|s| s.0).sum::<f64>() / n, w.iter().map(|s| s.1[0]).sum::<f64>() / n);
                    let num: f64 = w.iter().map(|(t, v)| (t - tm) * (v[0] - xm)).sum();
                    let den: f64 = w.iter().map(|(t, _)| (t - tm).powi(2)).sum();
                    let speed = if den > 0.0 { num / den } else { f64::NAN };
                    out.extend([
                        ("bore_front_mean_rel".into(), front_rel),
                        ("bore_speed_m_s".into(), speed),
                        ("bore_speed_error".into(), (speed - st.bore_speed).abs() / st.bore_speed),
                        ("stoker_bore_speed_m_s".into(), st.bore_speed),
                        ("plateau_depth_m".into(), w.iter().map(|s| s.1[1]).sum::<f64>() / n),
                        ("plateau_depth_error".into(), depth_rel),
                        ("window_samples".into(), n),
                    ]);
                }
            }
            Case::Pump { euler, catalogue, .. } => {
                let rho0 = sim.setup().physics.rho0;
                let w = &self.pump_window;
                let pts: Vec<_> = w.iter().map(|r| r.point(rho0, euler.as_ref())).collect();
                let (q, q_sd) = mean_sd(w.iter().map(|r| r.q_discharge * 3600.0));
                let (h, h_sd) = mean_sd(pts.iter().map(|p| p.head));
                let (t, t_sd) = mean_sd(w.iter().map(|r| r.torque));
                let (ps, ps_sd) = mean_sd(pts.iter().map(|p| p.shaft_power / 1000.0));
                let (ph, _) = mean_sd(pts.iter().map(|p| p.hydraulic_power / 1000.0));
                let (pe, _) = mean_sd(pts.iter().map(|p| p.euler_power / 1000.0));
                // Efficiency of the means: the ratio of two fluctuating powers is not averaged.
                let eta = if ps > 0.0 { ph / ps } else { f64::NAN };
                out.extend([
                    ("window_samples".into(), w.len() as f64),
                    ("flow_m3h".into(), q),
                    ("flow_sd_m3h".into(), q_sd),
                    ("head_m".into(), h),
                    ("head_sd_m".into(), h_sd),
                    ("torque_nm".into(), t),
                    ("torque_sd_nm".into(), t_sd),
                    ("shaft_power_kw".into(), ps),
                    ("shaft_power_sd_kw".into(), ps_sd),
                    ("hydraulic_power_kw".into(), ph),
                    ("efficiency".into(), eta),
                    ("euler_power_kw".into(), pe),
                    ("p_suction_kpa".into(), mean_sd(w.iter().map(|r| r.p_suction / 1000.0)).0),
                    ("p_discharge_kpa".into(), mean_sd(w.iter().map(|r| r.p_discharge / 1000.0)).0),
                ]);
                // The head budget at the zones: each zone's pressure (an outlet's includes its
                // valve drop) and the fluid's in front of it, so that a jump at an interface
                // or a loss between a zone and its flange shows as a difference of two means.
                for (name, samples) in &self.pump_zones {
                    out.push((format!("zone_{name}_kpa"), mean_sd(samples.iter().map(|s| s.0 / 1000.0)).0));
                    out.push((format!("zone_{name}_front_kpa"), mean_sd(samples.iter().map(|s| s.1 / 1000.0)).0));
                }
                if let Some(c) = catalogue {
                    out.extend([
                        ("flow_error".into(), (q - c.flow_m3h).abs() / c.flow_m3h),
                        ("head_error".into(), (h - c.head_m).abs() / c.head_m),
                        ("shaft_power_error".into(), (ps - c.shaft_power_kw).abs() / c.shaft_power_kw),
                        ("euler_power_error".into(), (pe - c.shaft_power_kw).abs() / c.shaft_power_kw),
                        ("efficiency_error_points".into(), (eta - c.efficiency).abs() * 100.0),
                    ]);
                }
            }
            Case::YehPetroff { data_dir, .. } => {
                let force: Vec<(f64, f64)> = self.series.iter().map(|(t, v)| (*t, v[0])).collect();
                let vel: Vec<(f64, f64)> = self.series.iter().map(|(t, v)| (*t, v[1])).collect();
                if let Some((tp, fp)) = force.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)) {
                    out.push(("force_peak_n".into(), fp));
                    out.push(("force_peak_time_s".into(), tp));
                }
                if let Some(ti) = first_crossing_time(&force, 1.0) {
                    out.push(("impact_time_s".into(), ti));
                }
                // The experiment's force, loaded once with the case (empty if unreadable).
                if !self.experiment.is_empty() {
                    let exp = &self.experiment;
                    if let Ok(s) = n_m_measures(&force, exp) {
                        out.push(("force_n".into(), s.n));
                        out.push(("force_m".into(), s.m));
                        out.push(("force_samples".into(), s.samples_used as f64));
                    }
                    // Diagnostic, not the paper's measure: how much of N is the impact's timing
                    // (rises timed at a quarter of the experiment's peak, above its digitisation
                    // scatter of a few newtons).
                    if let Some((lag, s)) = rise_aligned_n_m(&force, exp, IMPACT_FRACTION) {
                        out.push(("impact_lag_s".into(), lag));
                        out.push(("force_n_aligned".into(), s.n));
                        out.push(("force_m_aligned".into(), s.m));
                    }
                    for (name, lo, hi) in [("surge", f64::NEG_INFINITY, SURGE_END_S), ("after", SURGE_END_S, f64::INFINITY)] {
                        if let Ok(s) = windowed_n_m(&force, exp, lo, hi) {
                            out.push((format!("force_n_{name}"), s.n));
                            out.push((format!("force_m_{name}"), s.m));
                        }
                    }
                }
                if let (Ok(exp), Some(ta)) = (YehPetroffSource::PysphVelocity.load_from(data_dir.as_deref()), first_crossing_time(&vel, 1.0)) {
                    // The digitised velocity's time origin is the bore's arrival: align ours.
                    let shifted = shift_time(&vel, -ta);
                    if let Ok(s) = n_m_measures(&shifted, &exp) {
                        out.push(("velocity_n".into(), s.n));
                        out.push(("velocity_m".into(), s.m));
                        out.push(("velocity_arrival_s".into(), ta));
                    }
                }
            }
        }
        out
    }

    /// The sampled series (time, values) for plotting: dam-break front (m) and Martin &
    /// Moyce's; force (N), velocity (m/s) and the experiment's force; or pump flow (m^3/h),
    /// head (m), torque (N m), shaft power (W) and the two flange pressures (kPa). Unused
    /// columns are zero; an experiment's column is NaN outside its record. See
    /// [`SERIES_OVERLAYS`] for which column the chart draws each reference over.
    pub fn series(&self) -> &[(f64, [f64; SERIES_WIDTH])] {
        &self.series
    }

    /// The names (with units) of the columns of [`Evaluator::series`] that this case fills;
    /// empty for cases without a time series.
    pub fn series_columns(&self) -> &'static [&'static str] {
        self.case.series_columns()
    }
}

impl Case {
    /// The names (with units) of the series columns this case fills; empty for cases without
    /// a time series.
    pub fn series_columns(&self) -> &'static [&'static str] {
        match self {
            Case::Dambreak2d { .. } => &["front_m", "martin_moyce_front_m"],
            Case::WetDambreak2d { .. } => &["bore_front_m", "plateau_depth_m", "stoker_front_m", "stoker_plateau_m", "toe_m"],
            Case::YehPetroff { .. } => &["force_x_n", "probe_u_m_s", "experiment_force_x_n"],
            Case::Pump { .. } => &["flow_m3h", "head_m", "torque_nm", "shaft_power_w", "p_suction_kpa", "p_discharge_kpa"],
            Case::None | Case::Poiseuille { .. } | Case::Couette { .. } | Case::StillWater { .. } => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wet_bed_front_and_plateau_read_a_lattice_filled_to_stokers_profile() {
        let st = Stoker::new(0.3, 0.01, 9.81).expect("solution");
        let (dp, gate, t) = (0.0025, 0.4, 0.25);
        // Particles on a dp lattice up to the exact depth, from the back wall to 1.6 m.
        let mut pos = Vec::new();
        for i in 0..640 {
            let x = (i as f64 + 0.5) * dp;
            let h = st.state(x - gate, t).0;
            for j in 0..((h / dp).round() as usize) {
                pos.push([x, (j as f64 + 0.5) * dp, 0.0]);
            }
        }
        let (front, plateau, toe) = wet_bed_front_and_plateau(&pos, dp, gate, &st, t, 0.02);
        assert!((front - st.bore_speed * t).abs() <= dp, "front {front} against {}", st.bore_speed * t);
        assert!((plateau - st.h2).abs() <= dp, "plateau {plateau} against {}", st.h2);
        // Stoker's bore is a step: its toe is its front.
        assert_eq!(toe, front);
        // Without the bore (bed depth everywhere downstream) there is no front and no toe.
        let bed: Vec<[f64; 3]> = pos.iter().copied().filter(|p| p[0] < gate || p[1] < 0.01).collect();
        let (front, _, toe) = wet_bed_front_and_plateau(&bed, dp, gate, &st, t, 0.02);
        assert_eq!((front, toe), (0.0, 0.0));
        // A bore 30 mm deep, under the front's depth (Stoker's plateau is 87 mm here) but over
        // the toe's, ending 0.3 m from the gate: a toe and no front.
        let shallow: Vec<[f64; 3]> = pos.iter().copied().filter(|p| p[0] < gate || p[1] < 0.01 || (p[0] < gate + 0.3 && p[1] < 0.03)).collect();
        let (front, _, toe) = wet_bed_front_and_plateau(&shallow, dp, gate, &st, t, 0.02);
        assert_eq!(front, 0.0);
        assert!((toe - 0.3).abs() <= dp, "toe {toe}");
    }

    fn scene(rel: &str) -> Scene {
        Scene::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../launch_configs").join(rel)).expect("scene")
    }

    /// The experiment columns carry the record in the series' units, interpolated at the
    /// sample's time, and nothing outside it; every reference column names a column of its
    /// case to be drawn over.
    #[test]
    fn experiment_columns_hold_the_record_in_the_series_units() {
        let yp = Evaluator::new(&Case::YehPetroff { body: "column".into(), data_dir: None }, &scene("validation/yeh_petroff_3d.toml")).expect("evaluator");
        // Raad & Bidoae's force, digitised by PySPH: about 33 N at 0.40 s, none before 0.3 s.
        let peak = yp.experiment.iter().copied().fold((0.0, 0.0), |m: (f64, f64), p| if p.1 > m.1 { p } else { m });
        assert!((peak.0 - 0.40).abs() < 0.03 && (peak.1 - 33.0).abs() < 3.0, "peak {peak:?}");
        assert!((yp.experiment_at(peak.0) - peak.1).abs() < 1e-9);
        assert!(yp.experiment_at(-1.0).is_nan() && yp.experiment_at(100.0).is_nan());
        let db = Evaluator::new(&Case::Dambreak2d { a: 0.05715, data_dir: None }, &scene("validation/dambreak_2d.toml")).expect("evaluator");
        // Martin & Moyce's first reading: Z = 1.22 at T = 0.83 (x = Z a, t = T / sqrt(2 g / a));
        // at the knot T = 2.547 it reads Z = 2.995.
        let scale = (2.0 * 9.81 / 0.05715f64).sqrt();
        let (t0, x0) = db.experiment[0];
        assert!((t0 * scale - 0.83).abs() < 0.05 && (x0 / 0.05715 - 1.22).abs() < 0.05, "first {t0} {x0}");
        assert!((db.experiment_at(2.547 / scale) - 2.995 * 0.05715).abs() < 1e-9);
        for case in [&yp, &db] {
            let cols = case.series_columns();
            for (r, over) in SERIES_OVERLAYS {
                assert_eq!(cols.contains(r), cols.contains(over), "{r} over {over} in {cols:?}");
            }
        }
    }
}
