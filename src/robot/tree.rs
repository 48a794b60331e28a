//! The kinematic tree of a description and the hand model built from it.
//!
//! Links are nodes, joints are edges (`parent_from_child = origin * motion(q)`). A finger
//! is the chain of movable joints from the root to a leaf link; fixed joints are merged
//! into the transform that follows them, so the engine's links stay "a fixed transform,
//! then a motion about an axis": finger base = the transform from the root to the first
//! joint's frame; link `k` = joint `k`'s motion, then the transform to joint `k+1`'s frame
//! (the last link: to the finger's leaf, or its `tips` link).

use super::{Description, ImportOptions, ImportedHand, JointKind};
use crate::kinematics::{Finger, HandModel, Link, Motion, NamedLink};
use crate::limits;
use crate::math::{Mat, Mat4};

type R<T> = std::result::Result<T, String>;

/// Builds the hand model of a description.
pub fn build(desc: Description, opts: &ImportOptions) -> R<ImportedHand> {
    let file = opts.file;
    let nl = desc.links.len();
    let mut warnings = desc.warnings.clone();
    // The joint that carries each link.
    let mut parent_joint: Vec<Option<usize>> = vec![None; nl];
    for (ji, j) in desc.joints.iter().enumerate() {
        if let Some(other) = parent_joint[j.child] {
            return Err(format!(
                "{}: link '{}' is the child of joints '{}' and '{}' (a link has one parent)",
                j.at, desc.links[j.child].name, desc.joints[other].name, j.name
            ));
        }
        parent_joint[j.child] = Some(ji);
    }
    let root = match opts.root {
        Some(r) => desc.links.iter().position(|l| l.name == r && !l.virtual_link).ok_or_else(|| {
            let hint = super::nearest(r, desc.links.iter().filter(|l| !l.virtual_link).map(|l| l.name.as_str()))
                .map(|s| format!(" (did you mean '{s}'?)"))
                .unwrap_or_default();
            format!("{file}: hand.root '{r}' is not a link of the description{hint}")
        })?,
        None => desc.root,
    };
    let mut children: Vec<Vec<usize>> = vec![vec![]; nl];
    for (ji, j) in desc.joints.iter().enumerate() {
        children[j.parent].push(ji);
    }
    // Depth-first from the root: each reached link's chain of movable joints and the
    // transform from the frame after its last movable joint's motion (or the root) to it.
    let mut reached = vec![false; nl];
    let mut chain: Vec<Vec<usize>> = vec![vec![]; nl];
    let mut acc: Vec<Mat4> = vec![Mat4::identity(); nl];
    // Per movable joint: the transform from the previous movable frame (or the root) to
    // the joint's frame.
    let mut pre: Vec<Mat4> = vec![Mat4::identity(); desc.joints.len()];
    let mut stack = vec![root];
    reached[root] = true;
    while let Some(l) = stack.pop() {
        for &ji in children[l].iter().rev() {
            let j = &desc.joints[ji];
            if reached[j.child] {
                return Err(format!(
                    "{}: joint '{}' closes a cycle at link '{}'",
                    j.at, j.name, desc.links[j.child].name
                ));
            }
            reached[j.child] = true;
            let to_joint = acc[l] * j.origin;
            let mut c = chain[l].clone();
            if j.kind == JointKind::Fixed {
                acc[j.child] = to_joint;
            } else {
                pre[ji] = to_joint;
                acc[j.child] = Mat4::identity();
                c.push(ji);
            }
            chain[j.child] = c;
            stack.push(j.child);
        }
    }
    // Links not reached: on a cycle (an error), or under another root (ignored).
    for start in (0..nl).filter(|&i| !reached[i]) {
        let mut l = start;
        for _ in 0..=nl {
            match parent_joint[l] {
                Some(ji) => l = desc.joints[ji].parent,
                None => break,
            }
            if l == start {
                return Err(format!("{file}: the joints form a cycle through link '{}'", desc.links[start].name));
            }
        }
    }
    // Movable joints not below the root: above it (an arm's, a wrist's: the one carrying
    // the root included) or in another tree. Below a chosen `hand.root` they are not part
    // of the hand, which hangs from the root placed by the scene's pose; with the default
    // root they are an error (a description with several roots: which is the hand?).
    let outside: Vec<usize> = (0..desc.joints.len())
        .filter(|&ji| desc.joints[ji].kind != JointKind::Fixed)
        .filter(|&ji| !reached[desc.joints[ji].child] || desc.joints[ji].child == root)
        .collect();
    if !outside.is_empty() {
        let names = outside.iter().map(|&ji| format!("'{}'", desc.joints[ji].name)).collect::<Vec<_>>().join(", ");
        if opts.root.is_none() {
            return Err(format!(
                "{file}: joints {names} are not below the root link '{}' (set hand.root to the link the hand hangs from, or remove them)",
                desc.links[root].name
            ));
        }
        warnings.push(format!(
            "{file}: joint{} {names} {} not below hand.root '{}': not part of the hand (held fixed; the root is placed by pose)",
            if outside.len() == 1 { "" } else { "s" },
            if outside.len() == 1 { "is" } else { "are" },
            desc.links[root].name
        ));
    }

    // The hand's movable joints in document order: their place in q.
    let movable: Vec<usize> =
        (0..desc.joints.len()).filter(|&i| desc.joints[i].kind != JointKind::Fixed && !outside.contains(&i)).collect();
    if movable.len() > limits::MAX_ROBOT_JOINTS {
        return Err(format!(
            "{file}: the hand has {} movable joints, at most {} allowed (set hand.root to the link the hand hangs from if some are an arm's)",
            movable.len(),
            limits::MAX_ROBOT_JOINTS
        ));
    }
    let mut qpos = vec![usize::MAX; desc.joints.len()];
    for (k, &ji) in movable.iter().enumerate() {
        qpos[ji] = k;
    }

    // Fingers: leaves whose chain is not a proper prefix of another leaf's chain, one per
    // last movable joint (the first leaf in document order).
    let is_leaf = |l: usize| reached[l] && children[l].iter().all(|&ji| !reached[desc.joints[ji].child]);
    let leaves: Vec<usize> = (0..nl).filter(|&l| is_leaf(l) && !chain[l].is_empty()).collect();
    let mut fingers_leaf: Vec<usize> = vec![];
    for &l in &leaves {
        let Some(&last) = chain[l].last() else { continue };
        let extended =
            leaves.iter().any(|&o| chain[o].len() > chain[l].len() && chain[o][..chain[l].len()] == chain[l][..]);
        if extended || fingers_leaf.iter().any(|&f| chain[f].last() == Some(&last)) {
            continue;
        }
        fingers_leaf.push(l);
    }
    // A movable joint on two fingers' chains cannot be a joint of the engine's fingers.
    for (a, &la) in fingers_leaf.iter().enumerate() {
        for &lb in &fingers_leaf[a + 1..] {
            if let Some(&shared) = chain[la].iter().find(|j| chain[lb].contains(j)) {
                return Err(format!(
                    "{}: joint '{}' moves both leaf '{}' and leaf '{}'; a movable joint shared by two fingers is not supported (set hand.root below it)",
                    desc.joints[shared].at, desc.joints[shared].name, desc.links[la].name, desc.links[lb].name
                ));
            }
        }
    }
    fingers_leaf.sort_by_key(|&l| chain[l].first().copied().unwrap_or(usize::MAX));
    if fingers_leaf.is_empty() {
        return Err(format!("{file}: no finger: no leaf link is reached through a movable joint"));
    }
    if fingers_leaf.len() > limits::MAX_FINGERS {
        return Err(format!("{file}: {} fingers, at most {} allowed", fingers_leaf.len(), limits::MAX_FINGERS));
    }

    // Tip links where given.
    let mut tip_of: Vec<usize> = fingers_leaf.clone();
    for (key, tip) in opts.tips {
        let fi = match key.parse::<usize>() {
            Ok(i) if i < fingers_leaf.len() => i,
            _ => fingers_leaf.iter().position(|&l| desc.links[l].name == *key).ok_or_else(|| {
                format!("{file}: hand.tips: '{key}' is neither a finger index nor a finger's leaf link")
            })?,
        };
        let t = desc.links.iter().position(|l| l.name == *tip && !l.virtual_link).ok_or_else(|| {
            let hint = super::nearest(tip, desc.links.iter().map(|l| l.name.as_str()))
                .map(|s| format!(" (did you mean '{s}'?)"))
                .unwrap_or_default();
            format!("{file}: hand.tips: '{tip}' is not a link of the description{hint}")
        })?;
        if !reached[t] || chain[t] != chain[fingers_leaf[fi]] {
            return Err(format!(
                "{file}: hand.tips: link '{tip}' does not move with the last joint of finger {fi} ('{}')",
                desc.links[fingers_leaf[fi]].name
            ));
        }
        tip_of[fi] = t;
    }

    let mut fingers = Vec::with_capacity(fingers_leaf.len());
    let mut q_map = vec![];
    let mut owner: Vec<Option<(usize, usize)>> = vec![None; desc.joints.len()];
    for (fi, (&leaf, &tip)) in fingers_leaf.iter().zip(&tip_of).enumerate() {
        let c = &chain[leaf];
        if c.len() > limits::MAX_JOINTS_PER_FINGER {
            return Err(format!(
                "{file}: the finger to '{}' has {} joints, at most {} allowed",
                desc.links[leaf].name,
                c.len(),
                limits::MAX_JOINTS_PER_FINGER
            ));
        }
        let links: Vec<Link> = c
            .iter()
            .enumerate()
            .map(|(k, &ji)| {
                let j = &desc.joints[ji];
                let fixed = match c.get(k + 1) {
                    Some(&next) => pre[next],
                    None => acc[tip],
                };
                let motion = if j.kind == JointKind::Prismatic { Motion::Prismatic } else { Motion::Revolute };
                owner[ji] = Some((fi, k));
                q_map.push(qpos[ji]);
                Link::general(motion, j.axis, j.pivot, j.q_ref, fixed)
            })
            .collect();
        fingers.push(Finger { name: desc.links[leaf].name.clone(), base: pre[c[0]], links });
    }
    // Every movable joint is on some finger's chain (each has a leaf below it).
    if let Some(&ji) = movable.iter().find(|&&ji| owner[ji].is_none()) {
        return Err(format!("{}: joint '{}' is on no finger's chain", desc.joints[ji].at, desc.joints[ji].name));
    }
    let q_map = if q_map.iter().enumerate().all(|(e, &k)| e == k) { vec![] } else { q_map };

    let links: Vec<NamedLink> = (0..nl)
        .filter(|&l| reached[l] && !desc.links[l].virtual_link)
        .map(|l| NamedLink {
            name: desc.links[l].name.clone(),
            attach: chain[l].last().and_then(|&ji| owner[ji]),
            local: acc[l],
            collision: desc.links[l].collision.clone(),
            visual: desc.links[l].visual.clone(),
        })
        .collect();

    let coupling = coupling_matrix(&desc, &movable, &qpos, file, &mut warnings)?;
    let placement = if opts.root.is_some() && root != desc.root {
        warnings.push(format!(
            "{file}: hand.root '{}' is at the origin without a pose (its placement in the file is not applied)",
            desc.links[root].name
        ));
        Mat4::identity()
    } else {
        desc.placement
    };
    let model = HandModel {
        name: desc.name.chars().take(limits::MAX_NAME_LEN).collect(),
        kind: "robot".into(),
        fingers,
        limits: movable.iter().map(|&ji| desc.joints[ji].limits).collect(),
        joint_names: movable.iter().map(|&ji| desc.joints[ji].name.clone()).collect(),
        q_map,
        links,
        coupling,
    };
    Ok(ImportedHand { model, placement, warnings })
}

