//! The built-in hands against their URDF and MJCF exports (`tests/robot_hands.rs`,
//! `tests/robot_cli.rs`): a reference case's scene on the exported hand, the built-in
//! side it is compared with, and two reports compared key by key.
//!
//! The built-in side ([`Reference`]) is the built-in hand's report, but for two hands
//! whose toolbox model no URDF or MJCF can express:
//! - `three_fingered`: two finger bases are reflections (det -1), and the toolbox's
//!   Jacobian turns their joints right-handedly about `z` (`JacobianConvention::Toolbox`),
//!   the opposite sign of the derivative of its own forward kinematics. A description's
//!   Jacobian is always the derivative: the built-in side is analysed with
//!   `JacobianConvention::Derivative`, and the export's `J` is checked separately to be the
//!   toolbox's with those fingers' columns negated ([`reflected_columns`]).
//! - `dlr_hit2`: its finger bases are rotations to 6.5e-7 only (the toolbox types their
//!   entries to six decimals), and URDF and MJCF hold rotations: the built-in side is the
//!   same hand with each base's nearest rotation (`export::as_exported`), given as a custom
//!   hand; the unmodified built-in hand is compared at the precision the rounding allows.
//!
//! Every key of the report is compared, recursively ([`Comparison`]), except [`EXCLUDED`].
//! A number is within `rtol * max(1, s)` of the other report's, `s` the largest magnitude
//! of the matrix (vector, number) it belongs to, so that entries that are zero up to
//! round-off are judged against their matrix's scale; `null` (undefined) matches `null`
//! only; strings, booleans and integers are equal. Some results are compared as what is
//! unique about them:
//! - a basis (`internal_forces`, `grasp_analysis.{E, N, V}`,
//!   `controllable_internal_forces.Es`, `rigid_body_motions.Zrb`) up to a change of basis
//!   `Q` (fitted by least squares on the basis), and the matrices made from it with the
//!   same `Q` (`Urb, Qrb, Zarb, Lrb, Trb = V, Q, Y, P, T times Zrb`);
//! - the principal directions of a manipulability ellipsoid (`V` and its task and input
//!   images) the same way within each group of equal values (a single value: up to sign);
//!   the force manipulability's values as `1/d`, its directions scaled by `1/sqrt(d)` (its
//!   large ratios are the round-off-sensitive end: as `tests/golden.rs` compares it);
//! - the best internal forces' coordinates `contact_forces.y` as the forces they stand for
//!   (`basis * y`), and a friction angle to the comparison's tolerance of the forces'
//!   scale over that force's size (the angle of a force that is zero to round-off, as in
//!   `3F_stretched`, is any angle);
//! - the joint and link names (`hand.joints`, `hand.links`) and a sampled bound
//!   ([`SAMPLED_BOUND`]) as described there.
//!
//! Two keys computed by iteration or by an ill-conditioned reduction are compared at the
//! wider tolerances of [`WIDER`].

use super::to_mat;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use syngrasp::analysis::Options;
use syngrasp::grasp::resolve_hand;
use syngrasp::kinematics::{HandModel, JacobianConvention};
use syngrasp::math::{pinv, rotation, translation, Mat, Mat3};
use syngrasp::report::{analyze_with, Report};
use syngrasp::robot::{export, Format};
use syngrasp::Scene;

/// The scene of a reference case (`doc`, its `scene`) with its hand replaced by `hand`
/// (the built-in hand exported, `{"urdf" | "mjcf": path, "text"?}`) and its link contacts
/// by the same points on the exported named links. Named synergies become their matrix
/// (`santello` is the paradigmatic hand's only).
pub fn exported_scene(doc: &Value, model: &HandModel, hand: Value) -> Value {
    let mut s = doc.clone();
    s["hand"] = hand;
    if s.get("synergies") == Some(&json!("santello")) {
        let (_, m) = syngrasp::hands::santello().unwrap();
        s["synergies"] = syngrasp::json::mat_to_json(&m);
    }
    if let Some(cs) = s.get_mut("contacts").and_then(|c| c.as_array_mut()) {
        for c in cs.iter_mut() {
            if c.get("tip") == Some(&json!(true)) || c.get("link").is_none() {
                continue;
            }
            let f = c["finger"].as_u64().unwrap() as usize;
            let k = c["link"].as_u64().unwrap() as usize;
            let alpha = c.get("alpha").and_then(|a| a.as_f64()).unwrap_or(1.0);
            let finger = &model.fingers[f];
            // The point in the frame after joint k's motion; a reflected base is written as
            // base * diag(1, 1, -1), so the exported link frames are the original ones times it.
            let mut p = translation(&finger.links[k].fixed_transform(alpha));
            if rotation(&finger.base).determinant() < 0.0 {
                p.z = -p.z;
            }
            let kind = c.get("type").cloned().unwrap_or(json!("hard_finger"));
            *c = json!({ "link": export::link_name(model, f, k).unwrap(), "point": [p.x, p.y, p.z], "type": kind });
        }
    }
    s
}

