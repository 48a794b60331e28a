//! The planner: set up once, then one pregrasp per step.

use super::pregrasp::uniform_rotation;
use super::{
    apply_offset, evaluate_offset, finger_centre, grasp_point, hand_defaults_with, hand_to_json, Candidate,
    CandidateContact, OffsetMode, Orientations, Plan, PlannerClosing, PlannerOptions, PregraspTarget,
};
use crate::analysis::quality::{quality_indices, Better, QualityIndices};
use crate::analysis::wrench_space::{epsilon_l1, WrenchContact};
use crate::error::{Error, Result};
use crate::grasp::{resolve_hand, Grasp};
use crate::kinematics::HandModel;
use crate::limits;
use crate::math::{rot_x, rot_y, rot_z, Mat, Mat4, Real, Vec3};
use crate::rng::Rng;
use crate::scene::{ContactSpec, HandSpec, ObjectSpec, Scene, Solid, SynergySpec};
use crate::synthesis::close::{close_hand, close_hand_synergies, Closure};
use std::f64::consts::PI;

/// The planner: set up once, then [`Planner::step`] evaluates one pregrasp at a time (so
/// a page can run it in chunks, show progress and stop), or [`Planner::run`] does all.
#[derive(Debug, Clone)]
pub struct Planner {
    scene: Scene,
    opts: PlannerOptions,
    model: HandModel,
    hand: HandSpec,
    solid: Solid,
    active: Vec<bool>,
    q_init: Vec<Real>,
    distance: Real,
    cloud_distance: Real,
    offset: Vec3,
    offset_mode: OffsetMode,
    /// Where every pregrasp puts the object's centre (wrist frame).
    target: Vec3,
    defaults_source: String,
    synergies: Option<Mat>,
    mu: Real,
    torque_scale: Real,
    rng: Rng,
    total: usize,
    candidates: Vec<Candidate>,
    warnings: Vec<String>,
}

impl Planner {
    /// Sets up a planner for the hand and the solid object of `scene` (its `pose` and
    /// `contacts` are ignored; its `q` is the initial posture unless the hand default or
    /// [`PlannerOptions::q_init`] says otherwise; its friction `mu` is used for force
    /// closure). Errors name the field: the object must be a solid.
    pub fn new(scene: &Scene, opts: PlannerOptions) -> Result<Planner> {
        let solid = match &scene.object {
            ObjectSpec::Solid(s) => s.clone(),
            _ => {
                return Err(Error::field(
                    "object",
                    "the planner needs a solid object ({\"shape\": sphere|cube|cylinder, \"center\", \"size\"} or {\"shape\": \"mesh\", \"file\"})",
                ))
            }
        };
        let base_model = resolve_hand(&scene.hand)?;
        let nq = base_model.nq();
        opts.validate(nq, &solid)?;
        let defaults = hand_defaults_with(&base_model, scene.q.as_deref(), opts.centering)?;
        let q_init = opts.q_init.clone().unwrap_or(defaults.q_init);
        let centering = defaults.centering;
        let active = match &opts.active {
            Some(a) => a.clone(),
            None => defaults.active,
        };
        let at_grasp_point = defaults.target == PregraspTarget::GraspPoint;
        let defaults_source = defaults.source;
        let distance = opts.distance.unwrap_or(defaults.distance);
        let mut cloud_distance = solid.radius() + distance;
        let mut warnings = vec![];
        let offset_mode = opts.offset.unwrap_or(defaults.offset);
        let (offset, model, hand) = match offset_mode {
            OffsetMode::Toolbox => {
                let o = evaluate_offset(&base_model);
                if o.norm() == 0.0 {
                    (o, base_model.clone(), scene.hand.clone())
                } else {
                    let mut m = apply_offset(&base_model, &o);
                    let keep = limits::MAX_NAME_LEN.saturating_sub(20);
                    m.name = format!("{} (pregrasp offset)", base_model.name.chars().take(keep).collect::<String>());
                    let spec = HandSpec::Custom(hand_to_json(&m));
                    (o, m, spec)
                }
            }
            OffsetMode::None => (Vec3::zeros(), base_model.clone(), scene.hand.clone()),
        };
        let synergies = match &opts.closing {
            PlannerClosing::Joints => None,
            PlannerClosing::Synergies(dz) => {
                let mut bare = scene.clone();
                bare.contacts.clear();
                bare.dzr = None;
                let s = Grasp::from_scene(&bare)?.s;
                if dz.len() != s.ncols() {
                    return Err(Error::field(
                        "closing",
                        format!("expected {} synergy steps (one per synergy), got {}", s.ncols(), dz.len()),
                    ));
                }
                Some(s)
            }
        };
        let mut base = scene.clone();
        if matches!(base.synergies, SynergySpec::Santello) && matches!(hand, HandSpec::Custom(_)) {
            let (_, s) = crate::hands::santello()?;
            base.synergies = SynergySpec::Matrix(s);
            warnings.push(
                "the exported scenes carry the Santello matrix explicitly (the offset hand is a custom hand), so their synergy reference posture is the candidate's q".into(),
            );
        }
        let target = if at_grasp_point {
            let target = grasp_point(&model, &q_init, &solid, distance)?;
            cloud_distance = target.norm();
            target
        } else {
            let lateral =
                if centering { finger_centre(&model, &q_init, &active, opts.close.step)? } else { Vec3::zeros() };
            lateral - Vec3::new(0.0, 0.0, cloud_distance)
        };
        let mu = opts.mu.unwrap_or(scene.friction.mu);
        let torque_scale = opts.wrench.torque_scale.unwrap_or_else(|| solid.radius());
        let total = opts.poses.as_ref().map(|p| p.len()).unwrap_or(opts.pregrasps);
        Ok(Planner {
            scene: base,
            rng: Rng::new(opts.seed),
            opts,
            model,
            hand,
            solid,
            active,
            q_init,
            distance,
            cloud_distance,
            offset,
            offset_mode,
            target,
            defaults_source,
            synergies,
            mu,
            torque_scale,
            total,
            candidates: Vec::with_capacity(total),
            warnings,
        })
    }

