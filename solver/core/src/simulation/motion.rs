//! Bodies: prescribed rigid motion over a step and the fluid's loads on them (force and
//! torque, from the boundary loop).

use super::*;

impl<D: Dim> Simulation<D> {
    /// Prescribed rigid motion of moving bodies over `dt`, exact rotation in f64.
    pub(super) fn move_bodies(&mut self, dt: f64) {
        let bodies = &mut self.bodies;
        let b = &mut self.bound;
        for (i, p) in b.pos64.iter_mut().enumerate() {
            let body = &bodies[b.body[i] as usize];
            if body.kind != BodyMotionKind::Moving {
                continue;
            }
            let a = p.to3();
            let c = body.center;
            let rel = [a[0] - c[0], a[1] - c[1], a[2] - c[2]];
            let rot = rotate3(rel, body.axis, body.omega * dt);
            let v = body.velocity;
            *p = D::P::from3([
                c[0] + rot[0] + v[0] * dt,
                c[1] + rot[1] + v[1] * dt,
                c[2] + rot[2] + v[2] * dt,
            ]);
        }
        for body in bodies.iter_mut().filter(|b| b.kind == BodyMotionKind::Moving) {
            body.angle += body.omega * dt;
            for k in 0..3 {
                body.center[k] += body.velocity[k] * dt;
            }
        }
    }

    /// The fluid's load on boundary particle `i` (of [`Simulation::boundary`], in its current
    /// order) in the last step (N; N/m in 2D), zero for a particle the last interaction did not
    /// reach (outside the domain, or created since, like fluid an outlet took into its buffer).
    pub fn boundary_load(&self, i: usize) -> [f64; 3] {
        let m = self.consts.mass as f64;
        self.bound_out.get(i).map_or([0.0; 3], |o| o.ace.to3().map(|a| a as f64 * m))
    }

    /// Sum force and torque of the fluid on each body from the boundary loop, sequentially in
    /// particle order (deterministic).
    pub(super) fn accumulate_loads(&mut self) {
        for b in self.bodies.iter_mut() {
            b.force = [0.0; 3];
            b.torque = [0.0; 3];
        }
        let m = self.consts.mass as f64;
        for (i, o) in self.bound_out.iter().enumerate() {
            let a = o.ace.to3();
            if a == [0.0; 3] {
                continue;
            }
            let body = &mut self.bodies[self.bound.body[i] as usize];
            let f = [a[0] as f64 * m, a[1] as f64 * m, a[2] as f64 * m];
            let p = self.bound.pos64[i].to3();
            let r = [p[0] - body.center[0], p[1] - body.center[1], p[2] - body.center[2]];
            let t = cross3(r, f);
            for k in 0..3 {
                body.force[k] += f[k];
                body.torque[k] += t[k];
            }
        }
    }
}
