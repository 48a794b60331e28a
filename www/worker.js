// A module worker running the grasp engine's long jobs off the page's thread: the same
// wasm module as the page, loaded once, and a small job runner.
//
// Messages in:  {type: 'run', id, name, args}  starts job `name` (a key of JOBS) with
//               structured-clonable `args`;
//               {type: 'cancel', id}           asks job `id` to stop at its next chunk.
// Messages out: {type: 'ready'} once the module is loaded ({type: 'failed', message} if not);
//               {type: 'progress', id, progress} as often as the job reports;
//               {type: 'done', id, result}     the job's result (structured clone);
//               {type: 'error', id, message, panicked}.
// A job is `async (args, ctx) => result`, where ctx = {progress(p), cancelled(), pause()}:
// it works in chunks, reports progress, and between chunks awaits pause() (which lets
// cancel messages in) and checks cancelled(). After a panic the module cannot be trusted:
// the page ends this worker and starts another.

import init, * as wasm from './pkg/syngrasp.js';
import { runSweep } from './sweep-run.js';

/** Milliseconds of engine work per chunk (no frames to keep here: only cancel latency). */
const CHUNK_MS = 40;
/**
 * At most one progress report per this many milliseconds (and the last one): each report
 * changes the page (a progress bar, a text), and every change costs the page a new
 * composited frame, which on a software renderer is what limits its frame rate.
 */
const PROGRESS_MS = 250;

/**
 * The planner (wasm PlannerRun) on `scene` (JSON text) with `opts` {pregrasps, quality,
 * seed}: progress {done, total} (see PROGRESS_MS); the result {plan, scenes}: the plan JSON
 * (with cancelled: true when stopped early) and, by pregrasp number, each candidate's scene
 * (JSON text), so that the page can load any of them.
 */
async function plan({ scene, opts, chunkMs = CHUNK_MS, progressMs = PROGRESS_MS }, ctx) {
  const run = new wasm.PlannerRun(scene, JSON.stringify(opts ?? {}));
  try {
    let cancelled = false;
    let reported = -Infinity;
    for (;;) {
      if (ctx.cancelled()) {
        cancelled = true;
        break;
      }
      const progress = JSON.parse(run.step(chunkMs));
      const finished = progress.done >= progress.total;
      if (finished || performance.now() - reported >= progressMs) {
        reported = performance.now();
        ctx.progress(progress);
      }
      if (finished) break;
      await ctx.pause();
    }
    const result = JSON.parse(run.result_json());
    const scenes = {};
    for (const c of result.candidates) scenes[c.pregrasp] = run.candidate_scene(c.pregrasp);
    return { plan: Object.assign(result, { cancelled }), scenes };
  } finally {
    run.free();
  }
}

/**
 * A sweep (sweep-run.js) of a copy of the page's session: `scene` (JSON text) with its
 * synergy sliders anchored as the page's (`synergies`: {reference, z} of its state), so
 * that the values and postures are the page's own; `spec` and the result as runSweep's.
 * Progress {done, total} (see PROGRESS_MS). A cancelled sweep rejects.
 */
async function sweep({ scene, synergies, spec, budgetMs = CHUNK_MS, progressMs = PROGRESS_MS }, ctx) {
  const session = new wasm.Session(scene);
  try {
    if (synergies) session.anchor_synergies(JSON.stringify(synergies));
    let reported = -Infinity;
    return await runSweep(spec, {
      part: (kind, index, n, start, count) => session.sweep(kind, index, n, start, count),
      budgetMs,
      onProgress: (p) => {
        if (p.done >= p.total || performance.now() - reported >= progressMs) {
          reported = performance.now();
          ctx.progress(p);
        }
      },
      isStale: ctx.cancelled,
      pause: ctx.pause,
    });
  } finally {
    session.free();
  }
}

/** The jobs this worker runs, by name. */
export const JOBS = { plan, sweep };

const cancelled = new Set();
/** A macrotask break (a MessageChannel round trip: no 4 ms timer clamp) so messages get in. */
const channel = new MessageChannel();
const waiting = [];
channel.port1.onmessage = () => waiting.shift()?.();
const pause = () =>
  new Promise((resolve) => {
    waiting.push(resolve);
    channel.port2.postMessage(0);
  });

const messageOf = (e) => (e instanceof Error ? e.message : String(e));

const ready = init().then(
  () => {
    postMessage({ type: 'ready' });
    return true;
  },
  (e) => {
    postMessage({ type: 'failed', message: messageOf(e) });
    return false;
  },
);

self.onmessage = async ({ data }) => {
  if (data?.type === 'cancel') {
    cancelled.add(data.id);
    return;
  }
  if (data?.type !== 'run') return;
  const { id, name, args } = data;
  try {
    if (!(await ready)) throw new Error('the grasp engine could not be loaded in the worker');
    const job = Object.hasOwn(JOBS, name) ? JOBS[name] : null;
    if (!job) throw new Error(`unknown job '${name}'`);
    const ctx = {
      progress: (progress) => postMessage({ type: 'progress', id, progress }),
      cancelled: () => cancelled.has(id),
      pause,
    };
    postMessage({ type: 'done', id, result: await job(args, ctx) });
  } catch (e) {
    const panicked = wasm.has_panicked();
    postMessage({
      type: 'error',
      id,
      message: panicked ? wasm.panic_message() || messageOf(e) : messageOf(e),
      panicked,
    });
  } finally {
    cancelled.delete(id);
  }
};
