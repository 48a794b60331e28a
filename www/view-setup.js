// How the view is drawn on this browser: antialiasing and where draft frames go, each
// decided from the browser's abilities unless the address forces it (url-flags.js).

/**
 * Whether to antialias the view: yes, except on a software renderer (SwiftShader,
 * llvmpipe), where multisampling doubles the cost of every frame. `forced` (true or
 * false; null to decide) overrides it.
 */
export function antialiasing(forced) {
  if (forced !== null) return forced;
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    const info = gl?.getExtension('WEBGL_debug_renderer_info');
    const renderer = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
    return !/swiftshader|llvmpipe|software/i.test(renderer);
  } catch {
    return true;
  }
}

/**
 * Where a draft frame goes. Where CSS `object-view-box` works (Chromium), into the
 * drawing buffer's lower-left corner, and the canvas shows only that corner, stretched by
 * the compositor: no extra GPU work. Elsewhere, or with `stretch`, the viewer stretches
 * it over the drawing buffer itself (a blit: a few ms on a software renderer).
 */
export function draftInPlace(stretch) {
  if (stretch) return false;
  return (
    typeof CSS === 'object' &&
    typeof CSS.supports === 'function' &&
    CSS.supports('object-view-box', 'inset(1px 1px 0px 0px)')
  );
}

/**
 * The canvas's `object-view-box` for a frame drawn at `drawn` [width, height] in a
 * drawing buffer `w` x `h`: '' (the whole buffer) unless the draft is in its lower-left
 * corner (`inPlace`).
 */
export function viewBox(inPlace, [dw, dh], w, h) {
  return inPlace && (dw !== w || dh !== h) ? `inset(${h - dh}px ${w - dw}px 0px 0px)` : '';
}
