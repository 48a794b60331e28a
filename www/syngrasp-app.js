// SyngraspApp: the one JavaScript object that owns the wasm handles (the engine module,
// the Session holding the scene and its analysis, the three-d Viewer, planner runs) and
// wires the page's parts: the address flags (url-flags.js), the interaction state
// (interaction-state.js: what is dragged, whether frames are drafts), the view's input
// (ui/camera-input.js), the frame timings (frame-timings.js) and the planner loop
// (planner-loop.js; in a worker, job-worker.js, when the page can start one).
// Every edit goes through the Session, which analyses once; the Viewer draws from the
// Session, so nothing is analysed twice. Slider edits are queued and applied once per
// animation frame (edit-queue.js; the latest value wins), followed in the same frame by the panels'
// update and the redraw. It never writes scene text into the page: callers show what it
// returns with textContent.

import { EditQueue } from './edit-queue.js';
import { EngineJobs } from './engine-jobs.js';
import { messageOf, PanicError, StartupError } from './errors.js';
import { FrameTimings } from './frame-timings.js';
import { InteractionState } from './interaction-state.js';
import init, * as wasm from './pkg/syngrasp.js';
import { attachCameraInput } from './ui/camera-input.js';
import { readUrlFlags } from './url-flags.js';
import { antialiasing, draftInPlace, viewBox } from './view-setup.js';

export { PanicError, StartupError };

