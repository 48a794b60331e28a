//! Golden tests: every case of `tests/reference/cases`, produced by the original
//! SynGrasp 2.2 under GNU Octave, analysed by `syngrasp::analyze` and compared key by key
//! (bases as subspaces, eigenvalues as sets). Keys where the toolbox failed or warned are
//! checked against what the paper means instead (see `docs/DIFFERENCES.md`).
// Native only: it reads files, spawns processes or is too slow for the wasm runner.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::*;
use serde_json::Value;
use syngrasp::{analyze, Scene};

const RTOL: f64 = 1e-6;

struct Check<'a> {
    case: &'a str,
    failures: Vec<String>,
    checked: usize,
}

impl Check<'_> {
    fn record(&mut self, key: &str, r: Result<(), String>) {
        self.checked += 1;
        if let Err(e) = r {
            self.failures.push(format!("{} / {key}: {e}", self.case));
        }
    }
}

/// `uh` and `wh` blocks of the homogeneous solution (zero in theory) whose largest entry
/// is below this fraction of the largest entry of their kernel vectors are round-off
/// (compared as "both that small").
const ROUNDOFF_BLOCK_RTOL: f64 = 1e-5;

fn is_error(v: &Value) -> bool {
    v.get("error").is_some()
}

fn warned(expect: &Value, key: &str, sub: &str) -> bool {
    expect["warnings"].get(key).map(|w| w.get(sub).is_some() || w.is_array()).unwrap_or(false)
}

fn complex(expect: &Value, key: &str) -> bool {
    expect["complex_keys"].as_array().map(|a| a.iter().any(|k| k == key)).unwrap_or(false)
}

