//! The forward chain as the product of the dissertation's Denavit–Hartenberg transforms (its
//! Table 3.1: α1 = 90°, a2 = d2, a3 = d3, d1 on the first joint), plus the tool offset in the
//! base-parallel frame. The reference the closed form [`Geometry::fk`] is tested against.

use crate::coords::Joints;
use crate::kinematics::Geometry;
use nalgebra::{Isometry3, Matrix4, Translation3, UnitQuaternion, Vector3};

/// One row of the DH table: link twist α, link length a, link offset d (θ is the joint angle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhLink {
    pub alpha_deg: f64,
    pub a_mm: f64,
    pub d_mm: f64,
}

impl DhLink {
    /// The link's transform at joint angle θ: Rot_z(θ) · Trans_z(d) · Trans_x(a) · Rot_x(α).
    #[inline]
    pub fn transform(&self, theta_deg: f64) -> Isometry3<f64> {
        let z = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, self.d_mm),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta_deg.to_radians()),
        );
        let x = Isometry3::from_parts(
            Translation3::new(self.a_mm, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha_deg.to_radians()),
        );
        z * x
    }
}

impl Geometry {
    /// The DH table (Table 3.1) of this arm.
    #[inline]
    pub fn dh_table(&self) -> [DhLink; 3] {
        [
            DhLink { alpha_deg: 90.0, a_mm: 0.0, d_mm: self.d1_mm },
            DhLink { alpha_deg: 0.0, a_mm: self.d2_mm, d_mm: 0.0 },
            DhLink { alpha_deg: 0.0, a_mm: self.d3_mm, d_mm: 0.0 },
        ]
    }

    /// The wrist pin's frame in the base frame: A1(j1) · A2(j2) · A3(j3).
    #[inline]
    pub fn dh_wrist(&self, q: Joints) -> Isometry3<f64> {
        let [l1, l2, l3] = self.dh_table();
        l1.transform(q.j1) * l2.transform(q.j2) * l3.transform(q.j3)
    }

    /// The TCP's pose from the DH chain: the wrist pin moved by the tool offset along the
    /// base-parallel frame turned by j1, with that frame's axes (as [`Geometry::tool_pose`]).
    #[inline]
    pub fn dh_tool(&self, q: Joints) -> Isometry3<f64> {
        let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q.j1.to_radians());
        let offset = yaw * Vector3::new(self.tool_dx_mm, 0.0, self.tool_dz_mm);
        let wrist = self.dh_wrist(q).translation.vector;
        Isometry3::from_parts(Translation3::from(wrist + offset), yaw)
    }

    /// [`Geometry::dh_tool`] as a homogeneous matrix.
    #[inline]
    pub fn dh_matrix(&self, q: Joints) -> Matrix4<f64> {
        self.dh_tool(q).to_homogeneous()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin::EEZYBOT_MK2;

    #[test]
    fn home_is_upright_with_the_forearm_level() {
        let g = EEZYBOT_MK2.geometry;
        let home = Joints::new(0.0, 90.0, -90.0);
        let wrist = g.dh_wrist(home).translation.vector;
        assert!((wrist - Vector3::new(147.0, 0.0, 92.0 + 135.0)).norm() < 1e-9, "{wrist:?}");
        let m = g.dh_matrix(home);
        assert!((m[(0, 3)] - 234.0).abs() < 1e-9 && (m[(2, 3)] - 227.0).abs() < 1e-9);
    }
}
