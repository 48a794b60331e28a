// Bar charts of the singular values of the grasp matrix G and the hand Jacobian J of the
// current analysis (Session.spectra: the report's G and J), redrawn after every analysis.
// A chart keeps its bars and writes only the numbers that changed, and its value axis
// ends at a round number above the largest (niceCeiling), so a slider drag costs a few
// attribute writes per frame and the axis stays put.

import { fill, fmt, h } from './dom.js';
import { explainSvg, s, scale, yAxis } from './svg-plot.js';

const W = 260;
const H = 120;
const LEFT = 46;
const RIGHT = 6;
const TOP = 8;
const BOTTOM = 20;

/** Tops of the value axis within each decade: the axis moves in these steps during a drag. */
const STEPS = [1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10];

/**
 * The smallest "round" number at least `x` (1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8 times a power
 * of ten; 0 for 0): the top of the value axis, so that it stays put while a slider moves
 * the bars (and is not rebuilt every frame).
 */
export function niceCeiling(x) {
  if (!(x > 0) || !Number.isFinite(x)) return 0;
  const decade = 10 ** Math.floor(Math.log10(x));
  const step = STEPS.find((f) => f * decade >= x * (1 - 1e-12)) ?? 10;
  return Number((step * decade).toPrecision(3));
}

/** One chart (data-plot="sv-<name>"); returns {el, update(values)}. */
function chart(name) {
  const key = `singular_values_${name}`;
  const box = h('figure', { class: 'plot-figure' });
  const caption = h('figcaption', {}, `singular values of ${name}`);
  let svg = null;
  let bars = [];
  let axis = null;
  let empty = null;

  function build(count) {
    svg = s('svg', {
      viewBox: `0 0 ${W} ${H}`,
      class: 'plot bars',
      role: 'img',
      'aria-label': `bar chart of the ${count} singular values of ${name}`,
      dataset: { plot: `sv-${name}` },
    });
    explainSvg(svg, key);
    bars = [];
    const slot = (W - LEFT - RIGHT) / Math.max(1, count);
    for (let i = 0; i < count; i++) {
      const bar = s('rect', {
        x: LEFT + i * slot + slot * 0.12,
        width: Math.max(1, slot * 0.76),
        y: H - BOTTOM,
        height: 0,
        class: 'bar',
        dataset: { index: String(i) },
      });
      bars.push(bar);
      svg.append(bar);
    }
    const base = s('line', { x1: LEFT, x2: W - RIGHT, y1: H - BOTTOM, y2: H - BOTTOM, class: 'baseline' });
    const label = s('text', { x: (LEFT + W - RIGHT) / 2, y: H - 5, 'text-anchor': 'middle', class: 'label' });
    label.textContent = `σ1 … σ${count} (descending)`;
    svg.append(base, label);
    axis = s('g');
    svg.append(axis);
    empty = null;
    fill(box, svg, caption);
  }

  function update(values) {
    const list = Array.isArray(values) ? values : [];
    if (list.length === 0) {
      if (!empty) {
        svg = null;
        bars = [];
        empty = s('svg', { viewBox: `0 0 ${W} ${H}`, class: 'plot bars', dataset: { plot: `sv-${name}` } });
        explainSvg(empty, key);
        const t = s('text', { x: W / 2, y: H / 2, 'text-anchor': 'middle', class: 'label' });
        t.textContent = 'no contacts';
        empty.append(t);
        fill(box, empty, caption);
      }
      return;
    }
    if (!svg || bars.length !== list.length) build(list.length);
    const max = niceCeiling(Math.max(...list.map((v) => (Number.isFinite(v) ? v : 0)), 0));
    const y = scale(0, max > 0 ? max : 1, H - BOTTOM, TOP);
    list.forEach((v, i) => {
      const bar = bars[i];
      const text = String(v);
      if (bar.dataset.value === text) return;
      bar.dataset.value = text;
      const top = y(Number.isFinite(v) ? v : 0);
      bar.setAttribute('y', String(top));
      bar.setAttribute('height', String(Math.max(0, H - BOTTOM - top)));
      explainSvg(bar, key, `σ${i + 1} = ${fmt(v, 4)}.`);
    });
    const maxText = String(max);
    if (axis.dataset.max !== maxText) {
      axis.dataset.max = maxText;
      const next = yAxis({ y, lo: 0, hi: max, x0: LEFT, key, role: 'y-axis' });
      next.dataset.max = maxText;
      axis.replaceWith(next);
      axis = next;
    }
  }

  return { el: box, update };
}

/** The two charts in `root` (the analysis section); update() reads the app's spectra. */
export function createSpectrumCharts(root, app) {
  const g = chart('G');
  const j = chart('J');
  fill(root, h('h3', {}, 'Singular values'), h('div', { class: 'plot-row' }, g.el, j.el));
  return {
    update() {
      const sp = app.spectra();
      g.update(sp?.G);
      j.update(sp?.J);
    },
  };
}
