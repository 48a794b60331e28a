//! The shapes the view draws and the geometry of a hand and of an analysed scene.

use super::{hand_extent, link_scale};
use crate::grasp::Grasp;
use crate::kinematics::{HandKinematics, HandModel};
use crate::math::{rotation, translation, Mat, Mat3, Mat4, Real, Vec3};
use crate::objects::{surface_mesh, Mesh};

/// Colour roles; the renderer picks the actual colours (and the legend).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Link,
    Joint,
    Fingertip,
    Contact,
    Normal,
    Force,
    Object,
    KinematicEllipsoid,
    ForceEllipsoid,
    FrictionCone,
    /// Axes of a link frame (x red, y green, z blue by convention).
    FrameX,
    FrameY,
    FrameZ,
    /// The hand at the synergies' reference posture (the "initial" hand of `SGplotSyn`).
    Ghost,
    /// The wrench-space inset ([`super::wrench_view`]): the force section, the torque
    /// section, the epsilon ball and the worst direction.
    WrenchForces,
    WrenchTorques,
    EpsilonBall,
    WorstDirection,
}

/// A link of the hand: finger and link index (both 0-based, as the scene's contacts).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkId {
    pub finger: usize,
    pub link: usize,
}

/// A capsule-like segment (drawn as a cylinder).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub a: Vec3,
    pub b: Vec3,
    pub radius: f64,
    pub role: Role,
    /// The hand link this segment draws, if any (for picking).
    pub link: Option<LinkId>,
}

/// A sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct Ball {
    pub center: Vec3,
    pub radius: f64,
    pub role: Role,
}

/// An arrow from `tail` to `head` (a shaft of `radius` and a conical head).
#[derive(Debug, Clone, PartialEq)]
pub struct Arrow {
    pub tail: Vec3,
    pub head: Vec3,
    pub radius: f64,
    pub role: Role,
}

/// A solid circular cone: apex, unit axis from the apex toward the base, height and
/// half-angle (rad). The base radius is `height * tan(half_angle)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cone {
    pub apex: Vec3,
    pub axis: Vec3,
    pub height: f64,
    pub half_angle: f64,
    pub role: Role,
}

impl Cone {
    /// Radius of the base circle.
    pub fn base_radius(&self) -> f64 {
        self.height * self.half_angle.tan()
    }
}

/// Principal axes of an ellipsoid `{T xi : |xi| = 1}` (see [`ellipsoid_axes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct EllipsoidAxes {
    /// Unit principal directions, as the columns (right-handed), largest semi-axis first.
    pub directions: Mat3,
    /// Semi-axes, decreasing (the units of `T`).
    pub semi_axes: [f64; 3],
}

/// An ellipsoid to draw: centre, principal directions (columns), drawn radii, and the true
/// semi-axes with the scale that turned them into the drawn radii.
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipsoid {
    pub center: Vec3,
    pub axes: Mat3,
    /// Drawn radii (scene length units): `scale * semi_axes`, at least a small fraction
    /// of the largest one so that a flat ellipsoid stays visible.
    pub radii: [f64; 3],
    /// True semi-axes (the units of the analysed quantity).
    pub semi_axes: [f64; 3],
    /// Drawn length per unit of the semi-axes.
    pub scale: f64,
    pub role: Role,
}

/// Everything to draw.
#[derive(Debug, Clone, Default)]
pub struct Geometry {
    pub segments: Vec<Segment>,
    pub balls: Vec<Ball>,
    pub arrows: Vec<Arrow>,
    pub cones: Vec<Cone>,
    pub ellipsoids: Vec<Ellipsoid>,
    /// The object's surface (world frame), if it is a solid.
    pub mesh: Option<Mesh>,
}

