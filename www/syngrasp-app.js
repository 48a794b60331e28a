// SyngraspApp: the one JavaScript object that owns the wasm handles (the engine module,
// the Session holding the scene and its analysis, the three-d Viewer, planner runs).
// Every edit goes through the Session, which analyses once; the Viewer draws from the
// Session, so nothing is analysed twice. Slider edits are queued and applied once per
// animation frame (the latest value wins), followed in the same frame by the panels'
// update and the redraw. It never writes scene text into the page: callers show what it
// returns with textContent.

import init, * as wasm from './pkg/syngrasp.js';

/** A startup failure, with `kind` = 'wasm' | 'webgl' and a plain-words message. */
export class StartupError extends Error {
  constructor(kind, message, cause) {
    super(message, { cause });
    this.name = 'StartupError';
    this.kind = kind;
  }
}

/** The Rust code panicked: the module is dead, the page has to be reloaded. */
export class PanicError extends Error {
  constructor(message) {
    super(`The grasp engine crashed (${message}). Reload the page to start again.`);
    this.name = 'PanicError';
  }
}

function messageOf(e) {
  return e instanceof Error ? e.message : String(e);
}

/**
 * Whether to antialias the view: yes, except on a software renderer (SwiftShader,
 * llvmpipe), where multisampling doubles the cost of every frame. `?aa=1` / `?aa=0` in
 * the address force it.
 */
function antialiasing() {
  const forced = new URLSearchParams(location.search).get('aa');
  if (forced === '0' || forced === '1') return forced === '1';
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    const info = gl?.getExtension('WEBGL_debug_renderer_info');
    const renderer = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
    return !/swiftshader|llvmpipe|software/i.test(renderer);
  } catch {
    return true;
  }
}

/**
 * Draft frames while the user drags a slider or the camera: the viewer draws them at this
 * fraction of the drawing buffer's width and height, with coarser meshes; the frame after
 * the drag is full resolution again. The drawing buffer keeps its size throughout
 * (resizing it makes the browser wait for the GPU: at the drag's start and again at its
 * release). `?draft=0.5` in the address sets the fraction, `?draft=1` turns drafts off.
 */
function draftScale() {
  const forced = Number(new URLSearchParams(location.search).get('draft'));
  return forced > 0 && forced <= 1 ? forced : DRAFT_SCALE;
}
const DRAFT_SCALE = 0.5;

/**
 * Where a draft frame goes. Where CSS `object-view-box` works (Chromium), into the
 * drawing buffer's lower-left corner, and the canvas shows only that corner, stretched by
 * the compositor: no extra GPU work. Elsewhere, or with `?draftfit=stretch`, the viewer
 * stretches it over the drawing buffer itself (a blit: a few ms on a software renderer).
 */
function draftInPlace() {
  if (new URLSearchParams(location.search).get('draftfit') === 'stretch') return false;
  return typeof CSS === 'object' && typeof CSS.supports === 'function' && CSS.supports('object-view-box', 'inset(1px 1px 0px 0px)');
}

/**
 * A wheel zoom stays a draft until the wheel has been still this long (ms); `?wheelsettle=ms`
 * in the address sets it (the tests lengthen it, to see the draft on a slow machine).
 */
const WHEEL_SETTLE_MS = 150;

/**
 * Arrow-key steps on a slider analyse and draw like a drag until the keys have been still
 * this long (ms); then one full analysis and a full-size frame. `?keysettle=ms` in the
 * address sets it (the tests lengthen it, to see the steps before they settle).
 */
const KEY_SETTLE_MS = 300;

/** A positive number of milliseconds from the address's `name` parameter, else `fallback`. */
function settleMs(name, fallback) {
  const forced = Number(new URLSearchParams(location.search).get(name));
  return forced > 0 ? forced : fallback;
}

/**
 * A press on the view that moves less than this (CSS pixels, summed over the moves) is a
 * click (it may pick a link); beyond it the press is a camera drag, drawn in drafts.
 */
const CLICK_SLOP = 4;

/** How many frame timings are kept. */
const TIMINGS_KEPT = 500;

