// The page's side of worker.js: runs named engine jobs in a module worker, with progress
// and cancel, and says whether the worker is usable (the page falls back to its own
// thread when it is not: no Worker, no module workers, or the wasm failed to load there).

/** Whether this page may use the worker: off with ?worker=0 (for comparisons and tests). */
export function workerWanted(search = location.search) {
  return typeof Worker === 'function' && new URLSearchParams(search).get('worker') !== '0';
}

/** The error of a job that panicked the worker's engine (the worker is then replaced). */
export class WorkerPanic extends Error {}

export class JobWorker {
  #url;
  #worker = null;
  #ready = null;
  #next = 1;
  /** Running jobs by id: {resolve, reject, onProgress}. */
  #jobs = new Map();

  /** `url`: the worker module (default: worker.js beside this file). */
  constructor(url = new URL('./worker.js', import.meta.url)) {
    this.#url = url;
    this.#start();
  }

  #start() {
    let settle;
    this.#ready = new Promise((resolve) => {
      settle = resolve;
    });
    let worker;
    try {
      worker = new Worker(this.#url, { type: 'module' });
    } catch {
      settle(false);
      return;
    }
    this.#worker = worker;
    worker.onmessage = ({ data }) => {
      if (data.type === 'ready') settle(true);
      else if (data.type === 'failed') settle(false);
      else this.#message(data);
    };
    // A worker that cannot start (module workers unsupported, a missing file) fails here.
    worker.onerror = (e) => {
      e.preventDefault?.();
      settle(false);
      this.#failAll(new Error(`the worker failed: ${e.message || 'it could not start'}`));
    };
  }

  /** Resolves true once the worker has loaded the engine, false when it cannot. */
  get ready() {
    return this.#ready;
  }

  #message(data) {
    const job = this.#jobs.get(data.id);
    if (!job) return;
    if (data.type === 'progress') {
      job.onProgress(data.progress);
      return;
    }
    this.#jobs.delete(data.id);
    if (data.type === 'done') job.resolve(data.result);
    else if (data.type === 'error') {
      if (data.panicked) {
        // Its module's state cannot be trusted: end it; the next job gets a new worker.
        job.reject(new WorkerPanic(data.message));
        this.#restart();
      } else job.reject(new Error(data.message));
    }
  }

  #failAll(e) {
    for (const job of this.#jobs.values()) job.reject(e);
    this.#jobs.clear();
  }

  #restart() {
    this.#worker?.terminate();
    this.#failAll(new Error('the worker was restarted'));
    this.#start();
  }

  /**
   * Runs job `name` with `args` (structured-clonable). Returns {promise, cancel}: the
   * promise resolves with the job's result (a cancelled job resolves with what it has,
   * as the job defines) or rejects with its error; onProgress gets each progress report.
   */
  run(name, args, { onProgress = () => {} } = {}) {
    const id = this.#next++;
    const promise = new Promise((resolve, reject) => {
      this.#jobs.set(id, { resolve, reject, onProgress });
    });
    this.#worker?.postMessage({ type: 'run', id, name, args });
    if (!this.#worker) this.#failAll(new Error('no worker'));
    return {
      promise,
      cancel: () => this.#worker?.postMessage({ type: 'cancel', id }),
    };
  }

  /** Ends the worker; running jobs reject. */
  terminate() {
    this.#worker?.terminate();
    this.#worker = null;
    this.#failAll(new Error('the worker was stopped'));
  }
}
