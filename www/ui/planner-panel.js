// The planner panel: N random pregrasps around the solid object, closed and ranked by a
// quality index (force-closure grasps first), run in chunks between frames with a
// progress bar and a Cancel button; a results table sortable by every index; a row loads
// its grasp.

import { fill, fmt, h, numberInput, select } from './dom.js';
import { drawPlannerScatter } from './planner-scatter.js';

const INDICES = [
  ['gii', 'GII (grasp isotropy)'],
  ['mev', 'MEV (manipulability volume)'],
  ['msvg', 'MSVG (min. singular value of G)'],
  ['dtsc', 'DTSC (distance from singularity)'],
  ['uot', 'UOT (uniformity; smaller is better)'],
];
const COLUMNS = [
  ['rank', 'rank', (c) => c.rank],
  ['pregrasp', 'pregr.', (c) => c.pregrasp],
  ['mev', 'MEV', (c) => c.quality.mev],
  ['gii', 'GII', (c) => c.quality.gii],
  ['msvg', 'MSVG', (c) => c.quality.msvg],
  ['dtsc', 'DTSC', (c) => c.quality.dtsc],
  ['uot', 'UOT', (c) => c.quality.uot],
  ['epsilon', 'ε', (c) => c.epsilon],
  ['force_closure', 'FC', (c) => (c.force_closure ? 1 : 0)],
  ['contacts', 'nc', (c) => c.contacts.length],
];

/**
 * The scene to plan from: `current`, unless it is a loaded planner result (its hand
 * carries the pregrasp offset) on the object planned before, whose planning would offset
 * the hand twice; then the scene planned before, `base`.
 */
export function sceneToPlan(current, base) {
  if (
    base &&
    /\(pregrasp offset\)$/.test(current.hand?.name ?? '') &&
    JSON.stringify(current.object) === JSON.stringify(base.object)
  ) {
    return base;
  }
  return current;
}