/// The scene with `format`'s export of its hand inline.
pub fn inline_exported_scene(doc: &Value, model: &HandModel, format: Format) -> Value {
    let text = match format {
        Format::Urdf => export::to_urdf(model),
        Format::Mjcf => export::to_mjcf(model),
    };
    exported_scene(doc, model, json!({ format.key(): format!("exported.{}", format.key()), "text": text }))
}

/// Whether some finger base of `model` is a reflection (`three_fingered`).
pub fn reflected(model: &HandModel) -> bool {
    model.fingers.iter().any(|f| rotation(&f.base).determinant() < 0.0)
}

/// Whether some finger base of `model` is not a rotation (nor a reflection) to round-off
/// (`dlr_hit2`, to 6.5e-7).
pub fn rounded_bases(model: &HandModel) -> bool {
    model.fingers.iter().any(|f| {
        let r = rotation(&f.base);
        (r.transpose() * r - Mat3::identity()).amax() > 1e-14
    })
}

/// A DH hand model as a custom hand of the scene format.
fn custom_hand(model: &HandModel) -> Value {
    let fingers: Vec<Value> = model
        .fingers
        .iter()
        .map(|f| {
            let dh: Vec<Value> = f.links.iter().map(|l| json!([l.alpha, l.a, 0.0, l.d])).collect();
            let axes: Vec<Value> = f.links.iter().map(|l| json!([l.axis.x, l.axis.y, l.axis.z])).collect();
            let base: Vec<Vec<f64>> = (0..4).map(|i| (0..4).map(|j| f.base[(i, j)]).collect()).collect();
            json!({ "name": f.name, "dh": dh, "axes": axes, "base": base })
        })
        .collect();
    let limits: Vec<Value> = model.limits.iter().map(|&(a, b)| json!([a, b])).collect();
    json!({ "name": model.name, "hand_type": model.kind, "fingers": fingers, "limits": limits })
}

/// What the exported hand's report of a reference case's scene is compared with (see the
/// module's comment): the scene and options analysed, and the exception taken, if any.
pub struct Reference {
    pub scene: Scene,
    pub opts: Options,
    pub exception: Option<&'static str>,
}

impl Reference {
    pub fn of(doc: &Value) -> Result<Reference, String> {
        let scene = Scene::from_value(doc).map_err(|e| e.to_string())?;
        let model = resolve_hand(&scene.hand).map_err(|e| e.to_string())?;
        let opts = Options::default();
        if reflected(&model) {
            let opts = Options { jacobian: JacobianConvention::Derivative, ..opts };
            let exception = Some("reflected finger bases: the built-in hand with the derivative Jacobian");
            return Ok(Reference { scene, opts, exception });
        }
        if rounded_bases(&model) {
            let mut d = doc.clone();
            d["hand"] = custom_hand(&export::as_exported(&model));
            let scene = Scene::from_value(&d).map_err(|e| e.to_string())?;
            let exception = Some("rounded finger bases: the built-in hand with their nearest rotations");
            return Ok(Reference { scene, opts, exception });
        }
        Ok(Reference { scene, opts, exception: None })
    }

    pub fn report(&self) -> Result<Report, String> {
        analyze_with(&self.scene, &self.opts).map_err(|e| e.to_string())
    }

