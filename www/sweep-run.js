// Runs a sweep (interaction::sweep: one synergy or joint over n values of its slider's
// range, each posture's quality indices and epsilon) in parts, yielding between them, so
// that whoever runs it keeps taking input: the page's worker (worker.js, on a copy of the
// page's session) or, without one, the page's thread (between tasks). The one entry point
// is runSweep; everything it needs from the engine is `part(kind, index, n, start, count)`
// (a call into a wasm Session).

/** What a sweep moves: {kind: 'synergy' | 'joint', index} of {synergy: k} or {joint: i}. */
export function sweepTarget(spec) {
  const given = ['synergy', 'joint'].filter((k) => spec?.[k] !== undefined && spec?.[k] !== null);
  if (given.length !== 1) throw new Error('target: give exactly one of {synergy: k} or {joint: i}');
  const kind = given[0];
  const index = spec[kind];
  if (!(Number.isInteger(index) && index >= 0)) throw new Error(`${kind}: expected a whole number, 0 or more`);
  return { kind, index };
}

const KEYS = ['mev', 'gii', 'msvg', 'dtsc', 'uot'];

/** Yields to the event loop (input, frames) between parts. */
const yieldTask = () => new Promise((resolve) => setTimeout(resolve, 0));

/**
 * Sweeps `spec` ({synergy: k, n} or {joint: i, n}; n from 2 to 200) with `part`, about
 * `budgetMs` of engine work per task. Calls onProgress({done, total}) after each part;
 * `isStale()` true aborts (the scene changed under the sweep). Resolves with
 * {values, quality: {mev, gii, msvg, dtsc, uot}, epsilon_l1, force_closure, current}
 * (arrays of length n, null for an undefined index) and `ms`, the time it took; rejects
 * with the core's message naming the field ("n: must be 2 to 200, got 1"). `pause` is
 * awaited between parts (a worker passes its own, which lets cancel messages in).
 */
export async function runSweep(
  spec,
  { part, budgetMs = 30, onProgress = () => {}, isStale = () => false, pause = yieldTask },
) {
  const { kind, index } = sweepTarget(spec);
  const n = spec.n;
  if (!Number.isInteger(n)) throw new Error('n: expected a whole number from 2 to 200');
  const t0 = performance.now();
  const out = {
    values: [],
    quality: Object.fromEntries(KEYS.map((k) => [k, []])),
    epsilon_l1: [],
    force_closure: [],
    current: null,
  };
  let done = 0;
  let count = 1;
  while (done < n) {
    const c = Math.min(count, n - done);
    const ts = performance.now();
    const p = part(kind, index, n, done, c);
    const per = (performance.now() - ts) / c;
    out.values.push(...p.values);
    for (const k of KEYS) out.quality[k].push(...p.quality[k]);
    out.epsilon_l1.push(...p.epsilon_l1);
    out.force_closure.push(...p.force_closure);
    out.current = p.current;
    done += c;
    onProgress({ done, total: n });
    // The next part fills about budgetMs at the pace measured on this one.
    count = Math.max(1, Math.floor(budgetMs / Math.max(per, 0.05)));
    if (done < n) {
      await pause();
      if (isStale()) throw new Error('the scene changed during the sweep; run it again');
    }
  }
  out.ms = performance.now() - t0;
  return out;
}