export function createPlannerPanel(root, app, { onError, onStatus }) {
  const n = numberInput(20, { min: 1, max: 10000, step: 1, label: 'number of pregrasps' });
  n.id = 'plan-n';
  const quality = select(INDICES, 'gii', { id: 'plan-quality' });
  const seed = numberInput(1, { min: 0, step: 1, label: 'seed' });
  seed.id = 'plan-seed';
  const start = h('button', { type: 'button', id: 'plan-start', class: 'primary' }, 'Plan');
  const cancel = h('button', { type: 'button', id: 'plan-cancel', disabled: true }, 'Cancel');
  const progress = h('progress', { id: 'plan-progress', max: '1', value: '0', 'aria-label': 'planner progress' });
  const status = h('p', { id: 'plan-status', role: 'status', class: 'note' });
  const results = h('div', { id: 'plan-results' });
  const scatter = h('div', { id: 'plan-scatter', class: 'plot-box' });
  let running = null;
  let plan = null;
  let base = null;
  let sort = { key: 'rank', dir: 1 };

  fill(
    root,
    h('h2', {}, 'Grasp planner'),
    h(
      'p',
      { class: 'note' },
      'Random wrist poses around the solid object (SGgraspPlanner); the hand closes from each and the grasps are ranked by the index, force-closure grasps first. Choose the object in “Object & contacts”.',
    ),
    h(
      'div',
      { class: 'grid3' },
      h('label', { class: 'cell' }, h('span', {}, 'pregrasps N'), n),
      h('label', { class: 'cell' }, h('span', {}, 'quality index'), quality),
      h('label', { class: 'cell' }, h('span', {}, 'seed'), seed),
    ),
    h('div', { class: 'buttons' }, start, cancel, progress),
    status,
    scatter,
    results,
  );

  function sorted() {
    const col = COLUMNS.find(([k]) => k === sort.key) ?? COLUMNS[0];
    const val = (c) => {
      const v = col[2](c);
      return v === null || v === undefined ? null : v;
    };
    return [...plan.candidates].sort((a, b) => {
      const x = val(a);
      const y = val(b);
      if (x === null && y === null) return a.rank - b.rank;
      if (x === null) return 1;
      if (y === null) return -1;
      return (x - y) * sort.dir || a.rank - b.rank;
    });
  }

  function loadCandidate(c) {
    try {
      app.load(app.candidateScene(c.pregrasp));
      onStatus(
        `Loaded pregrasp ${c.pregrasp} (rank ${c.rank}): ${c.contacts.length} contacts, ${c.force_closure ? 'force closure' : 'not force closure'}.`,
      );
      for (const r of results.querySelectorAll('tr.selected')) r.classList.remove('selected');
      results.querySelector(`tr[data-pregrasp="${c.pregrasp}"]`)?.classList.add('selected');
    } catch (e) {
      onError(e);
    }
  }

  function renderTable() {
    if (!plan) {
      fill(results);
      return;
    }
    const header = COLUMNS.map(([key, label]) => {
      const active = sort.key === key;
      const b = h(
        'button',
        {
          type: 'button',
          class: 'sort',
          onclick: () => {
            sort = { key, dir: active ? -sort.dir : key === 'uot' || key === 'rank' || key === 'pregrasp' ? 1 : -1 };
            renderTable();
          },
        },
        label,
        active ? (sort.dir > 0 ? ' ▲' : ' ▼') : '',
      );
      return h(
        'th',
        { scope: 'col', 'aria-sort': active ? (sort.dir > 0 ? 'ascending' : 'descending') : 'none', dataset: { key } },
        b,
      );
    });
    const rows = sorted().map((c) => {
      // The rank is a button: the keyboard way to load a row's grasp.
      const load = h(
        'button',
        {
          type: 'button',
          class: 'load',
          title: 'Load this grasp',
          'aria-label': `load the grasp of rank ${c.rank} (pregrasp ${c.pregrasp})`,
          onclick: (e) => {
            e.stopPropagation();
            loadCandidate(c);
          },
        },
        String(c.rank),
      );
      const tr = h(
        'tr',
        {
          dataset: { pregrasp: String(c.pregrasp), rank: String(c.rank) },
          class: c.usable ? '' : 'unusable',
          onclick: () => loadCandidate(c),
        },
        COLUMNS.map(([key, , get]) => {
          const v = get(c);
          if (key === 'rank') return h('td', {}, load);
          if (key === 'force_closure')
            return h(
              'td',
              { title: c.force_closure ? 'force closure' : 'not force closure' },
              c.force_closure ? '✓' : '–',
            );
          if (key === 'pregrasp' || key === 'contacts') return h('td', {}, String(v));
          return h('td', { dataset: { value: v === null ? 'null' : String(v) } }, fmt(v, 3));
        }),
      );
      return tr;
    });
    fill(
      results,
      h(
        'table',
        { class: 'plan', id: 'plan-table' },
        h(
          'caption',
          {},
          `${plan.candidates.length} grasps, ranked by ${plan.quality.toUpperCase()} (${plan.better} is better), force closure first. Click a row (or its rank) to load its grasp.`,
        ),
        h('thead', {}, h('tr', {}, header)),
        h('tbody', {}, rows),
      ),
    );
  }

  /** Starts a run with the inputs' settings; returns its promise, throws on bad input. */
  function begin() {
    if (running) throw new Error('the planner is already running');
    const opts = { pregrasps: Number(n.value), quality: quality.value, seed: Number(seed.value) };
    if (!(Number.isInteger(opts.pregrasps) && opts.pregrasps >= 1 && opts.pregrasps <= 10000)) {
      throw new Error('pregrasps: choose a whole number from 1 to 10000');
    }
    if (!(Number.isInteger(opts.seed) && opts.seed >= 0)) {
      throw new Error('seed: choose a whole number, 0 or more');
    }
    // A loaded result carries the planner's hand (with the pregrasp offset applied):
    // planning again from it would offset it twice, so start from the scene planned before.
    const scene = sceneToPlan(app.scene(), base);
    let handle;
    try {
      handle = app.plan(opts, {
        scene,
        onProgress: ({ done, total }) => {
          progress.max = total;
          progress.value = done;
          status.textContent = `Evaluated ${done} of ${total} pregrasps…`;
        },
      });
    } catch (e) {
      throw new Error(
        `${e.message}${/^object/.test(e.message) ? ' — choose a sphere, cube or cylinder in “Object & contacts” first.' : ''}`,
      );
    }
    running = handle;
    base = scene;
    start.disabled = true;
    cancel.disabled = false;
    status.textContent = 'Planning…';
    progress.value = 0;
    const t0 = performance.now();
    return handle.promise
      .then(
        (p) => {
          if (p.superseded) return;
          plan = p;
          sort = { key: 'rank', dir: 1 };
          const fc = p.candidates.filter((c) => c.force_closure).length;
          status.textContent = `${p.cancelled ? 'Cancelled after' : 'Done:'} ${p.candidates.length} pregrasps in ${fmt((performance.now() - t0) / 1000, 2)} s; ${fc} force-closure grasps.${p.warnings?.length ? ` ${p.warnings.join(' ')}` : ''}`;
          renderTable();
          drawPlannerScatter(scatter, p, { onPick: loadCandidate });
          return p;
        },
        (e) => {
          status.textContent = '';
          throw e;
        },
      )
      .finally(() => {
        running = null;
        start.disabled = false;
        cancel.disabled = true;
      });
  }
  start.addEventListener('click', () => {
    try {
      begin().catch(onError);
    } catch (e) {
      onError(e);
    }
  });
  cancel.addEventListener('click', () => running?.cancel());

  return {
    /** Runs the planner as the page's button does; resolves with the plan. */
    run(opts) {
      if (opts?.pregrasps !== undefined) n.value = String(opts.pregrasps);
      if (opts?.quality !== undefined) quality.value = opts.quality;
      if (opts?.seed !== undefined) seed.value = String(opts.seed);
      return begin();
    },
    cancel: () => running?.cancel(),
  };
}
