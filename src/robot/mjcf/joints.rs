//! An MJCF's joints (`hinge` and `slide`, their axes, references and limits as MuJoCo's
//! compiler reads them) and its `<equality><joint>` couplings.

use super::defaults::{Resolved, MAIN};
use super::{Reader, R};
use crate::math::{Mat4, Real};
use crate::robot::{numbers, vec3, Coupling, JointDesc, JointKind, MM_PER_M};
use roxmltree::Node;
use std::f64::consts::PI;

impl Reader<'_> {
    pub(super) fn joint(&mut self, j: Node, class: &str) -> R<JointDesc> {
        let at = self.at(j);
        let jname = match j.attribute("name") {
            Some(n) => n.to_string(),
            None => self.unnamed_joint_name(),
        };
        let what = format!("{at}: joint '{jname}'");
        let el = Resolved::new(j, class, &self.defaults, &what)?;
        let limited = match el.attr("limited").unwrap_or("auto") {
            "true" => Some(true),
            "false" => Some(false),
            "auto" => None,
            other => return Err(format!("{what}: limited='{other}' (expected true, false or auto)")),
        };
        let kind = match el.attr("type").unwrap_or("hinge") {
            "hinge" => JointKind::Revolute,
            "slide" => JointKind::Prismatic,
            t @ ("ball" | "free") => {
                return Err(format!("{what}: a {t} joint is not supported (a hand's joints are hinges and slides)"))
            }
            other => return Err(format!("{what}: unknown joint type '{other}' (MJCF has hinge, slide, ball, free)")),
        };
        let axis = vec3(&numbers(el.attr("axis").unwrap_or("0 0 1"), 3, &format!("{what} axis"))?);
        let n = axis.norm();
        if n.is_nan() || n <= 1e-12 {
            return Err(format!("{what}: the axis is zero"));
        }
        let pivot = vec3(&numbers(el.attr("pos").unwrap_or("0 0 0"), 3, &format!("{what} pos"))?) * MM_PER_M;
        let unit = |x: Real| if kind == JointKind::Revolute { self.compiler.angle(x) } else { x * MM_PER_M };
        let q_ref = match el.attr("ref") {
            Some(s) => unit(numbers(s, 1, &format!("{what} ref"))?[0]),
            None => 0.0,
        };
        let range = match el.attr("range") {
            Some(s) => {
                let v = numbers(s, 2, &format!("{what} range"))?;
                (v[0], v[1])
            }
            None => (0.0, 0.0),
        };
        // MuJoCo's rules (user_objects.cc, mjCJoint::Compile): "0 0" is no range; `auto`
        // is limited iff lower < upper, and with autolimits off a range must come with
        // `limited`; a limited joint needs lower < upper.
        let has_range = range != (0.0, 0.0);
        let auto = limited.is_none();
        if auto && has_range && !self.compiler.autolimits {
            return Err(format!(
                "{what}: a range without limited, and <compiler autolimits='false'> (MuJoCo refuses it): give limited='true' or 'false', or remove the range"
            ));
        }
        let limited = limited.unwrap_or(range.0 < range.1);
        if limited && range.0 >= range.1 {
            return Err(if has_range {
                format!(
                    "{what}: limited with the range {} {} (the lower end must be below the upper)",
                    range.0, range.1
                )
            } else {
                format!("{what}: limited='true' without a range")
            });
        }
        if auto && !limited && has_range {
            self.warnings.push(format!(
                "{what}: the range {} {} is empty (lower not below upper): the joint is unlimited, as in MuJoCo",
                range.0, range.1
            ));
        }
        let limits = if limited {
            (unit(range.0), unit(range.1))
        } else if kind == JointKind::Revolute {
            (-PI, PI)
        } else {
            (-MM_PER_M, MM_PER_M)
        };
        Ok(JointDesc {
            name: jname,
            kind,
            parent: 0,
            child: 0,
            origin: Mat4::identity(),
            axis: axis / n,
            pivot,
            q_ref,
            limits,
            at,
        })
    }

    /// A name for an unnamed joint: `joint<k>` (`k` its index), made unique against every
    /// joint name the document writes, so that a coupling or a report never mistakes it for
    /// a named joint.
    fn unnamed_joint_name(&self) -> String {
        super::unused_name(format!("joint{}", self.joints.len()), |n| {
            self.written_joint_names.contains(n) || self.joints.iter().any(|j| j.name == n)
        })
    }

    pub(super) fn read_equality(&mut self, root: Node) -> R<()> {
        let mut out = vec![];
        for e in root.children().filter(|n| n.has_tag_name("equality")).flat_map(|e| e.children()) {
            if !e.is_element() {
                continue;
            }
            if !e.has_tag_name("joint") {
                // Closed loops (<connect>, <weld>) and tendon or flex couplings constrain the
                // tree in ways a hand model of joint chains and linear couplings cannot hold.
                self.warnings.push(format!(
                    "{}: <equality><{}> is ignored: only <joint> couplings are modelled (closed loops and tendon couplings are not)",
                    self.at(e),
                    e.tag_name().name()
                ));
                continue;
            }
            let what = format!("{}: <equality><joint>", self.at(e));
            // Its defaults are those of <default><equality> (every kind of constraint shares them).
            let el = Resolved::new(e, MAIN, &self.defaults, &what)?.with_defaults_of("equality");
            if el.attr("active") == Some("false") {
                continue;
            }
            match el.attr("active") {
                None | Some("true") => {}
                Some(other) => return Err(format!("{what}: active='{other}' (expected true or false)")),
            }
            let j1 = el.attr("joint1").ok_or_else(|| format!("{what} without joint1"))?.to_string();
            let mut j2 = el.attr("joint2").map(|s| s.to_string());
            let c = numbers(el.attr("polycoef").unwrap_or("0 1 0 0 0"), 5, &format!("{what} polycoef"))?;
            if c[2..].iter().any(|&x| x != 0.0) {
                self.warnings.push(format!(
                    "{what}: polycoef '{}' is not linear; the coupling uses its linear term {} (the slope at the reference posture)",
                    el.attr("polycoef").unwrap_or(""),
                    c[1]
                ));
            }
            // The root body's joints are not part of the hand (it is the fixed wrist, placed
            // by pose): a coupling of one is left out; a joint of the hand coupled to one is
            // held fixed with it.
            if self.root_joints.contains_key(&j1) {
                continue;
            }
            if let Some(body) = j2.as_ref().and_then(|j| self.root_joints.get(j)) {
                self.warnings.push(format!(
                    "{what}: joint '{j1}' is coupled to '{}' of the root body '{body}', which is not part of the hand: it is held fixed",
                    j2.as_deref().unwrap_or("")
                ));
                j2 = None;
            }
            for j in std::iter::once(&j1).chain(j2.iter()) {
                if !self.joint_names.contains_key(j) {
                    // Sorted, so a tie gives the same hint every run.
                    let mut names: Vec<&str> = self.joint_names.keys().map(|s| s.as_str()).collect();
                    names.sort_unstable();
                    let hint = crate::robot::nearest(j, names.into_iter())
                        .map(|s| format!(" (did you mean '{s}'?)"))
                        .unwrap_or_default();
                    return Err(format!("{what}: '{j}' is not a joint of the hand{hint}"));
                }
            }
            out.push(Coupling {
                joint: j1,
                other: j2.clone(),
                multiplier: if j2.is_some() { c[1] } else { 0.0 },
                offset: c[0],
            });
        }
        self.couplings = Some(out);
        Ok(())
    }
}
