//! The contact bookkeeping of closing: which hits are new, recording them as contacts,
//! the palm's contacts, bisecting a step to the first touch and the final contact points.

use super::{CloseOptions, FoundContact};
use crate::error::Result;
use crate::kinematics::HandModel;
use crate::math::{translation, Mat4, Real};
use crate::synthesis::collide::{Detector, Hit, PalmHit};

/// Whether a hit is new: on a link the step moved (`>= from`), not inside, and not a
/// contact already found (the same shape, or the same link and alpha of a segment).
fn is_fresh(h: &Hit, f: usize, from: usize, contacts: &[FoundContact]) -> bool {
    h.link >= from
        && !h.starts_inside
        && !contacts.iter().any(|c| {
            c.finger == f
                && match &h.shape {
                    Some(s) => c.shape == Some(s.id),
                    None => c.shape.is_none() && c.link == h.link && c.alpha == h.alpha,
                }
        })
}

/// Adds the entering hits as contacts (no duplicates); returns the most distal link hit.
pub(super) fn record_hits(
    model: &HandModel,
    hits: &[Hit],
    finger: usize,
    tolerance: Real,
    contacts: &mut Vec<FoundContact>,
    blocked: &mut Vec<(usize, usize)>,
) -> Option<usize> {
    let mut m = None;
    for h in hits {
        m = Some(m.map_or(h.link, |x: usize| x.max(h.link)));
        // A shape deeper in than the tolerance that no bisection placed (a link that did
        // not move, in the object from the start) is blocked like a segment inside.
        let deep = h.shape.as_ref().is_some_and(|s| s.depth > tolerance);
        if h.starts_inside || (deep && is_fresh(h, finger, 0, contacts)) {
            if !blocked.contains(&(finger, h.link)) {
                blocked.push((finger, h.link));
            }
            continue;
        }
        if !is_fresh(h, finger, 0, contacts) {
            continue;
        }
        let named = h.shape.as_ref().and_then(|s| Some((model.links.get(s.named)?.name.clone(), s.link_point)));
        contacts.push(FoundContact {
            finger,
            link: h.link,
            alpha: h.alpha,
            point: h.point,
            named,
            normal: h.shape.as_ref().map(|s| s.normal),
            shape: h.shape.as_ref().map(|s| s.id),
            palm: false,
        });
    }
    m
}

/// The palm's contacts where closing ended: every palm shape within `tolerance` of the
/// object's surface, outside or in it ([`Detector::palm_hits`]), at the object's surface
/// point with its inward normal. A shape deeper in (the object placed into the palm) gives
/// no contact, as a finger link that starts inside; hits on one link within
/// [`PALM_MERGE`] of an earlier one (overlapping shapes of one palm) are that contact.
pub(super) fn palm_contacts(model: &HandModel, det: &Detector, pose: &Mat4, tolerance: Real) -> Vec<FoundContact> {
    let mut kept: Vec<PalmHit> = vec![];
    for h in det.palm_hits(pose, tolerance) {
        let merged = kept.iter().any(|k| k.named == h.named && (k.point - h.point).norm() <= PALM_MERGE);
        if h.distance >= -tolerance && !merged {
            kept.push(h);
        }
    }
    kept.into_iter()
        .filter_map(|PalmHit { id, named, point, link_point, normal, .. }| {
            Some(FoundContact {
                finger: 0,
                link: 0,
                alpha: 0.0,
                point,
                named: Some((model.links.get(named)?.name.clone(), link_point)),
                normal: Some(normal),
                shape: Some(id),
                palm: true,
            })
        })
        .collect()
}

/// Palm hits on one link closer than this (mm) are one contact ([`palm_contacts`]).
pub(super) const PALM_MERGE: Real = 1.0;

/// What [`refine`] needs besides the finger and its move.
#[derive(Clone, Copy)]
pub(super) struct Refine<'a> {
    pub(super) det: &'a Detector<'a>,
    pub(super) pose: &'a Mat4,
    pub(super) opts: &'a CloseOptions,
    /// Whether segment hits are bisected too (`refine_bisections`; joint closing only).
    pub(super) segments: bool,
}

/// The smallest fraction `t` of a move (`posture(t)`, `t` in `(0, 1]`) at which finger
/// `f` has a fresh hit (`hits` at `t = 1` has one), by bisection: for collision shapes
/// until the fresh shapes penetrate by at most `contact_tolerance` (at most 60 halvings),
/// for segments `refine_bisections` halvings (when `segments`). Returns `t` and the hits there; a fresh shape
/// still deeper than the tolerance at the end was inside before the move (`starts_inside`).
pub(super) fn refine(
    ctx: &Refine,
    f: usize,
    from: usize,
    contacts: &[FoundContact],
    hits: Vec<Hit>,
    posture: &mut dyn FnMut(Real) -> Vec<Real>,
) -> (Real, Vec<Hit>) {
    let Refine { det, pose, opts, segments } = *ctx;
    let fresh = |hs: &[Hit]| hs.iter().any(|h| is_fresh(h, f, from, contacts));
    let too_deep = |hs: &[Hit]| {
        hs.iter().any(|h| {
            is_fresh(h, f, from, contacts) && h.shape.as_ref().is_some_and(|s| s.depth > opts.contact_tolerance)
        })
    };
    let any_shape = hits.iter().any(|h| h.shape.is_some() && is_fresh(h, f, from, contacts));
    let seg_rounds = if segments { opts.refine_bisections } else { 0 };
    let rounds = if any_shape { seg_rounds.max(60) } else { seg_rounds };
    if rounds == 0 || !fresh(&hits) {
        return (1.0, hits);
    }
    let (mut a, mut b) = (0.0, 1.0);
    let mut best = hits;
    for round in 0..rounds {
        if any_shape && round >= seg_rounds && !too_deep(&best) {
            break;
        }
        let t = 0.5 * (a + b);
        let h = det.finger_hits(pose, &posture(t), f);
        if fresh(&h) {
            b = t;
            best = h;
        } else {
            a = t;
        }
    }
    if too_deep(&best) {
        for h in best.iter_mut().filter(|h| h.shape.as_ref().is_some_and(|s| s.depth > opts.contact_tolerance)) {
            h.starts_inside = true;
        }
    }
    (b, best)
}

/// The contact points at the final posture, placed as the scene places them
/// (`SGaddContact`: the link frame with only its DH `a` scaled by `alpha`; a named link's
/// point in its frame). For links with DH `d = 0` (every built-in hand) this is the
/// detected point.
pub(super) fn refresh_points(
    model: &HandModel,
    pose: &Mat4,
    q: &[Real],
    contacts: Vec<FoundContact>,
) -> Result<Vec<FoundContact>> {
    let kin = model.kinematics(pose, q)?;
    Ok(contacts
        .into_iter()
        .map(|c| {
            let p = match &c.named {
                Some((name, local)) => model
                    .link_index(name)
                    .and_then(|i| kin.named_link_frame(model, i))
                    .map(|t| (t * local.push(1.0)).xyz()),
                None => kin.link_point_frame(model, c.finger, c.link, c.alpha).map(|t| translation(&t)),
            };
            FoundContact { point: p.unwrap_or(c.point), ..c }
        })
        .collect())
}
