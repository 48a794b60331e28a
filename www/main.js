// The page: starts SyngraspApp on the canvas, opens the scene of the share link (or the
// default scene), builds the panels and publishes `window.syngrasp` (README, "The page").
// Text that comes from a scene, a file or the engine is only ever set with textContent.

import { LOCAL_PREFIX, loadStoredFragment, SceneHistory } from './scene-history.js';
import { SyngraspApp } from './syngrasp-app.js';
import { createAnalysisPanel } from './ui/analysis-panel.js';
import { $, download, fill, h, setText } from './ui/dom.js';
import { createExamplesPanel } from './ui/examples-panel.js';
import { installExplanations } from './ui/explain.js';
import { createGraspPanel } from './ui/grasp-panel.js';
import { createHandPanel } from './ui/hand-panel.js';
import { createInspector } from './ui/inspector.js';
import { pngOf, setupLecture } from './ui/lecture.js';
import { createPlannerPanel } from './ui/planner-panel.js';
import { createSpectrumCharts } from './ui/spectrum-charts.js';
import { createSweepPanel } from './ui/sweep-panel.js';
import { readUrlFlags } from './url-flags.js';

const canvas = $('view');
// The embed view (?embed=1, README "Embedding"): the view, its legend and the key numbers only.
if (readUrlFlags().embed) document.body.classList.add('embed');

let app = null;
let panels = null;
/** Undo, redo and the address bar (scene-history.js); made once the first scene is open. */
let sceneHistory = null;
/** Presentation mode, framing and pictures (ui/lecture.js). */
let lecture = null;
let resolveReady;
let rejectReady;
const ready = new Promise((resolve, reject) => {
  resolveReady = resolve;
  rejectReady = reject;
});
ready.catch(() => {}); // the failure is shown on the page; callers may still await it

function need() {
  if (!app || !panels) throw new Error('syngrasp is not ready yet (await window.syngrasp.ready)');
  return app;
}

/** Runs an edit now and resolves with the report (rejects with the core's message). */
const editNow = async (f, kind) => {
  need().edit(f, kind);
  return app.report();
};

window.syngrasp = Object.freeze({
  ready,
  scene: () => need().scene(),
  load: async (scene) => need().load(scene),
  report: () => {
    // Pending arrow-key steps finish first: the report is always the complete analysis.
    need().settle();
    return app.report();
  },
  shareUrl: () => need().shareUrl(),
  summary: () => need().summary(),
  state: () => need().state(),
  setJoint: (i, v) => editNow((s) => s.set_joint(i, v), 'analysis'),
  setSynergy: (k, z) => editNow((s) => s.set_synergy(k, z), 'analysis'),
  setPose: (position, degrees = [0, 0, 0]) => editNow((s) => s.set_pose(...position, ...degrees), 'analysis'),
  setObject: (object) => editNow((s) => s.set_object(JSON.stringify(object))),
  addContact: (contact) => editNow((s) => s.add_contact(JSON.stringify(contact))),
  removeContact: (i) => editNow((s) => s.remove_contact(i)),
  setContact: (i, contact) => editNow((s) => s.set_contact(i, JSON.stringify(contact))),
  closeHand: async (mode = 'joints') => JSON.parse(need().edit((s) => s.close_hand(mode))),
  openHand: () => editNow((s) => s.open_hand()),
  setLayer: (name, on) => need().setLayer(name, on),
  layers: () => need().layers(),
  wrenchInset: () => need().wrenchInset(),
  runExample: (name) => {
    need();
    return panels.examples.run(name);
  },
  plan: (opts = {}) => {
    need();
    return panels.planner.run(opts);
  },
  /**
   * Sweeps a slider ({synergy: k, n} or {joint: i, n}); resolves with the arrays of length
   * n and `thread`, where it ran ('worker', or 'main' without a worker).
   */
  sweep: async (spec = {}) => {
    const r = await need().sweep(spec);
    const { values, quality, epsilon_l1, force_closure, thread } = r;
    return { values, quality, epsilon_l1, force_closure, thread };
  },
  /** Runs a sweep from the Sweep panel (drawn there); resolves with its result. */
  sweepPanel: (spec = {}) => {
    need();
    return panels.sweep.run(spec);
  },
  /** The singular values {G, J} of the current analysis. */
  spectra: () => need().spectra(),
  bench: (reps = 100) => need().bench(reps),
  timings: () => need().timings(),
  clearTimings: () => need().clearTimings(),
  /**
   * Draws the view now, over the whole drawing buffer (also during a drag). The canvas
   * keeps its pixels only until the frame is shown, so read it (drawImage, toDataURL) in
   * the same task as this call.
   */
  draw: () => need().renderNow({ fullSize: true }),
  /** Whether the view draws draft frames now (lower resolution, coarser meshes: during a drag). */
  draft: () => need().draft,
  /** For measurements: each frame waits for the GPU (reads a pixel back) before it is timed. */
  syncFrames: (on) => {
    need().syncFrames = Boolean(on);
  },
  analysisCount: () => need().analysisCount(),
  pick: (x, y) => need().pick(x, y),
  project: (p) => need().project(p),
  /** Goes one edit back (resolves with the report; unchanged when there is nothing to undo). */
  undo: async () => {
    need();
    sceneHistory.undo();
    return app.report();
  },
  /** Goes one undone edit forward again (resolves with the report). */
  redo: async () => {
    need();
    sceneHistory.redo();
    return app.report();
  },
  /** A PNG of the view ({scale: 2, background: 'white', as: 'dataurl' | 'blob'}; see ui/lecture.js). */
  png: (opts = {}) => pngOf(need(), opts),
  /** Frames the scene so that it fills the view (key F). */
  frame: () => need().frameView(),
  /** Presentation mode on (true) or off (false); resolves with whether it is on. */
  present: async (on = true) => {
    need();
    if (on) lecture.enter();
    else lecture.leave();
    return lecture.active();
  },
  /** Where the last planner run ran: 'worker' or 'main'. */
  plannerThread: () => need().plannerThread,
  /** Runs "Grasp it" (the planner on the object; loads the best grasp); resolves with the candidate. */
  graspIt: () => {
    need();
    return panels.grasp.graspIt();
  },
  /** For tests: {palmCorners, linkThickness} of the drawing. */
  drawingInfo: () => need().drawingInfo(),
});

