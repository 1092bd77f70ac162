//! Boundary bodies: identity, prescribed motion and the loads the fluid exerts on them.

use serde::{Deserialize, Serialize};

use crate::math::{cross3, dot3};

/// Whether a body moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyMotionKind {
    /// Never moves.
    Fixed,
    /// Rigid motion prescribed by the caller between steps.
    Moving,
}

/// A rigid boundary body made of boundary particles (dynamic boundary condition).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Body {
    /// Name from the scene (used in reports and measurements).
    pub name: String,
    /// Fixed or moving.
    pub kind: BodyMotionKind,
    /// Rotation centre and the point torques are taken about (m). Moves with the body's
    /// translation.
    pub center: [f64; 3],
    /// Unit rotation axis (in 2D always +z).
    pub axis: [f64; 3],
    /// Angular velocity about `axis` (rad/s), set by the caller; applies from the next step.
    pub omega: f64,
    /// Translational velocity (m/s), set by the caller.
    pub velocity: [f64; 3],
    /// Accumulated rotation angle (rad).
    pub angle: f64,
    /// Number of boundary particles in the body.
    pub particle_count: usize,
    /// Force of the fluid on the body (N; N/m in 2D), from the last interaction.
    pub force: [f64; 3],
    /// Torque of the fluid on the body about `center` (N m; N m/m in 2D).
    pub torque: [f64; 3],
    /// True for the buffer body of an open-boundary zone (velocity and density set by the zone).
    #[serde(default)]
    pub open_boundary: bool,
}

impl Body {
    /// A new body at rest.
    pub fn new(name: impl Into<String>, kind: BodyMotionKind, center: [f64; 3], axis: [f64; 3]) -> Self {
        let n = dot3(axis, axis).sqrt();
        let axis = if n > 0.0 { [axis[0] / n, axis[1] / n, axis[2] / n] } else { [0.0, 0.0, 1.0] };
        Self {
            name: name.into(),
            kind,
            center,
            axis,
            omega: 0.0,
            velocity: [0.0; 3],
            angle: 0.0,
            particle_count: 0,
            force: [0.0; 3],
            torque: [0.0; 3],
            open_boundary: false,
        }
    }

    /// Velocity of the body's material point at `p` (m/s): `v + omega axis x (p - c)`.
    pub fn point_velocity(&self, p: [f64; 3]) -> [f64; 3] {
        let r = [p[0] - self.center[0], p[1] - self.center[1], p[2] - self.center[2]];
        let w = [self.axis[0] * self.omega, self.axis[1] * self.omega, self.axis[2] * self.omega];
        let c = cross3(w, r);
        [self.velocity[0] + c[0], self.velocity[1] + c[1], self.velocity[2] + c[2]]
    }

    /// Torque of the fluid about the body's axis (N m): `torque . axis`.
    pub fn axial_torque(&self) -> f64 {
        dot3(self.torque, self.axis)
    }

    /// Angular velocity in revolutions per minute.
    pub fn rpm(&self) -> f64 {
        self.omega * 60.0 / (2.0 * std::f64::consts::PI)
    }
}
