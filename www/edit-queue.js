// Slider edits waiting for the next animation frame, and that frame's request: the last
// edit queued under a key wins, and one frame runs them all (SyngraspApp's frame loop:
// schedule, settle, the frame itself). SyngraspApp owns one.

export class EditQueue {
  #edits = new Map();
  /** When the first of the queued edits was queued (performance.now()). */
  #since = 0;
  #frame = 0;
  #onFrame;
  #blocked;

  /** `onFrame()` runs on the animation frame; no frame is requested while `blocked()`. */
  constructor({ onFrame, blocked }) {
    this.#onFrame = onFrame;
    this.#blocked = blocked;
  }

  /** Queues `f` under `key` (replacing what was queued under it) and requests a frame. */
  add(key, f) {
    if (this.#edits.size === 0) this.#since = performance.now();
    this.#edits.set(key, f);
    this.requestFrame();
  }

  delete(key) {
    this.#edits.delete(key);
  }

  clear() {
    this.#edits.clear();
  }

  /** How many edits are queued. */
  get size() {
    return this.#edits.size;
  }

  /** Takes every queued edit: `{ keys, edits, since }` (in the order first queued). */
  take() {
    const taken = { keys: [...this.#edits.keys()], edits: [...this.#edits.values()], since: this.#since };
    this.#edits.clear();
    return taken;
  }

  /** Requests one animation frame (requests before it runs make that one frame). */
  requestFrame() {
    if (this.#frame || this.#blocked()) return;
    this.#frame = requestAnimationFrame(() => {
      this.#frame = 0;
      this.#onFrame();
    });
  }

  /** Cancels the requested frame and drops the queued edits. */
  stop() {
    if (this.#frame) cancelAnimationFrame(this.#frame);
    this.#frame = 0;
    this.#edits.clear();
  }
}
