// Small SVG plotting helpers shared by the sweep plot, the singular-value bar charts and
// the planner's scatter: elements, linear scales, round tick values, axes, and the
// explanations (data-explain, a <title> child, aria-describedby) of explain.js on SVG
// elements. Text is only ever set with textContent.

import { fmt } from './dom.js';
import { explainId, explanation } from './explain.js';

const NS = 'http://www.w3.org/2000/svg';

/** Creates an SVG element: s('circle', { cx: 1, cy: 2, r: 3 }, child, ...). */
export function s(tag, attrs = {}, ...children) {
  const el = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs ?? {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
    else if (k === 'text') el.textContent = String(v);
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else el.setAttribute(k, String(v));
  }
  for (const c of children.flat()) {
    if (c === undefined || c === null || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

/**
 * Gives an SVG element the explanation of `key`: data-explain, a <title> child (the
 * tooltip browsers show for SVG), the title attribute and property with the same text
 * (for tests and tools reading titles, as on HTML elements), and aria-describedby. `prefix` goes before the text (a
 * value, "σ1 = 3.2."). Returns el.
 */
export function explainSvg(el, key, prefix = '') {
  const text = prefix ? `${prefix} ${explanation(key)}` : explanation(key);
  el.setAttribute('data-explain', key);
  el.setAttribute('title', text);
  // SVG elements have no title property; give them one, so that code reading el.title
  // (as for HTML elements) finds the text.
  el.title = text;
  el.setAttribute('aria-describedby', explainId(key));
  let t = el.querySelector(':scope > title');
  if (!t) {
    t = document.createElementNS(NS, 'title');
    el.prepend(t);
  }
  t.textContent = text;
  return el;
}

/** A linear map of [d0, d1] onto [r0, r1] (a degenerate domain maps to the middle). */
export function scale(d0, d1, r0, r1) {
  const span = d1 - d0;
  if (!(Math.abs(span) > 0) || !Number.isFinite(span)) return () => (r0 + r1) / 2;
  return (x) => r0 + ((x - d0) / span) * (r1 - r0);
}

/** The finite [min, max] of `values` (nulls skipped), or null when none is finite. */
export function extent(values) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (typeof v !== 'number' || !Number.isFinite(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return lo <= hi ? [lo, hi] : null;
}

/** About `count` round tick values (1, 2, 5 × 10^k steps) within [lo, hi]. */
export function ticks(lo, hi, count = 5) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((st) => st >= raw) ?? 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step)
    out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return out;
}

/**
 * A horizontal axis at `y` from the scale `x` over [lo, hi]: the line, ticks with
 * labels, and a label; the group carries the explanation `key`.
 */
export function xAxis({ x, lo, hi, y, label, key, count = 5, role = 'x-axis' }) {
  const g = s('g', { class: 'axis', dataset: { role } });
  g.append(s('line', { x1: x(lo), x2: x(hi), y1: y, y2: y }));
  for (const t of ticks(lo, hi, count)) {
    const tx = x(t);
    g.append(s('line', { x1: tx, x2: tx, y1: y, y2: y + 4 }));
    g.append(s('text', { x: tx, y: y + 14, 'text-anchor': 'middle', text: fmt(t, 3), dataset: { value: String(t) } }));
  }
  if (label)
    g.append(s('text', { x: (x(lo) + x(hi)) / 2, y: y + 28, 'text-anchor': 'middle', class: 'label', text: label }));
  if (key) explainSvg(g, key);
  return g;
}

/** A vertical axis at `x0` showing [lo, hi] of the scale `y` by its two ends and a label. */
export function yAxis({ y, lo, hi, x0, label, key, role = 'y-axis' }) {
  const g = s('g', { class: 'axis', dataset: { role } });
  g.append(s('line', { x1: x0, x2: x0, y1: y(lo), y2: y(hi) }));
  const ends = lo === hi ? [lo] : [lo, hi];
  for (const v of ends) {
    g.append(
      s('text', { x: x0 - 4, y: y(v) + 4, 'text-anchor': 'end', text: fmt(v, 3), dataset: { value: String(v) } }),
    );
  }
  if (label) g.append(s('text', { x: x0 + 6, y: y(hi) + 10, class: 'label', text: label }));
  if (key) explainSvg(g, key);
  return g;
}

/** Where a mouse event is in the SVG's own coordinates (its viewBox). */
export function svgPoint(svgEl, event) {
  const m = svgEl.getScreenCTM();
  if (!m) return { x: 0, y: 0 };
  const p = new DOMPoint(event.clientX, event.clientY).matrixTransform(m.inverse());
  return { x: p.x, y: p.y };
}