export class SyngraspApp {
  #canvas;
  #viewer;
  #session = null;
  /** Slider edits for the next animation frame, and that frame's request. */
  #edits = new EditQueue({
    onFrame: () => this.#handle(() => this.#runFrame()),
    blocked: () => Boolean(this.#panic),
  });
  #events = new AbortController();
  /** The view's input (attachCameraInput), with the canvas's CSS size; null without a viewer. */
  #input = null;
  #flags = readUrlFlags();
  /** What is dragged, the key and wheel timers, whether frames are drafts. */
  #ix = new InteractionState({
    draftScale: this.#flags.draftScale,
    keySettleMs: this.#flags.keySettleMs,
    wheelSettleMs: this.#flags.wheelSettleMs,
    onDraft: (draft) => {
      this.#handle(() => this.#call(() => this.#viewer.set_draft(draft)));
      this.requestRender();
    },
  });
  #panic = null;
  #onPanic;
  #onChange;
  #onPick;
  #onError;
  #timings = new FrameTimings();
  /** Planner runs and sweeps, in the worker where there is one (engine-jobs.js). */
  #engineJobs = new EngineJobs({ call: (f) => this.#call(f) });
  /** The resolution the last frame was drawn at ([width, height]). */
  #drawn = [0, 0];
  #draftInPlace = draftInPlace(this.#flags.draftStretch);
  /** The canvas's object-view-box: '' (the whole drawing buffer) or the corner a draft is in. */
  #viewBox = '';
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
      throw new StartupError(
        'wasm',
        'This page needs WebAssembly, which this browser does not support or has turned off.',
      );
    }
    try {
      await init();
    } catch (e) {
      throw new StartupError('wasm', `The grasp engine (WebAssembly) could not be loaded: ${messageOf(e)}`, e);
    }
    let viewer = null;
    let viewerError = null;
    try {
      viewer = wasm.Viewer.with_antialias(canvas, antialiasing(readUrlFlags().antialias));
    } catch (e) {
      viewerError = new StartupError(
        'webgl',
        `The 3-D view needs WebGL2, which is not available here (${messageOf(e)}). The analysis still works.`,
        e,
      );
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
      viewer.set_draft_scale(this.#flags.draftScale);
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
    // Whatever is pending (key steps, a drag's last edit) finishes first, so that a
    // rejected scene leaves the session with the drag's last posture; the drag ends here
    // either way (its drafts too).
    this.settle();
    this.#ix.slider = false;
    try {
      if (this.#session) this.#call(() => this.#session.load(text));
      else this.#session = this.#call(() => new wasm.Session(text));
    } finally {
      // Rejected or not, the drag is over: its drafts end with it.
      this.#updateDraft();
    }
    this.#edits.clear();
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
    this.#edits.add(key, f);
  }

  /**
   * A slider drag starts: until endInteraction(), frames are drafts (url-flags.js). Every
   * frame's edit is analysed in full, the wrench space included, as `syngrasp analyze`
   * prints it.
   */
  beginInteraction() {
    if (!this.#session || this.#ix.slider || this.#panic) return;
    // A previous drag's full-size redraw still queued: this drag's release redraws.
    this.#edits.delete('~end');
    this.#ix.slider = true;
    this.#updateDraft();
  }

  /**
   * An arrow-key step on a slider (called on its keydown): like a drag, frames are drafts
   * until the key-settle time (url-flags.js) after the last step, when the posture is
   * drawn at full size (a slider's own `change` events, which every key step fires, do not
   * end it).
   */
  keyStep() {
    if (!this.#session || this.#panic) return;
    // During a pointer drag the keys change nothing: its release ends it.
    if (this.#ix.slider && !this.#ix.keyStepping) return;
    this.beginInteraction();
    if (!this.#ix.slider) return;
    this.#ix.restartKeyTimer(() => this.endInteraction());
  }

  /**
   * Finishes pending key steps now: their queued edits run at once
   * (window.syngrasp.report() and every direct edit call this, so they always see the
   * complete analysis, as `syngrasp analyze` prints it).
   */
  settle() {
    if (this.#ix.keyStepping) {
      this.#ix.stopKeyTimer();
      this.endInteraction();
    }
    if (this.#edits.size > 0) this.#handle(() => this.#runFrame());
  }

  /**
   * The drag ended: the next frame (its timings keyed `~end`) draws the last posture at
   * full size; its analysis is already complete.
   */
  endInteraction() {
    if (!this.#ix.slider || this.#ix.keyStepping) return;
    this.#ix.slider = false;
    this.#updateDraft();
    this.schedule('~end', () => {});
  }

  /**
   * Turns draft frames (see url-flags.js) on or off from the interaction state
   * (InteractionState.wantsDraft). Called wherever that state changes. Turning them off
   * redraws at full size on the next animation frame.
   */
  #updateDraft() {
    this.#ix.refresh(Boolean(this.#viewer) && !this.#panic);
  }

  /** Whether a slider is being dragged or stepped by keys (its edit has not settled). */
  get interacting() {
    return this.#ix.slider || this.#ix.keyStepping;
  }

  /** Whether frames are drafts now (a slider or the camera is being dragged). */
  get draft() {
    return this.#ix.draft;
  }

  #runFrame() {
    const start = performance.now();
    // Measuring with the GPU: first wait for what it still has queued (the compositing of
    // the previous frame), so that `render` is this frame's own drawing.
    if (this.syncFrames && this.#edits.size > 0) this.#sync();
    const t0 = performance.now();
    let edits = 0;
    let analysed = t0;
    if (this.#edits.size > 0 && this.#session) {
      const { keys, edits: queued, since } = this.#edits.take();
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
      this.#timings.record({
        keys,
        analyses: edits,
        draft: this.#ix.draft,
        size: this.#drawn,
        buffer: [this.#canvas.width, this.#canvas.height],
        since,
        start,
        t0,
        analysed,
        shown,
        panels,
        drawn,
      });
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
    return this.#timings.list();
  }

  clearTimings() {
    this.#timings.clear();
  }

  /** Whether edits are waiting for the next frame. */
  get busy() {
    return this.#edits.size > 0;
  }

  #show(keepView) {
    if (this.#viewer && this.#session) this.#call(() => this.#viewer.show(this.#session, keepView));
  }

  /** Whether every analysis also finds the L-infinity epsilon exactly (false before the first load). */
  get exactLinf() {
    return this.#session ? this.#call(() => this.#session.exact_linf()) : false;
  }

  /**
   * Every analysis also finds the L-infinity epsilon exactly, or no longer: the report then
   * has `wrench_space.epsilon_linf_exact`, as `syngrasp analyze --exact-linf` prints it.
   */
  setExactLinf(on) {
    this.edit((s) => s.set_exact_linf(Boolean(on)), 'analysis');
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

  /** The view layers [{name, label}] in the page's order (interaction::layers::LAYERS). */
  layerList() {
    return this.#call(() => wasm.layer_list());
  }

  /**
   * A solid of `shape` ('sphere', 'cube', 'cylinder') where the open hand can close on
   * it, sized to the hand's aperture (page_defaults::default_solid): the object
   * {shape, center, size, euler_deg} for Session.set_object.
   */
  defaultObject(shape) {
    const s = this.#need();
    return this.#call(() => wasm.default_object(shape, s.scene_json()));
  }

  /** The scene (JSON text) of built-in hand `name` with a contact at every fingertip. */
  tipsScene(name) {
    return this.#call(() => wasm.builtin_tips_scene(name));
  }

  /** The scene (JSON text) of a hand file's text (a hand or a scene), with a contact at every fingertip. */
  handFileScene(text) {
    return this.#call(() => wasm.hand_file_scene(text));
  }

  /** The bundled robot hands [{name, label, format, path, nq, fingers}] (robot_hands::bundled). */
  robotHands() {
    return JSON.parse(this.#call(() => wasm.bundled_robot_hands()));
  }

  /** The size limits {description_bytes, mesh_bytes} of a robot hand's files. */
  robotLimits() {
    return JSON.parse(this.#call(() => wasm.robot_limits()));
  }

  /** The scene (JSON text) of a bundled robot hand: default posture, fingertip contacts. */
  bundledHandScene(name) {
    return this.#call(() => wasm.bundled_hand_scene(name));
  }

  /** The scene (JSON text) of a URDF/MJCF text from `source` (file name or URL), carrying the text. */
  openedHandScene(source, text) {
    return this.#call(() => wasm.opened_hand_scene(source, text));
  }

  /**
   * Starts the files opened with a description (its collision meshes and MJCF includes,
   * then added by addHandFile), which is at baseDir among their paths (a folder's): the
   * scenes that carry that description find them.
   */
  openHandFiles(source, text, baseDir = '') {
    this.#call(() => wasm.open_hand_files(source, text, baseDir));
  }

  /** Adds a file opened with the description openHandFiles started (its path in the opened folder, or its name). */
  addHandFile(path, bytes) {
    this.#call(() => wasm.add_hand_file(path, bytes));
  }

  /** The scene format's mesh object (JSON text) of an OBJ/STL file's bytes, placed by the engine. */
  meshObject(file, bytes) {
    const s = this.#need();
    return this.#call(() => wasm.mesh_object(file, bytes, s.scene_json()));
  }

  /** The robot hand's visual meshes {needed, loaded, drawn, triangles} (null without a viewer). */
  visualMeshes() {
    return this.#viewer ? JSON.parse(this.#call(() => this.#viewer.visual_meshes_json())) : null;
  }

  /**
   * Hands visual mesh files [[file, bytes]] to the viewer, then redraws once. Returns the
   * errors [{file, message}] of the files it could not read.
   */
  addVisualMeshes(files) {
    if (!this.#viewer) return [];
    const errors = [];
    for (const [file, bytes] of files) {
      try {
        this.#call(() => this.#viewer.add_visual_mesh(file, bytes));
      } catch (e) {
        if (e instanceof PanicError) throw e;
        errors.push({ file, message: messageOf(e) });
      }
    }
    this.#show(true);
    this.requestRender();
    return errors;
  }

  /** The sliders' ranges {joints: [[min, max, step]] (nq), synergies: [...] (nz)} of the current state. */
  sliderRanges() {
    const s = this.#need();
    return this.#call(() => s.slider_ranges());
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
    return this.#viewer ? this.#call(() => this.#viewer.layers()) : {};
  }

  /**
   * The wrench-space inset {on, force_closure, epsilon, torque_scale, note, panels: [{label,
   * left, bottom, size_x, size_y}]} (regions as fractions of the view; see Viewer::wrench_inset_json).
   */
  wrenchInset() {
    return this.#viewer ? JSON.parse(this.#call(() => this.#viewer.wrench_inset_json())) : { on: false, panels: [] };
  }

  /**
   * What is under a point of the view (CSS pixels relative to the canvas): a robot hand's
   * surface {link_name, point (link frame), world, normal}, else a link {finger, link,
   * alpha, point}, or null (see Viewer::pick).
   */
  pick(x, y) {
    if (!this.#viewer || !this.#session) return null;
    const sx = this.#canvas.width / Math.max(1, this.#canvas.clientWidth);
    const sy = this.#canvas.height / Math.max(1, this.#canvas.clientHeight);
    return JSON.parse(this.#call(() => this.#viewer.pick(this.#session, x * sx, y * sy)));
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
    return this.#engineJobs.plan(text, opts, { onProgress, budgetMs });
  }

  /** Where the last finished planner run ran: 'worker', 'main' (the page's thread) or null. */
  get plannerThread() {
    return this.#engineJobs.plannerThread;
  }

  /**
   * The engine's job worker (job-worker.js: run(name, args, {onProgress}) -> {promise,
   * cancel}; jobs in worker.js), or null where the page has none (then run on this thread).
   */
  get jobs() {
    return this.#engineJobs.worker;
  }

  /**
   * Part of a sweep of the current scene (Session.sweep): values start..start+count of the
   * n values of slider `kind` ('synergy' or 'joint') number `index`.
   */
  sweepPart(kind, index, n, start, count) {
    const s = this.#need();
    return this.#call(() => s.sweep(kind, index, n, start, count));
  }

  /**
   * Sweeps a slider of the current scene ({synergy: k, n} or {joint: i, n}): in the job
   * worker on a copy of the session (its synergy sliders anchored as this one's), or on
   * this thread between tasks where there is no worker (engine-jobs.js). Rejects when an
   * edit changes the scene meanwhile. The result carries `thread`: 'worker' or 'main'.
   */
  sweep(spec, { onProgress = () => {}, budgetMs = 30 } = {}) {
    this.settle();
    const s = this.#need();
    const count = this.analysisCount();
    const session = this.#session;
    const { reference, z } = JSON.parse(s.state_json()).synergies;
    return this.#engineJobs.sweep(spec, {
      scene: s.scene_json(),
      synergies: { reference, z },
      part: (...args) => this.sweepPart(...args),
      isStale: () => this.#session !== session || this.analysisCount() !== count,
      onProgress,
      budgetMs,
    });
  }

  /** The singular values {G, J} (descending) of the current report, or null. */
  spectra() {
    return this.#session ? this.#call(() => this.#session.spectra()) : null;
  }

  /** The scene (object) of a candidate of the last planner run, by pregrasp number. */
  candidateScene(pregrasp) {
    return this.#engineJobs.candidateScene(pregrasp);
  }

  resetView() {
    if (!this.#viewer) return;
    this.#call(() => this.#viewer.reset_view());
    this.requestRender();
  }

  /** Frames the scene (hand, contacts, object) from the current direction so that it fills the view. */
  frameView() {
    if (!this.#viewer) return;
    this.#call(() => this.#viewer.frame());
    this.requestRender();
  }

  /** Radii of the links, joints, fingertips and contacts times `factor` (1: as computed); redraws. */
  setLinkThickness(factor) {
    if (!this.#viewer) return;
    this.#call(() => this.#viewer.set_link_thickness(factor));
    this.#show(true);
    this.requestRender();
  }

  /** Details of the drawing for tests: {palmCorners, linkThickness} (null without a viewer). */
  drawingInfo() {
    const v = this.#viewer;
    return v ? { palmCorners: this.#call(() => v.palm_corners()), linkThickness: v.link_thickness() } : null;
  }

  /**
   * Draws one frame at `scale` times the drawing buffer's size, on white when `white`,
   * hands the canvas to `read(canvas)` in the same task (the buffer is not preserved),
   * then draws at the usual size again. Returns what `read` returned.
   */
  drawScaled(scale, white, read) {
    if (!this.#viewer) throw new Error('nothing is drawn on this page (no WebGL2)');
    this.settle();
    this.renderNow({ fullSize: true });
    const c = this.#canvas;
    const [w0, h0] = [c.width, c.height];
    const [w, h] = [Math.max(1, Math.round(w0 * scale)), Math.max(1, Math.round(h0 * scale))];
    const v = this.#viewer;
    try {
      this.#call(() => v.set_white_background(Boolean(white)));
      c.width = w;
      c.height = h;
      this.#call(() => v.render(w, h, true));
      return read(c);
    } finally {
      if (this.#viewer) v.set_white_background(false);
      c.width = w0;
      c.height = h0;
      this.renderNow();
    }
  }

  /** Draws on the next animation frame (several requests make one frame). */
  requestRender() {
    if (!this.#viewer) return;
    this.#edits.requestFrame();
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
    const [cw, ch] = this.#input?.cssSize() ?? [this.#canvas.clientWidth, this.#canvas.clientHeight];
    const w = Math.max(1, Math.round(cw * scale));
    const h = Math.max(1, Math.round(ch * scale));
    if (this.#canvas.width !== w) this.#canvas.width = w;
    if (this.#canvas.height !== h) this.#canvas.height = h;
    const v = this.#viewer;
    this.#call(() => v.render(w, h, fullSize));
    this.#drawn = this.#call(() => [v.drawn_width(), v.drawn_height()]);
    // The canvas shows the part of the drawing buffer this frame was drawn in (set with
    // the frame, so the page composites them together).
    const box = viewBox(this.#draftInPlace, this.#drawn, w, h);
    if (box !== this.#viewBox) {
      this.#viewBox = box;
      this.#canvas.style.objectViewBox = box;
    }
  }

  #listen() {
    this.#input = attachCameraInput(this.#canvas, {
      ix: this.#ix,
      signal: this.#events.signal,
      act: (f) =>
        this.#handle(() => {
          this.#call(() => f(this.#viewer));
          this.requestRender();
        }),
      refreshDraft: () => this.#updateDraft(),
      isPickMode: () => this.pickMode,
      onClick: (x, y) => this.#handle(() => this.#onPick(this.pick(x, y))),
      onRelease: () => this.endInteraction(),
      onResize: () => this.requestRender(),
    });
  }

  #stop() {
    this.#edits.stop();
    this.#ix.stopWheelTimer();
    this.#ix.stopKeyTimer();
    this.#events.abort();
    this.#input?.disconnect();
  }

  /** Stops drawing, removes the listeners and frees the wasm handles. */
  destroy() {
    this.#stop();
    const free = !wasm.has_panicked();
    if (free) {
      this.#viewer?.destroy();
      this.#session?.free();
    }
    this.#engineJobs.destroy({ free });
    this.#viewer = null;
    this.#session = null;
  }
}