export class SyngraspApp {
  #canvas;
  #viewer;
  #session = null;
  #frame = 0;
  #pending = new Map();
  #pendingSince = 0;
  #events = new AbortController();
  #resize = null;
  /**
   * The canvas's CSS size [width, height] as the ResizeObserver last saw it (null before):
   * reading clientWidth in a frame would force a layout of the panels just updated.
   */
  #cssSize = null;
  #drag = null;
  /** The timer that ends arrow-key steps on a slider (keyStep): non-zero while stepping by keys. */
  #keyTimer = 0;
  #panic = null;
  #onPanic;
  #onChange;
  #onPick;
  #onError;
  #timings = [];
  #planRun = null;
  #interacting = false;
  #draft = false;
  /** The resolution the last frame was drawn at ([width, height]). */
  #drawn = [0, 0];
  #draftScale = draftScale();
  #draftInPlace = draftInPlace();
  /** The canvas's object-view-box: '' (the whole drawing buffer) or the corner a draft is in. */
  #viewBox = '';
  #keySettleMs = settleMs('keysettle', KEY_SETTLE_MS);
  #wheelSettleMs = settleMs('wheelsettle', WHEEL_SETTLE_MS);
  #wheelTimer = 0;
  /** When set, a frame reads back one pixel so that its time includes the GPU's work. */
  syncFrames = false;
  /** When set, a click on the view picks a link (onPick) instead of only orbiting. */
  pickMode = false;

  /**
   * Loads the wasm module and creates the viewer on `canvas`.
   * Throws a StartupError of kind 'wasm' when WebAssembly cannot run. When WebGL2 is
   * missing the app still analyses scenes; `viewerError` then says why nothing is drawn.
   */
  static async create(canvas, { onPanic = () => {}, onChange = () => {}, onPick = () => {}, onError = () => {} } = {}) {
    if (typeof WebAssembly !== 'object' || typeof WebAssembly.instantiate !== 'function') {
      throw new StartupError('wasm', 'This page needs WebAssembly, which this browser does not support or has turned off.');
    }
    try {
      await init();
    } catch (e) {
      throw new StartupError('wasm', `The grasp engine (WebAssembly) could not be loaded: ${messageOf(e)}`, e);
    }
    let viewer = null;
    let viewerError = null;
    try {
      viewer = wasm.Viewer.with_antialias(canvas, antialiasing());
    } catch (e) {
      viewerError = new StartupError('webgl', `The 3-D view needs WebGL2, which is not available here (${messageOf(e)}). The analysis still works.`, e);
    }
    return new SyngraspApp(canvas, viewer, viewerError, { onPanic, onChange, onPick, onError });
  }