impl Geometry {
    /// Axis-aligned bounds of the segments and balls (the hand and its contacts), for
    /// framing the camera.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let pts = self.segments.iter().flat_map(|s| [s.a, s.b]).chain(self.balls.iter().map(|b| b.center));
        let mut it = pts.peekable();
        let first = *it.peek()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.inf(&p), hi.sup(&p))))
    }

    /// Appends another geometry.
    pub fn extend(&mut self, other: Geometry) {
        self.segments.extend(other.segments);
        self.balls.extend(other.balls);
        self.arrows.extend(other.arrows);
        self.cones.extend(other.cones);
        self.ellipsoids.extend(other.ellipsoids);
        if other.mesh.is_some() {
            self.mesh = other.mesh;
        }
    }

    /// The roles present, in drawing order, each once (for a legend).
    pub fn roles(&self) -> Vec<Role> {
        let mut roles = vec![];
        let all = self
            .segments
            .iter()
            .map(|s| s.role)
            .chain(self.balls.iter().map(|b| b.role))
            .chain(self.arrows.iter().map(|a| a.role))
            .chain(self.cones.iter().map(|c| c.role))
            .chain(self.ellipsoids.iter().map(|e| e.role))
            .chain(self.mesh.iter().map(|_| Role::Object));
        for r in all {
            if !roles.contains(&r) {
                roles.push(r);
            }
        }
        roles
    }
}

/// Roles of the three parts of a drawn hand.
#[derive(Debug, Clone, Copy)]
struct SkeletonRoles {
    link: Role,
    joint: Role,
    tip: Role,
}

/// Links as segments between consecutive joint positions (tagged with their
/// [`LinkId`]), joints as balls, fingertips marked.
fn skeleton(model: &HandModel, kin: &HandKinematics, scale: f64, roles: SkeletonRoles) -> Geometry {
    let mut geo = Geometry::default();
    for f in 0..model.fingers.len() {
        let pts = kin.joint_positions(f);
        for (k, w) in pts.windows(2).enumerate() {
            if (w[1] - w[0]).norm() > 1e-9 {
                geo.segments.push(Segment {
                    a: w[0],
                    b: w[1],
                    radius: 0.18 * scale,
                    role: roles.link,
                    link: Some(LinkId { finger: f, link: k }),
                });
            }
        }
        for p in &pts[..pts.len().saturating_sub(1)] {
            geo.balls.push(Ball { center: *p, radius: 0.26 * scale, role: roles.joint });
        }
        if let Some(tip) = pts.last() {
            geo.balls.push(Ball { center: *tip, radius: 0.3 * scale, role: roles.tip });
        }
    }
    geo
}

/// The hand: links as segments between consecutive joint positions, joints as balls,
/// fingertips marked, and the contact points.
pub fn hand_geometry(g: &Grasp) -> Geometry {
    let scale = link_scale(g);
    let roles = SkeletonRoles { link: Role::Link, joint: Role::Joint, tip: Role::Fingertip };
    let mut geo = skeleton(&g.model, &g.kin, scale, roles);
    for c in &g.contacts {
        geo.balls.push(Ball { center: c.point, radius: 0.35 * scale, role: Role::Contact });
    }
    geo
}

/// The hand of `g` at another posture `q` (nq), drawn as a thinner [`Role::Ghost`]
/// skeleton: the reference hand of a synergy preview. `None` when `q` does not fit.
pub fn ghost_geometry(g: &Grasp, q: &[Real]) -> Option<Geometry> {
    let kin = g.model.kinematics(&g.pose, q).ok()?;
    let roles = SkeletonRoles { link: Role::Ghost, joint: Role::Ghost, tip: Role::Ghost };
    let mut geo = skeleton(&g.model, &kin, 0.85 * link_scale(g), roles);
    for s in &mut geo.segments {
        s.link = None;
    }
    Some(geo)
}

/// Principal axes of the ellipsoid `{T xi : |xi| = 1}` of the first three rows of `t`
/// (`3.. x k`: e.g. the translational rows of the manipulability directions `ueig`
/// or `weig`, whose columns map unit input directions to task directions), using only the
/// columns with `keep[c]` (all when `keep` is shorter). The shape matrix is `T T'` (3x3):
/// the semi-axes are the square roots of its eigenvalues, along its eigenvectors.
/// `None` when no column is kept, `t` has fewer than 3 rows, or `T` is zero or not finite.
pub fn ellipsoid_axes(t: &Mat, keep: &[bool]) -> Option<EllipsoidAxes> {
    if t.nrows() < 3 {
        return None;
    }
    let cols: Vec<usize> = (0..t.ncols()).filter(|&c| keep.get(c).copied().unwrap_or(true)).collect();
    if cols.is_empty() {
        return None;
    }
    let mut m = Mat3::zeros();
    for &c in &cols {
        let v = Vec3::new(t[(0, c)], t[(1, c)], t[(2, c)]);
        m += v * v.transpose();
    }
    if !m.iter().all(|x| x.is_finite()) || m.amax() <= 0.0 {
        return None;
    }
    let eig = nalgebra::SymmetricEigen::new(m);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| eig.eigenvalues[j].partial_cmp(&eig.eigenvalues[i]).unwrap_or(std::cmp::Ordering::Equal));
    let mut directions = Mat3::zeros();
    let mut semi_axes = [0.0; 3];
    for (c, &i) in idx.iter().enumerate() {
        directions.set_column(c, &eig.eigenvectors.column(i).normalize());
        semi_axes[c] = eig.eigenvalues[i].max(0.0).sqrt();
    }
    if directions.determinant() < 0.0 {
        let last = -directions.column(2);
        directions.set_column(2, &last);
    }
    Some(EllipsoidAxes { directions, semi_axes })
}

