//! Which way an impeller mesh's blades lean for its body's rotation: a mesh impeller turned
//! the wrong way (forward-curved blades) pumps a fraction of its design head, and nothing in
//! the mesh file says which way is right. The launch-configuration smoke test checks every
//! mesh impeller shipped.

use pumpsph_core::math::{cross3 as cross, dot3 as dot, norm3 as norm, scale3 as scale, sub3 as sub};
use pumpsph_geometry::mesh::TriMesh;

/// Which way an impeller mesh's blades sweep for a rotation about `axis` through `center`
/// (right-handed, as the bodies turn: positive rpm moves a point at `p` along
/// `axis x (p - center)`): the area-weighted mean of `(n . e_r)(n . e_phi)` over the
/// triangles, divided by that of its absolute value, in [-1, 1]. A blade surface that leans
/// back from the rotation as it goes out (backward-curved, the tip trailing the root) has
/// `(n . e_r)(n . e_phi) > 0` on both faces, so +1 means every blade face is backward-curved
/// for positive rpm and -1 forward-curved (the impeller turning the wrong way); shrouds
/// (axial normals) and hub or rim cylinders (radial normals) add nothing, and a body
/// without a handed shape (a flat paddle, a cube) gives about 0. `None` when no triangle's
/// normal has both a radial and a circumferential part, or `axis` is zero.
pub fn blade_sweep(mesh: &TriMesh, center: [f64; 3], axis: [f64; 3]) -> Option<f64> {
    let la = norm(axis);
    if la == 0.0 || !la.is_finite() {
        return None;
    }
    let k = scale(axis, 1.0 / la);
    let (mut signed, mut total) = (0.0, 0.0);
    for [a, b, c] in mesh.triangles.iter().filter_map(|t| mesh.triangle(t)) {
        let n2 = cross(sub(b, a), sub(c, a));
        let an = norm(n2);
        let d = sub(scale([a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]], 1.0 / 3.0), center);
        let radial = sub(d, scale(k, dot(d, k)));
        let r = norm(radial);
        if an == 0.0 || r == 0.0 {
            continue;
        }
        let e_r = scale(radial, 1.0 / r);
        let e_phi = cross(k, e_r);
        // Area-weighted: |n2| / 2 times the unit normal's product.
        let w = 0.5 * dot(n2, e_r) * dot(n2, e_phi) / an;
        signed += w;
        total += w.abs();
    }
    (total > 0.0).then(|| signed / total)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Seven log-spiral blades (beta = 22 deg from the tangent) between r 0.05 and 0.16 about
    /// the z axis, each a strip of quads 20 mm high: `lean` = -1 puts each tip behind its root for
    /// a counter-clockwise (positive about +z) rotation, backward-curved; +1 ahead of it.
    fn spiral_blades(lean: f64) -> TriMesh {
        let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
        let cot = 1.0 / 22f64.to_radians().tan();
        for blade in 0..7 {
            let phi0 = blade as f64 * std::f64::consts::TAU / 7.0;
            let base = vertices.len() as u32;
            let steps = 20;
            for i in 0..=steps {
                let r = 0.05 + 0.11 * i as f64 / steps as f64;
                let phi = phi0 + lean * cot * (r / 0.05).ln();
                for z in [0.0, 0.02] {
                    vertices.push([r * phi.cos(), r * phi.sin(), z]);
                }
            }
            for i in 0..steps as u32 {
                let (a, b, c, d) = (base + 2 * i, base + 2 * i + 1, base + 2 * i + 2, base + 2 * i + 3);
                triangles.push([a, c, d]);
                triangles.push([a, d, b]);
            }
        }
        TriMesh { vertices, triangles }
    }

    #[test]
    fn blade_sweep_tells_backward_from_forward_curved_blades_and_flips_with_the_axis() {
        let back = spiral_blades(-1.0);
        let s = blade_sweep(&back, [0.0; 3], [0.0, 0.0, 1.0]).unwrap();
        assert!(s > 0.99, "backward-curved about +z: {s}");
        // The same blades turned the other way are forward-curved; so are mirrored blades.
        let s = blade_sweep(&back, [0.0; 3], [0.0, 0.0, -2.0]).unwrap();
        assert!(s < -0.99, "about -z: {s}");
        let s = blade_sweep(&spiral_blades(1.0), [0.0; 3], [0.0, 0.0, 1.0]).unwrap();
        assert!(s < -0.99, "forward-curved about +z: {s}");
        // A mirror-symmetric body (a cube about its centre) has no net sweep.
        let s = blade_sweep(&cube(), [0.5, 0.5, 0.5], [1.0, 0.0, 0.0]).unwrap();
        assert!(s.abs() < 1e-12, "cube: {s}");
        assert!(blade_sweep(&back, [0.0; 3], [0.0; 3]).is_none());
    }

    fn cube() -> TriMesh {
        TriMesh::cuboid([0.0; 3], [1.0; 3])
    }
}
