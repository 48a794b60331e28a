//! The report's additions of `robot-hands.md`, for every hand: `hand.joints` (names in `q`
//! order), `hand.links` (the description's links; for a DH hand the names its URDF/MJCF
//! export gives them, `f{i}_{finger}_l{k}`), `contacts[i].link_name`,
//! `contacts[i].finger = null` for a palm contact (with a warning), and `units: "mm"`.
//! Kept apart so that a typed report can take them over.

use crate::grasp::Grasp;
use serde_json::{json, Map, Value};

/// Joint names in `q` order: the description's, or `finger name + index` for a DH hand.
pub fn joint_names(g: &Grasp) -> Vec<String> {
    if g.model.joint_names.len() == g.model.nq() {
        return g.model.joint_names.clone();
    }
    g.model.fingers.iter().flat_map(|f| (0..f.n_joints()).map(move |k| format!("{}_{k}", f.name))).collect()
}

/// Adds the keys to a report object (`hand` and `contacts` must be there already).
pub fn add_to(g: &Grasp, r: &mut Map<String, Value>) {
    if let Some(Value::Object(hand)) = r.get_mut("hand") {
        hand.insert("joints".into(), json!(joint_names(g)));
        let links: Vec<String> = if g.model.links.is_empty() {
            std::iter::once("palm".to_string())
                .chain(g.model.fingers.iter().enumerate().flat_map(|(f, fg)| {
                    (0..fg.n_joints()).filter_map(move |k| super::export::link_name(&g.model, f, k))
                }))
                .collect()
        } else {
            g.model.links.iter().map(|l| l.name.clone()).collect()
        };
        hand.insert("links".into(), json!(links));
    }
    if let Some(Value::Array(cs)) = r.get_mut("contacts") {
        for (c, v) in g.contacts.iter().zip(cs.iter_mut()) {
            if let Value::Object(o) = v {
                o.insert("link_name".into(), json!(c.link_name));
                if c.palm {
                    o.insert("finger".into(), Value::Null);
                    o.insert("link".into(), Value::Null);
                    o.insert("alpha".into(), Value::Null);
                }
            }
        }
    }
    r.insert("units".into(), json!("mm"));
}