/// An ellipsoid drawn at `center` with its largest semi-axis `target` long (the shape
/// kept; axes shorter than 2 % of `target` drawn at 2 % so that a flat ellipsoid shows).
pub fn display_ellipsoid(center: Vec3, axes: &EllipsoidAxes, target: f64, role: Role) -> Ellipsoid {
    let largest = axes.semi_axes[0];
    let scale = if largest > 0.0 { target / largest } else { 1.0 };
    let radii = axes.semi_axes.map(|s| (s * scale).max(0.02 * target));
    Ellipsoid { center, axes: axes.directions, radii, semi_axes: axes.semi_axes, scale, role }
}

/// Which analysis layers to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layers {
    pub normals: bool,
    pub forces: bool,
    pub cones: bool,
    pub kinematic_ellipsoid: bool,
    pub force_ellipsoid: bool,
    pub frames: bool,
    pub ghost: bool,
    pub object: bool,
    /// The wrench-space inset ([`super::wrench_view`]; off by default).
    pub wrench_space: bool,
}

impl Layers {
    /// Every layer off: the hand's links and joints only.
    pub const NONE: Layers = Layers {
        normals: false,
        forces: false,
        cones: false,
        kinematic_ellipsoid: false,
        force_ellipsoid: false,
        frames: false,
        ghost: false,
        object: false,
        wrench_space: false,
    };
}

impl Default for Layers {
    /// Everything except the link frames and the wrench-space inset (on demand).
    fn default() -> Self {
        Layers {
            normals: true,
            forces: true,
            cones: true,
            kinematic_ellipsoid: true,
            force_ellipsoid: true,
            frames: false,
            ghost: true,
            object: true,
            wrench_space: false,
        }
    }
}

/// Results of an analysis that the view draws (taken from the report by the caller).
#[derive(Debug, Clone, Default)]
pub struct AnalysisDrawing {
    /// Contact force vector `lambda` (nl; the three force components of every contact
    /// first), e.g. the best internal forces.
    pub lambda: Option<Vec<Real>>,
    /// Friction coefficient of the cones (half-angle `atan(mu)`).
    pub mu: Option<Real>,
    /// Kinematic manipulability ellipsoid (object translations per unit synergy motion).
    pub kinematic: Option<EllipsoidAxes>,
    /// Force manipulability ellipsoid (object forces per unit synergy force).
    pub force: Option<EllipsoidAxes>,
    /// The reference posture of a synergy preview (drawn as a ghost hand).
    pub ghost_q: Option<Vec<Real>>,
}

/// Display lengths, relative to [`hand_extent`].
const NORMAL_LENGTH: f64 = 0.14;
const FORCE_LENGTH: f64 = 0.3;
const CONE_HEIGHT: f64 = 0.14;
const ELLIPSOID_SIZE: f64 = 0.3;

