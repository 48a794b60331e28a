use crate::math::{axis_angle, homogeneous, Mat4, Real, Vec3};

/// How a joint moves: a rotation about its axis or a translation along it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Motion {
    /// A rotation by the joint value (rad) about the axis (revolute, continuous, hinge).
    #[default]
    Revolute,
    /// A translation by the joint value (model units, mm) along the axis (prismatic, slide).
    Prismatic,
}

/// One link of a finger: the joint that moves it (a rotation about `axis`, expressed in
/// the frame before the joint) and the fixed DH part `Tz(d) Tx(a) Rx(alpha)` after it.
/// Lengths in model units (mm for the built-in hands), angles in rad.
///
/// Robot descriptions (URDF, MJCF) use the general form: `fixed` replaces the DH part by
/// any rigid transform, `motion` may be a translation, the axis may pass through `pivot`
/// (MJCF joint `pos`) and the joint moves by `q - q_ref` (MJCF `ref`). The DH hands keep
/// the defaults (`Revolute`, zero pivot, zero `q_ref`, no `fixed`).
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// DH twist `alpha` (rad).
    pub alpha: Real,
    /// DH length `a` along the rotated x axis.
    pub a: Real,
    /// DH offset `d` along the joint axis.
    pub d: Real,
    /// Joint axis in the frame before the joint (unit; `z` for DH).
    pub axis: Vec3,
    /// Rotation or translation.
    pub motion: Motion,
    /// A point of the joint axis in the frame before the joint (zero for DH).
    pub pivot: Vec3,
    /// The joint value at which the joint is at rest (MJCF `ref`): it moves by `q - q_ref`.
    pub q_ref: Real,
    /// The fixed part after the joint as a rigid transform, replacing the DH part.
    pub fixed: Option<Mat4>,
}

impl Link {
    /// A standard DH link (joint about z).
    pub fn dh(alpha: Real, a: Real, d: Real) -> Self {
        Link { alpha, a, d, axis: Vec3::z(), motion: Motion::Revolute, pivot: Vec3::zeros(), q_ref: 0.0, fixed: None }
    }

    /// A link of a robot description: the motion about (along) `axis` through `pivot`, then
    /// the rigid transform `fixed` to the next joint's frame (or to the finger's leaf link).
    pub fn general(motion: Motion, axis: Vec3, pivot: Vec3, q_ref: Real, fixed: Mat4) -> Self {
        Link { alpha: 0.0, a: 0.0, d: 0.0, axis, motion, pivot, q_ref, fixed: Some(fixed) }
    }

    /// The moving part of the joint as a 4x4 transform: `Rot(axis, q - q_ref)` about the
    /// axis through `pivot`, or `Trans((q - q_ref) axis)`.
    pub fn joint_transform(&self, q: Real) -> Mat4 {
        let v = q - self.q_ref;
        match self.motion {
            Motion::Revolute => {
                let r = axis_angle(&self.axis, v);
                homogeneous(&r, &(self.pivot - r * self.pivot))
            }
            Motion::Prismatic => homogeneous(&crate::math::Mat3::identity(), &(self.axis * v)),
        }
    }

    /// The fixed part after the joint, with the length `a` scaled by `alpha_frac`
    /// (`1` = whole link): `Tz(d) Tx(frac a) Rx(alpha)`. A contact at `alpha_frac` on the
    /// link lies at the origin of `F_k Rot(q) fixed(alpha_frac)` (as `SGaddContact`).
    ///
    /// With a general `fixed` transform, its translation is scaled by `alpha_frac`.
    pub fn fixed_transform(&self, alpha_frac: Real) -> Mat4 {
        if let Some(f) = &self.fixed {
            let mut t = *f;
            for r in 0..3 {
                t[(r, 3)] *= alpha_frac;
            }
            return t;
        }
        let (s, c) = self.alpha.sin_cos();
        let mut t = Mat4::identity();
        t[(1, 1)] = c;
        t[(1, 2)] = -s;
        t[(2, 1)] = s;
        t[(2, 2)] = c;
        t[(0, 3)] = alpha_frac * self.a;
        t[(2, 3)] = self.d;
        t
    }

    /// Length of the link segment drawn between consecutive frame origins.
    pub fn length(&self) -> Real {
        if let Some(f) = &self.fixed {
            return crate::math::translation(f).norm();
        }
        (self.a * self.a + self.d * self.d).sqrt()
    }
}

/// A serial finger: its base frame in the wrist frame and its links, joint by joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Finger {
    /// Human-readable name ("thumb", "index", ...).
    pub name: String,
    /// `wrist_from_finger_base`, a homogeneous 4x4 transform.
    pub base: Mat4,
    /// The links, one per joint.
    pub links: Vec<Link>,
}

impl Finger {
    /// Number of joints (= links).
    pub fn n_joints(&self) -> usize {
        self.links.len()
    }

    /// Frames `F_0 .. F_n` (n+1 transforms, world frame) for joint values `q` (length n),
    /// given `world_from_wrist`.
    pub fn frames(&self, world_from_wrist: &Mat4, q: &[Real]) -> Vec<Mat4> {
        let mut frames = Vec::with_capacity(self.links.len() + 1);
        let mut f = world_from_wrist * self.base;
        frames.push(f);
        for (link, &qk) in self.links.iter().zip(q) {
            f = f * link.joint_transform(qk) * link.fixed_transform(1.0);
            frames.push(f);
        }
        frames
    }
}
