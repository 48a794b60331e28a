// The page's address flags, read in one place (tests and measurements set them):
//   ?draft=0.5        the draft frames' fraction of the drawing buffer (1 turns drafts off)
//   ?draftfit=stretch drafts stretched by the viewer instead of the canvas's object-view-box
//   ?aa=0 | ?aa=1     force antialiasing off or on (else: off on software renderers)
//   ?keysettle=ms     how long arrow-key steps on a slider stay drafts after the last key
//   ?wheelsettle=ms   how long a wheel zoom stays a draft after the last wheel step
//   ?urlmax=chars     the longest share fragment kept in the address bar (longer: localStorage)
//   ?embed=1          the embed view: the 3-D view, its legend and the key numbers only

/**
 * Draft frames while the user drags a slider or the camera: the viewer draws them at this
 * fraction of the drawing buffer's width and height, with coarser meshes; the frame after
 * the drag is full resolution again. The drawing buffer keeps its size throughout
 * (resizing it makes the browser wait for the GPU: at the drag's start and again at its
 * release).
 */
export const DRAFT_SCALE = 0.5;

/**
 * Arrow-key steps on a slider analyse and draw like a drag until the keys have been still
 * this long (ms); then one full analysis and a full-size frame.
 */
export const KEY_SETTLE_MS = 300;

/** A wheel zoom stays a draft until the wheel has been still this long (ms). */
export const WHEEL_SETTLE_MS = 150;

/** A share fragment longer than this (characters) is kept in localStorage, not in the address. */
export const URL_MAX_CHARS = 32 * 1024;

/**
 * The flags of an address's query string (`location.search` by default), each with its
 * default when absent or invalid: `antialias` (true, false, or null: decide from the
 * renderer), `draftScale` (0 < s <= 1), `draftStretch`, `keySettleMs`, `wheelSettleMs`,
 * `urlMax` (positive), `embed`.
 */
export function readUrlFlags(search = location.search) {
  const p = new URLSearchParams(search);
  const aa = p.get('aa');
  const draft = Number(p.get('draft'));
  const ms = (name, fallback) => {
    const v = Number(p.get(name));
    return v > 0 ? v : fallback;
  };
  return Object.freeze({
    antialias: aa === '0' || aa === '1' ? aa === '1' : null,
    draftScale: draft > 0 && draft <= 1 ? draft : DRAFT_SCALE,
    draftStretch: p.get('draftfit') === 'stretch',
    keySettleMs: ms('keysettle', KEY_SETTLE_MS),
    wheelSettleMs: ms('wheelsettle', WHEEL_SETTLE_MS),
    urlMax: ms('urlmax', URL_MAX_CHARS),
    embed: p.get('embed') === '1',
  });
}
