//! Turning a [`Scene`] into a running simulation: particles on the lattice, bodies, setup.

use std::collections::HashSet;

use super::description::{PartSpec, Scene};
use pumpsph_core::DynSimulation;
use pumpsph_core::error::{Result, SolverError};
use pumpsph_geometry::shapes::{tank_walls, Lattice, Region};
use pumpsph_core::math::{Dim, D2, D3};
use pumpsph_core::neighbours::Periodicity;
use pumpsph_core::params::{Numerics, Physics};
use pumpsph_core::simulation::{Setup, Simulation};

impl Scene {
    /// The solver setup described by this scene.
    pub fn setup(&self) -> Setup {
        let p = &self.physics;
        let n = &self.numerics;
        let d = &self.domain;
        let per = |a: Option<[f64; 2]>| a.map(|[lo, hi]| (lo, hi));
        Setup {
            physics: Physics {
                rho0: p.rho0,
                gamma: p.gamma,
                gravity: p.gravity,
                speed_ref: p.speed_ref,
                coefsound: p.coefsound,
                c0: p.c0,
                viscosity: p.viscosity,
                density_diffusion: p.density_diffusion,
                shifting: p.shifting,
                background_pressure: p.background_pressure,
                tensile_correction: p.tensile_correction,
            },
            numerics: Numerics {
                dp: n.dp,
                coefh: n.coefh,
                kernel: n.kernel,
                integrator: n.integrator,
                time_step: n.time_step,
                dt_min: n.dt_min,
                eta2_coef: n.eta2_coef,
            },
            checks: (&self.checks).into(),
            periodicity: Periodicity { axes: [per(d.periodic_x), per(d.periodic_y), per(d.periodic_z)] },
            domain: (d.lo, d.hi),
            open_boundaries: self.open_boundaries.clone(),
        }
    }

    /// The particle lattice of this scene.
    pub fn lattice(&self) -> Lattice {
        Lattice { origin: self.domain.lattice_origin, dp: self.numerics.dp, dim: self.scene.dimensions }
    }

    fn part_nodes(&self, body: usize, part: usize, spec: &PartSpec, lat: &Lattice) -> Result<Vec<[i64; 3]>> {
        let raster = |segs: &[pumpsph_pump::pump2d::Segment]| {
            pumpsph_geometry::lattice::segments_to_points(segs, [lat.origin[0], lat.origin[1]], lat.dp)
        };
        Ok(match spec {
            PartSpec::TankWalls { lo, hi, layers, open, outside } => tank_walls(lat, *lo, *hi, *layers, open, *outside),
            PartSpec::Solid { shapes, minus } => Region { shapes: shapes.clone(), minus: minus.clone() }.fill(lat),
            PartSpec::Shell { shapes, minus, layers } => {
                Region { shapes: shapes.clone(), minus: minus.clone() }.shell(lat, *layers)
            }
            PartSpec::Rings(rf) => annulus_nodes(rf, lat),
            PartSpec::Sheet { corner, edges } => flat_sheet(*corner, edges).nodes(lat),
            PartSpec::Impeller2d(im) => raster(&im.segments(lat.dp)),
            PartSpec::Volute2d(v) => raster(&v.segments(lat.dp)),
            PartSpec::Impeller3d {} | PartSpec::Casing3d { .. } => {
                let Some(pm) = &self.pump3d else {
                    return Err(SolverError::SceneValue {
                        file: self.file.clone(),
                        field: format!("bodies[{body}].parts[{part}].kind"),
                        value: "pump part".into(),
                        allowed: "needs the scene's [pump3d] table".into(),
                    });
                };
                match spec {
                    PartSpec::Casing3d { layers } => pm.casing_nodes(lat, *layers),
                    _ => pm.impeller_nodes(lat),
                }
            }
            PartSpec::Mesh { layers, slice_point, slice_normal, slice_x, .. } => {
                use pumpsph_geometry::lattice as gl;
                let mesh = spec.placed_mesh(&self.base_dir).expect("a mesh part")?;
                if lat.dim == 2 {
                    let field = format!("bodies[{body}].parts[{part}]");
                    let missing = |what: &str| SolverError::SceneValue {
                        file: self.file.clone(),
                        field: format!("{field}.{what}"),
                        value: "missing".into(),
                        allowed: "a 2D scene slices meshes: give slice_point, slice_normal and slice_x".into(),
                    };
                    let pt = slice_point.ok_or_else(|| missing("slice_point"))?;
                    let nrm = slice_normal.ok_or_else(|| missing("slice_normal"))?;
                    let ax = slice_x.ok_or_else(|| missing("slice_x"))?;
                    let segs = gl::slice_mesh_2d(&mesh, pt, nrm, ax);
                    gl::segments_to_points(&segs, [lat.origin[0], lat.origin[1]], lat.dp)
                } else {
                    let index = mesh.index();
                    gl::mesh_surface_points(&index, &mesh, lat.origin, lat.dp, *layers, gl::Side::Inside)
                }
            }
        })
    }