/// The whole scene: the hand ([`hand_geometry`]), its object's mesh, and the analysis
/// layers of `a` that `layers` turns on: contact normals (arrows into the object),
/// contact forces (arrows along `lambda`'s force components, the largest drawn
/// `0.3 * extent` long), friction cones (apex at the contact, opening along the inward
/// normal, half-angle `atan(mu)`), the two manipulability ellipsoids at the object
/// centre (largest semi-axis drawn `0.3 * extent` long), link frames and the ghost hand.
pub fn scene_geometry(g: &Grasp, a: &AnalysisDrawing, layers: &Layers) -> Geometry {
    let mut geo = hand_geometry(g);
    let scale = link_scale(g);
    let extent = hand_extent(g);
    if layers.object {
        if let Some(solid) = &g.solid {
            geo.mesh = Some(surface_mesh(solid, 48));
        }
    }
    for (c, n) in g.contacts.iter().zip(&g.normals) {
        let Some(n) = n else { continue };
        if layers.normals {
            geo.arrows.push(Arrow {
                tail: c.point,
                head: c.point + NORMAL_LENGTH * extent * n,
                radius: 0.07 * scale,
                role: Role::Normal,
            });
        }
        if layers.cones {
            if let Some(mu) = a.mu.filter(|m| m.is_finite() && *m > 0.0) {
                geo.cones.push(Cone {
                    apex: c.point,
                    axis: *n,
                    height: CONE_HEIGHT * extent,
                    half_angle: mu.atan(),
                    role: Role::FrictionCone,
                });
            }
        }
    }
    if layers.forces {
        if let Some(lambda) = &a.lambda {
            let forces: Vec<Vec3> = (0..g.contacts.len())
                .filter(|i| 3 * i + 2 < lambda.len())
                .map(|i| Vec3::new(lambda[3 * i], lambda[3 * i + 1], lambda[3 * i + 2]))
                .collect();
            let largest = forces.iter().map(|f| f.norm()).fold(0.0, f64::max);
            if largest.is_finite() && largest > 0.0 {
                let per_unit = FORCE_LENGTH * extent / largest;
                for (c, f) in g.contacts.iter().zip(&forces) {
                    if f.norm() > 1e-9 * largest {
                        geo.arrows.push(Arrow {
                            tail: c.point,
                            head: c.point + per_unit * f,
                            radius: 0.13 * scale,
                            role: Role::Force,
                        });
                    }
                }
            }
        }
    }
    let target = ELLIPSOID_SIZE * extent;
    if layers.kinematic_ellipsoid {
        if let Some(k) = &a.kinematic {
            geo.ellipsoids.push(display_ellipsoid(g.center, k, target, Role::KinematicEllipsoid));
        }
    }
    if layers.force_ellipsoid {
        if let Some(f) = &a.force {
            geo.ellipsoids.push(display_ellipsoid(g.center, f, target, Role::ForceEllipsoid));
        }
    }
    if layers.frames {
        geo.segments.extend(frame_axes(&g.pose, 6.0 * scale, 0.09 * scale));
        for frames in &g.kin.frames {
            for f in frames {
                geo.segments.extend(frame_axes(f, 3.0 * scale, 0.06 * scale));
            }
        }
    }
    if layers.ghost {
        if let Some(q) = &a.ghost_q {
            if q.len() == g.kin.q.len() && q.iter().zip(&g.kin.q).any(|(a, b)| (a - b).abs() > 1e-9) {
                if let Some(ghost) = ghost_geometry(g, q) {
                    geo.extend(ghost);
                }
            }
        }
    }
    geo
}

