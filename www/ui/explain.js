// What every number on the page means, in one place: each quantity of the analysis panel
// and each matrix of the inspector has a key here, and the element that shows it carries
// data-explain="<key>", the explanation as its title, and aria-describedby pointing at a
// hidden paragraph with the same text (installExplanations). Each text says what the
// quantity is, its unit, whether larger or smaller is better where that applies, and
// where the paper (SynGrasp 2.2, Malvezzi et al.) defines it.

export const EXPLAIN = {
  // Counts.
  hand: 'The hand of the scene: a built-in model (paradigmatic, 3-fingered, modular, DLR-HIT II, ...) or a hand file’s name. Section II-B (hand modelling).',
  nq: 'nq, the number of joints of the hand (joint variables q, in rad). Section II-B of the paper (hand modelling).',
  nz: 'nz, the number of synergies (columns of S): the hand’s inputs, q = q_ref + S z. Section II-B.',
  nc: 'nc, the number of contact points between the hand and the object. Section II-C (grasp definition).',
  nl: 'nl, the number of constrained contact components: 3 per hard-finger, 4 per soft-finger, 6 per complete contact; the length of λ. Section II-C.',

  // Quality indices (Section II-D, the paragraph on grasp quality measures).
  'quality.mev':
    'Manipulability ellipsoid volume (MEV): the product of the singular values of Ho = G⁺J (SGmanipEllisoidVolume), in the units of object velocity per joint velocity (mm/rad, rad/rad). Larger is better. Section II-D, grasp quality.',
  'quality.gii':
    'Grasp isotropy index (GII): σmin(G) / σmax(G), without unit, between 0 and 1. Larger is better: the contact forces contribute evenly to the object wrench. Section II-D, grasp quality (SGgraspIsotropyIndex).',
  'quality.msvg':
    'Minimum singular value of the grasp matrix G (MSVG), in the units of G (1 for forces, mm for torques). Larger is better: the grasp is farther from a singular configuration. Section II-D, grasp quality (SGminSVG).',
  'quality.dtsc':
    'Distance from singular configurations (DTSC): the smallest singular value of Ho = G⁺J (object velocity per joint velocity). Larger is better: the fingers are far from singular postures. Section II-D, grasp quality (SGdistSingularConfiguration).',
  'quality.uot':
    'Uniformity of transformation (UOT): σmax(Ho) / σmin(Ho) with Ho = G⁺J, without unit, at least 1. Smaller is better (1: every joint velocity moves the object equally). Section II-D, grasp quality (SGunifTransf).',

  // Wrench space.
  force_closure:
    'Force closure: whether the contact forces, inside their friction cones, can resist any object wrench, i.e. the origin is strictly inside the grasp wrench space. Yes is better. Ferrari–Canny wrench-space analysis (an extension of the paper’s quality measures, Section II-D).',
  epsilon_l1:
    'ε (L1), the Ferrari–Canny quality: the radius of the largest ball around the origin inside the convex hull of the contact wrenches (sum of normal forces bounded by 1), in N (torques divided by the torque scale in mm). Larger is better; 0 without force closure.',
  epsilon_linf:
    'ε (L∞), the Ferrari–Canny quality with each normal force bounded by 1 (Minkowski sum of the contact wrench sets), in N; shown as a range when only bounds are known. Larger is better; 0 without force closure.',
  epsilon_linf_exact:
    'Exact ε (L∞): without it, beyond two contacts ε (L∞) is shown as a range (from ε (L1) to a support-function bound); ticked, every analysis also finds it exactly, by an expanding polytope inside the Minkowski sum of the contact wrench sets, run until it reaches the sum’s nearest facet (as syngrasp analyze --exact-linf; about doubles the analysis time at five contacts).',
  wrench_volume:
    'The volume of the L1 grasp wrench space: the 6-D volume of the convex hull of the contact wrenches, in N⁶ (torques divided by the torque scale count as N). Larger is better.',
  wrench_cones:
    'The friction cones used for the wrench space: friction coefficient μ (no unit), the number of edges of each linearised cone, and the torque scale (mm) that makes torques comparable with forces.',

  // Subspaces.
  dim_E:
    'dim E: the number of independent internal forces, contact forces λ with G λ = 0 that the hand can produce (columns of E, a basis of R(N(G)) ∩ R([J, G′])), a count. Larger gives more freedom to squeeze the object. Section II-D (SGgraspAnalysis).',
  dim_Es:
    'dim Es: the number of internal forces the synergies can control, dim R(P) with Δλ = P Δz_r, a count. Larger is better (more controllable squeezing). Section II-D, eq. (9).',
  rigid_body_motions:
    'The number of independent rigid-body motions: object displacements the synergies can produce without changing the contact forces (Δz_r in N(P), Δu = V Δz_r), a count. Section II-D (SGrbMotions).',

  // Friction check.
  friction_check:
    'Friction check: whether the best internal forces keep every contact force inside its friction cone and within the normal-force bounds (SGcheckFriction). Yes is better. Section II-D, the force-closure cost SGVcost.',
  contact_forces_cost:
    'The cost SGVcost of the best internal forces: how close the contact forces are to the friction-cone boundaries, without unit. Smaller is better. Section II-D (SGVcost).',
  joint_effort:
    'The joint effort |J′λ| of the best contact forces: the norm of the joint torques needed to apply them, in N·mm. Smaller is better. Section II-D (SGCFtau).',
  contact_force:
    'One contact’s force in the best internal-force solution: its magnitude and normal component in N, its angle from the normal against the friction cone’s half-angle atan μ, and whether it lies inside the cone (SGcheckAngle).',

  // Ellipsoids.
  kinematic_ellipsoid:
    'Semi-axes of the kinematic manipulability ellipsoid: the object translations (mm) reached by unit synergy motions, the singular values along its principal directions. Larger is better. Section II-D, eq. (12) (SGkinManipulability).',
  force_ellipsoid:
    'Semi-axes of the force manipulability ellipsoid: the object forces (N) produced by unit synergy forces, along its principal directions. Larger is better. Section II-D, eq. (12) and the force version (SGforceManipulability).',

  // Stiffness.
  grasp_stiffness:
    'Grasp stiffness K (6 × 6): the object wrench change per object displacement, Δw = K Δu, in N/mm for forces per translation and N·mm/rad for torques per rotation. Larger entries mean a stiffer grasp. Section II-D, eqs. (10)–(11).',

  // Plots (sweep, singular values, planner scatter).
  sweep_value:
    'The swept value: the synergy activation z_k (no unit, q = q_ref + S z) or the joint angle q_i (rad), at n evenly spaced points of its slider’s range, every other input kept. Each point is the posture analysed on its own.',
  sweep_current:
    'The slider’s current value (the posture the report describes). Click a point of the sweep to move the slider there.',
  singular_values_G:
    'Singular values of the grasp matrix G (6 × nl), descending: how strongly the contact forces λ reach each object-wrench direction (N per N, mm for torques). The smallest is MSVG and σmin/σmax is GII; a zero means a wrench the contacts cannot resist. Section II-D, grasp quality.',
  singular_values_J:
    'Singular values of the hand Jacobian J (nl × nq), descending: contact velocity (mm/s) per joint velocity (rad/s) along each principal direction. A zero means a contact direction the joints cannot move (a singular posture). Section II-C (SGjacobianMatrix).',
  planner_candidate:
    'One grasp of the planner: the quality index it was ranked by against its L1 epsilon (N); filled when force closure. Click to load it.',

  // Inspector matrices.
  'matrix.G':
    'Grasp matrix G (6 × nl): the object wrench w = G λ (force in N, then torque in N·mm) produced by the contact forces λ. Section II-C (SGgraspMatrix), used in eq. (1).',
  'matrix.J':
    'Hand Jacobian J (nl × nq): the velocities of the constrained contact components (mm/s) from the joint velocities (rad/s). Section II-C (SGjacobianMatrix), eq. (1).',
  'matrix.E':
    'Internal forces E (nl × dim E), orthonormal columns: a basis of the contact forces with G λ = 0 that the hand can produce, R(N(G)) ∩ R([J, G′]), in N. Section II-D (SGgraspAnalysis).',
  'matrix.Es':
    'Controllable internal forces Es (nl × dim Es): a basis of R(P), the internal forces the synergy references can change, in N. Section II-D, eq. (9).',
  'matrix.K':
    'Grasp stiffness K (6 × 6): Δw = K Δu, in N/mm and N·mm/rad, from the contact, joint and synergy compliances. Section II-D, eqs. (10)–(11).',
  'matrix.P':
    'P (nl × nz): the contact-force change per synergy reference change, Δλ = P Δz_r, in N per unit synergy. Section II-D, eq. (8) (SGquasistaticMaps).',
  'matrix.V':
    'V (6 × nz): the object displacement per synergy reference change, Δu = V Δz_r, in mm and rad per unit synergy. Section II-D, eq. (5) (SGquasistaticMaps).',
  'matrix.Q':
    'Q (nq × nz): the joint displacement per synergy reference change, Δq = Q Δz_r, in rad per unit synergy. Section II-D, eq. (6) (SGquasistaticMaps).',
  'matrix.Y':
    'Y (nz × nz): the actual synergy change per reference change, Δz = Y Δz_r, without unit (the identity for a rigid actuation). Section II-D, eq. (7).',
  'matrix.S':
    'Synergy matrix S (nq × nz): each column is a coordinated joint motion, q = q_ref + S z, in rad per unit synergy. Section II-B (SGdefineSynergies).',
  'matrix.H':
    'Selection matrix H (nl × 6nc): picks the constrained components of each contact (hard finger 3, soft finger 4, complete 6), zeros and ones. Section II-C (SGselectionMatrix).',
  'matrix.Urb':
    'Rigid-body motions Urb (6 × ·): a basis of the object displacements (mm, rad) the synergies produce without changing the contact forces. Section II-D (SGrbMotions, Gamma.urb).',
};