fn check_case(name: &str, doc: &Value) -> Check<'static> {
    let case: &'static str = Box::leak(name.to_string().into_boxed_str());
    let mut c = Check { case, failures: vec![], checked: 0 };
    let e = &doc["expect"];
    let scene = match Scene::from_value(&doc["scene"]) {
        Ok(s) => s,
        Err(err) => {
            c.failures.push(format!("{name}: scene does not parse: {err}"));
            return c;
        }
    };
    let report = match analyze(&scene) {
        Ok(r) => r,
        Err(err) => {
            c.failures.push(format!("{name}: analyze failed: {err}"));
            return c;
        }
    };
    let r = &report.to_value();
    for k in ["nq", "nz", "nc", "nl"] {
        c.record(k, if r[k] == e[k] { Ok(()) } else { Err(format!("{} != {}", r[k], e[k])) });
    }
    for k in ["fingertips", "joints", "object_center", "H", "G", "J", "S"] {
        if e.get(k).is_some() {
            c.record(k, close_json(&r[k], &e[k], 1e-9));
        }
    }
    // Contacts: points and normals (a null normal is an undefined one on both sides).
    if let Some(ec) = e["contacts"].as_array() {
        for (i, ecc) in ec.iter().enumerate() {
            let rc = &r["contacts"][i];
            c.record(&format!("contacts[{i}].point"), close_json(&rc["point"], &ecc["point"], 1e-9));
            if ecc["normal"].is_null()
                || ecc["normal"].as_array().map(|a| a.iter().any(|x| x.is_null())).unwrap_or(false)
            {
                c.record(
                    &format!("contacts[{i}].normal"),
                    if rc["normal"].is_null() { Ok(()) } else { Err("expected undefined".into()) },
                );
            } else {
                c.record(&format!("contacts[{i}].normal"), close_json(&rc["normal"], &ecc["normal"], 1e-9));
            }
        }
    }
    // Maps: compared where the toolbox computed them; where it failed (soft/complete
    // contacts, its Kc sizing bug) ours must exist and satisfy eq. (4), which
    // tests/properties.rs checks.
    if !is_error(&e["maps"]) && !e["maps"].is_null() {
        if warned(e, "maps", "") {
            c.record(
                "maps",
                if r["maps"].is_null() { Ok(()) } else { Err("toolbox warned (singular); expected null".into()) },
            );
        } else {
            for k in ["V", "P", "Q", "T", "Y", "Vq", "X", "Pq"] {
                if e["maps"].get(k).is_some() {
                    c.record(&format!("maps.{k}"), close_json(&r["maps"][k], &e["maps"][k], RTOL));
                }
            }
        }
    }
    if !is_error(&e["grasp_stiffness"]) && e.get("grasp_stiffness").is_some() {
        c.record("grasp_stiffness", close_json(&r["grasp_stiffness"], &e["grasp_stiffness"], RTOL));
    }
    for qk in ["quality", "quality_JS"] {
        let Some(eq) = e.get(qk) else { continue };
        if is_error(eq) {
            continue;
        }
        let reference = &e[format!("{qk}_reference_eig")];
        for idx in ["mev", "gii", "msvg", "dtsc", "uot"] {
            let ours = &r[qk][idx];
            let theirs = &eq[idx];
            let key = format!("{qk}.{idx}");
            let of_g = reference.get(idx).filter(|x| x.is_number() && (idx == "gii" || idx == "msvg"));
            if let (true, Some(eig)) = (warned(e, qk, idx), of_g) {
                // The toolbox's eigs warned on a singular G G' (its gii and msvg are
                // garbage): the case's eig-based recomputation of the same formulas (0 for
                // a rank-deficient G) holds the value.
                c.record(&key, close_json(ours, eig, RTOL));
            } else if warned(e, qk, idx) || theirs.is_object() || complex(e, qk) && theirs.is_object() {
                // The toolbox warned (eigs on a singular matrix) or returned a complex
                // number: the index is undefined or ~0. Ours must be null or, for mev, ~0.
                let ok = ours.is_null()
                    || (idx == "mev"
                        && ours.as_f64().map(|x| x.abs() < 1e-6 * reference_scale(reference)).unwrap_or(false));
                c.record(
                    &key,
                    if ok { Ok(()) } else { Err(format!("toolbox value undefined ({theirs}); ours {ours}")) },
                );
            } else if theirs.is_null() {
                c.record(&key, if ours.is_null() { Ok(()) } else { Err(format!("expected null, ours {ours}")) });
            } else if idx == "mev" && r[qk]["dtsc"].is_null() {
                // Ho is rank-deficient (ours says so): the true volume is 0 and the
                // toolbox's sqrt(det) is round-off: ours is exactly 0, the toolbox's
                // negligible next to the volume scale sigma_max(Ho)^6.
                let scale = ho_sigma_max(r, qk).powi(6).max(1e-300);
                let (a, b) = (ours.as_f64().unwrap_or(0.0).abs(), theirs.as_f64().unwrap_or(0.0).abs());
                c.record(
                    &key,
                    if a == 0.0 && b <= 1e-6 * scale {
                        Ok(())
                    } else {
                        Err(format!("degenerate ellipsoid: ours {a:e}, toolbox {b:e}, scale {scale:e}"))
                    },
                );
            } else {
                c.record(&key, close_json(ours, theirs, RTOL));
            }
        }
    }
    if let Some(eqs) = e.get("quasistatic") {
        if warned(e, "quasistatic", "") && r["quasistatic"].is_null() {
            // The toolbox warned (a singular grasp: its response is a singular solve's);
            // ours is undefined, with a warning.
            c.record("quasistatic", Ok(()));
        } else if !is_error(eqs) && !eqs.is_null() {
            for k in ["du", "dq", "dz", "dlambda", "dtau", "dsigma", "dqr"] {
                if eqs.get(k).is_some() {
                    c.record(&format!("quasistatic.{k}"), close_json(&r["quasistatic"][k], &eqs[k], RTOL));
                }
            }
        }
    }
    subspace_checks(&mut c, r, e);
    c
}