/// The three axes of a frame as segments of `length` (x, y, z roles).
pub fn frame_axes(frame: &Mat4, length: f64, radius: f64) -> [Segment; 3] {
    let o = translation(frame);
    let r = rotation(frame);
    let axis = |k: usize, role: Role| Segment { a: o, b: o + length * r.column(k), radius, role, link: None };
    [axis(0, Role::FrameX), axis(1, Role::FrameY), axis(2, Role::FrameZ)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::viz::test_scenes::{grasp, TIPS5};

    fn rot(a: f64, b: f64, c: f64) -> Mat3 {
        crate::math::rotation_from_euler_deg([a, b, c])
    }

    fn mat(rows: usize, cols: usize, f: impl Fn(usize, usize) -> f64) -> Mat {
        Mat::from_fn(rows, cols, f)
    }

    #[test]
    fn ellipsoid_of_a_diagonal_map_has_its_entries_as_semi_axes() {
        // 6 x 3: translation rows diag(2, 3, 1), rotation rows anything (ignored).
        let t = mat(6, 3, |i, j| {
            if i < 3 && i == j {
                [2.0, 3.0, 1.0][i]
            } else if i >= 3 {
                7.0
            } else {
                0.0
            }
        });
        let e = ellipsoid_axes(&t, &[]).unwrap();
        assert!((e.semi_axes[0] - 3.0).abs() < 1e-12 && (e.semi_axes[1] - 2.0).abs() < 1e-12);
        assert!((e.semi_axes[2] - 1.0).abs() < 1e-12);
        assert!((e.directions.column(0).dot(&Vec3::y())).abs() > 1.0 - 1e-12, "largest along y");
        assert!((e.directions.column(2).dot(&Vec3::z())).abs() > 1.0 - 1e-12);
        assert!((e.directions.determinant() - 1.0).abs() < 1e-9, "right-handed");
    }

    #[test]
    fn ellipsoid_is_the_image_of_the_unit_sphere() {
        // T = R diag(5, 2, 0.5) Q with Q orthogonal in the input space: the image of the
        // unit sphere has semi-axes 5, 2, 0.5 along R's columns, whatever Q.
        let r = rot(20.0, -35.0, 70.0);
        let q = rot(-10.0, 50.0, 5.0);
        let t3 = r * Mat3::from_diagonal(&Vec3::new(5.0, 2.0, 0.5)) * q;
        let t = mat(6, 3, |i, j| if i < 3 { t3[(i, j)] } else { 0.0 });
        let e = ellipsoid_axes(&t, &[true, true, true]).unwrap();
        for (k, want) in [5.0, 2.0, 0.5].iter().enumerate() {
            assert!((e.semi_axes[k] - want).abs() < 1e-9, "semi-axis {k}: {:?}", e.semi_axes);
            assert!(e.directions.column(k).dot(&r.column(k)).abs() > 1.0 - 1e-9, "direction {k}");
        }
        // Every image point T xi of a unit xi lies on the ellipsoid: sum (x . d_k / a_k)^2 = 1.
        for xi in [Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.6, -0.8, 0.0), Vec3::new(1.0, 2.0, -2.0) / 3.0] {
            let p = t3 * xi;
            let s: f64 = (0..3).map(|k| (p.dot(&e.directions.column(k)) / e.semi_axes[k]).powi(2)).sum();
            assert!((s - 1.0).abs() < 1e-9, "T xi on the surface: {s}");
        }
    }

    #[test]
    fn ellipsoid_uses_the_kept_columns_and_matches_the_singular_values() {
        // 3 x 5 block: semi-axes are the singular values of T (T T' = U S^2 U').
        let t = mat(6, 5, |i, j| ((i * 5 + j) as f64 * 0.37).sin() * if i < 3 { 1.0 } else { 0.0 });
        let e = ellipsoid_axes(&t, &[]).unwrap();
        let sv = crate::math::singular_values(&t.rows(0, 3).into_owned()).unwrap();
        for k in 0..3 {
            assert!((e.semi_axes[k] - sv[k]).abs() < 1e-9, "{:?} vs {:?}", e.semi_axes, sv);
        }
        // Skipping columns (e.g. infinite force ratios) changes the shape; skipping all is None.
        let keep = [true, false, true, false, false];
        let kept = mat(3, 2, |i, j| t[(i, [0, 2][j])]);
        let e2 = ellipsoid_axes(&t, &keep).unwrap();
        let sv2 = crate::math::singular_values(&kept).unwrap();
        assert!((e2.semi_axes[0] - sv2[0]).abs() < 1e-9 && (e2.semi_axes[1] - sv2[1]).abs() < 1e-9);
        assert!(e2.semi_axes[2].abs() < 1e-7, "two columns span a flat ellipse");
        assert!(ellipsoid_axes(&t, &[false; 5]).is_none());
        assert!(ellipsoid_axes(&Mat::zeros(6, 3), &[]).is_none());
        assert!(ellipsoid_axes(&Mat::zeros(2, 3), &[]).is_none());
        // One column: a segment of half-length |t|.
        let one = mat(6, 1, |i, _| [3.0, 4.0, 0.0, 1.0, 1.0, 1.0][i]);
        let e1 = ellipsoid_axes(&one, &[]).unwrap();
        assert!((e1.semi_axes[0] - 5.0).abs() < 1e-12 && e1.semi_axes[1].abs() < 1e-7);
    }

    #[test]
    fn display_ellipsoid_keeps_the_shape_and_the_true_numbers() {
        let axes = EllipsoidAxes { directions: Mat3::identity(), semi_axes: [10.0, 5.0, 0.0] };
        let e = display_ellipsoid(Vec3::new(1.0, 2.0, 3.0), &axes, 40.0, Role::KinematicEllipsoid);
        assert_eq!(e.semi_axes, [10.0, 5.0, 0.0]);
        assert!((e.scale - 4.0).abs() < 1e-12);
        assert!((e.radii[0] - 40.0).abs() < 1e-12 && (e.radii[1] - 20.0).abs() < 1e-12);
        assert!((e.radii[2] - 0.8).abs() < 1e-12, "a flat axis is drawn at 2 %");
    }

    #[test]
    fn scene_geometry_draws_every_layer_asked_for() {
        let g = grasp(TIPS5);
        let lambda: Vec<f64> = (0..g.nl()).map(|i| if i % 3 == 2 { 2.0 } else { 0.5 }).collect();
        let k = EllipsoidAxes { directions: Mat3::identity(), semi_axes: [3.0, 2.0, 1.0] };
        let a = AnalysisDrawing {
            lambda: Some(lambda),
            mu: Some(0.5),
            kinematic: Some(k.clone()),
            force: Some(k),
            ghost_q: Some(vec![0.0; 20]),
        };
        let all = Layers { frames: true, ..Layers::default() };
        let geo = scene_geometry(&g, &a, &all);
        let count = |role| geo.arrows.iter().filter(|x| x.role == role).count();
        assert_eq!(count(Role::Normal), 5);
        assert_eq!(count(Role::Force), 5);
        assert_eq!(geo.cones.len(), 5);
        assert!(geo.cones.iter().all(|c| (c.half_angle - 0.5f64.atan()).abs() < 1e-12));
        assert_eq!(geo.ellipsoids.len(), 2);
        assert!(geo.ellipsoids.iter().all(|e| (e.center - g.center).norm() < 1e-12));
        let frames = 1 + g.kin.frames.iter().map(|f| f.len()).sum::<usize>();
        assert_eq!(geo.segments.iter().filter(|s| s.role == Role::FrameX).count(), frames);
        assert!(geo.segments.iter().any(|s| s.role == Role::Ghost), "the ghost hand");
        assert!(geo.mesh.is_none(), "no solid object");
        // Force arrows start at the contacts; the largest is 0.3 extent long.
        let longest =
            geo.arrows.iter().filter(|x| x.role == Role::Force).map(|x| (x.head - x.tail).norm()).fold(0.0, f64::max);
        assert!((longest - 0.3 * hand_extent(&g)).abs() < 1e-9);
        // Cones open into the object: the base centre is on the inward normal's side.
        for (c, n) in geo.cones.iter().zip(&g.normals) {
            assert!((c.axis - n.unwrap()).norm() < 1e-12);
        }

        let bare = scene_geometry(&g, &a, &Layers::NONE);
        assert!(bare.arrows.is_empty() && bare.cones.is_empty() && bare.ellipsoids.is_empty());
        assert_eq!(bare.segments.len(), hand_geometry(&g).segments.len());
        assert_eq!(
            bare.roles(),
            vec![Role::Link, Role::Joint, Role::Fingertip, Role::Contact],
            "legend roles in drawing order"
        );
        // No ghost when the reference posture is the current one.
        let same = AnalysisDrawing { ghost_q: Some(g.kin.q.clone()), ..AnalysisDrawing::default() };
        assert!(!scene_geometry(&g, &same, &Layers::default()).segments.iter().any(|s| s.role == Role::Ghost));
    }

    #[test]
    fn a_solid_object_is_meshed() {
        let g = grasp(
            r#"{"version":1,"hand":{"model":"paradigmatic"},"contacts":[{"finger":1,"tip":true},{"finger":2,"tip":true}],
               "object":{"shape":"sphere","center":[0,60,-30],"size":30}}"#,
        );
        let geo = scene_geometry(&g, &AnalysisDrawing::default(), &Layers::default());
        let mesh = geo.mesh.as_ref().expect("the sphere's mesh");
        assert!(mesh.triangles.len() > 100);
        assert!(mesh.positions.iter().all(|p| ((p - Vec3::new(0.0, 60.0, -30.0)).norm() - 30.0).abs() < 1e-9));
        assert!(geo.roles().contains(&Role::Object));
        assert!(geo.cones.is_empty(), "no cones without mu");
    }
}
