// The scene's history: undo and redo of every edit, and the address bar that always holds
// the current scene.
//
// Every change the app reports (SyngraspApp's onChange) calls `changed()`. While a slider
// is dragged or stepped by keys (`isInteracting()`), nothing is recorded; once the edit has
// settled (no change for RECORD_SETTLE_MS, not interacting) the scene is compared with the
// last recorded one and, when it differs, the last one goes on the undo stack. So a slider
// drag (or a run of arrow-key steps) is one step, and so is a run of quick object edits.
// After a recorded step the address bar gets the share fragment (history.replaceState, at
// most once per URL_MIN_INTERVAL_MS, and always after the last step). A fragment longer
// than the address flag `urlmax` (url-flags.js, 32 KiB by default) is kept in
// localStorage instead: the fragment is then `local.<key>` and `onStored` is told.

/** How long after the last change an edit counts as settled (ms). */
export const RECORD_SETTLE_MS = 250;
/** The address bar is written at most this often (ms). */
export const URL_MIN_INTERVAL_MS = 500;
/** At least this many steps are kept to undo. */
export const HISTORY_LIMIT = 200;
/** The prefix of a fragment that names a scene kept in localStorage. */
export const LOCAL_PREFIX = 'local.';
const STORE_PREFIX = 'syngrasp.scene.';
const STORE_INDEX = 'syngrasp.scenes';
/** How many large scenes localStorage keeps (the oldest go first). */
const STORE_KEEP = 20;

/** FNV-1a of a string, as 8 hex digits. */
function fnv(text) {
  let h = 2166136261;
  for (let i = 0; i < text.length; i += 1) h = Math.imul(h ^ text.charCodeAt(i), 16777619) >>> 0;
  return h.toString(16).padStart(8, '0');
}

/**
 * Keeps the fragment `fragment` (without '#') in localStorage; returns its key. Throws
 * when the storage is full or unavailable.
 */
export function storeFragment(fragment) {
  const id = `${fnv(fragment)}${fragment.length.toString(36)}`;
  localStorage.setItem(STORE_PREFIX + id, fragment);
  let index = [];
  try {
    index = JSON.parse(localStorage.getItem(STORE_INDEX) || '[]');
  } catch {
    index = [];
  }
  index = [...index.filter((k) => k !== id), id];
  while (index.length > STORE_KEEP) localStorage.removeItem(STORE_PREFIX + index.shift());
  localStorage.setItem(STORE_INDEX, JSON.stringify(index));
  return id;
}

/** The share fragment kept under `id` (storeFragment), or null. */
export function loadStoredFragment(id) {
  try {
    return localStorage.getItem(STORE_PREFIX + id);
  } catch {
    return null;
  }
}

export class SceneHistory {
  #app;
  #isInteracting;
  #onStored;
  #onHistory;
  #urlMax;
  /** Scenes (JSON text) to go back to, oldest first; the same arrays for the whole life. */
  #undo = [];
  #redo = [];
  /** The last recorded scene (JSON text). */
  #current;
  #recordTimer = 0;
  #urlTimer = 0;
  #urlWritten = 0;
  #urlDirty = false;
  #restoring = false;
  /** The fragment the address had when last written or opened: another one is a navigation not yet handled. */
  #knownHash = location.hash;

  /**
   * `app` (SyngraspApp, with a scene loaded), `isInteracting()`, `onStored(key | null)`
   * (the scene went to localStorage, or back into the address), `onHistory({canUndo,
   * canRedo})`, `urlMax` (the longest fragment kept in the address).
   */
  constructor(app, { isInteracting, onStored = () => {}, onHistory = () => {}, urlMax = 32 * 1024 }) {
    this.#app = app;
    this.#isInteracting = isInteracting;
    this.#onStored = onStored;
    this.#onHistory = onHistory;
    this.#urlMax = urlMax;
    this.#current = JSON.stringify(app.scene());
    this.#notify();
  }

  get canUndo() {
    return this.#undo.length > 0;
  }

  get canRedo() {
    return this.#redo.length > 0;
  }

  /** The app changed something: record it once it has settled. */
  changed() {
    if (this.#restoring) return;
    clearTimeout(this.#recordTimer);
    this.#recordTimer = setTimeout(() => {
      this.#recordTimer = 0;
      if (this.#isInteracting()) return; // the drag's end reports a change again
      this.flush();
    }, RECORD_SETTLE_MS);
  }

  /** Records the current scene now (if it differs from the last recorded one). */
  flush() {
    clearTimeout(this.#recordTimer);
    this.#recordTimer = 0;
    const now = JSON.stringify(this.#app.scene());
    if (now === this.#current) return;
    this.#undo.push(this.#current);
    if (this.#undo.length > HISTORY_LIMIT) this.#undo.shift();
    this.#redo.length = 0; // emptied in place: #step holds the arrays
    this.#current = now;
    this.#notify();
    this.#scheduleUrl();
  }

  /** Goes one step back; returns whether there was one. */
  undo() {
    return this.#step(this.#undo, this.#redo);
  }

  /** Goes one step forward again; returns whether there was one. */
  redo() {
    return this.#step(this.#redo, this.#undo);
  }

  #step(from, to) {
    this.#app.settle();
    if (!this.#isInteracting()) this.flush();
    if (from.length === 0) return false;
    const target = from.pop();
    this.#restoring = true;
    try {
      this.#app.load(target, { keepView: true });
    } catch (e) {
      from.push(target);
      throw e;
    } finally {
      this.#restoring = false;
    }
    to.push(this.#current);
    this.#current = JSON.stringify(this.#app.scene());
    this.#notify();
    this.#scheduleUrl();
    return true;
  }

  #notify() {
    this.#onHistory({ canUndo: this.canUndo, canRedo: this.canRedo });
  }

  #scheduleUrl() {
    this.#urlDirty = true;
    if (this.#urlTimer) return;
    const wait = Math.max(0, this.#urlWritten + URL_MIN_INTERVAL_MS - performance.now());
    if (wait === 0) {
      this.writeUrl();
      return;
    }
    this.#urlTimer = setTimeout(() => {
      this.#urlTimer = 0;
      this.writeUrl();
    }, wait);
  }

  /** The page has handled the address as it is now (a hashchange, or its own write). */
  addressHandled() {
    this.#knownHash = location.hash;
  }

  /** Writes the current scene's share fragment into the address bar now. */
  writeUrl() {
    clearTimeout(this.#urlTimer);
    this.#urlTimer = 0;
    if (!this.#urlDirty) return;
    // The address was changed by someone else (a link followed, a fragment typed) and its
    // hashchange has not been handled yet: writing now would replace it unseen.
    if (location.hash !== this.#knownHash) return;
    this.#urlDirty = false;
    this.#urlWritten = performance.now();
    const url = this.#app.shareUrl();
    const hash = url.indexOf('#');
    const fragment = url.slice(hash + 1);
    if (fragment.length <= this.#urlMax) {
      history.replaceState(null, '', url);
      this.#knownHash = location.hash;
      this.#onStored(null);
      return;
    }
    try {
      const key = storeFragment(fragment);
      history.replaceState(null, '', `${url.slice(0, hash)}#${LOCAL_PREFIX}${key}`);
      this.#knownHash = location.hash;
      this.#onStored(key);
    } catch (e) {
      this.#onStored(null, e);
    }
  }
}
