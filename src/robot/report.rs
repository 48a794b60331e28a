//! The report's additions of `robot-hands.md`, for every hand: `hand.joints` (names in `q`
//! order), `hand.links` (named links, robot descriptions only), `contacts[i].link_name`
//! (`null` where the hand has no link names), `contacts[i].finger = null` for a palm
//! contact, and `units: "mm"`. Kept apart so that a typed report can take them over.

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
        hand.insert("links".into(), json!(g.model.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>()));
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