    /// Generate particles and bodies into a simulation of dimension `D`.
    pub fn build_into<D: Dim>(&self) -> Result<Simulation<D>> {
        let mut sim = Simulation::<D>::new(self.setup())?;
        let lat = self.lattice();
        let mut occupied: HashSet<[i64; 3]> = HashSet::new();
        for (i, b) in self.bodies.iter().enumerate() {
            let id = sim.add_body(&b.name, b.motion, b.center, b.axis)?;
            let mut nodes = Vec::new();
            for (j, part) in b.parts.iter().enumerate() {
                for n in self.part_nodes(i, j, part, &lat)? {
                    if occupied.insert(n) {
                        nodes.push(n);
                    }
                }
            }
            if nodes.is_empty() && !b.parts.iter().any(|p| matches!(p, PartSpec::Sheet { .. })) {
                return Err(SolverError::SceneValue {
                    file: self.file.clone(),
                    field: format!("bodies[{i}].parts"),
                    value: b.name.clone(),
                    allowed: "generate no particles at this dp: the body is thinner than the lattice".into(),
                });
            }
            let mut pts: Vec<[f64; 3]> = nodes.iter().map(|n| lat.point(*n)).collect();
            // Ring shrouds: the shrouds' lattice nodes still block the fluid fill and the other
            // bodies (`occupied`), but their particles sit on rings about the shaft.
            if let Some(pm) = self.pump3d.as_ref().filter(|p| p.shroud_rings) {
                if b.parts.iter().any(|p| matches!(p, PartSpec::Impeller3d {})) {
                    pts.retain(|q| !pm.is_shroud(*q, lat.dp));
                    pts.extend(pm.shroud_ring_points(&lat));
                }
            }
            // Ring parts: their lattice nodes block the rest (`occupied`); their particles sit
            // on rings.
            for part in &b.parts {
                if let PartSpec::Rings(rf) = part {
                    pts.retain(|q| !rf.contains(*q));
                    pts.extend(pumpsph_geometry::lattice::ring_points(rf.center, rf.r_in, rf.r_out, lat.dp));
                }
            }
            // Sheet parts: their nodes block the rest (`occupied`); their particles sit on the
            // sheet, weighed against the body's other particles.
            let sheets: Vec<_> = b.parts.iter().filter_map(|p| if let PartSpec::Sheet { corner, edges } = p { Some(flat_sheet(*corner, edges)) } else { None }).collect();
            pts.retain(|q| sheets.iter().all(|s| s.distance(*q) >= 0.5 * lat.dp - 1e-9 * lat.dp));
            let mut sheet_pts: Vec<[f64; 3]> = sheets.iter().flat_map(|s| s.points(lat.dp)).collect();
            // Sheet blades: their lattice nodes block the fluid fill; their particles sit on the
            // camber surfaces.
            if let Some(pm) = self.pump3d.as_ref().filter(|p| p.blade_sheets) {
                if b.parts.iter().any(|p| matches!(p, PartSpec::Impeller3d {})) {
                    pts.retain(|q| !pm.is_blade(*q, lat.dp));
                    sheet_pts.extend(pm.blade_sheet_points(lat.dp));
                }
            }
            sim.add_boundary(id, &pts)?;
            if !sheet_pts.is_empty() {
                sim.add_sheet(id, &sheet_pts)?;
            }
        }
        for (i, z) in self.open_boundaries.iter().enumerate() {
            // Nodes outside the domain box would be removed as escaped once they become fluid,
            // and in a periodic direction they would duplicate their images.
            let pts: Vec<[f64; 3]> = buffer_nodes(z, &lat)
                .into_iter()
                .filter(|n| in_one_period(&self.domain, lat.point(*n), lat.dim, lat.dp) && occupied.insert(*n))
                .map(|n| lat.point(n))
                .collect();
            if pts.is_empty() {
                return Err(SolverError::SceneValue {
                    file: self.file.clone(),
                    field: format!("open_boundaries[{i}].surface"),
                    value: z.name.clone(),
                    allowed: "generates no buffer particles at this dp: the zone is narrower than the lattice or covered by bodies".into(),
                });
            }
            sim.add_open_boundary(i, &pts)?;
        }
        // Each region's particles, as ranges of the fluid set, for the regions with a surface
        // of their own.
        let mut own_surface: Vec<(std::ops::Range<usize>, f64)> = Vec::new();
        for (i, f) in self.fluid.iter().enumerate() {
            let mut nodes: Vec<[i64; 3]> = if let Some(fl) = &f.flood {
                let lo = lat.node(fl.lo);
                let hi = lat.node(fl.hi);
                pumpsph_geometry::lattice::flood_fill(&occupied, lat.node(fl.seed), lo, hi, lat.dim)?
            } else {
                Vec::new()
            };
            if !f.shapes.is_empty() {
                let region = Region { shapes: f.shapes.clone(), minus: f.minus.clone() };
                if nodes.is_empty() {
                    nodes = region.fill(&lat);
                } else {
                    nodes.retain(|n| region.sdf(lat.point(*n), lat.dim) <= 1e-6 * lat.dp);
                }
            }
            let pts: Vec<[f64; 3]> = if let Some(rf) = &f.rings {
                // On rings: the annulus's lattice nodes are taken, so no later region fills them.
                occupied.extend(annulus_nodes(rf, &lat));
                pumpsph_geometry::lattice::ring_points(rf.center, rf.r_in, rf.r_out, lat.dp)
            } else {
                nodes.into_iter().filter(|n| occupied.insert(*n)).map(|n| lat.point(n)).collect()
            };
            if pts.is_empty() && f.optional {
                continue;
            }
            if pts.is_empty() {
                return Err(SolverError::SceneValue {
                    file: self.file.clone(),
                    field: format!("fluid[{i}]"),
                    value: "region".into(),
                    allowed: "generates no free lattice nodes: it is empty or fully covered by bodies".into(),
                });
            }
            let first = sim.fluid().len();
            sim.add_fluid(&pts, f.velocity);
            if let Some(z) = f.hydrostatic_surface {
                own_surface.push((first..sim.fluid().len(), z));
            }
        }
        if sim.fluid().is_empty() {
            return Err(SolverError::SceneValue {
                file: self.file.clone(),
                field: "fluid".into(),
                value: "all regions".into(),
                allowed: "generate no fluid particles at this dp".into(),
            });
        }
        match (self.initial.hydrostatic_surface, self.initial.pressure) {
            _ if !own_surface.is_empty() => {
                // The other regions (and open-boundary buffers) at the scene's surface, or at
                // the uniform pressure alone without one.
                let global = self.initial.hydrostatic_surface.unwrap_or(f64::NEG_INFINITY);
                let mut surface = vec![global; sim.fluid().len()];
                for (range, z) in &own_surface {
                    surface[range.clone()].fill(*z);
                }
                sim.set_hydrostatic_density_by_particle(&surface, global, self.initial.pressure.unwrap_or(0.0))?;
            }
            (Some(z), p) => sim.set_hydrostatic_density(z, p.unwrap_or(0.0)),
            (None, Some(p)) => sim.set_uniform_pressure(p),
            (None, None) => {}
        }
        self.apply_profiles(&mut sim, 0.0)?;
        Ok(sim)
    }