    /// The report's own precision at this posture: the largest change of a key (outside
    /// [`WIDER`]'s, relative to its scale) when every joint value moves by one ulp (four
    /// patterns: all up, all down, alternating either way). An export changes `J` and `G` by
    /// a few ulps (their round trip through `rpy`, `quat` and metres), so no comparison can
    /// be tighter than a few times this. It is below 1e-10 on every case but
    /// `DLR_grasp_tips3` (its maps and kinematic manipulability), whose `P` has round-off
    /// singular values near the rank threshold (`docs/DIFFERENCES.md`, "Rank of P").
    pub fn noise_floor(&self) -> Result<f64, String> {
        let base = self.report()?.to_value();
        let q = self.scene.q.clone().unwrap_or_default();
        let mut worst = 0.0f64;
        for pattern in 0..4 {
            let mut s = self.scene.clone();
            let up = |k: usize| match pattern {
                0 => true,
                1 => false,
                2 => k.is_multiple_of(2),
                _ => !k.is_multiple_of(2),
            };
            s.q = Some(q.iter().enumerate().map(|(k, x)| if up(k) { x.next_up() } else { x.next_down() }).collect());
            let r = analyze_with(&s, &self.opts).map_err(|e| e.to_string())?.to_value();
            let mut c = Comparison::new(f64::INFINITY);
            c.reports("noise", &r, &base);
            worst = worst.max(c.worst.0);
        }
        Ok(worst)
    }
}

/// The export's `J` against the toolbox's: equal but for the columns of the joints of
/// reflected fingers, which are negated (`rtol` of `max(1, max |J|)`).
pub fn reflected_columns(exported_j: &Value, builtin_j: &Value, model: &HandModel, rtol: f64) -> Result<(), String> {
    let (Some(a), Some(mut b)) = (to_mat(exported_j), to_mat(builtin_j)) else {
        return Err("J is not a matrix".into());
    };
    if a.shape() != b.shape() {
        return Err(format!("shape {:?}, built-in {:?}", a.shape(), b.shape()));
    }
    for (f, off) in model.fingers.iter().zip(model.joint_offsets()) {
        if rotation(&f.base).determinant() < 0.0 {
            for k in 0..f.n_joints() {
                b.column_mut(model.q_index(off + k)).neg_mut();
            }
        }
    }
    let s = b.amax().max(1.0);
    let d = (&a - &b).amax();
    if d.is_nan() || d > rtol * s {
        return Err(format!("max |J - J_toolbox D| = {d:.3e} > {rtol:.0e} * {s:.3e}"));
    }
    Ok(())
}

/// The keys (paths, `[]` for any index) that differ between a built-in hand and its
/// export by construction, and why.
pub const EXCLUDED: [(&str, &str); 4] = [
    ("hand.kind", "an imported description is of kind 'robot', a built-in hand has the toolbox's hand.type"),
    ("hand.fingers[].name", "an imported finger is named by its leaf link (f{i}_{finger}_tip)"),
    (
        "contacts[].alpha",
        "a contact on an exported link is given as its point on the named link, which has no fraction along the link",
    ),
    (
        "contact_forces.iterations",
        "the optimiser's step count: its stopping test (gradient below 1e-10 of the cost) passes a step earlier or later with the last bits",
    ),
];

/// An L-infinity epsilon that is only bracketed (`method` `SupportBounds`): its `upper` is
/// the smallest support value of a local search from sampled directions, started from the
/// L1 facets nearest the origin, whose order on near-ties (symmetric grasps) flips with the
/// last bit (measured: 8.7e-2 apart on `3F_grasp_tips3`, 8.4e-2 on `U1_tendon_example`).
/// Each side's is checked to be an upper bound of the other side's `lower`.
pub const SAMPLED_BOUND: &str = "wrench_space.epsilon_linf.upper";

/// Keys compared at a wider tolerance than the comparison's, and why (measured on the
/// reference cases between a built-in hand and its exports, whose `J` and `G` agree to
/// 2e-15 of their scale).
pub const WIDER: [(&str, f64, &str); 1] = [
    (
        "contact_forces",
        1e-6,
        "the best internal forces are a BFGS minimiser that stops when the gradient is below 1e-10 of the cost, which fixes them to about 1e-7 (measured: 8.1e-8, 3F_midlinks)",
    ),
];

