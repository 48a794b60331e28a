//! Hand kinematics: the model (fingers, links, joint axes, limits) and the data that
//! depends on the posture (frames, joint positions, fingertips, Jacobian columns).
//!
//! A joint is "a fixed transform then a rotation about an axis": finger frame
//! `F_0 = world_from_wrist * base`, and for link `k` (0-based)
//! `F_{k+1} = F_k * Rot(axis_k, q_k) * Tz(d_k) * Tx(a_k) * Rx(alpha_k)`.
//! With `axis = z` this is the standard Denavit-Hartenberg `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)`
//! of SynGrasp's `SGDHMatrix`, with `theta` replaced by the joint value as `SGmoveHand` does.

mod finger;
mod hand;

pub use finger::{Finger, Link, Motion};
pub use hand::{HandKinematics, HandModel, JacobianConvention, JointRef, NamedLink};