    /// Set every scripted body motion for time `t` (s).
    pub fn apply_profiles<D: Dim>(&self, sim: &mut Simulation<D>, t: f64) -> Result<()> {
        for b in &self.bodies {
            if let (Some(p), Some(id)) = (&b.profile, sim.body_id(&b.name)) {
                sim.set_body_motion(id, p.omega_at(t), p.velocity)?;
            }
        }
        Ok(())
    }
}

impl Scene {
    /// [`Scene::apply_profiles`] for a dimension-erased simulation.
    pub fn apply_profiles_dyn(&self, sim: &mut dyn DynSimulation, t: f64) -> Result<()> {
        for b in &self.bodies {
            if let (Some(p), Some(id)) = (&b.profile, sim.body_id(&b.name)) {
                sim.set_body_motion(id, p.omega_at(t), p.velocity)?;
            }
        }
        Ok(())
    }
}

/// A `sheet` part's geometry (in 2D on the plane z = 0).
fn flat_sheet(corner: [f64; 3], edges: &[[f64; 3]]) -> pumpsph_geometry::lattice::FlatSheet {
    pumpsph_geometry::lattice::FlatSheet { corner, edges: edges.to_vec() }
}

/// The lattice nodes of a ring fill's annulus.
fn annulus_nodes(rf: &super::description::RingFill, lat: &Lattice) -> Vec<[i64; 3]> {
    let annulus = pumpsph_geometry::shapes::Shape::Annulus { base: rf.center, axis: [0.0, 0.0, 1.0], inner: rf.r_in, outer: rf.r_out, length: 0.0 };
    Region { shapes: vec![annulus], minus: vec![] }.fill(lat)
}