/// The part of the toolbox's basis `b` that `G` annihilates (its `orth` can keep a
/// round-off column at singular postures, documented in the reference README).
fn internal_part(g: &syngrasp::math::Mat, b: &syngrasp::math::Mat) -> syngrasp::math::Mat {
    if b.ncols() == 0 {
        return b.clone();
    }
    let ge = g * b;
    let keep = syngrasp::math::null_space(&ge, 1e-8 * g.norm()).unwrap();
    b * keep
}

/// Where the toolbox's block is round-off (at most `noise`), ours must be too: there is no
/// direction to compare.
fn both_roundoff(ours: &syngrasp::math::Mat, noise: f64) -> Result<(), String> {
    if ours.amax() <= noise {
        Ok(())
    } else {
        Err(format!("reference block is round-off (<= {noise:.1e}) but ours reaches {:.1e}", ours.amax()))
    }
}

/// A toolbox basis; one all-zero column (Basile-Marro's "empty") becomes no column.
fn basis(v: &Value) -> Option<syngrasp::math::Mat> {
    let m = to_mat(v)?;
    if m.ncols() == 1 && m.amax() == 0.0 {
        return Some(syngrasp::math::Mat::zeros(m.nrows(), 0));
    }
    Some(m)
}

fn subspace_checks(c: &mut Check, r: &Value, e: &Value) {
    let tol = 1e-6;
    if let (Some(ours), Some(theirs)) = (basis(&r["internal_forces"]), e.get("internal_forces").and_then(basis)) {
        let g = to_mat(&r["G"]).unwrap();
        c.record("internal_forces", same_subspace(&ours, &internal_part(&g, &theirs), tol));
    }
    if let Some(erb) = e.get("rigid_body_motions").filter(|v| !is_error(v) && !v.is_null()) {
        if warned(e, "rigid_body_motions", "") {
            c.record(
                "rigid_body_motions",
                if r["rigid_body_motions"].is_null() { Ok(()) } else { Err("expected null".into()) },
            );
        } else {
            // The toolbox's Zrb = ker(P) by Basile-Marro can hold a column P does not
            // annihilate (|P z| a third of |P|, seen on random scenes): then ours is held to
            // the definition (annihilated, as many columns), and the blocks made from the
            // toolbox's Zrb are not comparable.
            let p_ref = to_mat(&e["maps"]["P"]);
            let z_ref = basis(&erb["Zrb"]);
            let kernel_ok = match (&p_ref, &z_ref) {
                (Some(p), Some(z)) if z.ncols() > 0 && p.ncols() == z.nrows() => (p * z).amax() <= 1e-6 * p.amax(),
                _ => true,
            };
            if !kernel_ok {
                let (p, zt) = (to_mat(&r["maps"]["P"]).unwrap(), z_ref.unwrap());
                let zo = basis(&r["rigid_body_motions"]["Zrb"]).unwrap();
                let res = if zo.ncols() != zt.ncols() {
                    Err(format!("dimension {} != reference {} (whose kernel is not one)", zo.ncols(), zt.ncols()))
                } else if zo.ncols() > 0 && (&p * &zo).amax() > 1e-9 * p.amax() {
                    Err(format!("|P Zrb| = {:e}: not a kernel", (&p * &zo).amax()))
                } else {
                    Ok(())
                };
                c.record("rigid_body_motions.Zrb", res);
            } else {
                // Blocks that are round-off on the toolbox's side (Urb of motions that leave
                // the object still: 1e-14 against unit Zrb columns) have no direction to
                // compare; ours must then be that small too.
                let scale =
                    ["Zrb", "Qrb", "Zarb"].iter().filter_map(|k| to_mat(&erb[*k])).fold(0.0f64, |m, b| m.max(b.amax()));
                let noise = ROUNDOFF_BLOCK_RTOL * scale;
                for k in ["Zrb", "Urb", "Qrb", "Zarb"] {
                    let (Some(a), Some(b)) = (basis(&r["rigid_body_motions"][k]), basis(&erb[k])) else {
                        c.record(&format!("rigid_body_motions.{k}"), Err("missing".into()));
                        continue;
                    };
                    let result = if b.ncols() > 0 && b.amax() <= noise {
                        both_roundoff(&a, noise)
                    } else {
                        // Ranks relative to the largest singular value, as the homogeneous
                        // solution's blocks: V Zrb of motions that leave the object nearly
                        // still keeps a 6e-14 column of round-off in the toolbox, which
                        // Octave's default tolerance (1.9e-14 there) would count.
                        same_subspace_rank_rtol(&a, &b, tol, 1e-9)
                    };
                    c.record(&format!("rigid_body_motions.{k}"), result);
                }
            }
        }
    }
    if let Some(eh) = e.get("quasistatic_hsolution").filter(|v| !is_error(v) && !v.is_null()) {
        if warned(e, "quasistatic_hsolution", "") {
            // The toolbox warned (a singular grasp) and then labels its columns by fixed
            // counts (6 co, rank(P) h), which no longer match where they come from; ours
            // labels each column by its origin. Only the kernel dimension is comparable.
            let rs = &r["quasistatic_hsolution"]["size"];
            c.record(
                "quasistatic_hsolution.size",
                if rs == &eh["size"] { Ok(()) } else { Err(format!("{rs} != {}", eh["size"])) },
            );
        } else {
            let rh = &r["quasistatic_hsolution"];
            for k in ["n_co", "nh", "nrb"] {
                c.record(
                    &format!("quasistatic_hsolution.{k}"),
                    if rh[k] == eh[k] { Ok(()) } else { Err(format!("{} != {}", rh[k], eh[k])) },
                );
            }
            for p in ["co", "h", "rb"] {
                // The object motion `uh` and wrench `wh` of the "h" solutions (hand
                // motions that leave the object still) are zero in theory; in a
                // toolbox block that is round-off of the rest of its kernel vectors
                // (e.g. `uh` of DLR_grasp_tips3: 1e-6 against 0.5 elsewhere, just above
                // the 1e-7 clipping) there is no direction to compare, so ours must
                // then be that small too. Every other block is compared as a subspace.
                let scale = ["w", "s", "u", "zr"]
                    .iter()
                    .filter_map(|u| eh.get(format!("{u}{p}")).and_then(to_mat))
                    .fold(0.0f64, |m, b| m.max(b.amax()));
                let noise = ROUNDOFF_BLOCK_RTOL * scale;
                for u in ["w", "s", "u", "zr"] {
                    let k = format!("{u}{p}");
                    if let (Some(a), Some(b)) = (to_mat(&rh[&k]), eh.get(&k).and_then(to_mat)) {
                        let zero_in_theory = p == "h" && (u == "u" || u == "w");
                        let result = if zero_in_theory && b.amax() <= noise {
                            both_roundoff(&a, noise)
                        } else {
                            same_subspace_rank_rtol(&a, &b, 1e-9, 1e-9)
                        };
                        c.record(&format!("quasistatic_hsolution.{k}"), result);
                    }
                }
            }
        }
    }
    for (ek, rk, task, input) in [
        ("kinematic_manipulability", "kinematic_manipulability", "ueig", "zeig"),
        ("force_manipulability_in_col_co", "force_manipulability", "weig", "seig"),
    ] {
        let Some(em) = e.get(ek).filter(|v| !is_error(v) && !v.is_null()) else { continue };
        let rm = &r[rk];
        let null_key = e["null_keys"].as_array().map(|a| a.iter().any(|k| k == ek)).unwrap_or(false);
        if null_key {
            // The toolbox produced NaN (a singular grasp); nothing to compare.
            continue;
        }
        if rm.is_null() {
            // Where the toolbox warned that its homogeneous system is singular, its Gamma
            // (and so this pencil) comes from a singular solve; ours may be undefined.
            let ok = warned(e, "quasistatic_hsolution", "");
            c.record(rk, if ok { Ok(()) } else { Err("ours is null".into()) });
            continue;
        }
        let ed: Vec<f64> = to_mat(&em["D"]).map(|d| d.diagonal().iter().copied().collect()).unwrap_or_default();
        let od: Vec<f64> =
            flatten(&rm["values"]).into_iter().map(|x| if x.is_nan() { f64::INFINITY } else { x }).collect();
        let scale = ed.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
        if rk == "kinematic_manipulability" {
            c.record(&format!("{rk}.values"), same_set(&od, &ed, 1e-6, scale));
        } else {
            // The wrench metric is definite, the synergy one may not be: compare the
            // reciprocals 1/d (the eigenvalues of the reversed pencil; infinity -> 0).
            // Where the toolbox produced NaN (its Cholesky of a singular metric), only its
            // finite values are matched.
            let inv = |v: &[f64]| v.iter().map(|&x| if x.is_infinite() { 0.0 } else { 1.0 / x }).collect::<Vec<f64>>();
            let (oi, ei) = (inv(&od), inv(&ed.iter().copied().filter(|x| !x.is_nan()).collect::<Vec<_>>()));
            let mscale = oi.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            // This pencil is ill-conditioned (1/d spans ~15 decades); with each ratio taken
            // from the Cholesky factor that resolves it, the values agree to 1e-7 relative
            // (U1_tendon_example; 1e-10 elsewhere).
            let r = if ei.len() == oi.len() {
                same_set(&oi, &ei, RTOL, mscale)
            } else {
                ei.iter()
                    .find(|&&x| !oi.iter().any(|&y| (x - y).abs() <= RTOL * mscale))
                    .map_or(Ok(()), |x| Err(format!("toolbox 1/d = {x} not among ours {oi:?}")))
            };
            c.record(&format!("{rk}.values"), r);
        }
        // Directions of the well-separated, significant eigenvalues, up to sign and scale.
        let (Some(ot), Some(et), Some(oi), Some(ei)) =
            (to_mat(&rm[task]), to_mat(&em[task]), to_mat(&rm[input]), to_mat(&em[input]))
        else {
            continue;
        };
        for (i, &d) in od.iter().enumerate() {
            if !d.is_finite()
                || d.abs() <= 1e-6 * scale
                || d > 1e6 * scale.min(1e300)
                || od.iter().enumerate().any(|(j, &x)| j != i && (x - d).abs() <= 1e-4 * scale)
            {
                continue;
            }
            let Some(k) = ed.iter().position(|&x| (x - d).abs() <= 1e-6 * scale.max(1e-300)) else { continue };
            for (name, o, t) in [(task, &ot, &et), (input, &oi, &ei)] {
                let a = o.column(i).normalize();
                let b = t.column(k).normalize();
                let cos = a.dot(&b).abs();
                c.record(
                    &format!("{rk}.{name}[{i}]"),
                    if 1.0 - cos < 1e-6 { Ok(()) } else { Err(format!("direction differs: |cos| = {cos}")) },
                );
            }
        }
    }
}

/// sigma_max of Ho = (G G')^-1 G J (or J S for quality_JS), from the report's matrices.
fn ho_sigma_max(r: &Value, qk: &str) -> f64 {
    let g = to_mat(&r["G"]).unwrap();
    let mut j = to_mat(&r["J"]).unwrap();
    if qk == "quality_JS" {
        j = &j * to_mat(&r["S"]).unwrap();
    }
    let ho = (&g * g.transpose()).lu().solve(&(&g * &j)).unwrap();
    syngrasp::math::singular_values(&ho).unwrap()[0]
}

fn reference_scale(reference: &Value) -> f64 {
    reference.get("mev").and_then(|x| x.as_f64()).unwrap_or(1.0).abs().max(1.0)
}

#[test]
fn every_reference_case_matches_the_toolbox() {
    let mut failures = vec![];
    let mut checked = 0;
    let cases = cases();
    for (name, doc) in &cases {
        let c = check_case(name, doc);
        checked += c.checked;
        failures.extend(c.failures);
    }
    eprintln!("golden: {} cases, {checked} comparisons, {} failures", cases.len(), failures.len());
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}
