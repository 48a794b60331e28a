//! Elementary rotations about the coordinate axes, and the page's Euler angles (`Rz Ry
//! Rx` in degrees about the fixed world axes). Angles are counter-clockwise about the
//! axis (right-handed).

use super::{Mat3, Real};

/// Rotation by `a` (rad) about the x axis.
pub fn rot_x(a: Real) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation by `a` (rad) about the y axis.
pub fn rot_y(a: Real) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation by `a` (rad) about the z axis.
pub fn rot_z(a: Real) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `Rz(z) Ry(y) Rx(x)` of angles `[x, y, z]` in degrees (roll, pitch, yaw about the fixed
/// world axes x, then y, then z): the rotation inputs of the page.
pub fn rotation_from_euler_deg(angles: [Real; 3]) -> Mat3 {
    let [x, y, z] = angles.map(f64::to_radians);
    rot_z(z) * rot_y(y) * rot_x(x)
}

/// The angles `[x, y, z]` (degrees) of [`rotation_from_euler_deg`] for a rotation matrix
/// (`y` in [-90, 90]; at `y = ±90` the split between `x` and `z` is chosen with `x = 0`).
pub fn euler_deg_from_rotation(r: &Mat3) -> [Real; 3] {
    let sy = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let y = sy.asin();
    let (x, z) = if sy.abs() < 1.0 - 1e-12 {
        (r[(2, 1)].atan2(r[(2, 2)]), r[(1, 0)].atan2(r[(0, 0)]))
    } else {
        (0.0, (-r[(0, 1)]).atan2(r[(1, 1)]))
    };
    [x, y, z].map(|a| {
        let d = a.to_degrees();
        if d.abs() < 1e-12 {
            0.0
        } else {
            d
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn elementary_rotations_turn_the_next_axis_into_the_one_after() {
        let q = std::f64::consts::FRAC_PI_2;
        assert!((rot_x(q) * Vec3::y() - Vec3::z()).norm() < 1e-15);
        assert!((rot_y(q) * Vec3::z() - Vec3::x()).norm() < 1e-15);
        assert!((rot_z(q) * Vec3::x() - Vec3::y()).norm() < 1e-15);
    }

    #[test]
    fn euler_angles_round_trip() {
        for a in [[0.0, 0.0, 0.0], [10.0, 20.0, 30.0], [-170.0, 45.0, 120.0], [90.0, -30.0, -60.0]] {
            let r = rotation_from_euler_deg(a);
            assert!((r.determinant() - 1.0).abs() < 1e-12 && (r * r.transpose() - Mat3::identity()).norm() < 1e-12);
            let b = euler_deg_from_rotation(&r);
            assert!((rotation_from_euler_deg(b) - r).norm() < 1e-9, "{a:?} -> {b:?}");
            assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9), "{a:?} -> {b:?}");
        }
        let gimbal = rotation_from_euler_deg([30.0, 90.0, 10.0]);
        assert!((rotation_from_euler_deg(euler_deg_from_rotation(&gimbal)) - gimbal).norm() < 1e-9);
        assert!((rotation_from_euler_deg([0.0, 0.0, 90.0]) * Vec3::x() - Vec3::y()).norm() < 1e-12);
    }
}
