// The timings of the frames that applied queued edits (window.syngrasp.timings()).

/** How many frame timings are kept. */
export const TIMINGS_KEPT = 500;

export class FrameTimings {
  #list = [];

  /**
   * Records a frame from its clock readings (performance.now(), ms): `since` (the first
   * input of the frame), `start` (the frame began), `t0` (after waiting for the GPU),
   * `analysed`, `shown` (viewer updated), `panels`, `drawn`; and `keys`, `analyses`,
   * `draft`, `size` (the resolution drawn at), `buffer` (the drawing buffer's size).
   */
  record({ keys, analyses, draft, size, buffer, since, start, t0, analysed, shown, panels, drawn }) {
    this.#list.push({
      keys,
      analyses,
      draft,
      size,
      buffer,
      inputToFrame: drawn - since,
      wait: start - since,
      gpuWait: t0 - start,
      analysis: analysed - t0,
      viewer: shown - analysed,
      panels: panels - shown,
      render: drawn - panels,
      total: drawn - t0,
    });
    if (this.#list.length > TIMINGS_KEPT) this.#list.shift();
  }

  /** Copies of the kept timings, oldest first. */
  list() {
    return this.#list.map((t) => ({ ...t }));
  }

  clear() {
    this.#list = [];
  }
}