/// Values of a manipulability ellipsoid closer than this (relative to the largest) are
/// one group, whose directions are compared as the space they span: a direction is
/// determined to round-off over the gap to the next value.
const EIGEN_GROUP_RTOL: f64 = 1e-5;

/// The comparison of two reports, with what differed.
pub struct Comparison {
    pub rtol: f64,
    pub failures: Vec<String>,
    /// Numbers compared (a basis and its images count their entries).
    pub numbers: usize,
    /// The largest difference of a key at the comparison's own tolerance (outside
    /// [`WIDER`]), relative to its scale `max(1, s)`, and where.
    pub worst: (f64, String),
    /// The largest difference of each key (the path with indices written `[]`, [`WIDER`]'s
    /// included), and where, for the record.
    pub worst_by_key: BTreeMap<String, (f64, String)>,
}

fn scale(v: &[f64]) -> f64 {
    v.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs())).max(1.0)
}

/// A warning's text with every number below 1e-12 in magnitude written `<round-off>`: a
/// singular grasp's warning quotes its round-off (`sigma_min / sigma_max = 1.35e-19`
/// exported, `0.00e0` built-in).
fn without_round_off(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut token = String::new();
    let flush = |token: &mut String, out: &mut String| {
        let tiny = token.contains('e') && token.parse::<f64>().is_ok_and(|x| x.abs() < 1e-12);
        out.push_str(if tiny { "<round-off>" } else { token });
        token.clear();
    };
    for ch in text.chars() {
        if ch.is_ascii_digit() || ch == '.' || (!token.is_empty() && matches!(ch, 'e' | '-' | '+')) {
            token.push(ch);
        } else {
            flush(&mut token, &mut out);
            out.push(ch);
        }
    }
    flush(&mut token, &mut out);
    out
}

/// `path` with its indices written `[]` and any note in parentheses left out (the form of
/// [`EXCLUDED`]).
fn generic(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for ch in path.split(" (").next().unwrap_or(path).chars() {
        match ch {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(ch),
        }
    }
    out
}