/// Lattice nodes of a zone's buffer: within the zone depth behind its surface.
fn buffer_nodes(z: &pumpsph_core::open_boundary::OpenBoundarySpec, lat: &pumpsph_geometry::shapes::Lattice) -> Vec<[i64; 3]> {
    use pumpsph_core::open_boundary::ZoneSurface;
    let depth = z.layers as f64 * lat.dp;
    let (c, r) = match z.surface {
        ZoneSurface::Plane { point, half_width, .. } => (point, half_width + depth),
        ZoneSurface::Ring { center, radius } => (center, radius),
    };
    let (a, b) = lat.range([c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + r, c[2] + r], lat.dp);
    lat.select(a, b, |p| {
        let (d, lateral) = z.surface.locate(p);
        // A surface on a lattice plane must give exactly `layers` layers: the tolerance keeps
        // rounding from dropping the last one (or adding the plane itself).
        let tol = 1e-6 * lat.dp;
        lateral && d < -tol && d >= -depth - tol
    })
}

/// Whether `p` lies in the domain box, and in a periodic direction in `[lo, hi)` of the
/// period (one image of each node).
fn in_one_period(domain: &super::description::DomainSpec, p: [f64; 3], dim: usize, dp: f64) -> bool {
    let tol = 1e-6 * dp;
    let periods = [domain.periodic_x, domain.periodic_y, domain.periodic_z];
    (0..dim).all(|k| match periods[k] {
        Some([a, b]) => p[k] >= a - tol && p[k] < b - tol,
        None => p[k] >= domain.lo[k] - tol && p[k] <= domain.hi[k] + tol,
    })
}

/// Build the simulation a scene describes, in its dimension.
pub fn build(scene: &Scene) -> Result<Box<dyn DynSimulation>> {
    Ok(match scene.scene.dimensions {
        2 => Box::new(scene.build_into::<D2>()?),
        _ => Box::new(scene.build_into::<D3>()?),
    })
}