function showMessage(text) {
  $('message-text').textContent = text;
  $('message').hidden = false;
}

const onError = (e) => showMessage(e instanceof Error ? e.message : String(e));

let statusTimer = 0;
function setStatus(text, { sticky = false } = {}) {
  const status = $('status');
  status.textContent = text;
  status.hidden = !text;
  clearTimeout(statusTimer);
  if (text && !sticky) statusTimer = setTimeout(() => setStatus(''), 5000);
}

let legendEntries = [];
function legendColors() {
  return Object.fromEntries(legendEntries.map((e) => [e.role, e.color]));
}

let legendKey = '';
/** The legend's detail elements, by role (the ellipsoids' semi-axes, which change every slider frame). */
let legendDetails = new Map();
function showLegend() {
  const entries = app.legend();
  legendEntries = entries;
  // Rebuilt only when the entries themselves change; the details (text) are updated in place.
  const key = JSON.stringify(entries.map(({ role, label, color, detail }) => [role, label, color, detail != null]));
  if (key === legendKey) {
    for (const { role, detail } of entries) {
      const d = legendDetails.get(role);
      if (d) setText(d, detail);
    }
    return;
  }
  legendKey = key;
  legendDetails = new Map();
  const list = $('legend');
  list.replaceChildren(
    ...entries.map(({ role, label, color, detail }) => {
      const item = document.createElement('li');
      item.dataset.role = role;
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.backgroundColor = color;
      item.append(swatch, document.createTextNode(label));
      if (detail != null) {
        const d = document.createElement('span');
        d.className = 'detail';
        d.textContent = detail;
        item.append(d);
        legendDetails.set(role, d);
      }
      return item;
    }),
  );
  list.hidden = list.childElementCount === 0;
}

let insetKey = '';
/** The labels of the wrench-space inset over its viewports (or its note without force closure). */
function showWrenchInset() {
  const inset = app.wrenchInset();
  const box = $('wrench-inset');
  box.hidden = !inset.on;
  const eps = inset.force_closure ? `ε = ${inset.epsilon.toPrecision(3)} (ball)` : '';
  const key = JSON.stringify([inset.on, inset.note, inset.panels, eps]);
  if (!inset.on || key === insetKey) return;
  insetKey = key;
  const view = $('view');
  const [x0, y0, w, hgt] = [view.offsetLeft, view.offsetTop, view.clientWidth, view.clientHeight];
  const at = (el, p, top) => {
    el.style.left = `${x0 + p.left * w + 4}px`;
    el.style.top = `${y0 + (1 - p.bottom - (top ? p.size_y : 0)) * hgt + (top ? 2 : -20)}px`;
    return el;
  };
  const labels = inset.panels.map((p, i) =>
    at(h('p', { class: 'inset-label', id: `inset-label-${i}` }, p.label), p, true),
  );
  if (eps && inset.panels[0])
    labels.push(at(h('p', { class: 'inset-label', id: 'inset-eps' }, eps), inset.panels[0], false));
  const note = inset.note ? [h('p', { class: 'inset-note', id: 'inset-note' }, `Wrench space: ${inset.note}.`)] : [];
  box.replaceChildren(...labels, ...note);
}

