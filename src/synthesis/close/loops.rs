//! The closing loops: by joint steps ([`close_hand`]), along synergies
//! ([`close_hand_synergies`]) and on a scene ([`close_scene`]).

use super::contacts::{palm_contacts, record_hits, refine, refresh_points, Refine};
use super::joints::{closing_directions, closing_start, default_active_joints, ordered};
use super::{CloseOptions, Closure, StopReason};
use crate::error::{Error, Result};
use crate::kinematics::HandModel;
use crate::math::{Mat, Mat4, Real};
use crate::scene::{Scene, Solid};
use crate::synthesis::collide::Detector;

fn check_inputs(model: &HandModel, q0: &[Real], solid: &Solid, opts: &CloseOptions) -> Result<()> {
    model.check_q(q0, "q")?;
    if model.limits.len() != model.nq() {
        return Err(Error::field(
            "hand.limits",
            format!("expected {} joint limits, got {}", model.nq(), model.limits.len()),
        ));
    }
    opts.validate(solid)
}

/// Closes the hand by joint steps (see the [module docs](super)), from posture `q0` (nq; a robot
/// description's clamped into its limits, [`closing_start`]) with the wrist at `pose`
/// (`world_from_wrist`), on `solid`. `active` (nq, `q` order) marks the joints that close
/// (e.g. [`default_active_joints`]); each steps in its [`closing_directions`] at the start.
pub fn close_hand(
    model: &HandModel,
    pose: &Mat4,
    q0: &[Real],
    solid: &Solid,
    active: &[bool],
    opts: &CloseOptions,
) -> Result<Closure> {
    check_inputs(model, q0, solid, opts)?;
    if active.len() != model.nq() {
        return Err(Error::field(
            "active",
            format!("expected {} flags (one per joint), got {}", model.nq(), active.len()),
        ));
    }
    let q0 = &closing_start(model, q0);
    let directions = closing_directions(model, pose, q0)?;
    let offsets = model.joint_offsets();
    let det = Detector::new(model, solid, opts)?;
    let ctx = Refine { det: &det, pose, opts, segments: true };
    let mut q = q0.to_vec();
    let mut active = active.to_vec();
    let mut contacts = vec![];
    let mut blocked = vec![];
    let mut sweeps = 0;
    while active.iter().any(|&a| a) {
        if sweeps >= opts.max_sweeps {
            contacts.extend(palm_contacts(model, &det, pose, opts.contact_tolerance));
            let contacts = refresh_points(model, pose, &q, contacts)?;
            return Ok(Closure { q, contacts, sweeps, stop: StopReason::MaxSweeps, blocked_inside: blocked });
        }
        sweeps += 1;
        for (f, finger) in model.fingers.iter().enumerate() {
            let off = offsets[f];
            for j in 0..finger.n_joints() {
                let k = model.q_index(off + j);
                if !active[k] {
                    continue;
                }
                let (lo, hi) = ordered(model.limits[k]);
                let step = directions[k] * opts.step;
                let old = q[k];
                let new = old + step;
                if !(lo..=hi).contains(&new) {
                    active[k] = false;
                    continue;
                }
                q[k] = new;
                let hits = det.finger_hits(pose, &q, f);
                let mut at = |t: Real| {
                    let mut qt = q.clone();
                    qt[k] = old + t * step;
                    qt
                };
                let (t, hits) = refine(&ctx, f, j, &contacts, hits, &mut at);
                q[k] = old + t * step;
                if let Some(m) = record_hits(model, &hits, f, opts.contact_tolerance, &mut contacts, &mut blocked) {
                    for j in 0..=m {
                        if let Some(flag) = active.get_mut(model.q_index(off + j)) {
                            *flag = false;
                        }
                    }
                }
            }
        }
    }
    contacts.extend(palm_contacts(model, &det, pose, opts.contact_tolerance));
    let contacts = refresh_points(model, pose, &q, contacts)?;
    Ok(Closure { q, contacts, sweeps, stop: StopReason::AllStopped, blocked_inside: blocked })
}

