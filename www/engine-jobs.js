// The engine's long jobs for the app: planner runs and sweeps, in the module worker
// (worker.js through job-worker.js) where the page has one, on the page's thread
// otherwise. Owns the worker, the current planner run (a wasm PlannerRun, kept so that
// any candidate's scene can be loaded) and the running sweep. SyngraspApp holds one and
// passes it its session's text and state; `call` is the app's guard around wasm calls
// (it turns a panic into the app's panic state).

import { JobWorker, workerWanted } from './job-worker.js';
import * as wasm from './pkg/syngrasp.js';
import { routePlanner, stepPlanner } from './planner-loop.js';
import { runSweep } from './sweep-run.js';

const staleSweep = () => new Error('the scene changed during the sweep; run it again');

export class EngineJobs {
  #call;
  /** Engine jobs off the page's thread (worker.js), or null where workers are unavailable. */
  #jobs = workerWanted() ? new JobWorker() : null;
  #planRun = null;
  /** The running plan's {cancel}; the worker's candidate scenes {run, scenes}; where it ran. */
  #planHandle = null;
  #planScenes = null;
  #planWhere = null;
  /** The running sweep job in the worker ({promise, cancel}), if any. */
  #sweepJob = null;

  constructor({ call }) {
    this.#call = call;
  }

  /**
   * Starts a planner run on scene `text` (JSON) with `opts` {pregrasps, quality, seed}: in
   * the worker, or stepped on this thread in chunks of about `budgetMs`, one per animation
   * frame, calling onProgress({done, total}). Returns {promise, cancel}; the promise
   * resolves with the plan JSON (partial when cancelled, with cancelled: true).
   */
  plan(text, opts, { onProgress, budgetMs }) {
    // Made here even when the worker plans: a bad scene or option fails now, with the core's message.
    const run = this.#call(() => new wasm.PlannerRun(text, JSON.stringify(opts)));
    const previous = this.#planRun;
    this.#planHandle?.cancel();
    this.#planRun = run;
    this.#planScenes = null;
    if (previous) previous.free();
    const isCurrent = () => run === this.#planRun;
    const superseded = { candidates: [], cancelled: true, superseded: true };
    const handle = routePlanner({
      ready: this.#jobs ? this.#jobs.ready : false,
      inWorker: () => {
        const job = this.#jobs.run('plan', { scene: text, opts }, { onProgress: (p) => isCurrent() && onProgress(p) });
        return {
          cancel: job.cancel,
          promise: job.promise.then(({ plan, scenes }) => {
            if (!isCurrent()) return superseded;
            this.#planScenes = { run, scenes };
            return plan;
          }),
        };
      },
      onThread: () => stepPlanner(run, { call: this.#call, isCurrent, onProgress, budgetMs }),
    });
    this.#planHandle = handle;
    handle.promise.then(
      () => {
        if (isCurrent()) this.#planWhere = handle.where();
      },
      () => {},
    );
    return { promise: handle.promise, cancel: handle.cancel };
  }

  /** Where the last finished planner run ran: 'worker', 'main' (the page's thread) or null. */
  get plannerThread() {
    return this.#planWhere;
  }

  /** The job worker (job-worker.js), or null where the page has none. */
  get worker() {
    return this.#jobs;
  }

  /** The scene (object) of a candidate of the last planner run, by pregrasp number. */
  candidateScene(pregrasp) {
    if (!this.#planRun) throw new Error('no planner run');
    const fromWorker = this.#planScenes?.run === this.#planRun ? this.#planScenes.scenes[pregrasp] : undefined;
    if (fromWorker !== undefined) return JSON.parse(fromWorker);
    return JSON.parse(this.#call(() => this.#planRun.candidate_scene(pregrasp)));
  }

  /**
   * Sweeps `spec` ({synergy: k, n} or {joint: i, n}; sweep-run.js) of a session: in the
   * worker on a copy made from `scene` (JSON text) with its synergy sliders anchored at
   * `synergies` ({reference, z} of the session's state), or on this thread through
   * `part` (the session's Session.sweep). `isStale()` true (an edit) cancels it and
   * rejects. The result carries `thread`: 'worker' or 'main'.
   */
  sweep(spec, { scene, synergies, part, isStale, onProgress, budgetMs }) {
    const onThread = () =>
      runSweep(spec, { part, isStale, onProgress, budgetMs }).then((r) => Object.assign(r, { thread: 'main' }));
    if (!this.#jobs) return onThread();
    return Promise.resolve(this.#jobs.ready).then((ok) => {
      if (!ok) return onThread();
      if (isStale()) throw staleSweep();
      this.#sweepJob?.cancel();
      // An edit during the sweep cancels it at its next progress report.
      const progress = (p) => (isStale() ? job.cancel() : onProgress(p));
      const job = this.#jobs.run('sweep', { scene, synergies, spec }, { onProgress: progress });
      this.#sweepJob = job;
      return job.promise.then((r) => {
        if (isStale()) throw staleSweep();
        return Object.assign(r, { thread: 'worker' });
      });
    });
  }

  /** Ends the worker and frees the planner run (not after a panic: the module is gone). */
  destroy({ free = true } = {}) {
    if (free) this.#planRun?.free();
    this.#planRun = null;
    this.#jobs?.terminate();
  }
}
