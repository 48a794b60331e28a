// Speed of the page in headless Chromium (software WebGL2 through SwiftShader): the time
// from a slider move to the redrawn frame for the paradigmatic hand with five fingertip
// contacts and Santello's synergies (the default scene), and the engine's own benchmarks
// in the browser's wasm (syngrasp::bench::analysis_benchmarks through web::bench).
//
//   node e2e/bench.mjs            (serves www/ itself; or BASE_URL=http://127.0.0.1:8000/)
//   BENCH_MOVES=60 BENCH_REPS=50  (slider moves per series, repetitions of the wasm bench)
//   BENCH_RELEASES=12             (short drags of the `releases` series)
//
// Prints one JSON object (also written to target/e2e/bench.json). Times in ms unless the
// key says us. The page records each frame that applied an edit (SyngraspApp.timings):
//   gpu_wait  (gpu_synced only) waiting, before the frame starts, for the GPU to finish
//             earlier work: mostly Chromium's compositing of the previous frame, which
//             headless Chromium reads back whole (1280 x 800) every frame,
//   analysis  Session edit (one analysis), viewer  Viewer::show, panels  the DOM update,
//   render    Viewer::render (+ a one-pixel readback when `gpu_synced`, so that the
//             rasterisation of the frame is included), total  the frame's own work
//             (analysis to drawn), input_to_frame  from the first input event of the frame
//             to the end of its rendering (including the waits).
// `browser_work_per_drag_frame`: Chromium's own main-thread work per frame of the same
// drag (style, layout, paint, pre-paint, layerize, commit, from a trace), which follows
// the page's frame and is not in its timings.
// Series: `mouse_drag` (real mouse on the z1 slider: every frame's edit is the full
// analysis, the wrench space included, as the page does, and the frames are drafts: drawn
// at half resolution with coarser meshes, as the user sees them during the drag;
// `release_*`: the full-size frame after the release), `keyboard` (arrow keys on the
// slider: draft frames like a drag's until the keys settle), each with and without the GPU
// synced;
// `mouse_drag_full_size_gpu`, the same drag on a page opened with ?draft=1 (every frame
// full size), for comparison; and `releases`, BENCH_RELEASES short drags, for the frame
// after each release (`release_*`, with the GPU not synced: the main thread's time, as
// the user waits for it) and the first frame of each drag (`first_frame`). Each series
// lists the resolutions its frames were drawn at (`drawn_at`), the drawing-buffer sizes
// (`drawing_buffers`; the page never resizes it during a drag) and the share of drafts.

import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { dragSlider, frames, launch } from './lib.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const MOVES = Number(process.env.BENCH_MOVES || 60);
const RELEASES = Number(process.env.BENCH_RELEASES || 12);
const REPS = Number(process.env.BENCH_REPS || 50);
const OUT = path.resolve(ROOT, process.env.E2E_OUT || 'target/e2e');

async function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
    s.on('error', reject);
  });
}

let server = null;
let base = process.env.BASE_URL;
if (!base) {
  if (!fs.existsSync(path.join(ROOT, 'www/pkg/syngrasp.js'))) {
    console.error('bench: www/pkg is missing: run make web first');
    process.exit(1);
  }
  const port = await freePort();
  server = spawn(
    'python3',
    ['-m', 'http.server', String(port), '--bind', '127.0.0.1', '--directory', path.join(ROOT, 'www')],
    { stdio: 'ignore' },
  );
  base = `http://127.0.0.1:${port}/`;
  for (let i = 0; i < 100; i++) {
    try {
      await fetch(base);
      break;
    } catch {
      await new Promise((r) => setTimeout(r, 100));
    }
  }
}
const stop = () => server?.kill();
process.on('exit', stop);

const stats = (xs) => {
  const v = [...xs].sort((a, b) => a - b);
  const q = (p) => v[Math.min(v.length - 1, Math.floor(p * v.length))];
  return v.length ? { n: v.length, median: q(0.5), p90: q(0.9), min: v[0], max: v[v.length - 1] } : { n: 0 };
};
const round = (o) =>
  JSON.parse(JSON.stringify(o, (_k, x) => (typeof x === 'number' ? Math.round(x * 1000) / 1000 : x)));

const browser = await launch();
const errors = [];
async function open(query = '') {
  const p = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  p.on('pageerror', (e) => errors.push(e.message));
  await p.goto(new URL(query, base).href);
  await p.waitForFunction(() => window.syngrasp);
  await p.evaluate(() => window.syngrasp.ready);
  return p;
}
let page = await open();
const setup = await page.evaluate(() => {
  const r = window.syngrasp.report();
  const gl = document.getElementById('view').getContext('webgl2');
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return {
    hand: r.hand.name,
    nq: r.nq,
    nz: r.nz,
    nc: r.nc,
    nl: r.nl,
    canvas: [gl.drawingBufferWidth, gl.drawingBufferHeight],
    antialias: gl.getContextAttributes().antialias,
    renderer: info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
    userAgent: navigator.userAgent,
  };
});