/// The report's key that `path` is under.
fn top_key(path: &str) -> &str {
    path.split(['.', '[', ' ']).next().unwrap_or(path)
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl Comparison {
    pub fn new(rtol: f64) -> Self {
        Comparison { rtol, failures: vec![], numbers: 0, worst: (0.0, String::new()), worst_by_key: BTreeMap::new() }
    }

    /// Two whole reports (`ours` the exported hand's, `theirs` the built-in side's).
    pub fn reports(&mut self, label: &str, ours: &Value, theirs: &Value) {
        self.value(label, "", ours, theirs, ours, theirs);
    }

    /// Whether the key at `path` is one of [`WIDER`]'s.
    fn wider(path: &str) -> Option<f64> {
        WIDER.iter().find(|(k, _, _)| *k == top_key(path)).map(|(_, t, _)| *t)
    }

    /// The tolerance of the key at `path`: the comparison's, or [`WIDER`]'s where wider.
    fn rtol_for(&self, path: &str) -> f64 {
        Self::wider(path).map_or(self.rtol, |t| t.max(self.rtol))
    }

    fn fail(&mut self, label: &str, path: &str, msg: String) {
        self.failures.push(format!("{label}: {path}: {msg}"));
    }

    /// Entry-wise, each entry within `rtol * max(1, largest of theirs)`, or `widen(i)` where
    /// that is larger.
    fn numbers_with(&mut self, label: &str, path: &str, ours: &[f64], theirs: &[f64], widen: &dyn Fn(usize) -> f64) {
        if ours.len() != theirs.len() {
            return self.fail(label, path, format!("{} numbers, built-in {}", ours.len(), theirs.len()));
        }
        let s = scale(theirs);
        let rtol = self.rtol_for(path);
        let own = Self::wider(path).is_none();
        for (i, (&a, &b)) in ours.iter().zip(theirs).enumerate() {
            self.numbers += 1;
            if a.is_nan() && b.is_nan() {
                continue;
            }
            let d = (a - b).abs();
            let tol = (rtol * s).max(widen(i));
            // The record is of the differences at the key's tolerance (not of the angles of
            // forces that are nearly zero).
            let rel = if d.is_nan() { f64::INFINITY } else { d / s };
            if tol <= rtol * s {
                if own && rel > self.worst.0 {
                    self.worst = (rel, format!("{label}: {path}"));
                }
                let w = self.worst_by_key.entry(generic(path)).or_insert((0.0, String::new()));
                if rel > w.0 {
                    *w = (rel, label.to_string());
                }
            }
            if d.is_nan() || d > tol {
                return self.fail(
                    label,
                    path,
                    format!("entry {i}: exported {a}, built-in {b} (|diff| {d:.3e} > {tol:.3e}, scale {s:.3e})"),
                );
            }
        }
    }

    fn numbers(&mut self, label: &str, path: &str, ours: &Value, theirs: &Value) {
        self.numbers_with(label, path, &super::flatten(ours), &super::flatten(theirs), &|_| 0.0);
    }

    fn matrices(&mut self, label: &str, path: &str, ours: &Mat, theirs: &Mat) {
        if ours.shape() != theirs.shape() {
            return self.fail(label, path, format!("shape {:?}, built-in {:?}", ours.shape(), theirs.shape()));
        }
        // Row by row, as the JSON is.
        let rows = |m: &Mat| (0..m.nrows()).flat_map(|i| m.row(i).iter().copied().collect::<Vec<_>>()).collect();
        let (a, b): (Vec<f64>, Vec<f64>) = (rows(ours), rows(theirs));
        self.numbers_with(label, path, &a, &b, &|_| 0.0);
    }

    /// `ours` against `theirs` at `path`; `ro`, `rt` are the whole reports (for the keys
    /// compared through others).
    fn value(&mut self, label: &str, path: &str, ours: &Value, theirs: &Value, ro: &Value, rt: &Value) {
        let g = generic(path);
        if EXCLUDED.iter().any(|(k, _)| *k == g) {
            return;
        }
        match g.as_str() {
            "internal_forces"
            | "grasp_analysis.E"
            | "grasp_analysis.N"
            | "grasp_analysis.V"
            | "controllable_internal_forces.Es" => return self.basis(label, path, ours, theirs, &[]),
            "rigid_body_motions" => {
                let images: Vec<(String, &Value, &Value)> = ["Lrb", "Qrb", "Trb", "Urb", "Zarb"]
                    .iter()
                    .map(|k| (join(path, k), &ours[*k], &theirs[*k]))
                    .collect();
                return self.keys_then(label, path, ours, theirs, |c| {
                    c.basis(label, &join(path, "Zrb"), &ours["Zrb"], &theirs["Zrb"], &images)
                });
            }
            "kinematic_manipulability" => return self.eigen(label, path, ours, theirs, ["ueig", "zeig"], false),
            "force_manipulability" => return self.eigen(label, path, ours, theirs, ["weig", "seig"], true),
            "contact_forces.y" => return self.coordinates(label, path, ours, theirs, ro, rt),
            "contact_forces.friction[].angle" => return self.angle(label, path, ours, theirs, rt),
            "hand.limits" => {
                // The toolbox's own ranges where they are ranges; an MJCF export writes a
                // range typed upper first (human24's) in order and a joint held at one
                // value unlimited (MuJoCo refuses a limited joint without lower < upper):
                // either form of those is the same joint's.
                let pairs = |v: &Value| -> Vec<(f64, f64)> {
                    let p = |x: &Value| (x[0].as_f64().unwrap_or(f64::NAN), x[1].as_f64().unwrap_or(f64::NAN));
                    v.as_array().map(|a| a.iter().map(p).collect()).unwrap_or_default()
                };
                let (a, b) = (pairs(ours), pairs(theirs));
                if a.len() != b.len() {
                    self.fail(label, path, format!("{} limits, built-in {}", a.len(), b.len()));
                    return;
                }
                let tol = self.rtol * 10.0;
                let near = |x: f64, y: f64| (x - y).abs() <= tol * x.abs().max(y.abs()).max(1.0);
                for (i, (&(ol, oh), &(tl, th))) in a.iter().zip(&b).enumerate() {
                    let same = near(ol, tl) && near(oh, th);
                    let ordered = tl > th && near(ol, th) && near(oh, tl);
                    let held = tl == th && ol <= tl && oh >= th;
                    if !(same || ordered || held) {
                        self.fail(label, path, format!("entry {i}: exported [{ol}, {oh}], built-in [{tl}, {th}]"));
                    }
                }
                return;
            }
            "hand.joints" => {
                // Named by the export `f{i}_{finger}_j{k}` (unique even where two fingers share
                // a name), by the built-in report `{finger}_{k}`: the same joints, in q order.
                let n = |v: &Value| v.as_array().map(|a| a.len());
                if n(ours) != n(theirs) {
                    self.fail(label, path, format!("{:?} joints, built-in {:?}", n(ours), n(theirs)));
                }
                return;
            }
            "hand.links" => {
                // The export ends each finger in a fixed tip link `f{i}_{finger}_tip` (the
                // finger's last frame), which a DH hand has no link for; the others are the
                // built-in report's names, in its order.
                let names = |v: &Value, tips: bool| -> Vec<String> {
                    let all = v.as_array().map(|a| a.iter().filter_map(|x| x.as_str()).collect::<Vec<_>>());
                    all.unwrap_or_default()
                        .into_iter()
                        .filter(|x| tips || !x.ends_with("_tip"))
                        .map(String::from)
                        .collect()
                };
                if names(ours, false) != names(theirs, true) {
                    let (a, b) = (names(ours, false), names(theirs, true));
                    self.fail(label, path, format!("{a:?} (without the tips), built-in {b:?}"));
                }
                return;
            }
            SAMPLED_BOUND if rt["wrench_space"]["epsilon_linf"]["method"] == "SupportBounds" => {
                let lower = |r: &Value| r["wrench_space"]["epsilon_linf"]["lower"].as_f64();
                let bounds =
                    |u: Option<f64>, l: Option<f64>| matches!((u, l), (Some(u), Some(l)) if u >= l * (1.0 - self.rtol));
                let (uo, ut) = (ours.as_f64(), theirs.as_f64());
                if !(bounds(uo, lower(rt)) && bounds(ut, lower(ro))) {
                    let msg = format!("sampled upper bounds {uo:?}, {ut:?} below a lower bound");
                    self.fail(label, path, msg);
                }
                self.numbers += 1;
                return;
            }
            _ => {}
        }
        match (ours, theirs) {
            (Value::Object(a), Value::Object(b)) => {
                for k in a.keys().filter(|k| !b.contains_key(*k)) {
                    self.fail(label, &join(path, k), "only in the exported hand's report".into());
                }
                for (k, bv) in b {
                    match a.get(k) {
                        None => self.fail(label, &join(path, k), "missing".into()),
                        Some(av) => self.value(label, &join(path, k), av, bv, ro, rt),
                    }
                }
            }
            (Value::Array(a), Value::Array(b)) if b.iter().chain(a).any(|x| x.is_object() || x.is_string()) => {
                if a.len() != b.len() {
                    return self.fail(label, path, format!("{} entries, built-in {}", a.len(), b.len()));
                }
                for (i, (av, bv)) in a.iter().zip(b).enumerate() {
                    self.value(label, &format!("{path}[{i}]"), av, bv, ro, rt);
                }
            }
            (Value::Number(x), Value::Number(y)) if x.is_u64() && y.is_u64() => {
                self.numbers += 1;
                if x != y {
                    self.fail(label, path, format!("exported {x}, built-in {y}"));
                }
            }
            (Value::Array(_) | Value::Number(_) | Value::Null, Value::Array(_) | Value::Number(_) | Value::Null) => {
                self.numbers(label, path, ours, theirs)
            }
            (Value::String(a), Value::String(b)) if g.starts_with("warnings.") => {
                if without_round_off(a) != without_round_off(b) {
                    self.fail(label, path, format!("exported {a:?}, built-in {b:?}"));
                }
            }
            (a, b) if a == b => {}
            (a, b) => self.fail(label, path, format!("exported {a}, built-in {b}")),
        }
    }

    /// An object compared by `f`, which covers all of its keys; `null` matches `null`.
    fn keys_then(&mut self, label: &str, path: &str, ours: &Value, theirs: &Value, f: impl FnOnce(&mut Self)) {
        if ours.is_null() || theirs.is_null() {
            if ours != theirs {
                self.fail(label, path, format!("exported {ours}, built-in {theirs}"));
            }
            return;
        }
        let keys = |v: &Value| v.as_object().map(|o| o.keys().cloned().collect::<Vec<_>>()).unwrap_or_default();
        if keys(ours) != keys(theirs) {
            self.fail(label, path, format!("keys {:?}, built-in {:?}", keys(ours), keys(theirs)));
        }
        f(self)
    }

    /// A basis up to a change of basis `Q` (least squares on the basis), and its images
    /// `(path, ours, theirs)` with the same `Q`.
    fn basis(&mut self, label: &str, path: &str, ours: &Value, theirs: &Value, images: &[(String, &Value, &Value)]) {
        if ours.is_null() || theirs.is_null() {
            if ours != theirs {
                self.fail(label, path, format!("exported {ours}, built-in {theirs}"));
            }
            return;
        }
        let (Some(a), Some(b)) = (to_mat(ours), to_mat(theirs)) else {
            return self.fail(label, path, "not a matrix".into());
        };
        let q = self.fit(label, path, &a, &b);
        for (p, o, t) in images {
            match (to_mat(o), to_mat(t), &q) {
                (Some(mo), Some(mt), Some(q)) if mt.ncols() == q.nrows() => self.matrices(label, p, &mo, &(mt * q)),
                (Some(mo), Some(mt), _) => self.matrices(label, p, &mo, &mt),
                _ => self.fail(label, p, "not a matrix".into()),
            }
        }
    }

    /// `Q` with `ours ~ theirs Q`, the fit checked entry-wise; `None` when the shapes
    /// differ (a failure) or there are no columns.
    fn fit(&mut self, label: &str, path: &str, ours: &Mat, theirs: &Mat) -> Option<Mat> {
        if ours.shape() != theirs.shape() {
            self.fail(label, path, format!("shape {:?}, built-in {:?}", ours.shape(), theirs.shape()));
            return None;
        }
        if theirs.ncols() == 0 || theirs.nrows() == 0 {
            return None;
        }
        let q = pinv(theirs, 1e-12 * theirs.amax())? * ours;
        self.matrices(label, path, ours, &(theirs * &q));
        Some(q)
    }

    /// A manipulability ellipsoid: `values` and `D`, then `V` and its images (task, input
    /// directions) group by group. `reciprocal`: the values compared as `1/d` and the
    /// directions scaled by `1/sqrt(d)` (an infinite ratio, `null`, is `1/d = 0`, and its
    /// direction is already of unit task metric).
    fn eigen(&mut self, label: &str, path: &str, ours: &Value, theirs: &Value, images: [&str; 2], reciprocal: bool) {
        self.keys_then(label, path, ours, theirs, |c| {
            let vals = |v: &Value| super::flatten(&v["values"]);
            let (vo, vt) = (vals(ours), vals(theirs));
            if vo.len() != vt.len() || vo.iter().zip(&vt).any(|(a, b)| a.is_nan() != b.is_nan()) {
                return c.fail(label, &join(path, "values"), format!("{vo:?}, built-in {vt:?}"));
            }
            let form = |d: f64| match (reciprocal, d.is_nan()) {
                (false, _) => d,
                (true, true) => 0.0,
                (true, false) => 1.0 / d,
            };
            let forms = |v: &[f64]| v.iter().map(|&d| form(d)).collect::<Vec<_>>();
            let (fo, ft) = (forms(&vo), forms(&vt));
            c.numbers_with(label, &join(path, "values"), &fo, &ft, &|_| 0.0);
            match (to_mat(&ours["D"]), to_mat(&theirs["D"])) {
                (Some(a), Some(b)) if a.is_square() && a.shape() == b.shape() && a.nrows() == vt.len() => {
                    let diagonal = |m: &Mat| forms(&m.diagonal().iter().copied().collect::<Vec<_>>());
                    c.numbers_with(label, &join(path, "D (diagonal)"), &diagonal(&a), &diagonal(&b), &|_| 0.0);
                    let off_diagonal =
                        |m: &Mat| (0..m.nrows()).any(|i| (0..m.ncols()).any(|j| i != j && m[(i, j)] != 0.0));
                    if off_diagonal(&a) || off_diagonal(&b) {
                        c.fail(label, &join(path, "D"), "not diagonal".into());
                    }
                }
                _ => c.fail(label, &join(path, "D"), "not a square matrix of the values' size".into()),
            }
            // Groups of equal values (in the compared form, to well above their tolerance),
            // in the built-in's order.
            let s = scale(&ft);
            let group_rtol = EIGEN_GROUP_RTOL.max(10.0 * c.rtol_for(path));
            let mut groups: Vec<Vec<usize>> = vec![];
            for (i, &x) in ft.iter().enumerate() {
                match groups.last_mut() {
                    Some(g) if (ft[g[g.len() - 1]] - x).abs() <= group_rtol * s => g.push(i),
                    _ => groups.push(vec![i]),
                }
            }
            let scaled = |v: &Value, key: &str, vals: &[f64]| -> Option<Mat> {
                let mut m = to_mat(&v[key])?;
                if reciprocal && m.ncols() == vals.len() {
                    for (j, &d) in vals.iter().enumerate() {
                        if d.is_finite() && d > 0.0 {
                            m.column_mut(j).scale_mut(1.0 / d.sqrt());
                        }
                    }
                }
                Some(m)
            };
            let keys = ["V", images[0], images[1]];
            let mut mats = vec![];
            for k in keys {
                match (scaled(ours, k, &vo), scaled(theirs, k, &vt)) {
                    (Some(o), Some(t)) if o.shape() == t.shape() && t.ncols() == vt.len() => mats.push((o, t)),
                    (o, t) => {
                        let shape = |m: &Option<Mat>| m.as_ref().map(|m| m.shape());
                        let msg = format!("shape {:?}, built-in {:?}, {} values", shape(&o), shape(&t), vt.len());
                        return c.fail(label, &join(path, k), msg);
                    }
                }
            }
            for g in &groups {
                let cols = |m: &Mat| Mat::from_fn(m.nrows(), g.len(), |r, j| m[(r, g[j])]);
                let at = |k: &str| format!("{} (columns {g:?})", join(path, k));
                if let Some(q) = c.fit(label, &at("V"), &cols(&mats[0].0), &cols(&mats[0].1)) {
                    for (k, (o, t)) in images.iter().zip(&mats[1..]) {
                        c.matrices(label, &at(k), &cols(o), &(cols(t) * &q));
                    }
                }
            }
        })
    }

    /// `contact_forces.y`, the coordinates of the best internal forces in `basis` (`E` or
    /// `Es`), as `basis * y`.
    fn coordinates(&mut self, label: &str, path: &str, ours: &Value, theirs: &Value, ro: &Value, rt: &Value) {
        let basis = |r: &Value| match r["contact_forces"]["basis"].as_str() {
            Some("Es") => to_mat(&r["controllable_internal_forces"]["Es"]),
            Some("E") => to_mat(&r["grasp_analysis"]["E"]),
            _ => None,
        };
        match (basis(ro), basis(rt), to_mat(ours), to_mat(theirs)) {
            (Some(bo), Some(bt), Some(yo), Some(yt)) if bo.ncols() == yo.nrows() && bt.ncols() == yt.nrows() => {
                self.matrices(label, &format!("{path} (as basis * y)"), &(bo * yo), &(bt * yt))
            }
            _ => self.numbers(label, path, ours, theirs),
        }
    }

    /// A friction angle: a force known to `rtol` of the forces' scale has its direction to
    /// that over its size.
    fn angle(&mut self, label: &str, path: &str, ours: &Value, theirs: &Value, rt: &Value) {
        let cf = &rt["contact_forces"];
        let i: Option<usize> =
            path.rsplit_once('[').and_then(|(_, t)| t.split(']').next()).and_then(|t| t.parse().ok());
        let f = &cf["friction"][i.unwrap_or(usize::MAX)];
        let size = f["normal_force"].as_f64().unwrap_or(0.0).hypot(f["tangential_force"].as_f64().unwrap_or(0.0));
        let tol = self.rtol_for(path) * scale(&super::flatten(&cf["lambda"])) / size;
        self.numbers_with(label, path, &super::flatten(ours), &super::flatten(theirs), &|_| tol);
    }
}
