// Small DOM helpers. Text is only ever set as text (textContent or a text node's data, never
// innerHTML), so scene and link text cannot become markup.

/** Creates an element: h('button', { type: 'button', onclick }, 'text', child, ...). */
export function h(tag, props = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(props ?? {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
    else if (k === 'class') el.className = v;
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else if (k === 'style') Object.assign(el.style, v);
    else if (k === 'text') el.textContent = String(v);
    else if (k in el && typeof v !== 'string') el[k] = v;
    else el.setAttribute(k, v === true ? '' : String(v));
  }
  append(el, children);
  return el;
}

function append(el, children) {
  for (const c of children.flat()) {
    if (c === undefined || c === null || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
}

/** Replaces the children of `el`. */
export function fill(el, ...children) {
  el.replaceChildren();
  append(el, children);
  return el;
}

export const $ = (id) => document.getElementById(id);

/** A number with `digits` significant digits ("–" for null/undefined, "∞" for Infinity). */
export function fmt(x, digits = 4) {
  if (x === null || x === undefined) return '–';
  if (typeof x !== 'number') return String(x);
  if (!Number.isFinite(x)) return Number.isNaN(x) ? 'NaN' : x > 0 ? '∞' : '−∞';
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a >= 1e6 || a < 1e-4) return x.toExponential(digits - 1).replace('e+', 'e');
  return Number(x.toPrecision(digits)).toString();
}

/**
 * Sets the text of `el` (which holds text only), writing into its text node when it has
 * one: the browser then re-lays out that text alone, where textContent would replace the
 * node (a new layout object, its style recomputed) on every slider frame.
 */
export function setText(el, text) {
  const t = el.firstChild;
  if (t && t.nodeType === Node.TEXT_NODE && !t.nextSibling) {
    if (t.data !== text) t.data = text;
  } else if (el.textContent !== text) {
    el.textContent = text;
  }
}

/** A <span> showing fmt(x) that keeps the exact number in data-value (for tests and copying). */
export function num(x, digits = 4) {
  return h(
    'span',
    { class: 'num', dataset: { value: x === null || x === undefined ? 'null' : String(x) } },
    fmt(x, digits),
  );
}

let uid = 0;
/** A unique id for label/for pairs. */
export const nextId = (prefix = 'id') => `${prefix}-${++uid}`;

/** A labelled control row: <label for> text, control, optional trailing nodes. */
export function row(labelText, control, ...rest) {
  if (!control.id) control.id = nextId('c');
  return h('div', { class: 'row' }, h('label', { for: control.id }, labelText), control, ...rest);
}

/** A number input. */
export function numberInput(value, { min, max, step = 'any', label } = {}) {
  return h('input', {
    type: 'number',
    value: String(value),
    min,
    max,
    step,
    'aria-label': label,
    inputmode: 'decimal',
  });
}

/** A <select> with [value, label] options. */
export function select(options, value, props = {}) {
  const el = h(
    'select',
    props,
    options.map(([v, l]) => h('option', { value: v }, l)),
  );
  el.value = value;
  return el;
}

/** Triggers a download of `data` (a Blob or a data: URL) as `filename`. */
export function download(data, filename) {
  const url = data instanceof Blob ? URL.createObjectURL(data) : data;
  const a = h('a', { href: url, download: filename, hidden: true });
  document.body.append(a);
  a.click();
  a.remove();
  if (data instanceof Blob) setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** Copies text to the clipboard; resolves true on success, false when not allowed. */
export async function copyText(text) {
  try {
    await navigator.clipboard.writeText(text);
    return true;
  } catch {
    return false;
  }
}
