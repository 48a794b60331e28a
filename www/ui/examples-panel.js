// The examples panel: the paper's examples (section III). Each runs in the engine, opens
// its scene in the view when it has one, and shows our numbers beside the paper's.

import { fill, fmt, h, num } from './dom.js';

const ABOUT = {
  tendon: [
    'Tendon-driven underactuated hand',
    'Section III-C: three two-phalanx fingers, a tendon per finger (pulley radii 10 mm); grasp stiffness and the contact-force map P.',
  ],
  fourbar: [
    'Four-bar underactuated finger',
    'Section III-C, Fig. 9: the non-linear synergy entry dγ/dz_p at three configurations.',
  ],
  writing: [
    'Handwriting',
    'Section III-A: the paradigmatic hand holding a stylus (thumb and index tips, middle finger side); kinematic manipulability of the stylus’ rigid-body motions.',
  ],
  mapping: [
    'Mapping human synergies onto a robotic hand',
    'Section III-B: the paradigmatic hand’s synergies mapped onto the modular hand through virtual spheres (eq. 23).',
  ],
  planner: [
    'Grasp planner',
    'Section III-D, Table II: the three-fingered hand on a 50 mm cube, 10 pregrasps ranked by GII.',
  ],
};

/** Rows [label, ours, paper] of an example's comparison. */
function comparison(name, v) {
  const rows = [];
  const p = v.paper ?? {};
  if (name === 'tendon') {
    ['x', 'y', 'z'].forEach((a, i) => {
      rows.push([`K translational ${a}${a} (N/m)`, v.Kt_diag_N_per_m?.[i], p.Kt_diag_N_per_m?.[i]]);
    });
    const P = v.P ?? [];
    const paperP = p.P_first_columns ?? [];
    const diff = paperP.flatMap((r, i) => r.map((x, j) => Math.abs((P[i]?.[j] ?? NaN) - x)));
    if (diff.length)
      rows.push(['P, first three columns: largest |difference|', Math.max(...diff), 'printed to 4 decimals']);
  } else if (name === 'fourbar') {
    (v.configs ?? []).forEach((c, i) => {
      rows.push([`dγ/dz_p at z_a = ${fmt(c.za, 3)}, z_p = ${fmt(c.zp, 3)}`, c.dgamma_dzp, p.dgamma_dzp?.[i]]);
    });
  } else if (name === 'writing') {
    (v.kinematic_manipulability?.values ?? []).forEach((x, i) => {
      rows.push([`kinematic manipulability value ${i + 1}`, x, undefined]);
    });
  } else if (name === 'mapping') {
    rows.push(['scale factor (robot / human sphere radius)', v.scale_factor, undefined]);
    rows.push(['human virtual sphere radius (mm)', v.human_sphere?.radius, undefined]);
    rows.push(['robot virtual sphere radius (mm)', v.robot_sphere?.radius, undefined]);
    if (Array.isArray(v.Sr))
      rows.push(['Sr (robot joints × human synergies)', `${v.Sr.length} × ${v.Sr[0]?.length ?? 0}`, undefined]);
  } else if (name === 'planner') {
    const ours = v.ranges_three_fingers ?? {};
    const tb = v.toolbox_ranges ?? {};
    for (const k of ['mev', 'gii', 'msvg', 'dtsc', 'uot']) {
      rows.push([
        `${k.toUpperCase()} over three-finger grasps (min – max)`,
        ours[k] ? `${fmt(ours[k][0], 3)} – ${fmt(ours[k][1], 3)}` : null,
        tb[k] ? `${fmt(tb[k][0], 3)} – ${fmt(tb[k][1], 3)}` : undefined,
      ]);
    }
    rows.push(['grasps touching with three fingers', v.three_finger_candidates, undefined]);
    rows.push(['force-closure grasps', v.force_closure_candidates, undefined]);
  }
  return rows;
}

