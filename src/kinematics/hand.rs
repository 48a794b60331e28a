use super::Finger;
use crate::error::{Error, Result};
use crate::math::{rotation, translation, Mat4, Real, Vec3};

/// A hand model: fingers and joint limits. It never changes while analysing; everything
/// that depends on the posture lives in [`HandKinematics`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HandModel {
    /// Model name (`paradigmatic`, ... or the custom hand's name).
    pub name: String,
    /// SynGrasp's `hand.type` (selects planner defaults); informative.
    pub kind: String,
    /// Fingers in order; joint values are stacked finger by finger.
    pub fingers: Vec<Finger>,
    /// `[q_min, q_max]` per joint (rad), `nq` entries, in `q` order. An inverted interval
    /// (as two joints of SynGrasp's human24) is kept as given.
    pub limits: Vec<(Real, Real)>,
    /// Joint names in `q` order (robot descriptions; empty for the DH hands).
    pub joint_names: Vec<String>,
    /// Where each joint of the chains (finger by finger, joint by joint) sits in `q`; empty
    /// when `q` is already finger by finger (every DH hand). A robot description's `q` is in
    /// the document order of its joints, which need not follow the fingers.
    pub q_map: Vec<usize>,
    /// The named links of a robot description (empty for the DH hands).
    pub links: Vec<NamedLink>,
    /// The default synergy matrix `S` (nq x nz) of coupled joints (URDF `mimic`, MJCF
    /// `<equality><joint>`): `None` when every joint is independent.
    pub coupling: Option<crate::math::Mat>,
}

/// A named link (URDF link, MJCF body) of a robot description, rigidly attached to the
/// moving frame of one finger link or to the palm, with its geometry (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedLink {
    /// The description's name of the link (body).
    pub name: String,
    /// `(finger, link)` whose moving frame `F_link Rot(q_link)` carries the link; `None`
    /// for a link fixed to the palm (the root).
    pub attach: Option<(usize, usize)>,
    /// The link's frame in the carrying frame (the palm's: the wrist frame `pose`).
    pub local: Mat4,
    /// Collision geometry in the link's frame.
    pub collision: Vec<crate::robot::Geom>,
    /// Visual geometry in the link's frame.
    pub visual: Vec<crate::robot::Geom>,
}

/// How joint columns of the Jacobian are oriented in a finger whose base frame is a
/// reflection (see [`HandKinematics::point_jacobian_columns`]). Identical otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JacobianConvention {
    /// SynGrasp: `z_k x (p - o_k)` whatever the handedness (the reference cases' `J`).
    #[default]
    Toolbox,
    /// The derivative of the forward kinematics.
    Derivative,
}

/// A joint named by its finger and its index within the finger (both 0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JointRef {
    pub finger: usize,
    pub joint: usize,
}

impl HandModel {
    /// Total number of joints `nq`.
    pub fn nq(&self) -> usize {
        self.fingers.iter().map(|f| f.n_joints()).sum()
    }

    /// Index in `q` of each finger's first joint (`n_fingers` entries).
    pub fn joint_offsets(&self) -> Vec<usize> {
        let mut off = Vec::with_capacity(self.fingers.len());
        let mut acc = 0;
        for f in &self.fingers {
            off.push(acc);
            acc += f.n_joints();
        }
        off
    }

    /// The index in `q` of joint `e` of the chains (finger by finger, joint by joint).
    pub fn q_index(&self, e: usize) -> usize {
        self.q_map.get(e).copied().unwrap_or(e)
    }

    /// The index of a named link, if the hand has one by that name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The finger and joint of global joint index `i` (an index of the chains).
    pub fn joint_ref(&self, i: usize) -> Option<JointRef> {
        let mut acc = 0;
        for (fi, f) in self.fingers.iter().enumerate() {
            if i < acc + f.n_joints() {
                return Some(JointRef { finger: fi, joint: i - acc });
            }
            acc += f.n_joints();
        }
        None
    }

    /// Checks `q` against the model (length, finiteness); `path` names the field.
    pub fn check_q(&self, q: &[Real], path: &str) -> Result<()> {
        if q.len() != self.nq() {
            return Err(Error::field(path, format!("expected {} values, got {}", self.nq(), q.len())));
        }
        if let Some(i) = q.iter().position(|x| !x.is_finite()) {
            return Err(Error::field(format!("{path}[{i}]"), "must be a finite number"));
        }
        Ok(())
    }

    /// Joint values clamped into the limits (each interval taken as ordered `min..max`).
    pub fn clamp_to_limits(&self, q: &[Real]) -> Vec<Real> {
        q.iter().zip(&self.limits).map(|(&x, &(a, b))| x.clamp(a.min(b), a.max(b))).collect()
    }

    /// Forward kinematics at posture `q` (length `nq`) with the wrist at `world_from_wrist`.
    pub fn kinematics(&self, world_from_wrist: &Mat4, q: &[Real]) -> Result<HandKinematics> {
        self.check_q(q, "q")?;
        let offsets = self.joint_offsets();
        let q_chain: Vec<Real> = if self.q_map.is_empty() {
            q.to_vec()
        } else {
            (0..q.len()).map(|e| q.get(self.q_index(e)).copied().unwrap_or(0.0)).collect()
        };
        let frames = self
            .fingers
            .iter()
            .zip(&offsets)
            .map(|(f, &o)| f.frames(world_from_wrist, &q_chain[o..o + f.n_joints()]))
            .collect();
        Ok(HandKinematics { q: q.to_vec(), q_chain, offsets, frames, pose: *world_from_wrist })
    }
}

