//! The wrench-space inset: the two 3-D sections of the grasp wrench space
//! ([`crate::analysis::wrench_sections`]) as flat-shaded meshes, the epsilon ball and the
//! worst direction, each section in its own small viewport at the lower right of the view.
//!
//! Coordinates are the wrench space's (force in N per unit normal force sum; torque over
//! the torque scale `rho`), world-oriented, centred on the origin: the page draws them with
//! the main camera's orientation, framed to each section's size ([`SectionPanel::extent`]).

use super::{Arrow, Ball, Role};
use crate::analysis::wrench_sections::{
    sections_of_wrench_facets, wrench_sections_of_grasp, ClosureSections, Section, SectionOptions, WrenchSections,
};
use crate::analysis::wrench_space::WrenchOptions;
use crate::grasp::Grasp;
use crate::math::{Real, Vec3};
use crate::objects::Mesh;

/// One section's drawing.
#[derive(Debug, Clone)]
pub struct SectionPanel {
    /// "forces (τ = 0)" or "torques (f = 0)".
    pub label: &'static str,
    /// The section, flat-shaded: three vertices per triangle with the face's normal.
    pub mesh: Mesh,
    pub role: Role,
    /// The epsilon ball (centre at the origin).
    pub ball: Ball,
    /// The worst direction's part in this section, from the origin (`None` when it has
    /// no part here, below a thousandth of epsilon).
    pub arrow: Option<Arrow>,
    /// The largest distance of a vertex from the origin (framing).
    pub extent: Real,
}

/// The whole inset: two panels under force closure, otherwise a note and nothing drawn.
#[derive(Debug, Clone)]
pub struct WrenchInset {
    pub panels: Vec<SectionPanel>,
    pub force_closure: bool,
    /// The L1 epsilon (0 without force closure).
    pub epsilon: Real,
    pub torque_scale: Option<Real>,
    /// Why nothing is drawn, when it is not.
    pub note: Option<String>,
}

/// A section as a flat-shaded mesh (vertices repeated per triangle).
pub fn flat_mesh(s: &Section) -> Mesh {
    let mut m = Mesh::default();
    for (t, n) in s.triangles.iter().zip(&s.normals) {
        let base = m.positions.len() as u32;
        for &i in t {
            m.positions.push(s.vertices[i as usize]);
            m.normals.push(*n);
        }
        m.triangles.push([base, base + 1, base + 2]);
    }
    m
}

fn panel(s: &Section, role: Role, c: &ClosureSections, part: Vec3) -> SectionPanel {
    let extent = s.radius().max(c.epsilon);
    let arrow = (part.norm() > 1e-3 * c.epsilon).then(|| Arrow {
        tail: Vec3::zeros(),
        head: part,
        radius: 0.025 * extent,
        role: Role::WorstDirection,
    });
    SectionPanel {
        label: s.kind.label(),
        mesh: flat_mesh(s),
        role,
        ball: Ball { center: Vec3::zeros(), radius: c.epsilon, role: Role::EpsilonBall },
        arrow,
        extent,
    }
}

/// The inset of sections already computed.
pub fn inset_of(sections: &WrenchSections) -> WrenchInset {
    match sections {
        WrenchSections::Closure(c) => WrenchInset {
            panels: vec![
                panel(&c.forces, Role::WrenchForces, c, c.worst.force),
                panel(&c.torques, Role::WrenchTorques, c, c.worst.torque),
            ],
            force_closure: true,
            epsilon: c.epsilon,
            torque_scale: Some(c.torque_scale),
            note: None,
        },
        WrenchSections::NotForceClosure { .. } => WrenchInset {
            panels: vec![],
            force_closure: false,
            epsilon: 0.0,
            torque_scale: None,
            note: Some("not force closure: the wrench space has no sections through the origin".into()),
        },
    }
}

/// The inset of a grasp with friction `mu` (the report's cone edges and torque scale).
/// A grasp whose wrench space cannot be computed (no contacts, undefined normals) gives
/// the reason as the note.
pub fn wrench_inset(g: &Grasp, mu: Real) -> WrenchInset {
    if g.contacts.is_empty() {
        return note("no contacts".into());
    }
    match wrench_sections_of_grasp(g, mu, &WrenchOptions::default(), &SectionOptions::default()) {
        Ok(s) => inset_of(&s),
        Err(e) => note(e.to_string()),
    }
}

/// [`wrench_inset`] of a report's grasp with friction `mu`: from the 6-D hull its wrench
/// space kept when it has one for that `mu` (the same hull: the report's cone edges,
/// tolerances and torque scale are the inset's), else computed.
pub fn wrench_inset_of_report(report: &crate::Report, mu: Real) -> WrenchInset {
    let kept = report
        .wrench_space
        .as_ref()
        .filter(|ws| ws.mu == mu)
        .and_then(|ws| ws.facets.as_ref().map(|f| (f, ws.torque_scale)));
    match kept {
        Some((facets, rho)) if !report.grasp.contacts.is_empty() => {
            let tol = WrenchOptions::default().force_closure_tol;
            match sections_of_wrench_facets(facets, tol, rho, &SectionOptions::default()) {
                Ok(s) => inset_of(&s),
                Err(e) => note(e.to_string()),
            }
        }
        _ => wrench_inset(&report.grasp, mu),
    }
}

fn note(reason: String) -> WrenchInset {
    WrenchInset { panels: vec![], force_closure: false, epsilon: 0.0, torque_scale: None, note: Some(reason) }
}