function buildLayers() {
  const on = app.layers();
  // The layers' names and labels come from the engine (interaction::layers).
  fill(
    $('layers'),
    h('legend', {}, 'Show in the view'),
    app.layerList().map(({ name: key, label }) => {
      const box = h('input', { type: 'checkbox', id: `layer-${key}`, checked: Boolean(on[key]) });
      box.addEventListener('change', () => {
        try {
          app.setLayer(key, box.checked);
        } catch (e) {
          onError(e);
        }
      });
      return h('label', { class: 'check' }, box, label);
    }),
  );
}

function setupTabs(onShow) {
  const tabs = [...document.querySelectorAll('#tabs [role=tab]')];
  const select = (tab, focus = false) => {
    for (const t of tabs) {
      const on = t === tab;
      t.setAttribute('aria-selected', String(on));
      t.tabIndex = on ? 0 : -1;
      $(t.getAttribute('aria-controls')).hidden = !on;
    }
    if (focus) tab.focus();
    onShow(tab.id);
  };
  tabs.forEach((t, i) => {
    t.addEventListener('click', () => select(t));
    t.addEventListener('keydown', (e) => {
      const moves = { ArrowRight: i + 1, ArrowLeft: i - 1, Home: 0, End: tabs.length - 1 };
      if (!(e.key in moves)) return;
      e.preventDefault();
      select(tabs[(moves[e.key] + tabs.length) % tabs.length], true);
    });
  });
}

/** Opens the scene of `fragment`, or the default scene (with a visible message) when it cannot be decoded or analysed. */
function openFragment(fragment) {
  if (fragment.startsWith(LOCAL_PREFIX)) {
    const stored = loadStoredFragment(fragment.slice(LOCAL_PREFIX.length));
    if (stored === null) {
      showMessage(
        'This link names a scene that was kept in this browser’s storage (too large for an address), and it is no longer there. Showing the default scene instead.',
      );
      app.load(app.defaultScene());
      return;
    }
    showStoredNotice(fragment.slice(LOCAL_PREFIX.length));
    fragment = stored;
  }
  if (fragment) {
    try {
      app.load(app.decodeShare(fragment));
      return;
    } catch (e) {
      showMessage(`This share link could not be opened: ${e.message}. Showing the default scene instead.`);
    }
  }
  app.load(app.defaultScene());
}

/** Says (or stops saying) that the address names a scene kept in localStorage under `key`. */
function showStoredNotice(key, error = null) {
  const notice = $('stored-notice');
  if (error) {
    notice.textContent = `This scene is too large for the address bar and could not be kept in this browser’s storage (${error.message}): export it as JSON to keep it.`;
    notice.hidden = false;
    return;
  }
  notice.hidden = !key;
  notice.textContent = key
    ? `This scene is too large for the address bar: it is kept in this browser’s storage (key ${key}), and the address points to it. The link works only in this browser; export the scene as JSON to share it.`
    : '';
}

/** Whether keyboard focus is in a text field (where Ctrl+Z edits the text). */
function inTextField(el) {
  if (!el) return false;
  if (el.isContentEditable || el.tagName === 'TEXTAREA' || el.tagName === 'SELECT') return true;
  if (el.tagName !== 'INPUT') return false;
  return !['range', 'checkbox', 'radio', 'button', 'submit', 'reset', 'color', 'file'].includes(el.type);
}

function setupHistory() {
  sceneHistory = new SceneHistory(app, {
    isInteracting: () => app.interacting,
    onStored: (key, error) => showStoredNotice(key, error),
    onHistory: ({ canUndo, canRedo }) => {
      $('undo').disabled = !canUndo;
      $('redo').disabled = !canRedo;
    },
    urlMax: readUrlFlags().urlMax,
  });
  const run = (f) => {
    try {
      f();
    } catch (e) {
      onError(e);
    }
  };
  $('undo').addEventListener('click', () => run(() => sceneHistory.undo()));
  $('redo').addEventListener('click', () => run(() => sceneHistory.redo()));
  document.addEventListener('keydown', (e) => {
    if (!(e.ctrlKey || e.metaKey) || e.altKey || inTextField(document.activeElement)) return;
    const key = e.key.toLowerCase();
    if (key === 'z' && !e.shiftKey) {
      e.preventDefault();
      run(() => sceneHistory.undo());
    } else if ((key === 'z' && e.shiftKey) || (key === 'y' && !e.shiftKey)) {
      e.preventDefault();
      run(() => sceneHistory.redo());
    }
  });
}

async function share() {
  const url = app.shareUrl();
  history.replaceState(null, '', url);
  sceneHistory?.addressHandled();
  try {
    await navigator.clipboard.writeText(url);
    setStatus('Share link copied to the clipboard (it is also in the address bar).');
  } catch {
    setStatus('The share link is in the address bar.');
  }
}