    /// `(done, total)` pregrasps.
    pub fn progress(&self) -> (usize, usize) {
        (self.candidates.len(), self.total)
    }

    /// Whether every pregrasp has been evaluated.
    pub fn is_done(&self) -> bool {
        self.candidates.len() >= self.total
    }

    /// The candidates evaluated so far, in generation order.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }

    /// The hand that is closed (the model with the pregrasp offset applied).
    pub fn model(&self) -> &HandModel {
        &self.model
    }

    /// The next pregrasp's wrist pose (consumes three random numbers).
    fn next_pose(&mut self) -> Mat4 {
        let i = self.candidates.len();
        if let Some(p) = self.opts.poses.as_ref().and_then(|p| p.get(i)) {
            return *p;
        }
        let (u1, u2, u3) = (self.rng.next_f64(), self.rng.next_f64(), self.rng.next_f64());
        let r = match self.opts.orientations {
            Orientations::ToolboxEuler => rot_x(2.0 * PI * u1) * rot_y(2.0 * PI * u2) * rot_z(2.0 * PI * u3),
            Orientations::Uniform => uniform_rotation(u1, u2, u3),
        };
        crate::math::homogeneous(&r, &(self.solid.center - r * self.target))
    }

    /// Evaluates the next pregrasp; `None` when all are done.
    pub fn step(&mut self) -> Result<Option<&Candidate>> {
        if self.is_done() {
            return Ok(None);
        }
        let pose = self.next_pose();
        let c = self.evaluate(self.candidates.len(), &pose)?;
        self.candidates.push(c);
        Ok(self.candidates.last())
    }

    /// Evaluates every remaining pregrasp.
    pub fn run(&mut self) -> Result<()> {
        while self.step()?.is_some() {}
        Ok(())
    }