/// The inset's viewports in a `width` x `height` frame: two squares side by side at the
/// lower right, `[x, y, size, size]` in pixels from the lower-left corner (GL's origin),
/// forces first.
pub fn inset_regions(width: u32, height: u32) -> [[u32; 4]; 2] {
    let size = ((f64::from(width) * 0.2).min(f64::from(height) * 0.32)).round().max(1.0) as u32;
    let margin = (size / 16).max(1);
    let right = width.saturating_sub(margin + size);
    let left = right.saturating_sub(margin + size);
    [[left, margin, size, size], [right, margin, size, size]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::wrench_sections::wrench_sections;
    use crate::analysis::wrench_space::WrenchContact;

    fn contacts() -> Vec<WrenchContact> {
        (0..4)
            .map(|i| {
                let t = std::f64::consts::FRAC_PI_2 * i as Real;
                let p = Vec3::new(t.cos(), t.sin(), 0.3 * (i as Real - 1.5)).normalize();
                WrenchContact { point: p, normal: -p }
            })
            .collect()
    }

    #[test]
    fn a_force_closure_grasp_gives_two_flat_shaded_panels() {
        let s =
            wrench_sections(&contacts(), &Vec3::zeros(), 0.5, None, &Default::default(), &Default::default()).unwrap();
        let inset = inset_of(&s);
        let WrenchSections::Closure(c) = &s else { panic!("{s:?}") };
        assert!(inset.force_closure && inset.note.is_none());
        assert_eq!(inset.panels.len(), 2);
        assert_eq!((inset.panels[0].label, inset.panels[1].label), ("forces (τ = 0)", "torques (f = 0)"));
        for (p, sec) in inset.panels.iter().zip([&c.forces, &c.torques]) {
            assert_eq!(p.mesh.positions.len(), 3 * sec.triangles.len());
            for t in &p.mesh.triangles {
                let [a, b, cc] = t.map(|i| p.mesh.positions[i as usize]);
                let n = p.mesh.normals[t[0] as usize];
                // Counter-clockwise seen from outside, the normal the face's own.
                let face = (b - a).cross(&(cc - a));
                assert!(face.dot(&n) > 0.0 && (face.normalize() - n).norm() < 1e-6);
            }
            assert!(p.ball.radius == c.epsilon && p.extent >= c.epsilon);
        }
        // The arrows are the worst direction's parts: together a unit normal times epsilon.
        let parts: Vec<Vec3> =
            inset.panels.iter().map(|p| p.arrow.as_ref().map_or(Vec3::zeros(), |a| a.head)).collect();
        let len = (parts[0].norm_squared() + parts[1].norm_squared()).sqrt();
        assert!((len - c.epsilon).abs() < 1e-3 * c.epsilon);
    }

    /// The inset a report's kept hull gives is the one computed afresh (the same
    /// sections to the bit), for the reference scene, a report without the wrench space
    /// and a grasp that is not force closure.
    #[test]
    fn the_inset_from_a_reports_hull_is_the_computed_one() {
        let scene = crate::bench::reference_scene().unwrap();
        let mu = scene.friction.mu;
        let same = |a: &WrenchInset, b: &WrenchInset| {
            assert_eq!(
                (a.force_closure, a.epsilon.to_bits(), &a.note),
                (b.force_closure, b.epsilon.to_bits(), &b.note)
            );
            assert_eq!(a.panels.len(), b.panels.len());
            for (p, q) in a.panels.iter().zip(&b.panels) {
                assert_eq!(p.mesh.positions, q.mesh.positions);
                assert_eq!(p.mesh.triangles, q.mesh.triangles);
            }
        };
        let report = crate::analyze(&scene).unwrap();
        assert!(report.wrench_space.as_ref().unwrap().facets.is_some(), "the report keeps its hull");
        let kept = wrench_inset_of_report(&report, mu);
        assert_eq!(kept.panels.len(), 2);
        same(&kept, &wrench_inset(&report.grasp, mu));
        // Another friction: not the kept hull.
        same(&wrench_inset_of_report(&report, 0.3), &wrench_inset(&report.grasp, 0.3));
        assert_ne!(wrench_inset_of_report(&report, 0.3).epsilon, kept.epsilon);
        let opts = crate::analysis::Options { wrench_space: false, ..Default::default() };
        let without = crate::report::analyze_with(&scene, &opts).unwrap();
        same(&wrench_inset_of_report(&without, mu), &kept);
        let mut two = scene.clone();
        two.contacts.truncate(2);
        let report = crate::analyze(&two).unwrap();
        let inset = wrench_inset_of_report(&report, mu);
        assert!(!inset.force_closure);
        same(&inset, &wrench_inset(&report.grasp, mu));
    }

    #[test]
    fn without_force_closure_only_a_note() {
        let inset = inset_of(&WrenchSections::NotForceClosure { affine_dim: 6, depth: -0.1 });
        assert!(inset.panels.is_empty() && !inset.force_closure);
        assert!(inset.note.unwrap().starts_with("not force closure"));
    }

    #[test]
    fn the_regions_are_disjoint_squares_inside_the_frame() {
        for (w, h) in [(800, 600), (320, 900), (100, 100), (1920, 400)] {
            let [a, b] = inset_regions(w, h);
            assert!(a[0] + a[2] <= b[0], "{w}x{h}: {a:?} {b:?}");
            for r in [a, b] {
                assert_eq!(r[2], r[3]);
                assert!(r[0] + r[2] <= w && r[1] + r[3] <= h && r[2] >= 20, "{w}x{h}: {r:?}");
            }
        }
    }
}
