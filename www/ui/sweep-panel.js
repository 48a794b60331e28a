// The sweep panel: one synergy or joint moved over n values of its slider's range, the
// five quality indices of J and the L1 epsilon of each posture drawn against the swept
// value as small multiples (each row on its own vertical scale, its ends labelled), the
// slider's current value marked. Hovering a column shows its numbers; clicking it moves
// the slider there (one edit: the posture and the report follow). The sweep runs in parts
// (SyngraspApp.sweep, sweep-run.js) so the page keeps drawing.

import { fill, fmt, h, numberInput, select } from './dom.js';
import { explainProps } from './explain.js';
import { explainSvg, extent, s, scale, svgPoint, xAxis, yAxis } from './svg-plot.js';

/** The rows of the plot: [key of the result, label, explanation key]. */
const SERIES = [
  ['mev', 'MEV', 'quality.mev'],
  ['gii', 'GII', 'quality.gii'],
  ['msvg', 'MSVG', 'quality.msvg'],
  ['dtsc', 'DTSC', 'quality.dtsc'],
  ['uot', 'UOT', 'quality.uot'],
  ['epsilon_l1', 'ε (L1)', 'epsilon_l1'],
];

const W = 560;
const LEFT = 64;
const RIGHT = 12;
const TOP = 8;
const ROW = 58;
const GAP = 8;
const BOTTOM = 40;

/** The series `key` of a sweep result. */
const seriesOf = (r, key) => (key === 'epsilon_l1' ? r.epsilon_l1 : r.quality[key]);

/** The state with what the sweep itself changes left out: equal fingerprints, the same sweep. */
function fingerprint(state, target) {
  if (!state || !target) return '';
  const syn = { ...state.synergies };
  let q = state.q;
  if (target.kind === 'synergy') {
    q = null;
    syn.z = syn.z.map((z, k) => (k === target.index ? null : z));
    syn.ranges = null;
    syn.residual = null;
  } else {
    q = q.map((v, i) => (i === target.index ? null : v));
    syn.z = null;
    syn.ranges = null;
    syn.residual = null;
  }
  // The object's centre (through the contacts) and the hand's extent follow the posture.
  return JSON.stringify({ ...state, q, synergies: syn, object_center: null, hand_extent: null });
}

/** The slider's current value in `state`. */
const currentOf = (state, target) =>
  target.kind === 'synergy' ? state.synergies.z[target.index] : state.q[target.index];

