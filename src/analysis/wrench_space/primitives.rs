//! The contacts of the wrench space and their primitive wrenches: the tangent basis of a
//! normal, the edges of a linearised friction cone and the 6-D wrenches of those edges,
//! and the checks that resolve the inputs and the torque scale every result uses.

use super::{TorqueScaleSource, WrenchOptions};
use crate::error::{Error, Result};
use crate::math::{Real, Vec3};

/// One contact for the wrench space: point and unit inward normal (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchContact {
    pub point: Vec3,
    pub normal: Vec3,
}

/// The tangent basis `(t1, t2)` of a unit normal (see the [`crate::analysis::wrench_space`]
/// docs).
pub fn tangent_basis(n: &Vec3) -> (Vec3, Vec3) {
    let mut best = 0;
    for k in 1..3 {
        if n[k].abs() < n[best].abs() {
            best = k;
        }
    }
    let mut e = Vec3::zeros();
    e[best] = 1.0;
    let t1 = (e - n * n.dot(&e)).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// Edge forces of a linearised cone: `k` vectors `n + r (cos t_j t1 + sin t_j t2)`.
pub fn cone_edges(n: &Vec3, radius: Real, k: usize) -> Vec<Vec3> {
    let (t1, t2) = tangent_basis(n);
    (0..k)
        .map(|j| {
            let th = 2.0 * std::f64::consts::PI * j as Real / k as Real;
            n + (t1 * th.cos() + t2 * th.sin()) * radius
        })
        .collect()
}

/// Primitive wrenches (6 each, force then torque / `rho`): per contact, the `k` edges of
/// its cone with edge radius `mu * radius_factor` (1 for the inscribed polygon). Returned
/// contact by contact.
pub fn primitive_wrenches(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    k: usize,
    rho: Real,
    radius_factor: Real,
) -> Vec<[Real; 6]> {
    let mut out = Vec::with_capacity(contacts.len() * k);
    for c in contacts {
        let r = c.point - center;
        for f in cone_edges(&c.normal, mu * radius_factor, k) {
            let t = r.cross(&f) / rho;
            out.push([f.x, f.y, f.z, t.x, t.y, t.z]);
        }
    }
    out
}

/// Checks the contacts and resolves the torque scale.
pub(crate) fn resolve_inputs(
    contacts: &[WrenchContact],
    center: &Vec3,
    mu: Real,
    object_radius: Option<Real>,
    opts: &WrenchOptions,
) -> Result<(Vec<WrenchContact>, Real, TorqueScaleSource)> {
    opts.validate()?;
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(Error::field("mu", format!("must be a non-negative number, got {mu}")));
    }
    if !(center.iter().all(|x| x.is_finite())) {
        return Err(Error::field("center", "must be finite"));
    }
    if contacts.len() > crate::limits::MAX_CONTACTS {
        return Err(Error::field(
            "contacts",
            format!("has {} contacts, at most {} allowed", contacts.len(), crate::limits::MAX_CONTACTS),
        ));
    }
    let mut cs = Vec::with_capacity(contacts.len());
    for (i, c) in contacts.iter().enumerate() {
        if !c.point.iter().all(|x| x.is_finite()) {
            return Err(Error::field(format!("contacts[{i}].point"), "must be finite"));
        }
        let n = c.normal.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(Error::field(format!("contacts[{i}].normal"), "must be a finite non-zero vector"));
        }
        cs.push(WrenchContact { point: c.point, normal: c.normal / n });
    }
    let (rho, src) = if let Some(r) = opts.torque_scale {
        (r, TorqueScaleSource::Option)
    } else if let Some(r) = object_radius.filter(|r| r.is_finite() && *r > 0.0) {
        (r, TorqueScaleSource::ObjectRadius)
    } else {
        let m = cs.iter().map(|c| (c.point - center).norm()).fold(0.0, Real::max);
        (if m > 0.0 { m } else { 1.0 }, TorqueScaleSource::MaxContactDistance)
    };
    Ok((cs, rho, src))
}

/// The contacts of a resolved grasp (points and inward normals) for the wrench space.
/// Every contact is treated as hard finger. Errors name the contact whose normal is
/// undefined (a contact at the object centre with default normals).
pub fn contacts_of_grasp(g: &crate::grasp::Grasp) -> Result<Vec<WrenchContact>> {
    g.contacts
        .iter()
        .zip(&g.normals)
        .enumerate()
        .map(|(i, (c, n))| {
            n.map(|normal| WrenchContact { point: c.point, normal })
                .ok_or_else(|| Error::field(format!("contacts[{i}]"), "the contact normal is undefined"))
        })
        .collect()
}