/** The explanation of `key` (throws for an unknown key: every explained element has a text). */
export function explanation(key) {
  const t = EXPLAIN[key];
  if (!t) throw new Error(`no explanation for ${key}`);
  return t;
}

/** The id of the hidden paragraph holding `key`'s explanation. */
export const explainId = (key) => `explain-${key.replace(/[^A-Za-z0-9_-]/g, '-')}`;

/** Props for h(): data-explain, title and aria-describedby of `key`. */
export function explainProps(key) {
  return { 'data-explain': key, title: explanation(key), 'aria-describedby': explainId(key) };
}

/** Sets data-explain, title and aria-describedby of `key` on `el`; returns el. */
export function explain(el, key) {
  if (!el) return el;
  el.dataset.explain = key;
  el.title = explanation(key);
  el.setAttribute('aria-describedby', explainId(key));
  return el;
}

/** The explanation key of a shown value's data-key (analysis panel), or null. */
export function explainKeyOf(dataKey) {
  const [head, second] = dataKey.split('.');
  if (head === 'quality' || head === 'quality_JS') return `quality.${second}`;
  const direct = {
    'wrench.force_closure': 'force_closure',
    'wrench.epsilon': 'epsilon_l1',
    'wrench.epsilon_linf': 'epsilon_linf',
    'wrench.epsilon_linf_range': 'epsilon_linf',
    'wrench.epsilon_linf_exact': 'epsilon_linf_exact',
    'wrench.cones': 'wrench_cones',
    'wrench.volume': 'wrench_volume',
    internal_forces: 'dim_E',
    controllable_internal_forces: 'dim_Es',
    rigid_body_motions: 'rigid_body_motions',
    'contact_forces.feasible': 'friction_check',
    'contact_forces.cost': 'contact_forces_cost',
    'contact_forces.joint_effort': 'joint_effort',
  }[dataKey];
  if (direct) return direct;
  if (head === 'contact_forces') return 'contact_force';
  if (head === 'KinematicEllipsoid') return 'kinematic_ellipsoid';
  if (head === 'ForceEllipsoid') return 'force_ellipsoid';
  if (head === 'grasp_stiffness') return 'grasp_stiffness';
  return null;
}

/** Adds the hidden paragraphs that aria-describedby points at (once) to `root`. */
export function installExplanations(root = document.body) {
  if (document.getElementById('explanations')) return;
  const box = document.createElement('div');
  box.id = 'explanations';
  box.hidden = true;
  for (const [key, text] of Object.entries(EXPLAIN)) {
    const p = document.createElement('p');
    p.id = explainId(key);
    p.textContent = text;
    box.append(p);
  }
  root.append(box);
}