function sceneFileName() {
  const s = app.scene();
  const name = (s.name || s.hand.model || s.hand.name || 'scene').replace(/[^A-Za-z0-9_.-]+/g, '-').slice(0, 60);
  return `syngrasp-${name}.json`;
}

function setupFiles() {
  const input = $('import-file');
  input.addEventListener('change', async () => {
    const file = input.files?.[0];
    input.value = '';
    if (!file) return;
    try {
      app.load(await file.text());
      setStatus(`Opened ${file.name}.`);
    } catch (e) {
      showMessage(`${file.name} could not be opened: ${e.message}`);
    }
  });
  $('export-json').addEventListener('click', () => {
    try {
      download(new Blob([`${JSON.stringify(app.scene(), null, 1)}\n`], { type: 'application/json' }), sceneFileName());
    } catch (e) {
      onError(e);
    }
  });
}

let inspectorTimer = 0;
function onChange(kind) {
  if (!panels) return;
  const state = app.state();
  if (kind === 'structure') {
    panels.hand.rebuild(state);
    panels.grasp.rebuild(state);
  } else {
    panels.hand.update(state);
    panels.grasp.update(state);
  }
  showLegend();
  showWrenchInset();
  panels.analysis.update(app.summary(), state);
  panels.spectra?.update();
  if (kind === 'structure') panels.sweep?.rebuild(state);
  else panels.sweep?.update(state);
  if (kind !== 'layers') sceneHistory?.changed();
  // The inspector parses the whole report: not on every slider frame.
  clearTimeout(inspectorTimer);
  inspectorTimer = setTimeout(() => panels?.inspector.update(), kind === 'analysis' ? 150 : 0);
}

async function boot() {
  installExplanations();
  $('message-close').addEventListener('click', () => {
    $('message').hidden = true;
  });
  try {
    app = await SyngraspApp.create(canvas, {
      onPanic: (e) => {
        showMessage(e.message);
        canvas.classList.add('dead');
      },
      onChange: (kind) => onChange(kind),
      onPick: (pick) => {
        if (panels.grasp.addPicked(pick)) setPickMode(false);
      },
      onError,
    });
  } catch (e) {
    showMessage(e.message);
    setStatus('');
    canvas.hidden = true;
    rejectReady(e);
    return;
  }
  if (app.viewerError) {
    showMessage(app.viewerError.message);
    canvas.hidden = true;
  }
  const onStatus = (t) => setStatus(t);
  try {
    panels = {
      hand: createHandPanel($('panel-hand'), app, { onError }),
      grasp: createGraspPanel($('panel-grasp'), app, { onError, onStatus }),
      analysis: createAnalysisPanel($('analysis-cards'), {
        colors: legendColors,
        exactLinf: () => app.exactLinf,
        onExactLinf: (on) => {
          try {
            app.setExactLinf(on);
          } catch (e) {
            onError(e);
          }
        },
      }),
      inspector: createInspector($('panel-inspector'), app, { onStatus }),
      planner: createPlannerPanel($('panel-planner'), app, { onError, onStatus }),
      examples: createExamplesPanel($('panel-examples'), app, { onError, onStatus }),
      sweep: createSweepPanel($('panel-sweep'), app, { onError, onStatus }),
      spectra: createSpectrumCharts($('sv-charts'), app),
    };
    setupTabs((id) => panels.inspector.setVisible(id === 'tab-inspector'));
    openFragment(location.hash.slice(1));
  } catch (e) {
    showMessage(e.message);
    rejectReady(e);
    return;
  }
  buildLayers();
  setupHistory();
  $('reset-view').addEventListener('click', () => {
    try {
      app.resetView();
    } catch (e) {
      showMessage(e.message);
    }
  });
  $('pick-mode').addEventListener('click', () => setPickMode(!app.pickMode));
  $('share').addEventListener('click', () => share().catch((e) => showMessage(e.message)));
  setupFiles();
  lecture = setupLecture(app, { onError, setStatus });
  window.addEventListener('hashchange', () => {
    sceneHistory?.addressHandled();
    try {
      openFragment(location.hash.slice(1));
    } catch (e) {
      showMessage(e.message);
    }
  });
  setStatus('');
  if (app.viewerError) rejectReady(app.viewerError);
  else resolveReady();
}

function setPickMode(on) {
  app.pickMode = on;
  const b = $('pick-mode');
  b.setAttribute('aria-pressed', String(on));
  canvas.classList.toggle('picking', on);
  $('hint').textContent = on
    ? 'Click a link of the hand to add a contact there (the type chosen in “Add a contact”). Press the button again to stop.'
    : 'Drag: orbit · wheel: zoom · right-drag or shift-drag: pan';
}

boot();
