// The analysis panel: quality indices, wrench-space quality (force closure, epsilon),
// subspace dimensions, grasp stiffness, friction check and best internal forces, and the
// manipulability ellipsoids' semi-axes. Numbers come from the session's summary (equal
// to report()'s); every shown value keeps its exact number in data-value.

import { $, fill, fmt, h, num, setText } from './dom.js';
import { explain, explainId, explainKeyOf, explainProps, explanation } from './explain.js';

const QUALITY = [
  ['mev', 'MEV', 'manipulability ellipsoid volume, ∏σ(Ho)', 'larger'],
  ['gii', 'GII', 'grasp isotropy index, σmin(G) / σmax(G)', 'larger'],
  ['msvg', 'MSVG', 'minimum singular value of G', 'larger'],
  ['dtsc', 'DTSC', 'distance from singular configurations, σmin(Ho)', 'larger'],
  ['uot', 'UOT', 'uniformity of transformation, σmax(Ho) / σmin(Ho)', 'smaller (1 is uniform)'],
];

/**
 * The panel is redrawn on every slider frame. It is built once with h(); later updates
 * run the same code with element creation switched off, and every value that can change
 * goes through a slot (keyed, yesNo, text, shape) that writes into the node it made the
 * first time. A slot sequence that differs (another key or shape) makes the panel
 * rebuild. Which values are shown is already in the sequence (a contact added adds its
 * row's slots; a value that becomes undefined drops its slots), so a shape key holds only
 * what changes the structure without a slot: the wrench space's drag note or its reason
 * for being unavailable, an ellipsoid's colour swatch.
 */
class Slots {
  building = true;
  list = [];
  cursor = 0;
  mismatch = false;

  /** h() while building, nothing while updating. */
  h = (...args) => (this.building ? h(...args) : null);

  #slot(key, kind, make, apply) {
    if (this.building) {
      const node = make();
      this.list.push({ key, kind, node });
      return node;
    }
    const s = this.list[this.cursor++];
    if (!s || s.key !== key || s.kind !== kind) this.mismatch = true;
    else apply(s.node);
    return null;
  }

  /** A number shown with fmt() that keeps the exact value in data-value and data-key. */
  keyed(key, x, digits) {
    const value = x === null || x === undefined ? 'null' : String(x);
    return this.#slot(
      key,
      'num',
      () => {
        const el = num(x, digits);
        el.dataset.key = key;
        const ek = explainKeyOf(key);
        if (ek) explain(el, ek);
        return el;
      },
      (el) => {
        if (el.dataset.value === value) return;
        el.dataset.value = value;
        setText(el, fmt(x, digits));
      },
    );
  }

  /** A ✓/✗ mark with data-key and data-value. */
  yesNo(key, v, yes = 'yes', no = 'no', short = false) {
    const ek = explainKeyOf(key);
    const show = (el) => {
      el.className = v ? 'ok' : 'bad';
      el.title = ek ? `${v ? yes : no}. ${explanation(ek)}` : v ? yes : no;
      if (ek) {
        el.dataset.explain = ek;
        el.setAttribute('aria-describedby', explainId(ek));
      }
      el.dataset.value = String(v);
      setText(el, short ? (v ? '✓' : '✗') : v ? `✓ ${yes}` : `✗ ${no}`);
    };
    return this.#slot(
      key,
      'yesno',
      () => {
        const el = h('span', { dataset: { key } });
        show(el);
        return el;
      },
      (el) => {
        if (el.dataset.value !== String(v)) show(el);
      },
    );
  }

  /** Text that changes with the numbers (a text node). */
  text(key, t) {
    return this.#slot(
      key,
      'text',
      () => document.createTextNode(t),
      (node) => {
        if (node.nodeValue !== t) node.nodeValue = t;
      },
    );
  }

  /** A structural fact (which parts are shown): when it changes, the panel rebuilds. */
  shape(key) {
    return this.#slot(
      key,
      'shape',
      () => null,
      () => {},
    );
  }
}

