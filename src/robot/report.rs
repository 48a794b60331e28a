//! The report's additions of `robot-hands.md`, for every hand: `hand.joints` (names in `q`
//! order), `hand.links` (the description's links; for a DH hand the names its URDF/MJCF
//! export gives them, `f{i}_{finger}_l{k}`), `contacts[i].link_name`,
//! `contacts[i].finger = null` for a palm contact (with a warning), and `units: "mm"`.
//! The typed report (`report::HandReport`, `report::ContactReport`) reads them from here.

use crate::grasp::Grasp;

/// Joint names in `q` order: the description's, or `finger name + index` for a DH hand.
pub fn joint_names(g: &Grasp) -> Vec<String> {
    if g.model.joint_names.len() == g.model.nq() {
        return g.model.joint_names.clone();
    }
    g.model.fingers.iter().flat_map(|f| (0..f.n_joints()).map(move |k| format!("{}_{k}", f.name))).collect()
}

/// Link names: the description's links, or for a DH hand `palm` and the names its
/// URDF/MJCF export gives the links (`f{i}_{finger}_l{k}`).
pub fn link_names(g: &Grasp) -> Vec<String> {
    if !g.model.links.is_empty() {
        return g.model.links.iter().map(|l| l.name.clone()).collect();
    }
    std::iter::once("palm".to_string())
        .chain(
            g.model
                .fingers
                .iter()
                .enumerate()
                .flat_map(|(f, fg)| (0..fg.n_joints()).filter_map(move |k| super::export::link_name(&g.model, f, k))),
        )
        .collect()
}
