// The matrix inspector: G, J, E, K, P and friends from the report, with their shape and
// meaning, as a table, copied as CSV or JSON.

import { copyText, fill, fmt, h, select } from './dom.js';
import { explain } from './explain.js';

export const MATRICES = [
  ['G', (r) => r.G, 'Grasp matrix (6 × nl): the object wrench w = G λ (force, then torque) of the contact forces λ.'],
  [
    'J',
    (r) => r.J,
    'Hand Jacobian (nl × nq): the velocities of the constrained contact components from the joint velocities.',
  ],
  [
    'E',
    (r) => r.internal_forces,
    'Internal forces (nl × ·), orthonormal columns: R(N(G)) ∩ R([J, G′]), contact forces with G λ = 0 the hand can produce (SGgraspAnalysis).',
  ],
  [
    'Es',
    (r) => r.controllable_internal_forces?.Es,
    'Controllable internal forces (nl × nh): R(P), the internal forces the synergies can change (eq. 9).',
  ],
  [
    'K',
    (r) => r.grasp_stiffness,
    'Grasp stiffness (6 × 6): w = K du, eq. (11) with the contact, joint and synergy compliances.',
  ],
  ['P', (r) => r.maps?.P, 'Contact forces per synergy reference variation (nl × nz): Δλ = P Δz_r (eq. 8).'],
  ['V', (r) => r.maps?.V, 'Object motion per synergy reference variation (6 × nz): Δu = V Δz_r (eq. 5).'],
  ['Q', (r) => r.maps?.Q, 'Joint displacements per synergy reference variation (nq × nz): Δq = Q Δz_r (eq. 6).'],
  ['Y', (r) => r.maps?.Y, 'Actual synergy variation per reference variation (nz × nz): Δz = Y Δz_r (eq. 7).'],
  ['S', (r) => r.S, 'Synergy matrix (nq × nz): q = q_ref + S z.'],
  [
    'H',
    (r) => r.H,
    'Selection matrix (nl × 6nc): the constrained components of each contact (hard finger 3, soft finger 4, complete 6).',
  ],
  [
    'Urb',
    (r) => r.rigid_body_motions?.Urb,
    'Rigid-body motions of the object (6 × ·): displacements that need no change of the contact forces (SGrbMotions).',
  ],
];

/** A matrix (array of rows) as CSV, full precision. */
export function toCsv(m) {
  return `${m.map((r) => r.map((x) => (x === null ? '' : String(x))).join(',')).join('\n')}\n`;
}

const shapeOf = (m) => [m.length, m.length ? m[0].length : 0];

export function createInspector(root, app, { onStatus }) {
  const which = select(
    MATRICES.map(([n]) => [n, n]),
    'G',
    { id: 'inspector-matrix' },
  );
  for (const option of which.options) explain(option, `matrix.${option.value}`);
  const meaning = h('p', { id: 'inspector-meaning' });
  const shape = h('p', { id: 'inspector-shape', class: 'note' });
  const tableBox = h('div', {
    class: 'matrix-box',
    id: 'inspector-table',
    tabindex: '0',
    'aria-label': 'matrix values',
  });
  const copyCsv = h('button', { type: 'button', id: 'copy-csv' }, 'Copy as CSV');
  const copyJson = h('button', { type: 'button', id: 'copy-json' }, 'Copy as JSON');
  const status = h('p', { id: 'inspector-status', role: 'status', class: 'note' });
  const fallback = h('textarea', {
    id: 'inspector-text',
    readonly: true,
    rows: '4',
    hidden: true,
    'aria-label': 'copied text (select it and copy it if the clipboard is not available)',
  });
  let visible = false;

  fill(
    root,
    h('h2', {}, 'Inspector'),
    h('div', { class: 'row' }, h('label', { for: which.id }, 'Matrix'), which),
    meaning,
    shape,
    tableBox,
    h('div', { class: 'buttons' }, copyCsv, copyJson),
    status,
    fallback,
  );

  const current = () => {
    const entry = MATRICES.find(([n]) => n === which.value);
    const report = app.report();
    const m = report ? entry[1](report) : null;
    return { name: entry[0], meaning: entry[2], m: Array.isArray(m) ? m : null };
  };

  function update() {
    if (!visible) return;
    const { name, meaning: text, m } = current();
    meaning.textContent = text;
    explain(meaning, `matrix.${name}`);
    explain(tableBox, `matrix.${name}`);
    if (!m) {
      shape.textContent = 'Undefined for this grasp (see the notes of the analysis).';
      fill(tableBox);
      return;
    }
    const [r, c] = shapeOf(m);
    shape.textContent = `${r} × ${c}`;
    const maxCols = 40;
    const maxRows = 60;
    fill(
      tableBox,
      h(
        'table',
        { class: 'matrix' },
        h(
          'thead',
          {},
          h(
            'tr',
            {},
            h('th', {}, ''),
            Array.from({ length: Math.min(c, maxCols) }, (_, j) => h('th', { scope: 'col' }, String(j))),
          ),
        ),
        h(
          'tbody',
          {},
          m.slice(0, maxRows).map((row, i) =>
            h(
              'tr',
              {},
              h('th', { scope: 'row' }, String(i)),
              row.slice(0, maxCols).map((x) => h('td', { title: String(x) }, fmt(x, 3))),
            ),
          ),
        ),
      ),
      r > maxRows || c > maxCols
        ? h('p', { class: 'note' }, `Showing ${Math.min(r, maxRows)} × ${Math.min(c, maxCols)}; copy for all of it.`)
        : null,
    );
  }

  async function copy(kind) {
    const { name, m } = current();
    if (!m) {
      status.textContent = `${name} is undefined for this grasp: nothing to copy.`;
      return;
    }
    const text = kind === 'csv' ? toCsv(m) : JSON.stringify(m);
    const [r, c] = shapeOf(m);
    const ok = await copyText(text);
    fallback.value = text;
    fallback.hidden = ok;
    status.textContent = ok
      ? `Copied ${name} (${r} × ${c}) as ${kind.toUpperCase()} to the clipboard.`
      : `The clipboard is not available here: ${name} as ${kind.toUpperCase()} is in the box below.`;
    onStatus?.(status.textContent);
  }
  which.addEventListener('change', update);
  copyCsv.addEventListener('click', () => copy('csv'));
  copyJson.addEventListener('click', () => copy('json'));

  return {
    update,
    setVisible(v) {
      visible = v;
      update();
    },
  };
}
