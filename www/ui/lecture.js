// The page in a lecture hall: presentation mode (button and key P: full screen where the
// browser allows it, else the whole window; larger type; only the view and the key
// numbers; Esc leaves), framing (button and key F), thicker links, and pictures for
// slides (PNG at twice the canvas resolution, optionally on white).

import { $, download } from './dom.js';

/** Link thickness of the "thick links" setting and of presentation mode. */
export const THICK = 2.2;

/**
 * A picture of the view: `scale` times the canvas's drawing buffer (0.25 to 4; default 2),
 * on white when background is 'white' (else the page's background). Resolves with a PNG
 * data URL, or a Blob with `as: 'blob'`.
 */
export function pngOf(app, { scale = 2, background = null, as = 'dataurl' } = {}) {
  if (!(Number.isFinite(scale) && scale >= 0.25 && scale <= 4)) {
    return Promise.reject(new RangeError('scale: choose a number from 0.25 to 4'));
  }
  if (![null, undefined, 'white', 'page'].includes(background)) {
    return Promise.reject(new TypeError("background: 'white' or 'page' (the default)"));
  }
  const copy = document.createElement('canvas');
  try {
    app.drawScaled(scale, background === 'white', (c) => {
      copy.width = c.width;
      copy.height = c.height;
      copy.getContext('2d').drawImage(c, 0, 0);
    });
  } catch (e) {
    return Promise.reject(e);
  }
  if (as !== 'blob') return Promise.resolve(copy.toDataURL('image/png'));
  return new Promise((resolve, reject) =>
    copy.toBlob((b) => (b ? resolve(b) : reject(new Error('the picture could not be encoded'))), 'image/png'),
  );
}

/** Whether a key press belongs to the focused control (typing, a select), not to the page. */
function typing(el) {
  if (!el) return false;
  if (el.isContentEditable || el.tagName === 'TEXTAREA' || el.tagName === 'SELECT') return true;
  return el.tagName === 'INPUT' && !['range', 'checkbox', 'radio', 'button', 'submit', 'reset'].includes(el.type);
}

/**
 * Wires the buttons (#present, #frame-view, #thick-links, #export-png with #png-white)
 * and the keys P, F and Escape. Returns {enter, leave, active, frame}.
 */
export function setupLecture(app, { onError, setStatus }) {
  const root = document.documentElement;
  const present = $('present');
  const thick = $('thick-links');
  let fullscreen = false;
  let refit = false;
  const run = (f) => {
    try {
      return f();
    } catch (e) {
      onError(e);
      return undefined;
    }
  };
  const thickness = () => (thick?.checked || active() ? THICK : 1);
  const active = () => document.body.classList.contains('present');
  const frame = () => run(() => app.frameView());

  // A layout change resizes the canvas: frame again once it has its new size.
  new ResizeObserver(() => {
    if (!refit) return;
    refit = false;
    frame();
  }).observe($('view'));

  function toggleLayout(on) {
    document.body.classList.toggle('present', on);
    root.classList.toggle('present', on);
    present?.setAttribute('aria-pressed', String(on));
    run(() => app.setLinkThickness(thickness()));
    refit = true;
    frame();
  }

  function enter() {
    if (active()) return;
    toggleLayout(true);
    if (document.fullscreenEnabled && !document.fullscreenElement) {
      root.requestFullscreen?.().then(
        () => {
          fullscreen = true;
        },
        () => {},
      );
    }
  }

  function leave() {
    if (!active()) return;
    toggleLayout(false);
    if (fullscreen && document.fullscreenElement) document.exitFullscreen().catch(() => {});
    fullscreen = false;
  }

  // Esc in full screen is the browser's: it leaves full screen, and then the mode.
  document.addEventListener('fullscreenchange', () => {
    if (!document.fullscreenElement && fullscreen) {
      fullscreen = false;
      leave();
    }
  });
  present?.addEventListener('click', () => (active() ? leave() : enter()));
  $('frame-view')?.addEventListener('click', frame);
  thick?.addEventListener('change', () => run(() => app.setLinkThickness(thickness())));
  document.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey || e.defaultPrevented || typing(document.activeElement)) return;
    const key = e.key.toLowerCase();
    if (key === 'p') {
      e.preventDefault();
      if (active()) leave();
      else enter();
    } else if (key === 'f') {
      e.preventDefault();
      frame();
    } else if (e.key === 'Escape' && active()) {
      e.preventDefault();
      leave();
    }
  });

  $('export-png')?.addEventListener('click', async () => {
    try {
      const white = Boolean($('png-white')?.checked);
      download(await pngOf(app, { scale: 2, background: white ? 'white' : null, as: 'blob' }), 'syngrasp-view.png');
      setStatus?.(`Saved the view as a PNG at twice the canvas resolution${white ? ', on white' : ''}.`);
    } catch (e) {
      onError(e);
    }
  });

  return { enter, leave, active, frame };
}