/// The default synergy matrix of the couplings: one column per independent joint (in `q`
/// order); a coupled joint's row is its multiplier times its leader's row (a chain of
/// couplings composes). A file's multiplier relates its units (radians, metres), `q` holds
/// radians and millimetres: a prismatic joint's factor is 1000 times its file's. `None`
/// without couplings.
///
/// A coupling of a joint that is not part of the hand (above `hand.root`) is left out; a
/// joint of the hand coupled to one that is not is held fixed with it (a warning says so).
fn coupling_matrix(
    desc: &Description,
    movable: &[usize],
    qpos: &[usize],
    file: &str,
    warnings: &mut Vec<String>,
) -> R<Option<Mat>> {
    if desc.couplings.is_empty() {
        return Ok(None);
    }
    let nq = movable.len();
    // Some(q index) for a joint of the hand, None for a movable joint outside it.
    let find = |name: &str| -> R<Option<usize>> {
        desc.joints
            .iter()
            .position(|j| j.name == name)
            .filter(|&ji| desc.joints[ji].kind != JointKind::Fixed)
            .map(|ji| (qpos[ji] < nq).then_some(qpos[ji]))
            .ok_or_else(|| format!("{file}: coupling: '{name}' is not a movable joint"))
    };
    // leader[i] = (leader index or None, multiplier).
    let mut leader: Vec<Option<(Option<usize>, f64)>> = vec![None; nq];
    for c in &desc.couplings {
        let Some(i) = find(&c.joint)? else {
            if let Some(n) = c.other.as_deref().filter(|n| matches!(find(n), Ok(Some(_)))) {
                warnings.push(format!(
                    "{file}: joint '{}', which is not part of the hand, follows '{n}' of the hand: the coupling is left out",
                    c.joint
                ));
            }
            continue;
        };
        if leader[i].is_some() {
            return Err(format!("{file}: joint '{}' is coupled twice", c.joint));
        }
        let o = match &c.other {
            Some(n) => match find(n)? {
                Some(o) => Some(o),
                None => {
                    warnings.push(format!(
                        "{file}: joint '{}' is coupled to '{n}', which is not part of the hand: it is held fixed",
                        c.joint
                    ));
                    leader[i] = Some((None, 0.0));
                    continue;
                }
            },
            None => None,
        };
        // q_i [mm or rad] = unit(i) q_i [file] = unit(i) m q_o [file] = unit(i) / unit(o) m q_o.
        let unit = |k: usize| if desc.joints[movable[k]].kind == JointKind::Prismatic { 1000.0 } else { 1.0 };
        leader[i] = Some((o, c.multiplier * unit(i) / o.map_or(1.0, unit)));
    }
    let independent: Vec<usize> = (0..nq).filter(|&i| leader[i].is_none()).collect();
    let mut s = Mat::zeros(nq, independent.len());
    for i in 0..nq {
        let (mut cur, mut factor) = (Some(i), 1.0);
        let mut steps = 0;
        while let Some(k) = cur {
            match leader[k] {
                None => {
                    if let Some(col) = independent.iter().position(|&x| x == k) {
                        s[(i, col)] = factor;
                    }
                    break;
                }
                Some((next, m)) => {
                    factor *= m;
                    cur = next;
                }
            }
            steps += 1;
            if steps > nq {
                return Err(format!("{file}: the couplings of joint '{}' form a cycle", desc.joints[movable[i]].name));
            }
        }
    }
    Ok(Some(s))
}