/** Our P beside the paper's (first three columns), to the paper's 4 decimals. */
function matrixComparison(ours, paper) {
  if (!paper.length) return null;
  const d4 = (x) => (typeof x === 'number' ? (Math.abs(x) < 5e-5 ? 0 : x).toFixed(4) : '–');
  return h(
    'table',
    { class: 'example-table', id: 'example-tendon-P' },
    h('caption', {}, 'P (contact forces per tendon input), first three columns: this page / paper'),
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        h('th', {}, 'row'),
        paper[0].map((_, j) => h('th', { scope: 'col' }, `column ${j}`)),
      ),
    ),
    h(
      'tbody',
      {},
      paper.map((r, i) =>
        h(
          'tr',
          {},
          h('th', { scope: 'row' }, String(i)),
          r.map((x, j) => h('td', {}, `${d4(ours[i]?.[j])} / ${d4(x)}`)),
        ),
      ),
    ),
  );
}

export function createExamplesPanel(root, app, { onError, onStatus }) {
  const out = h('div', { id: 'example-result', 'aria-live': 'polite' });
  const buttons = app.exampleNames().map((name) =>
    h(
      'button',
      {
        type: 'button',
        class: 'example',
        dataset: { example: name },
        onclick: () => run(name),
      },
      ABOUT[name]?.[0] ?? name,
    ),
  );
  fill(
    root,
    h('h2', {}, 'The paper’s examples'),
    h(
      'p',
      { class: 'note' },
      'Each example runs in this page; the ones with a scene open it in the view. Our numbers stand beside the ones the paper prints.',
    ),
    h('div', { class: 'buttons examples' }, buttons),
    out,
  );

  function run(name) {
    fill(out, h('p', { class: 'note' }, `Running ${name}…`));
    for (const b of buttons) b.setAttribute('aria-pressed', String(b.dataset.example === name));
    // Let the note paint before a long example (the planner).
    return new Promise((resolve, reject) =>
      setTimeout(() => {
        try {
          const v = app.runExample(name);
          let opened = false;
          if (v.scene) {
            app.load(v.scene);
            opened = true;
          }
          show(name, v, opened);
          onStatus?.(`Example ${name}${opened ? ': its scene is open in the view' : ''}.`);
          resolve(v);
        } catch (e) {
          fill(out, h('p', { class: 'bad' }, `${name}: ${e.message}`));
          onError(e);
          reject(e);
        }
      }, 0),
    );
  }

  function show(name, v, opened) {
    const rows = comparison(name, v);
    const hasPaper = rows.some((r) => r[2] !== undefined);
    const cell = (x) =>
      typeof x === 'number' ? num(x, 4) : h('span', {}, x === null || x === undefined ? '–' : String(x));
    fill(
      out,
      h('h3', {}, ABOUT[name]?.[0] ?? name),
      h('p', { class: 'note' }, ABOUT[name]?.[1] ?? ''),
      opened
        ? h('p', { class: 'note' }, 'Its scene is open in the view: the analysis panel shows its live analysis.')
        : h('p', { class: 'note' }, 'This example has no single scene to open; its numbers are below.'),
      h(
        'table',
        { class: 'example-table', id: `example-${name}` },
        h(
          'thead',
          {},
          h(
            'tr',
            {},
            h('th', { scope: 'col' }, 'quantity'),
            h('th', { scope: 'col' }, 'this page'),
            hasPaper ? h('th', { scope: 'col' }, name === 'planner' ? 'toolbox (Table II)' : 'paper') : null,
          ),
        ),
        h(
          'tbody',
          {},
          rows.map(([label, ours, paper]) =>
            h(
              'tr',
              {},
              h('th', { scope: 'row' }, label),
              h('td', { class: 'ours' }, cell(ours)),
              hasPaper ? h('td', { class: 'paper' }, cell(paper)) : null,
            ),
          ),
        ),
      ),
      hasPaper ? null : h('p', { class: 'note' }, 'The paper shows this example as a figure, without numbers.'),
      name === 'tendon' ? matrixComparison(v.P ?? [], v.paper?.P_first_columns ?? []) : null,
      h(
        'details',
        {},
        h('summary', {}, 'All numbers (JSON)'),
        h(
          'pre',
          { class: 'json' },
          JSON.stringify(v, (k, x) => (k === 'scene' || k === 'scenes' || k === 'plan' ? undefined : x), 1),
        ),
      ),
    );
  }

  return { run };
}