/// Posture-dependent kinematic data of a hand: every finger frame in the world frame.
#[derive(Debug, Clone)]
pub struct HandKinematics {
    /// The posture (length `nq`), in `q` order.
    pub q: Vec<Real>,
    /// The posture finger by finger, joint by joint (= `q` unless the model has a `q_map`).
    pub q_chain: Vec<Real>,
    /// `world_from_wrist`.
    pub pose: Mat4,
    /// Index in `q` of each finger's first joint.
    pub offsets: Vec<usize>,
    /// Per finger, frames `F_0 .. F_n` (world frame): `F_0` is the finger base and
    /// joint `k` turns about the axis of link `k` expressed in `F_k`.
    pub frames: Vec<Vec<Mat4>>,
}

impl HandKinematics {
    /// Fingertip positions (world), one per finger: origin of `F_n` (`hand.ftips`).
    pub fn fingertips(&self) -> Vec<Vec3> {
        self.frames.iter().map(|fr| fr.last().map(translation).unwrap_or_else(Vec3::zeros)).collect()
    }

    /// Joint positions of finger `f` (world): the base origin then each DH frame origin,
    /// `n + 1` points (`SGjoints`).
    pub fn joint_positions(&self, f: usize) -> Vec<Vec3> {
        self.frames.get(f).map(|fr| fr.iter().map(translation).collect()).unwrap_or_default()
    }

    /// World frame of a point at fraction `alpha` along link `link` of finger `finger`:
    /// `F_link * Rot(q) * Tz(d) Tx(alpha a) Rx(alpha_dh)` (as `SGaddContact`). Its origin is
    /// the contact point.
    pub fn link_point_frame(&self, model: &HandModel, finger: usize, link: usize, alpha: Real) -> Option<Mat4> {
        let f = model.fingers.get(finger)?;
        let l = f.links.get(link)?;
        let q = *self.q_chain.get(self.offsets.get(finger)? + link)?;
        let frame = self.frames.get(finger)?.get(link)?;
        Some(frame * l.joint_transform(q) * l.fixed_transform(alpha))
    }

    /// World frame of named link `i` of a robot description (its `local` frame in the
    /// moving frame of its finger link, or in the wrist frame for a palm link).
    pub fn named_link_frame(&self, model: &HandModel, i: usize) -> Option<Mat4> {
        let nl = model.links.get(i)?;
        match nl.attach {
            None => Some(self.pose * nl.local),
            Some((finger, link)) => {
                let l = model.fingers.get(finger)?.links.get(link)?;
                let q = *self.q_chain.get(self.offsets.get(finger)? + link)?;
                let frame = self.frames.get(finger)?.get(link)?;
                Some(frame * l.joint_transform(q) * nl.local)
            }
        }
    }

    /// Jacobian columns of a point `p` (world) rigidly attached to link `link` of finger
    /// `finger`: for each joint `k <= link` of that finger, `(global joint index,
    /// z_k x (p - o_k), z_k)`, with `z_k` the joint axis and `o_k` the origin of `F_k`
    /// (world). Rows of the velocity are linear then angular.
    ///
    /// With [`JacobianConvention::Toolbox`] the joint turns right-handedly about `z_k`, as
    /// SynGrasp's `SGjacobianMatrix`; with [`JacobianConvention::Derivative`] the columns are
    /// the exact derivative of the forward kinematics. The two differ only for a finger whose
    /// base is a reflection (determinant -1, e.g. fingers 1 and 2 of `three_fingered`), where
    /// the derivative is `det(R) z_k x (p - o_k)`.
    pub fn point_jacobian_columns(
        &self,
        model: &HandModel,
        finger: usize,
        link: usize,
        p: &Vec3,
    ) -> Vec<(usize, Vec3, Vec3)> {
        self.point_jacobian_columns_with(model, finger, link, p, JacobianConvention::Toolbox)
    }

    /// [`Self::point_jacobian_columns`] with an explicit convention.
    pub fn point_jacobian_columns_with(
        &self,
        model: &HandModel,
        finger: usize,
        link: usize,
        p: &Vec3,
        convention: JacobianConvention,
    ) -> Vec<(usize, Vec3, Vec3)> {
        let (Some(f), Some(frames), Some(&off)) =
            (model.fingers.get(finger), self.frames.get(finger), self.offsets.get(finger))
        else {
            return vec![];
        };
        (0..=link.min(f.n_joints().saturating_sub(1)))
            .filter_map(|k| {
                let fr = frames.get(k)?;
                let r = rotation(fr);
                let sign = match convention {
                    JacobianConvention::Derivative if r.determinant() < 0.0 => -1.0,
                    _ => 1.0,
                };
                let lk = &f.links[k];
                let col = model.q_index(off + k);
                if lk.motion == crate::kinematics::Motion::Prismatic {
                    return Some((col, r * lk.axis, Vec3::zeros()));
                }
                let z = r * lk.axis * sign;
                let o = translation(fr) + r * lk.pivot;
                Some((col, z.cross(&(p - o)), z))
            })
            .collect()
    }
}