  constructor(canvas, viewer, viewerError, { onPanic, onChange, onPick, onError }) {
    this.#canvas = canvas;
    this.#viewer = viewer;
    this.viewerError = viewerError;
    this.#onPanic = onPanic;
    this.#onChange = onChange;
    this.#onPick = onPick;
    this.#onError = onError;
    if (viewer) {
      viewer.set_draft_scale(this.#draftScale);
      viewer.set_draft_in_place(this.#draftInPlace);
      this.#listen();
    }
  }

  /**
   * Calls into wasm. A panic becomes a PanicError, reported once through onPanic; after it
   * every call throws that error (the module's state can no longer be trusted). Any other
   * error becomes an Error with the core's message.
   */
  #call(f) {
    if (this.#panic) throw this.#panic;
    try {
      return f();
    } catch (e) {
      if (wasm.has_panicked()) {
        this.#panic = new PanicError(wasm.panic_message() || messageOf(e));
        this.#stop();
        this.#viewer = null;
        this.#session = null;
        this.#onPanic(this.#panic);
        throw this.#panic;
      }
      throw e instanceof Error ? e : new Error(messageOf(e));
    }
  }

  /** Runs an input handler: a panic is already shown by onPanic, anything else goes to onError. */
  #handle(f) {
    try {
      return f();
    } catch (e) {
      if (!(e instanceof PanicError)) this.#onError(e);
      return undefined;
    }
  }

  #need() {
    if (!this.#session) throw new Error('no scene is loaded yet');
    return this.#session;
  }

  /** The scene the page opens with (an object). */
  defaultScene() {
    return JSON.parse(this.#call(() => wasm.default_scene()));
  }

  /**
   * Opens a scene (object or JSON text): analyses it, shows it, redraws. Returns the
   * report. On bad input it throws the core's message ("q: expected 20 values, got 2")
   * and keeps the previous scene. The camera frames the new scene unless `keepView`.
   */
  load(scene, { keepView = false } = {}) {
    let text;
    if (typeof scene === 'string') text = scene;
    else if (scene !== null && typeof scene === 'object') text = JSON.stringify(scene);
    else throw new TypeError('a scene is an object or JSON text');
    // Whatever is pending (key steps, a drag's last edit and its full analysis) finishes
    // first, so that a rejected scene leaves the session complete, not in drag mode.
    this.settle();
    if (this.#interacting && this.#session) {
      this.#interacting = false;
      this.#call(() => this.#session.end_interaction());
    }
    if (this.#session) this.#call(() => this.#session.load(text));
    else this.#session = this.#call(() => new wasm.Session(text));
    this.#pending.clear();
    this.#interacting = false;
    this.#updateDraft();
    this.#show(keepView);
    this.renderNow();
    this.#onChange('structure');
    return this.report();
  }

  /**
   * Applies an edit now: `f(session)` calls Session methods (one analysis), then the
   * view and the panels follow. `kind` 'structure' when contacts, hand or synergies
   * changed (the panels rebuild their lists), else 'analysis'. Throws the core's message
   * on bad input (the session keeps its state). Returns what `f` returned.
   */
  edit(f, kind = 'structure', { keepView = true } = {}) {
    this.settle();
    const s = this.#need();
    const out = this.#call(() => f(s));
    this.#show(keepView);
    this.requestRender();
    this.#onChange(kind);
    return out;
  }

  /**
   * Queues a slider edit for the next animation frame: `f(session)` runs then, the last
   * one queued under `key` winning. One frame applies every queued edit, updates the
   * panels once and draws once.
   */
  schedule(key, f) {
    if (!this.#session) return;
    if (this.#pending.size === 0) this.#pendingSince = performance.now();
    this.#pending.set(key, f);
    this.#requestFrame();
  }

  /**
   * A slider drag starts: until endInteraction(), analyses skip the wrench-space hull
   * (force closure and epsilon keep their last values, marked as such), so that every
   * frame stays short.
   */
  beginInteraction() {
    if (!this.#session || this.#interacting || this.#panic) return;
    // A previous drag's full analysis still queued would end this one: this drag's
    // release analyses in full instead.
    this.#pending.delete('~end');
    this.#interacting = true;
    this.#session.begin_interaction();
    this.#updateDraft();
  }

  /**
   * An arrow-key step on a slider (called on its keydown): like a drag, analyses skip the
   * hull and frames are drafts, until KEY_SETTLE_MS after the last step, when the posture
   * is analysed in full once and drawn at full size (a slider's own `change` events, which
   * every key step fires, do not end it).
   */
  keyStep() {
    if (!this.#session || this.#panic) return;
    // During a pointer drag the keys change nothing: its release ends it.
    if (this.#interacting && !this.#keyTimer) return;
    this.beginInteraction();
    if (!this.#interacting) return;
    clearTimeout(this.#keyTimer);
    this.#keyTimer = setTimeout(() => {
      this.#keyTimer = 0;
      this.endInteraction();
    }, this.#keySettleMs);
  }

  /**
   * Finishes pending key steps now: their queued edits and the full analysis run at once
   * (window.syngrasp.report() and every direct edit call this, so they always see the
   * complete analysis, as `syngrasp analyze` prints it).
   */
  settle() {
    if (this.#keyTimer) {
      this.#endKeySteps();
      this.endInteraction();
    }
    if (this.#pending.size > 0) this.#handle(() => this.#runFrame());
  }

  #endKeySteps() {
    clearTimeout(this.#keyTimer);
    this.#keyTimer = 0;
  }

  /** The drag ended: the next frame analyses the final posture in full (once), at full size. */
  endInteraction() {
    if (!this.#interacting || this.#keyTimer) return;
    this.#interacting = false;
    this.#updateDraft();
    this.schedule('~end', (s) => s.end_interaction());
  }

  /**
   * Turns draft frames (see DRAFT_SCALE) on or off from the app's state: they are on while
   * a slider is dragged or stepped by keys, the camera is dragged (past CLICK_SLOP) or a
   * wheel zoom has not settled. Called wherever that state changes. Turning them off
   * redraws at full size on the next animation frame.
   */
  #updateDraft() {
    const cameraDrag = this.#drag !== null && this.#drag.moved >= CLICK_SLOP;
    const on = this.#interacting || this.#keyTimer !== 0 || cameraDrag || this.#wheelTimer !== 0;
    const draft = on && this.#draftScale < 1;
    if (draft === this.#draft || !this.#viewer || this.#panic) return;
    this.#draft = draft;
    this.#handle(() => this.#call(() => this.#viewer.set_draft(draft)));
    this.requestRender();
  }

  /** Whether frames are drafts now (a slider or the camera is being dragged). */
  get draft() {
    return this.#draft;
  }

  #requestFrame() {
    if (this.#frame || this.#panic) return;
    this.#frame = requestAnimationFrame(() => {
      this.#frame = 0;
      this.#handle(() => this.#runFrame());
    });
  }

  #runFrame() {
    const start = performance.now();
    // Measuring with the GPU: first wait for what it still has queued (the compositing of
    // the previous frame), so that `render` is this frame's own drawing.
    if (this.syncFrames && this.#pending.size > 0) this.#sync();
    const t0 = performance.now();
    let edits = 0;
    let analysed = t0;
    if (this.#pending.size > 0 && this.#session) {
      const keys = [...this.#pending.keys()];
      const queued = [...this.#pending.values()];
      const since = this.#pendingSince;
      this.#pending.clear();
      const before = this.#session.analysis_count();
      try {
        for (const f of queued) this.#call(() => f(this.#session));
      } catch (e) {
        if (e instanceof PanicError) throw e;
        this.#onError(e);
      }
      edits = this.#session.analysis_count() - before;
      analysed = performance.now();
      this.#show(true);
      const shown = performance.now();
      this.#onChange('analysis');
      const panels = performance.now();
      this.renderNow();
      if (this.syncFrames) this.#sync();
      const drawn = performance.now();
      this.#timings.push({
        keys, analyses: edits, draft: this.#draft, size: this.#drawn, buffer: [this.#canvas.width, this.#canvas.height],
        inputToFrame: drawn - since, wait: start - since, gpuWait: t0 - start,
        analysis: analysed - t0, viewer: shown - analysed, panels: panels - shown, render: drawn - panels, total: drawn - t0,
      });
      if (this.#timings.length > TIMINGS_KEPT) this.#timings.shift();
      return;
    }
    this.renderNow();
  }

  /** Waits for the GPU: reads one pixel back (only for measurements). */
  #sync() {
    const gl = this.#canvas.getContext('webgl2');
    if (gl) gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
  }

  /**
   * Frame timings of queued edits (ms): inputToFrame (from the first input of the frame to
   * the end of its drawing), wait (for the animation frame), gpuWait (with syncFrames: for
   * the GPU to finish earlier work), analysis, viewer, panels, render, total (this frame's
   * own work, analysis to drawn); draft, size (the resolution it was drawn at: a draft's
   * is smaller) and buffer (the drawing buffer's size, the same for every frame).
   */
  timings() {
    return this.#timings.map((t) => ({ ...t }));
  }

  clearTimings() {
    this.#timings = [];
  }

  /** Whether edits are waiting for the next frame. */
  get busy() {
    return this.#pending.size > 0;
  }

  #show(keepView) {
    if (this.#viewer && this.#session) this.#call(() => this.#viewer.show(this.#session, keepView));
  }

  /** The current scene in canonical form (a fresh object each call), or null before the first load. */
  scene() {
    return this.#session ? JSON.parse(this.#call(() => this.#session.scene_json())) : null;
  }

  /** The current analysis report (a fresh copy each call), as `syngrasp analyze` prints it. */
  report() {
    return this.#session ? JSON.parse(this.#call(() => this.#session.report_json())) : null;
  }

  /** The report as JSON text (serialised once per change). */
  reportText() {
    return this.#session ? this.#call(() => this.#session.report_json()) : null;
  }

  /** The numbers of the analysis panel (see Session::summary_json). */
  summary() {
    return this.#session ? JSON.parse(this.#call(() => this.#session.summary_json())) : null;
  }

  /** The scene's stiffness as JSON text (scalars or full matrices; see Session::stiffness_json). */
  stiffnessJson() {
    return this.#session ? this.#call(() => this.#session.stiffness_json()) : '';
  }

  /** The controls' state (see Session::state_json). */
  state() {
    return this.#session ? JSON.parse(this.#call(() => this.#session.state_json())) : null;
  }

  /** How many analyses the session has run. */
  analysisCount() {
    return this.#session ? this.#session.analysis_count() : 0;
  }

  /** The scene of a share fragment (with or without '#'); throws the decoder's message. */
  decodeShare(fragment) {
    return JSON.parse(this.#call(() => wasm.share_decode(fragment)));
  }

  /** This page's address (without its fragment) with the current scene as share fragment. */
  shareUrl() {
    const s = this.#need();
    const base = location.href.split('#')[0];
    return `${base}#${this.#call(() => wasm.share_encode(s.scene_json()))}`;
  }

  /** Legend entries [{role, label, color, detail}] of the drawn scene ([] without a viewer). */
  legend() {
    return this.#viewer ? JSON.parse(this.#call(() => this.#viewer.legend())) : [];
  }

  hands() {
    return this.#call(() => wasm.builtin_hands());
  }

  exampleNames() {
    return this.#call(() => wasm.example_names());
  }

  /** Runs one of the paper's examples; returns its JSON (see wasm run_example). */
  runExample(name) {
    return JSON.parse(this.#call(() => wasm.run_example(name)));
  }

  /** The engine benchmarks in this browser (JSON object). */
  bench(reps = 100) {
    return JSON.parse(this.#call(() => wasm.bench(reps)));
  }

  /** Turns a view layer on or off and redraws. */
  setLayer(name, on) {
    if (!this.#viewer) return;
    this.#call(() => this.#viewer.set_layer(name, Boolean(on)));
    this.#show(true);
    this.requestRender();
    this.#onChange('layers');
  }

  layers() {
    return this.#viewer ? JSON.parse(this.#call(() => this.#viewer.layers_json())) : {};
  }

  /** The link under a point of the view (CSS pixels relative to the canvas), or null. */
  pick(x, y) {
    if (!this.#viewer) return null;
    const sx = this.#canvas.width / Math.max(1, this.#canvas.clientWidth);
    const sy = this.#canvas.height / Math.max(1, this.#canvas.clientHeight);
    return JSON.parse(this.#call(() => this.#viewer.pick(x * sx, y * sy)));
  }

  /** Where a world point is drawn (CSS pixels relative to the canvas), or null. */
  project(p) {
    if (!this.#viewer) return null;
    const r = JSON.parse(this.#call(() => this.#viewer.project(p[0], p[1], p[2])));
    if (!r) return null;
    const sx = this.#canvas.clientWidth / Math.max(1, this.#canvas.width);
    const sy = this.#canvas.clientHeight / Math.max(1, this.#canvas.height);
    return [r[0] * sx, r[1] * sy];
  }

  /**
   * Starts a planner run on the current scene (or `scene`: its hand, posture and solid object):
   * `opts` {pregrasps, quality, seed}. Steps it in chunks of about `budgetMs`, one per
   * animation frame, calling onProgress({done, total}). Returns {promise, cancel}; the
   * promise resolves with the plan JSON (partial when cancelled, with cancelled: true).
   */
  plan(opts = {}, { onProgress = () => {}, budgetMs = 12, scene = null } = {}) {
    const s = this.#need();
    const text = scene ? JSON.stringify(scene) : s.scene_json();
    const run = this.#call(() => new wasm.PlannerRun(text, JSON.stringify(opts)));
    const previous = this.#planRun;
    this.#planRun = run;
    if (previous) previous.free();
    let cancelled = false;
    let finish;
    let fail;
    const promise = new Promise((resolve, reject) => {
      finish = resolve;
      fail = reject;
    });
    const done = (extra) => {
      try {
        finish(Object.assign(JSON.parse(this.#call(() => run.result_json())), extra));
      } catch (e) {
        fail(e);
      }
    };
    const tick = () => {
      if (run !== this.#planRun) {
        finish({ candidates: [], cancelled: true, superseded: true });
        return;
      }
      if (cancelled) {
        done({ cancelled: true });
        return;
      }
      let progress;
      try {
        progress = JSON.parse(this.#call(() => run.step(budgetMs)));
      } catch (e) {
        fail(e);
        return;
      }
      onProgress(progress);
      if (progress.done >= progress.total) done({ cancelled: false });
      else next();
    };
    // One chunk per animation frame, so the page still draws and takes input (a hidden
    // page gets no frames: then timeouts).
    const next = () => (document.hidden ? setTimeout(tick, 0) : requestAnimationFrame(tick));
    next();
    return { promise, cancel: () => { cancelled = true; } };
  }

  /** The scene (object) of a candidate of the last planner run, by pregrasp number. */
  candidateScene(pregrasp) {
    if (!this.#planRun) throw new Error('no planner run');
    return JSON.parse(this.#call(() => this.#planRun.candidate_scene(pregrasp)));
  }

  resetView() {
    if (!this.#viewer) return;
    this.#call(() => this.#viewer.reset_view());
    this.requestRender();
  }

  /** Draws on the next animation frame (several requests make one frame). */
  requestRender() {
    if (!this.#viewer) return;
    this.#requestFrame();
  }

  /**
   * Draws a frame now, with the drawing buffer sized to the canvas's CSS size. A draft
   * frame is drawn at a fraction of it (into its lower-left corner, which the canvas then
   * shows stretched, or stretched over it by the viewer; see draftInPlace), unless
   * `fullSize`, which draws this frame over the whole drawing buffer (with the meshes of
   * the moment).
   * The drawing buffer is not preserved after the frame is shown: read the canvas
   * (toDataURL, drawImage) in the same task as this call.
   */
  renderNow({ fullSize = false } = {}) {
    if (!this.#viewer) return;
    const scale = window.devicePixelRatio || 1;
    const [cw, ch] = this.#cssSize ?? [this.#canvas.clientWidth, this.#canvas.clientHeight];
    const w = Math.max(1, Math.round(cw * scale));
    const h = Math.max(1, Math.round(ch * scale));
    if (this.#canvas.width !== w) this.#canvas.width = w;
    if (this.#canvas.height !== h) this.#canvas.height = h;
    const v = this.#viewer;
    this.#call(() => v.render(w, h, fullSize));
    this.#drawn = this.#call(() => [v.drawn_width(), v.drawn_height()]);
    const [dw, dh] = this.#drawn;
    // The canvas shows the part of the drawing buffer this frame was drawn in (set with
    // the frame, so the page composites them together).
    let box = '';
    if (this.#draftInPlace && (dw !== w || dh !== h)) box = `inset(${h - dh}px ${w - dw}px 0px 0px)`;
    if (box !== this.#viewBox) {
      this.#viewBox = box;
      this.#canvas.style.objectViewBox = box;
    }
  }

  #listen() {
    const c = this.#canvas;
    const signal = this.#events.signal;
    const dpr = () => window.devicePixelRatio || 1;
    c.addEventListener('pointerdown', (e) => {
      const pan = e.button === 1 || e.button === 2 || (e.button === 0 && e.shiftKey);
      if (!pan && e.button !== 0) return;
      this.#drag = { id: e.pointerId, x: e.clientX, y: e.clientY, pan, moved: 0 };
      c.setPointerCapture(e.pointerId);
      e.preventDefault();
    }, { signal });
    c.addEventListener('pointermove', (e) => {
      const d = this.#drag;
      if (!d || d.id !== e.pointerId) return;
      const dx = (e.clientX - d.x) * dpr();
      const dy = (e.clientY - d.y) * dpr();
      d.moved += Math.abs(e.clientX - d.x) + Math.abs(e.clientY - d.y);
      d.x = e.clientX;
      d.y = e.clientY;
      this.#updateDraft();
      this.#handle(() => {
        if (d.pan || e.shiftKey) this.#call(() => this.#viewer.pan(dx, dy));
        else this.#call(() => this.#viewer.orbit(dx, dy));
        this.requestRender();
      });
    }, { signal });
    const end = (e) => {
      const d = this.#drag;
      if (!d || d.id !== e.pointerId) return;
      this.#drag = null;
      this.#updateDraft();
      if (e.type === 'pointerup' && !d.pan && d.moved < CLICK_SLOP && this.pickMode) {
        const r = c.getBoundingClientRect();
        this.#handle(() => this.#onPick(this.pick(e.clientX - r.left, e.clientY - r.top)));
      }
    };
    c.addEventListener('pointerup', end, { signal });
    c.addEventListener('pointercancel', end, { signal });
    c.addEventListener('contextmenu', (e) => e.preventDefault(), { signal });
    c.addEventListener('wheel', (e) => {
      e.preventDefault();
      const step = e.deltaMode === 1 ? 0.05 : e.deltaMode === 2 ? 1 : 0.0015;
      clearTimeout(this.#wheelTimer);
      this.#wheelTimer = setTimeout(() => {
        this.#wheelTimer = 0;
        this.#updateDraft();
      }, this.#wheelSettleMs);
      this.#updateDraft();
      this.#handle(() => {
        this.#call(() => this.#viewer.zoom(Math.exp(Math.max(-1, Math.min(1, e.deltaY * step)))));
        this.requestRender();
      });
    }, { signal, passive: false });
    c.addEventListener('keydown', (e) => {
      const k = 20 * dpr();
      const moves = {
        ArrowLeft: () => this.#viewer.orbit(-k, 0), ArrowRight: () => this.#viewer.orbit(k, 0),
        ArrowUp: () => this.#viewer.orbit(0, -k), ArrowDown: () => this.#viewer.orbit(0, k),
        '+': () => this.#viewer.zoom(0.9), '=': () => this.#viewer.zoom(0.9), '-': () => this.#viewer.zoom(1 / 0.9),
        '0': () => this.#viewer.reset_view(),
      };
      const move = moves[e.key];
      if (!move) return;
      e.preventDefault();
      this.#handle(() => {
        this.#call(move);
        this.requestRender();
      });
    }, { signal });
    // A slider drag ends wherever the pointer is released.
    for (const type of ['pointerup', 'pointercancel']) {
      window.addEventListener(type, () => this.endInteraction(), { signal });
    }
    if (typeof ResizeObserver === 'function') {
      // The callback runs after layout, so these reads cost nothing.
      this.#resize = new ResizeObserver(() => {
        this.#cssSize = [c.clientWidth, c.clientHeight];
        this.requestRender();
      });
      this.#resize.observe(c);
    }
  }

  #stop() {
    if (this.#frame) cancelAnimationFrame(this.#frame);
    this.#frame = 0;
    clearTimeout(this.#wheelTimer);
    this.#wheelTimer = 0;
    this.#endKeySteps();
    this.#pending.clear();
    this.#events.abort();
    this.#resize?.disconnect();
  }

  /** Stops drawing, removes the listeners and frees the wasm handles. */
  destroy() {
    this.#stop();
    if (!wasm.has_panicked()) {
      this.#viewer?.destroy();
      this.#session?.free();
      this.#planRun?.free();
    }
    this.#viewer = null;
    this.#session = null;
    this.#planRun = null;
  }
}