export function createSweepPanel(root, app, { onError, onStatus }) {
  const targetSelect = select([], '', { id: 'sweep-target', 'aria-label': 'what to sweep' });
  const n = numberInput(41, { min: 2, max: 200, step: 1, label: 'number of values n' });
  n.id = 'sweep-n';
  const start = h('button', { type: 'button', id: 'sweep-start', class: 'primary' }, 'Sweep');
  const progress = h('progress', { id: 'sweep-progress', max: '1', value: '0', 'aria-label': 'sweep progress' });
  const status = h('p', { id: 'sweep-status', role: 'status', class: 'note' });
  const plotBox = h('div', { class: 'plot-box', id: 'sweep-plot' });
  const tip = h('div', { class: 'plot-tip', dataset: { plotTip: 'sweep' }, hidden: true, role: 'status' });
  let result = null;
  let target = null;
  let print = '';
  let running = false;
  let marker = null;
  let xScale = null;

  fill(
    root,
    h('h2', {}, 'Sweep a slider'),
    h(
      'p',
      { class: 'note' },
      'Moves one synergy or joint over its slider’s range (everything else kept) and plots the quality indices of J and the L1 epsilon of each posture. Hover a point for its numbers; click it to move the slider there.',
    ),
    h(
      'div',
      { class: 'grid3' },
      h('label', { class: 'cell' }, h('span', {}, 'slider'), targetSelect),
      h('label', { class: 'cell' }, h('span', {}, 'values n'), n),
    ),
    h('div', { class: 'buttons' }, start, progress),
    status,
    plotBox,
  );

  /** The target options of `state`: the synergy sliders (none for identity synergies), then every joint. */
  function rebuild(state) {
    if (!state) return;
    const previous = targetSelect.value;
    const opts = [];
    if (state.synergies.kind !== 'identity') {
      state.synergies.z.forEach((_, k) => {
        opts.push([`synergy:${k}`, `synergy z${k + 1}`]);
      });
    }
    for (const f of state.hand.fingers) {
      for (let k = 0; k < f.n_joints; k++) {
        const i = f.first_joint + k;
        opts.push([`joint:${i}`, `joint ${i} (${f.name || 'finger'} ${k + 1}, rad)`]);
      }
    }
    fill(
      targetSelect,
      opts.map(([v, l]) => h('option', { value: v }, l)),
    );
    if (opts.some(([v]) => v === previous)) targetSelect.value = previous;
    update(state);
  }

  /** After every analysis: the current value's marker moves; a sweep of another scene is cleared. */
  function update(state) {
    if (!result || !state) return;
    if (fingerprint(state, target) !== print) {
      clear('The scene changed since the sweep (another slider, the contacts or the object): run it again.');
      return;
    }
    placeMarker(currentOf(state, target));
  }

  function clear(note = '') {
    result = null;
    target = null;
    print = '';
    marker = null;
    fill(plotBox);
    tip.hidden = true;
    status.textContent = note;
  }

  function placeMarker(v) {
    if (!marker || !xScale || !Number.isFinite(v)) return;
    const x = xScale(v);
    marker.setAttribute('x1', String(x));
    marker.setAttribute('x2', String(x));
    marker.dataset.value = String(v);
    explainSvg(marker, 'sweep_current', `current value ${fmt(v, 4)}.`);
  }

  function draw(r, t) {
    const nv = r.values.length;
    const lo = r.values[0];
    const hi = r.values[nv - 1];
    const height = TOP + SERIES.length * (ROW + GAP) + BOTTOM;
    const x = scale(lo, hi, LEFT, W - RIGHT);
    xScale = x;
    const svg = s('svg', {
      viewBox: `0 0 ${W} ${height}`,
      class: 'plot',
      role: 'img',
      'aria-label': `sweep of ${t.label}: quality indices and epsilon against the value`,
      dataset: { plot: 'sweep', n: String(nv), kind: t.kind, index: String(t.index) },
    });
    const plotBottom = TOP + SERIES.length * (ROW + GAP) - GAP;
    const ys = [];
    SERIES.forEach(([key, label, ek], row) => {
      const top = TOP + row * (ROW + GAP);
      const vals = seriesOf(r, key);
      const ext = extent(vals) ?? [0, 0];
      const y = scale(ext[0], ext[1], top + ROW - 4, top + 4);
      ys.push(y);
      const g = s('g', { class: 'series', dataset: { series: key } });
      g.append(s('rect', { x: LEFT, y: top, width: W - RIGHT - LEFT, height: ROW, class: 'frame' }));
      g.append(yAxis({ y, lo: ext[0], hi: ext[1], x0: LEFT, label, key: ek, role: `y-axis-${key}` }));
      // The line, broken where the index is undefined.
      let d = '';
      let pen = false;
      vals.forEach((v, i) => {
        if (v === null || !Number.isFinite(v)) {
          pen = false;
          return;
        }
        d += `${pen ? 'L' : 'M'}${x(r.values[i]).toFixed(2)},${y(v).toFixed(2)}`;
        pen = true;
      });
      g.append(s('path', { d, class: `line line-${key}` }));
      svg.append(g);
    });
    svg.append(
      xAxis({ x, lo, hi, y: plotBottom + 4, label: `${t.label} (swept value)`, key: 'sweep_value', role: 'x-axis' }),
    );
    // One column per value: its points and a hit area for the mouse.
    const half = nv > 1 ? (x(hi) - x(lo)) / (nv - 1) / 2 : 8;
    const cols = s('g', { class: 'points' });
    for (let i = 0; i < nv; i++) {
      const xi = x(r.values[i]);
      const col = s('g', { class: 'pt', dataset: { index: String(i), value: String(r.values[i]) } });
      SERIES.forEach(([key], row) => {
        const v = seriesOf(r, key)[i];
        if (v === null || !Number.isFinite(v)) return;
        const fc = key === 'epsilon_l1' ? (r.force_closure[i] ? ' fc' : ' no-fc') : '';
        col.append(
          s('circle', {
            cx: xi,
            cy: ys[row](v),
            r: 2.6,
            class: `dot${fc}`,
            dataset: { series: key, index: String(i), value: String(v) },
          }),
        );
      });
      col.append(
        s('rect', {
          x: xi - half,
          y: TOP,
          width: 2 * half,
          height: plotBottom - TOP,
          class: 'hit',
          dataset: { index: String(i) },
        }),
      );
      cols.append(col);
    }
    const hover = s('line', { x1: 0, x2: 0, y1: TOP, y2: plotBottom, class: 'hover', visibility: 'hidden' });
    marker = s('line', { x1: 0, x2: 0, y1: TOP, y2: plotBottom, class: 'current', dataset: { role: 'current' } });
    svg.append(hover, marker, cols);
    placeMarker(r.current);

    const indexAt = (e) => {
      const hit = e.target.closest?.('[data-index]');
      if (hit) return Number(hit.dataset.index);
      const p = svgPoint(svg, e);
      const i = Math.round(((p.x - x(lo)) / Math.max(1e-9, x(hi) - x(lo))) * (nv - 1));
      return i >= 0 && i < nv ? i : null;
    };
    svg.addEventListener('mousemove', (e) => {
      const i = indexAt(e);
      if (i === null) return;
      const xi = x(r.values[i]);
      hover.setAttribute('x1', String(xi));
      hover.setAttribute('x2', String(xi));
      hover.setAttribute('visibility', 'visible');
      showTip(r, t, i, e);
    });
    svg.addEventListener('mouseleave', () => {
      hover.setAttribute('visibility', 'hidden');
      tip.hidden = true;
    });
    svg.addEventListener('click', (e) => {
      const i = indexAt(e);
      if (i !== null) moveTo(r, t, i);
    });
    fill(plotBox, svg, tip);
  }

  function showTip(r, t, i, e) {
    const entry = (key, label, ek, v, digits = 4) =>
      h(
        'div',
        {},
        h('span', { class: 'k' }, `${label} `),
        h(
          'span',
          {
            class: 'num',
            dataset: { key: `sweep.${key}`, value: v === null ? 'null' : String(v) },
            ...explainProps(ek),
          },
          fmt(v, digits),
        ),
      );
    fill(
      tip,
      entry('value', t.label, 'sweep_value', r.values[i], 5),
      SERIES.map(([key, label, ek]) => entry(key, label, ek, seriesOf(r, key)[i])),
      h(
        'div',
        {},
        h('span', { class: 'k' }, 'force closure '),
        h(
          'span',
          {
            dataset: { key: 'sweep.force_closure', value: String(r.force_closure[i]) },
            ...explainProps('force_closure'),
          },
          r.force_closure[i] ? '✓ yes' : '✗ no',
        ),
      ),
    );
    tip.dataset.index = String(i);
    tip.hidden = false;
    const box = plotBox.getBoundingClientRect();
    const left = Math.min(Math.max(0, e.clientX - box.left + 14), Math.max(0, box.width - 170));
    tip.style.left = `${left}px`;
    tip.style.top = `${Math.max(0, e.clientY - box.top + 12)}px`;
  }

  function moveTo(r, t, i) {
    const v = r.values[i];
    try {
      app.edit(
        (session) => (t.kind === 'synergy' ? session.set_synergy(t.index, v) : session.set_joint(t.index, v)),
        'analysis',
      );
      onStatus?.(`${t.label} set to ${fmt(v, 4)} (value ${i + 1} of ${r.values.length}).`);
    } catch (e) {
      onError(e);
    }
  }

  /** Runs a sweep ({synergy: k, n} or {joint: i, n}), draws it; resolves with the result. */
  async function run(spec) {
    if (running) throw new Error('a sweep is already running');
    const kind = spec.synergy !== undefined ? 'synergy' : 'joint';
    const index = spec[kind];
    const t = {
      kind,
      index,
      label: kind === 'synergy' ? `z${index + 1}` : `joint ${index}`,
    };
    running = true;
    start.disabled = true;
    progress.value = 0;
    status.textContent = 'Sweeping…';
    try {
      const r = await app.sweep(spec, {
        onProgress: ({ done, total }) => {
          progress.max = total;
          progress.value = done;
          status.textContent = `Analysed ${done} of ${total} postures…`;
        },
      });
      result = r;
      target = t;
      print = fingerprint(app.state(), t);
      draw(r, t);
      const fc = r.force_closure.filter(Boolean).length;
      status.textContent = `${r.values.length} postures of ${t.label} from ${fmt(r.values[0], 4)} to ${fmt(r.values.at(-1), 4)} in ${fmt(r.ms, 3)} ms; ${fc} force closure.`;
      status.dataset.ms = String(r.ms);
      return r;
    } catch (e) {
      status.textContent = '';
      throw e;
    } finally {
      running = false;
      start.disabled = false;
    }
  }

  start.addEventListener('click', () => {
    const [kind, index] = targetSelect.value.split(':');
    const spec = { [kind]: Number(index), n: Number(n.value) };
    run(spec).catch(onError);
  });

  return {
    run,
    rebuild,
    update,
    /** Chooses the target and n in the controls (as a user would). */
    choose(kind, index, count) {
      targetSelect.value = `${kind}:${index}`;
      n.value = String(count);
    },
  };
}