/// Closes the hand along synergies (see the [module docs](super)): `q = q0 + S z`, `z` advanced by
/// `dz` (nz) every sweep; `s` is `nq x nz`. A robot description's `q0` is clamped into its
/// limits ([`closing_start`]); the direction is the synergy's (the sign of `dz`).
pub fn close_hand_synergies(
    model: &HandModel,
    pose: &Mat4,
    q0: &[Real],
    solid: &Solid,
    s: &Mat,
    dz: &[Real],
    opts: &CloseOptions,
) -> Result<Closure> {
    check_inputs(model, q0, solid, opts)?;
    let nq = model.nq();
    if s.nrows() != nq || s.ncols() == 0 {
        return Err(Error::field(
            "synergies",
            format!("expected an {nq} x nz matrix, got {}x{}", s.nrows(), s.ncols()),
        ));
    }
    if dz.len() != s.ncols() {
        return Err(Error::field("dz", format!("expected {} values (one per synergy), got {}", s.ncols(), dz.len())));
    }
    if let Some(i) = dz.iter().position(|x| !x.is_finite()) {
        return Err(Error::field(format!("dz[{i}]"), "must be finite"));
    }
    if dz.iter().all(|&x| x == 0.0) {
        return Err(Error::field("dz", "must not be zero"));
    }
    let q0 = &closing_start(model, q0);
    let offsets = model.joint_offsets();
    let det = Detector::new(model, solid, opts)?;
    let ctx = Refine { det: &det, pose, opts, segments: false };
    let mut z = vec![0.0; s.ncols()];
    let mut q = q0.to_vec();
    let mut stopped = vec![false; nq];
    let mut contacts = vec![];
    let mut blocked = vec![];
    let mut sweeps = 0;
    let stop = loop {
        if stopped.iter().all(|&x| x) {
            break StopReason::AllStopped;
        }
        if sweeps >= opts.max_sweeps {
            break StopReason::MaxSweeps;
        }
        sweeps += 1;
        let prev = q.clone();
        z.iter_mut().zip(dz).for_each(|(a, b)| *a += b);
        let mut moved = false;
        for k in 0..nq {
            if stopped[k] {
                continue;
            }
            let target = q0[k] + (0..s.ncols()).map(|c| s[(k, c)] * z[c]).sum::<Real>();
            let (lo, hi) = ordered(model.limits[k]);
            let v = if target < lo || target > hi {
                stopped[k] = true;
                target.clamp(lo, hi)
            } else {
                target
            };
            if v != q[k] {
                moved = true;
                q[k] = v;
            }
        }
        if !moved {
            break StopReason::NoMotion;
        }
        for (f, finger) in model.fingers.iter().enumerate() {
            let off = offsets[f];
            let hits = det.finger_hits(pose, &q, f);
            // A collision shape's first touch: back along this sweep's move of the finger.
            let idx: Vec<usize> = (0..finger.n_joints()).map(|j| model.q_index(off + j)).collect();
            let mut at = |t: Real| {
                let mut qt = q.clone();
                for &k in &idx {
                    qt[k] = prev[k] + t * (q[k] - prev[k]);
                }
                qt
            };
            let (t, hits) = refine(&ctx, f, 0, &contacts, hits, &mut at);
            if t < 1.0 {
                q = at(t);
            }
            if let Some(m) = record_hits(model, &hits, f, opts.contact_tolerance, &mut contacts, &mut blocked) {
                for j in 0..(m + 1).min(finger.n_joints()) {
                    let Some(flag) = stopped.get_mut(model.q_index(off + j)) else { continue };
                    *flag = true;
                }
            }
        }
    };
    contacts.extend(palm_contacts(model, &det, pose, opts.contact_tolerance));
    let contacts = refresh_points(model, pose, &q, contacts)?;
    Ok(Closure { q, contacts, sweeps, stop, blocked_inside: blocked })
}

/// How [`close_scene`] closes.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum CloseMode {
    /// Joint steps on [`default_active_joints`].
    #[default]
    Joints,
    /// Joint steps on the given joints (nq flags).
    JointsMasked(Vec<bool>),
    /// Along the scene's synergies, `z` advanced by this (nz) every sweep.
    Synergies(Vec<Real>),
}

/// Closes the hand of `scene` from its pose and posture on its solid object and returns
/// the scene with the final `q` and the found contacts (hard finger; the scene's own
/// contacts are replaced), ready for [`crate::analyze`]. Errors name the field: the
/// object must be a solid.
pub fn close_scene(scene: &Scene, mode: &CloseMode, opts: &CloseOptions) -> Result<(Scene, Closure)> {
    let solid = match &scene.object {
        crate::scene::ObjectSpec::Solid(s) => s.clone(),
        _ => {
            return Err(Error::field(
                "object",
                "closing the hand needs a solid object ({\"shape\": sphere|cube|cylinder, \"center\", \"size\"} or {\"shape\": \"mesh\", \"file\"})",
            ))
        }
    };
    let model = crate::grasp::resolve_hand(&scene.hand)?;
    let q0 = match &scene.q {
        Some(q) => q.clone(),
        None => vec![0.0; model.nq()],
    };
    model.check_q(&q0, "q")?;
    let q0 = closing_start(&model, &q0);
    let closure = match mode {
        CloseMode::Joints => {
            let active = default_active_joints(&model, &scene.pose, &q0)?;
            close_hand(&model, &scene.pose, &q0, &solid, &active, opts)?
        }
        CloseMode::JointsMasked(active) => close_hand(&model, &scene.pose, &q0, &solid, active, opts)?,
        CloseMode::Synergies(dz) => {
            let mut bare = scene.clone();
            bare.contacts.clear();
            bare.dzr = None;
            let g = crate::grasp::Grasp::from_scene(&bare)?;
            close_hand_synergies(&model, &scene.pose, &q0, &solid, &g.s, dz, opts)?
        }
    };
    let mut out = scene.clone();
    out.q = Some(closure.q.clone());
    out.contacts = closure.contact_specs();
    Ok((out, closure))
}