/**
 * `exactLinf()` says whether the analyses find the L-infinity epsilon exactly, and
 * `onExactLinf(on)` asks for it (the wrench-space card's "exact" box, shown while the
 * report only brackets it).
 */
export function createAnalysisPanel(
  root,
  { colors = () => ({}), exactLinf = () => false, onExactLinf = () => {} } = {},
) {
  let slots = new Slots();

  function update(summary, state) {
    const set = (id, t) => {
      const el = $(id);
      setText(el, t);
    };
    for (const k of ['hand', 'nq', 'nz', 'nc', 'nl']) {
      const dd = $(`summary-${k}`);
      if (!dd.dataset.explain) {
        explain(dd, k);
        explain(dd.previousElementSibling, k);
      }
    }
    set('summary-hand', state.hand.builtin ? String(state.hand.model) : String(state.hand.name));
    set('summary-nq', String(summary.nq));
    set('summary-nz', String(summary.nz));
    set('summary-nc', String(summary.nc));
    set('summary-nl', String(summary.nl));
    showWarnings(summary);
    if (slots.list.length > 0) {
      slots.building = false;
      slots.cursor = 0;
      slots.mismatch = false;
      render(summary, slots);
      if (!slots.mismatch && slots.cursor === slots.list.length) return;
    }
    slots = new Slots();
    const cards = render(summary, slots);
    fill(root, cards);
  }

  function render(summary, slots) {
    const h = slots.h;
    const keyed = (...a) => slots.keyed(...a);
    const yesNo = (...a) => slots.yesNo(...a);
    const text = (...a) => slots.text(...a);
    const card = (title, id, ...body) =>
      h('section', { class: 'card', id, 'aria-label': title }, h('h3', {}, title), ...body);
    const cards = [];

    const q = summary.quality ?? {};
    const qjs = summary.quality_JS ?? {};
    cards.push(
      card(
        'Quality indices',
        'card-quality',
        h(
          'table',
          { class: 'quality' },
          h(
            'thead',
            {},
            h(
              'tr',
              {},
              h('th', { scope: 'col' }, 'index'),
              h('th', { scope: 'col', title: 'with G and the hand Jacobian J (as the toolbox planner)' }, 'G, J'),
              h('th', { scope: 'col', title: 'with G and J S (through the synergies)' }, 'G, J S'),
              h('th', { scope: 'col' }, 'better'),
            ),
          ),
          h(
            'tbody',
            {},
            QUALITY.map(([k, name, what, better]) =>
              h(
                'tr',
                explainProps(`quality.${k}`),
                h('th', { scope: 'row' }, h('abbr', { title: what }, name)),
                h('td', {}, keyed(`quality.${k}`, q[k])),
                h('td', {}, keyed(`quality_JS.${k}`, qjs[k])),
                h('td', { class: 'note' }, better),
              ),
            ),
          ),
        ),
      ),
    );

    const w = summary.wrench ?? {};
    // `reason` is only set when the wrench space is not available.
    cards.push(slots.shape(`wrench:${w.reason ?? ''}`));
    cards.push(
      card(
        'Wrench space (Ferrari–Canny)',
        'card-wrench',
        w.available
          ? [
              h(
                'dl',
                {},
                h('dt', explainProps('force_closure'), 'force closure'),
                h('dd', {}, yesNo('wrench.force_closure', w.force_closure)),
                h('dt', explainProps('epsilon_l1'), 'ε (L1)'),
                h('dd', {}, keyed('wrench.epsilon', w.epsilon)),
                h('dt', explainProps('epsilon_linf'), 'ε (L∞)'),
                h(
                  'dd',
                  {},
                  w.epsilon_linf.value !== null
                    ? keyed('wrench.epsilon_linf', w.epsilon_linf.value)
                    : (w.epsilon_linf_exact?.value ?? null) !== null
                      ? keyed('wrench.epsilon_linf_exact', w.epsilon_linf_exact.value)
                      : h(
                          'span',
                          explainProps('epsilon_linf'),
                          text(
                            'wrench.epsilon_linf_range',
                            `${fmt(w.epsilon_linf.lower, 3)} … ${fmt(w.epsilon_linf.upper, 3)}`,
                          ),
                        ),
                  // Where the report brackets it: the box that asks for the exact value.
                  w.epsilon_linf.value === null ? slots.shape(`exact-linf:${exactLinf()}`) : null,
                  w.epsilon_linf.value === null
                    ? h(
                        'label',
                        { class: 'note exact-linf', ...explainProps('epsilon_linf_exact') },
                        h('input', {
                          type: 'checkbox',
                          id: 'exact-linf',
                          checked: exactLinf(),
                          onchange: (e) => onExactLinf(e.target.checked),
                        }),
                        ' exact',
                      )
                    : null,
                ),
                h('dt', explainProps('wrench_volume'), 'volume'),
                h('dd', explainProps('wrench_volume'), keyed('wrench.volume', w.volume)),
                h('dt', explainProps('wrench_cones'), 'cones'),
                h(
                  'dd',
                  { class: 'note', ...explainProps('wrench_cones') },
                  text(
                    'wrench.cones',
                    `μ = ${fmt(w.mu)}, ${w.cone_edges} edges, hard-finger; torque scale ${fmt(w.torque_scale)} mm`,
                  ),
                ),
              ),
            ]
          : h('p', { class: 'note' }, `Not available: ${w.reason ?? 'no contacts'}.`),
      ),
    );

    cards.push(
      card(
        'Subspaces',
        'card-subspaces',
        h(
          'dl',
          {},
          h('dt', explainProps('dim_E'), 'internal forces, dim E'),
          h('dd', {}, keyed('internal_forces', summary.internal_forces)),
          h('dt', explainProps('dim_Es'), 'controllable internal forces, dim Es'),
          h('dd', {}, keyed('controllable_internal_forces', summary.controllable_internal_forces)),
          h('dt', explainProps('rigid_body_motions'), 'rigid-body motions'),
          h('dd', {}, keyed('rigid_body_motions', summary.rigid_body_motions)),
        ),
      ),
    );

    const cf = summary.contact_forces;
    cards.push(
      card(
        'Friction check and best internal forces',
        'card-forces',
        cf
          ? [
              h(
                'dl',
                {},
                h('dt', explainProps('friction_check'), 'every contact inside its cone and bounds'),
                h('dd', {}, yesNo('contact_forces.feasible', cf.feasible)),
                h('dt', explainProps('contact_forces_cost'), 'cost (SGVcost)'),
                h('dd', {}, keyed('contact_forces.cost', cf.cost)),
                h('dt', explainProps('joint_effort'), 'joint effort |J′λ|'),
                h('dd', {}, keyed('contact_forces.joint_effort', cf.joint_effort)),
              ),
              h(
                'p',
                { class: 'note' },
                text(
                  'contact_forces.note',
                  `Internal forces from ${cf.basis}, μ = ${fmt(cf.mu)}, normal force ≥ ${fmt(cf.fmin)} N, |f| ≤ ${fmt(cf.fmax)} N.`,
                ),
              ),
              h(
                'table',
                { class: 'forces', ...explainProps('contact_force') },
                h(
                  'thead',
                  {},
                  h(
                    'tr',
                    {},
                    ['#', '|f| (N)', 'normal (N)', 'angle', 'cone', 'in cone'].map((t) => h('th', { scope: 'col' }, t)),
                  ),
                ),
                h(
                  'tbody',
                  {},
                  cf.contacts.map((c, i) => {
                    const fr = c.friction ?? {};
                    return h(
                      'tr',
                      {},
                      h('td', {}, String(i)),
                      h('td', {}, keyed(`contact_forces.${i}.norm`, c.norm, 3)),
                      h('td', {}, keyed(`contact_forces.${i}.normal_force`, fr.normal_force, 3)),
                      h('td', {}, text(`contact_forces.${i}.angle`, `${fmt(((fr.angle ?? NaN) * 180) / Math.PI, 3)}°`)),
                      h('td', {}, text(`contact_forces.${i}.cone`, `${fmt((Math.atan(cf.mu) * 180) / Math.PI, 3)}°`)),
                      h(
                        'td',
                        {},
                        yesNo(
                          `contact_forces.${i}.inside_cone`,
                          fr.inside_cone,
                          'inside the friction cone',
                          'outside the friction cone',
                          true,
                        ),
                      ),
                    );
                  }),
                ),
              ),
            ]
          : h('p', { class: 'note' }, 'Not available (no contacts, or an undefined normal).'),
      ),
    );

    const ellipsoid = (e, role, label, unit) => {
      const c = colors()[role];
      slots.shape(`${role}:${c ?? ''}`);
      const ek = role === 'KinematicEllipsoid' ? 'kinematic_ellipsoid' : 'force_ellipsoid';
      return [
        h('dt', explainProps(ek), c ? h('span', { class: 'swatch', style: { backgroundColor: c } }) : null, label),
        h(
          'dd',
          explainProps(ek),
          e
            ? [
                keyed(`${role}.0`, e.semi_axes[0], 3),
                ', ',
                keyed(`${role}.1`, e.semi_axes[1], 3),
                ', ',
                keyed(`${role}.2`, e.semi_axes[2], 3),
                h('span', { class: 'note' }, ` ${unit}`),
              ]
            : h('span', { class: 'note' }, 'undefined'),
        ),
      ];
    };
    cards.push(
      card(
        'Manipulability ellipsoids (semi-axes)',
        'card-manipulability',
        h(
          'dl',
          {},
          ellipsoid(summary.kinematic_ellipsoid, 'KinematicEllipsoid', 'kinematic', 'mm per unit synergy motion'),
          ellipsoid(summary.force_ellipsoid, 'ForceEllipsoid', 'force', 'N per unit synergy force'),
        ),
        h(
          'p',
          { class: 'note' },
          'Object translations (forces) reached by unit synergy motions (forces): the ellipsoid {T ξ : |ξ| = 1} of the translational rows T of ueig (weig), drawn at the object centre.',
        ),
      ),
    );

    const K = summary.grasp_stiffness;
    // Entries below 1e-12 of the largest are round-off: shown (and kept) as 0.
    const kmax = K ? Math.max(...K.flat().map(Math.abs)) : 0;
    const axes = ['x', 'y', 'z', 'θx', 'θy', 'θz'];
    cards.push(
      card(
        'Grasp stiffness K (eq. 11)',
        'card-stiffness',
        K
          ? h(
              'table',
              { class: 'matrix', 'aria-label': 'grasp stiffness, 6 by 6', ...explainProps('grasp_stiffness') },
              h(
                'thead',
                {},
                h(
                  'tr',
                  {},
                  h('th', {}, ''),
                  axes.map((a) => h('th', { scope: 'col' }, a)),
                ),
              ),
              h(
                'tbody',
                {},
                K.map((r, i) =>
                  h(
                    'tr',
                    {},
                    h('th', { scope: 'row' }, axes[i]),
                    r.map((x, j) =>
                      h('td', {}, keyed(`grasp_stiffness.${i}.${j}`, Math.abs(x) < 1e-12 * kmax ? 0 : x, 3)),
                    ),
                  ),
                ),
              ),
            )
          : h('p', { class: 'note' }, 'Undefined for this grasp (see the notes).'),
        K
          ? h('p', { class: 'note' }, 'w = K du: N/mm for forces per translation, N·mm/rad for torques per rotation.')
          : null,
      ),
    );

    return cards;
  }

  /** The notes list, rebuilt only when its text changes (joints crossing a limit, ...). */
  let shownWarnings = null;
  function showWarnings(summary) {
    const warnings = Object.entries(summary.warnings ?? {}).flatMap(([key, list]) => list.map((t) => `${key}: ${t}`));
    const key = JSON.stringify(warnings);
    if (key === shownWarnings) return;
    shownWarnings = key;
    fill(
      $('summary-warnings'),
      warnings.map((t) => h('li', {}, t)),
    );
    $('summary-warnings-block').hidden = warnings.length === 0;
  }
  return { update };
}
