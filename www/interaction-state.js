// What the user is doing with the page, in one object: a slider dragged or stepped by
// keys, the camera dragged, a wheel zoom not yet settled; and whether frames are drafts
// because of it. SyngraspApp owns one and calls refresh() wherever it changes; the
// camera input (ui/camera-input.js) writes the camera drag and the wheel into it.

/**
 * A press on the view that moves less than this (CSS pixels, summed over the moves) is a
 * click (it may pick a link); beyond it the press is a camera drag, drawn in drafts.
 */
export const CLICK_SLOP = 4;

export class InteractionState {
  /**
   * A slider is being dragged or stepped by keys: until it ends, frames are drafts (see
   * SyngraspApp.beginInteraction).
   */
  slider = false;
  /** The timer that ends arrow-key steps on a slider: non-zero while stepping by keys. */
  keyTimer = 0;
  /** The camera drag {id, x, y, pan, moved} (moved: CSS pixels summed over the moves), or null. */
  camera = null;
  /** The timer that ends a wheel zoom's drafts: non-zero until the wheel has been still. */
  wheelTimer = 0;
  /** Whether frames are drafts now (the viewer was told so). */
  draft = false;

  #draftScale;
  #keySettleMs;
  #wheelSettleMs;
  #onDraft;

  /**
   * `draftScale` (drafts are off at 1), the settle times (ms) of key steps and wheel
   * zooms, and `onDraft(draft)`, called when frames turn drafts or full-size.
   */
  constructor({ draftScale, keySettleMs, wheelSettleMs, onDraft }) {
    this.#draftScale = draftScale;
    this.#keySettleMs = keySettleMs;
    this.#wheelSettleMs = wheelSettleMs;
    this.#onDraft = onDraft;
  }

  /** Whether a slider is being stepped by arrow keys (their settle timer runs). */
  get keyStepping() {
    return this.keyTimer !== 0;
  }

  /** Whether the camera is being dragged past CLICK_SLOP. */
  get cameraDragging() {
    return this.camera !== null && this.camera.moved >= CLICK_SLOP;
  }

  /**
   * Whether frames should be drafts: while a slider is dragged or stepped by keys, the
   * camera is dragged or a wheel zoom has not settled (and drafts are not turned off).
   */
  wantsDraft() {
    const on = this.slider || this.keyStepping || this.cameraDragging || this.wheelTimer !== 0;
    return on && this.#draftScale < 1;
  }

  /**
   * Brings `draft` up to date, calling onDraft when it changes. With `canDraw` false (no
   * viewer, or the engine panicked) nothing changes.
   */
  refresh(canDraw) {
    const draft = this.wantsDraft();
    if (draft === this.draft || !canDraw) return;
    this.draft = draft;
    this.#onDraft(draft);
  }

  /** (Re)starts the key-settle timer: `onSettled` runs when the keys have been still long enough. */
  restartKeyTimer(onSettled) {
    clearTimeout(this.keyTimer);
    this.keyTimer = setTimeout(() => {
      this.keyTimer = 0;
      onSettled();
    }, this.#keySettleMs);
  }

  stopKeyTimer() {
    clearTimeout(this.keyTimer);
    this.keyTimer = 0;
  }

  /** (Re)starts the wheel-settle timer: `onSettled` runs when the wheel has been still long enough. */
  restartWheelTimer(onSettled) {
    clearTimeout(this.wheelTimer);
    this.wheelTimer = setTimeout(() => {
      this.wheelTimer = 0;
      onSettled();
    }, this.#wheelSettleMs);
  }

  stopWheelTimer() {
    clearTimeout(this.wheelTimer);
    this.wheelTimer = 0;
  }
}