    /// Closes the hand with the wrist at `pose` and scores the grasp (does not record it).
    pub fn evaluate(&self, pregrasp: usize, pose: &Mat4) -> Result<Candidate> {
        let closure: Closure = match (&self.opts.closing, &self.synergies) {
            (PlannerClosing::Synergies(dz), Some(s)) => {
                close_hand_synergies(&self.model, pose, &self.q_init, &self.solid, s, dz, &self.opts.close)?
            }
            _ => close_hand(&self.model, pose, &self.q_init, &self.solid, &self.active, &self.opts.close)?,
        };
        let scene = self.scene_of(pose, &closure.q, closure.contact_specs());
        let g = Grasp::from_scene(&scene)?;
        let quality = if g.nc() == 0 {
            QualityIndices {
                warnings: vec!["no contact: the hand closed without touching the object".into()],
                ..Default::default()
            }
        } else {
            quality_indices(&g.g, &g.j, &self.opts.analysis)
        };
        // The grasp drops a repeated contact: each kept one takes its name from the found
        // contact at its point (the same link frame and point make both), not by position.
        let found_at =
            |p: &Vec3| closure.contacts.iter().min_by(|a, b| (a.point - p).norm().total_cmp(&(b.point - p).norm()));
        let contacts: Vec<CandidateContact> = g
            .contacts
            .iter()
            .zip(&g.normals)
            .map(|(c, n)| CandidateContact {
                finger: c.finger,
                link: c.link,
                alpha: c.alpha,
                point: c.point,
                normal: n.unwrap_or_else(|| self.solid.inward_normal(&c.point)),
                named: if c.link_name.is_some() { found_at(&c.point).and_then(|f| f.named.clone()) } else { None },
                palm: c.palm,
            })
            .collect();
        let (force_closure, epsilon) = if contacts.len() >= 2 {
            let wc: Vec<WrenchContact> =
                contacts.iter().map(|c| WrenchContact { point: c.point, normal: c.normal }).collect();
            let mut wo = self.opts.wrench.clone();
            wo.torque_scale = Some(self.torque_scale);
            let (fc, eps, _) = epsilon_l1(&wc, &self.solid.center, self.mu, Some(self.solid.radius()), &wo)?;
            (fc, eps)
        } else {
            (false, 0.0)
        };
        Ok(Candidate {
            pregrasp,
            pose: *pose,
            q: closure.q.clone(),
            fingers_in_contact: closure.fingers_in_contact(),
            contacts,
            quality,
            force_closure,
            epsilon,
            sweeps: closure.sweeps,
        })
    }

    /// The scene of a closed grasp: the input scene with the planned hand, `pose`, `q`,
    /// the contacts and the solid.
    fn scene_of(&self, pose: &Mat4, q: &[Real], contacts: Vec<ContactSpec>) -> Scene {
        let mut s = self.scene.clone();
        s.hand = self.hand.clone();
        s.pose = *pose;
        s.q = Some(q.to_vec());
        s.contacts = contacts;
        s.object = ObjectSpec::Solid(self.solid.clone());
        s
    }

    /// The scene of a candidate (format v1, analysable with [`crate::analyze`]).
    pub fn candidate_scene(&self, c: &Candidate) -> Scene {
        let contacts = c
            .contacts
            .iter()
            .map(|k| ContactSpec {
                finger: k.finger,
                place: match &k.named {
                    Some((link, point)) => crate::scene::ContactPlace::Named { link: link.clone(), point: *point },
                    None => crate::scene::ContactPlace::Link { link: k.link, alpha: k.alpha },
                },
                kind: crate::scene::ContactType::HardFinger,
            })
            .collect();
        self.scene_of(&c.pose, &c.q, contacts)
    }

    /// The candidates evaluated so far, ranked best first (see the module docs).
    pub fn ranked(&self) -> Vec<Candidate> {
        let q = self.opts.quality;
        let fcf = self.opts.force_closure_first;
        let mut v = self.candidates.clone();
        v.sort_by(|a, b| {
            a.tier(q, fcf)
                .cmp(&b.tier(q, fcf))
                .then_with(|| {
                    let (x, y) = (a.quality.get(q).unwrap_or(0.0), b.quality.get(q).unwrap_or(0.0));
                    match q.better() {
                        Better::Larger => y.total_cmp(&x),
                        Better::Smaller => x.total_cmp(&y),
                    }
                })
                .then_with(|| a.pregrasp.cmp(&b.pregrasp))
        });
        v
    }

    /// The result so far (ranked candidates and the settings used).
    pub fn result(&self) -> Plan {
        let candidates = self.ranked();
        let best = candidates.first().filter(|c| c.quality.get(self.opts.quality).is_some()).map(|_| 0);
        let best_scene = best.and_then(|i| candidates.get(i)).map(|c| self.candidate_scene(c));
        Plan {
            candidates,
            best,
            best_scene,
            quality: self.opts.quality,
            seed: self.opts.seed,
            pregrasps: self.total,
            distance: self.distance,
            cloud_distance: self.cloud_distance,
            offset: self.offset,
            offset_mode: self.offset_mode,
            active: self.active.clone(),
            q_init: self.q_init.clone(),
            defaults_source: self.defaults_source.clone(),
            mu: self.mu,
            torque_scale: self.torque_scale,
            torque_scale_source: if self.opts.wrench.torque_scale.is_some() { "option" } else { "object_radius" },
            cone_edges: self.opts.wrench.cone_edges,
            force_closure_first: self.opts.force_closure_first,
            hand: self.hand.clone(),
            warnings: self.warnings.clone(),
        }
    }
}
