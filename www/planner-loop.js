// Steps a planner run (wasm PlannerRun) in chunks, one per animation frame, so that the
// page still draws and takes input while it plans.

/**
 * Steps `run` in chunks of about `budgetMs`, calling onProgress({done, total}) after
 * each. `call(f)` runs a wasm call (see SyngraspApp); `isCurrent()` is false once a newer
 * run replaced this one (which then resolves as superseded). Returns {promise, cancel};
 * the promise resolves with the plan JSON (partial when cancelled, with cancelled: true).
 */
export function stepPlanner(run, { call, isCurrent, onProgress, budgetMs }) {
  let cancelled = false;
  let finish;
  let fail;
  const promise = new Promise((resolve, reject) => {
    finish = resolve;
    fail = reject;
  });
  const done = (extra) => {
    try {
      finish(Object.assign(JSON.parse(call(() => run.result_json())), extra));
    } catch (e) {
      fail(e);
    }
  };
  const tick = () => {
    if (!isCurrent()) {
      finish({ candidates: [], cancelled: true, superseded: true });
      return;
    }
    if (cancelled) {
      done({ cancelled: true });
      return;
    }
    let progress;
    try {
      progress = JSON.parse(call(() => run.step(budgetMs)));
    } catch (e) {
      fail(e);
      return;
    }
    onProgress(progress);
    if (progress.done >= progress.total) done({ cancelled: false });
    else next();
  };
  // One chunk per animation frame (a hidden page gets no frames: then timeouts).
  const next = () => (document.hidden ? setTimeout(tick, 0) : requestAnimationFrame(tick));
  next();
  return {
    promise,
    cancel: () => {
      cancelled = true;
    },
  };
}

/**
 * Runs the planner where it can: `inWorker()` once `ready` (a promise of whether the
 * worker is usable) says yes, else `onThread()` (the chunked loop above). Both return
 * {promise, cancel}. Returns {promise, cancel, where()}: where() is 'worker', 'main' or
 * null (not decided yet). A cancel before the decision cancels the run as it starts.
 */
export function routePlanner({ ready, inWorker, onThread }) {
  let cancelled = false;
  let inner = null;
  let where = null;
  const promise = Promise.resolve(ready).then((ok) => {
    where = ok ? 'worker' : 'main';
    inner = ok ? inWorker() : onThread();
    if (cancelled) inner.cancel();
    return inner.promise;
  });
  return {
    promise,
    cancel: () => {
      cancelled = true;
      inner?.cancel();
    },
    where: () => where,
  };
}
