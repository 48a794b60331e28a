// The view's own input: orbit (drag), pan (right, middle or shift drag), zoom (wheel),
// the keys (arrows, + - 0), a click that picks a link, the end of a slider drag wherever
// the pointer is released, and the canvas's CSS size (a ResizeObserver).

import { CLICK_SLOP } from '../interaction-state.js';

/**
 * Listens on `canvas` until `signal` aborts. `ix` is the InteractionState (the camera
 * drag and the wheel timer are written there; `refreshDraft()` is called after each
 * change). `act(f)` runs `f(viewer)` and redraws (errors handled by the app); `onClick(x,
 * y)` gets a press that did not move (CSS pixels relative to the canvas) while
 * `isPickMode()`; `onRelease()` any pointer release on the page; `onResize()` a new CSS
 * size. Returns {cssSize(): [width, height] or null before the first observation,
 * disconnect()}: reading clientWidth in a frame would force a layout of the panels just
 * updated.
 */
export function attachCameraInput(canvas, { ix, signal, act, refreshDraft, isPickMode, onClick, onRelease, onResize }) {
  const c = canvas;
  const dpr = () => window.devicePixelRatio || 1;
  c.addEventListener(
    'pointerdown',
    (e) => {
      const pan = e.button === 1 || e.button === 2 || (e.button === 0 && e.shiftKey);
      if (!pan && e.button !== 0) return;
      ix.camera = { id: e.pointerId, x: e.clientX, y: e.clientY, pan, moved: 0 };
      c.setPointerCapture(e.pointerId);
      e.preventDefault();
    },
    { signal },
  );
  c.addEventListener(
    'pointermove',
    (e) => {
      const d = ix.camera;
      if (!d || d.id !== e.pointerId) return;
      const dx = (e.clientX - d.x) * dpr();
      const dy = (e.clientY - d.y) * dpr();
      d.moved += Math.abs(e.clientX - d.x) + Math.abs(e.clientY - d.y);
      d.x = e.clientX;
      d.y = e.clientY;
      refreshDraft();
      act((v) => (d.pan || e.shiftKey ? v.pan(dx, dy) : v.orbit(dx, dy)));
    },
    { signal },
  );
  const end = (e) => {
    const d = ix.camera;
    if (!d || d.id !== e.pointerId) return;
    ix.camera = null;
    refreshDraft();
    if (e.type === 'pointerup' && !d.pan && d.moved < CLICK_SLOP && isPickMode()) {
      const r = c.getBoundingClientRect();
      onClick(e.clientX - r.left, e.clientY - r.top);
    }
  };
  c.addEventListener('pointerup', end, { signal });
  c.addEventListener('pointercancel', end, { signal });
  c.addEventListener('contextmenu', (e) => e.preventDefault(), { signal });
  c.addEventListener(
    'wheel',
    (e) => {
      e.preventDefault();
      const step = e.deltaMode === 1 ? 0.05 : e.deltaMode === 2 ? 1 : 0.0015;
      ix.restartWheelTimer(refreshDraft);
      refreshDraft();
      act((v) => v.zoom(Math.exp(Math.max(-1, Math.min(1, e.deltaY * step)))));
    },
    { signal, passive: false },
  );
  c.addEventListener(
    'keydown',
    (e) => {
      const k = 20 * dpr();
      const moves = {
        ArrowLeft: (v) => v.orbit(-k, 0),
        ArrowRight: (v) => v.orbit(k, 0),
        ArrowUp: (v) => v.orbit(0, -k),
        ArrowDown: (v) => v.orbit(0, k),
        '+': (v) => v.zoom(0.9),
        '=': (v) => v.zoom(0.9),
        '-': (v) => v.zoom(1 / 0.9),
        0: (v) => v.reset_view(),
      };
      const move = moves[e.key];
      if (!move) return;
      e.preventDefault();
      act(move);
    },
    { signal },
  );
  // A slider drag ends wherever the pointer is released.
  for (const type of ['pointerup', 'pointercancel']) {
    window.addEventListener(type, onRelease, { signal });
  }
  let size = null;
  let observer = null;
  if (typeof ResizeObserver === 'function') {
    // The callback runs after layout, so these reads cost nothing.
    observer = new ResizeObserver(() => {
      size = [c.clientWidth, c.clientHeight];
      onResize();
    });
    observer.observe(c);
  }
  return { cssSize: () => size, disconnect: () => observer?.disconnect() };
}