/** Frame timings of `moves` slider moves done by `drive`. */
async function series(drive, gpu) {
  await page.evaluate((on) => {
    window.syngrasp.syncFrames(on);
    window.syngrasp.clearTimings();
  }, gpu);
  const t0 = Date.now();
  await drive();
  await frames(page);
  await frames(page);
  const wall = Date.now() - t0;
  const t = await page.evaluate(() => window.syngrasp.timings());
  const moves = t.filter((x) => x.keys.some((k) => k.startsWith('z')));
  const pick = (k) => stats(moves.map((x) => x[k]));
  const sizes = (xs, k) => [...new Set(xs.map((x) => String(x[k])))];
  const releases = t.filter((x) => x.keys.includes('~end'));
  // The first frame of each drag: the first move after the start or after a release.
  const firsts = t.filter((x, i) => !x.keys.includes('~end') && (i === 0 || t[i - 1].keys.includes('~end')));
  return {
    gpu_synced: gpu,
    frames: moves.length,
    drawn_at: sizes(moves, 'size'),
    drawing_buffers: sizes(t, 'buffer'),
    draft_share: moves.filter((x) => x.draft).length / Math.max(1, moves.length),
    analyses: moves.reduce((a, x) => a + x.analyses, 0),
    gpu_wait: pick('gpuWait'),
    analysis: pick('analysis'),
    viewer: pick('viewer'),
    panels: pick('panels'),
    render: pick('render'),
    total: pick('total'),
    input_to_frame: pick('inputToFrame'),
    frames_per_second: (1000 * moves.length) / wall,
    // The release frame only redraws at full size (its last edit, if any, analyses here).
    release_analysis: stats(releases.map((x) => x.analysis)),
    release_render: stats(releases.map((x) => x.render)),
    release_frame: stats(releases.map((x) => x.total)),
    release_input_to_frame: stats(releases.map((x) => x.inputToFrame)),
    release_drawn_at: releases.map((x) => String(x.size))[0] ?? null,
    first_frame: stats(firsts.map((x) => x.total)),
  };
}

const mouse = async () => {
  for (let k = 0; k < Math.ceil(MOVES / 20); k++) {
    await dragSlider(page, '#synergy-0', k % 2 ? 0.3 : 0.75, 20);
  }
};
const shortDrags = async () => {
  for (let k = 0; k < RELEASES; k++) {
    await dragSlider(page, '#synergy-0', k % 2 ? 0.3 : 0.75, 10);
    await frames(page);
    await frames(page);
    await new Promise((r) => setTimeout(r, 150));
  }
};
const keyboard = async () => {
  await page.focus('#synergy-0');
  for (let k = 0; k < MOVES; k++) {
    await page.keyboard.press(k % 40 < 20 ? 'ArrowRight' : 'ArrowLeft');
    await frames(page);
  }
};

/**
 * The browser's own work on its main thread per drag frame, outside the page's frame
 * (which ends when the render call returns): style, layout, paint, pre-paint, layerize and
 * commit, summed from a Chromium trace of a mouse drag (devtools.timeline) and divided by
 * the frames the page recorded.
 */
async function browserWork() {
  const file = path.join(OUT, 'drag-trace.json');
  fs.mkdirSync(OUT, { recursive: true });
  await page.evaluate(() => {
    window.syngrasp.syncFrames(false);
    window.syngrasp.clearTimings();
  });
  await browser.startTracing(page, {
    path: file,
    categories: ['devtools.timeline', 'disabled-by-default-devtools.timeline'],
  });
  await mouse();
  await frames(page);
  await browser.stopTracing();
  const n = (await page.evaluate(() => window.syngrasp.timings())).length;
  const events = JSON.parse(fs.readFileSync(file, 'utf8')).traceEvents;
  fs.rmSync(file);
  const main = events.find((e) => e.name === 'thread_name' && e.args?.name === 'CrRendererMain');
  const names = {
    UpdateLayoutTree: 'style',
    Layout: 'layout',
    Paint: 'paint',
    PrePaint: 'pre_paint',
    Layerize: 'layerize',
    Commit: 'commit',
  };
  const ms = Object.fromEntries(Object.values(names).map((k) => [k, 0]));
  for (const e of events) {
    if (e.ph === 'X' && main && e.pid === main.pid && e.tid === main.tid && names[e.name])
      ms[names[e.name]] += e.dur / 1000;
  }
  const per = Object.fromEntries(Object.entries(ms).map(([k, v]) => [k, v / Math.max(1, n)]));
  per.total = Object.values(per).reduce((a, b) => a + b, 0);
  return { frames: n, ms_per_frame: per };
}

const out = { setup };
out.mouse_drag = await series(mouse, false);
out.browser_work_per_drag_frame = await browserWork();
out.mouse_drag_gpu = await series(mouse, true);
out.keyboard = await series(keyboard, false);
out.keyboard_gpu = await series(keyboard, true);
out.releases = await series(shortDrags, false);
out.wasm_bench = await page.evaluate((reps) => window.syngrasp.bench(reps), REPS);
await page.close();
page = await open('?draft=1');
out.mouse_drag_full_size_gpu = await series(mouse, true);
out.target_ms = 16;
out.errors = errors;
await browser.close();
stop();

const json = JSON.stringify(round(out), null, 1);
fs.mkdirSync(OUT, { recursive: true });
fs.writeFileSync(path.join(OUT, 'bench.json'), `${json}\n`);
console.log(json);
