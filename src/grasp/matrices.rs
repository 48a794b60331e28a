use super::Contact;
use crate::error::{Error, Result};
use crate::kinematics::{HandKinematics, HandModel, JacobianConvention};
use crate::math::{skew, Mat, Mat3, Vec3};
use crate::scene::ContactType;

/// Selection matrix `H` (nl x 6nc) of `SGselectionMatrix`: first the three force rows
/// of every contact (contact order; columns `3i..3i+3` of the contact twists), then the
/// moment rows of every contact: none for hard finger, `n_i'` for soft finger (the
/// torque about the normal), `I3` for complete (columns `3nc+3i..`).
pub fn selection_matrix(contacts: &[Contact], normals: &[Option<Vec3>]) -> Result<Mat> {
    let nc = contacts.len();
    let nl: usize = contacts.iter().map(|c| c.kind.components()).sum();
    let mut h = Mat::zeros(nl, 6 * nc);
    for i in 0..nc {
        for r in 0..3 {
            h[(3 * i + r, 3 * i + r)] = 1.0;
        }
    }
    let mut row = 3 * nc;
    for (i, c) in contacts.iter().enumerate() {
        match c.kind {
            ContactType::HardFinger => {}
            ContactType::SoftFinger => {
                let n = normals.get(i).copied().flatten().ok_or_else(|| {
                    Error::field(
                        format!("contacts[{i}].type"),
                        "a soft-finger contact needs a defined normal (the contact is at the object centre)",
                    )
                })?;
                for r in 0..3 {
                    h[(row, 3 * nc + 3 * i + r)] = n[r];
                }
                row += 1;
            }
            ContactType::Complete => {
                for r in 0..3 {
                    h[(row + r, 3 * nc + 3 * i + r)] = 1.0;
                }
                row += 3;
            }
        }
    }
    Ok(h)
}

/// `G~` (6 x 6nc): `[I3 .. I3, 0; [c_i - o]x .., I3 .. I3]`, the wrench on the object
/// (force, torque about `o`) of every contact's force and moment. `G = G~ H'`.
pub fn grasp_matrix_tilde(contacts: &[Contact], center: &Vec3) -> Mat {
    let nc = contacts.len();
    let mut g = Mat::zeros(6, 6 * nc);
    let i3 = Mat3::identity();
    for (i, c) in contacts.iter().enumerate() {
        g.fixed_view_mut::<3, 3>(0, 3 * i).copy_from(&i3);
        g.fixed_view_mut::<3, 3>(3, 3 * i).copy_from(&skew(&(c.point - center)));
        g.fixed_view_mut::<3, 3>(3, 3 * nc + 3 * i).copy_from(&i3);
    }
    g
}

/// `J~` (6nc x nq): rows `3i..3i+3` the linear velocity of contact `i`, rows
/// `3nc+3i..` its angular velocity; the column of joint `k` of the contact's finger, for
/// `k <= link`, is `z_k x (c - o_k)` and `z_k`. `J = H J~`.
pub fn hand_jacobian_tilde(
    model: &HandModel,
    kin: &HandKinematics,
    contacts: &[Contact],
    convention: JacobianConvention,
) -> Mat {
    let nc = contacts.len();
    let mut j = Mat::zeros(6 * nc, model.nq());
    for (i, c) in contacts.iter().enumerate().filter(|(_, c)| !c.palm) {
        for (col, lin, ang) in kin.point_jacobian_columns_with(model, c.finger, c.link, &c.point, convention) {
            for r in 0..3 {
                j[(3 * i + r, col)] = lin[r];
                j[(3 * nc + 3 * i + r, col)] = ang[r];
            }
        }
    }
    j
}
