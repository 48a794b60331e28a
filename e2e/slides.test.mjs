// End-to-end test of the page's lecture tools: the planner in a worker (frames keep
// coming, Cancel, the same result as on the page's thread), "Grasp it", presentation
// mode, PNG export at twice the resolution, framing, and the 18 closings of the built-in
// hands on the three solids, with the real mouse. scripts/e2e.sh serves www/ and sets
// BASE_URL.
//
//   BASE_URL=http://127.0.0.1:8000/ node e2e/slides.test.mjs [name filter]
//
// Prints one line per test (and the measured numbers: frames per second while planning, on
// the worker and on the page's thread; E2E_MIN_FPS=n asserts the worker's) and closes with
// "N passed, M failed".

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { frames, launch, runTests } from './lib.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const BASE_URL = process.env.BASE_URL;
const OUT = path.resolve(ROOT, process.env.E2E_OUT || 'target/e2e');
const FILTER = process.argv[2] || '';
const TEST_TIMEOUT_MS = 240_000;
const MIN_FPS = Number(process.env.E2E_MIN_FPS || 0);

if (!BASE_URL) {
  console.error('BASE_URL is not set (scripts/e2e.sh serves www/ and sets it)');
  process.exit(2);
}
fs.mkdirSync(OUT, { recursive: true });

// The paradigmatic hand (20 joints, five fingers) on the sphere the engine places: each
// pregrasp costs several times the three-fingered hand's, so that a run of PLAN_N is
// still going when Cancel is clicked on a fast machine.
const PLAN_SCENE = { version: 1, hand: { model: 'paradigmatic' }, object: { shape: 'sphere' } };

/** Pregrasps of the run whose frames are counted: the most the planner takes, so that it
 * is still running after the two half-second counts and the Cancel click. */
const PLAN_N = 10_000;

const browser = await launch();

async function openReady(query = '', { viewport = { width: 1024, height: 680 } } = {}) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1, acceptDownloads: true });
  const page = await context.newPage();
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') page.errors.push(`console.error: ${m.text()}`);
  });
  await page.goto(BASE_URL + query);
  await page.waitForFunction(() => window.syngrasp);
  await page.evaluate(() => window.syngrasp.ready);
  return page;
}

const noErrors = (page) => assert.deepEqual(page.errors, [], 'the page logged errors');
const report = (page) => page.evaluate(() => window.syngrasp.report());
const shot = (page, name) => page.screenshot({ path: path.join(OUT, `${name}.png`) });

async function tab(page, name) {
  await page.click(`#tab-${name}`);
  assert.equal(await page.locator(`#panel-${name}`).isVisible(), true);
}

/** Animation frames the page runs in the next `ms` milliseconds. */
const framesIn = (page, ms = 1000) =>
  page.evaluate(
    (ms) =>
      new Promise((resolve) => {
        let n = 0;
        const t0 = performance.now();
        const tick = (t) => {
          if (t - t0 >= ms) resolve(n);
          else {
            n += 1;
            requestAnimationFrame(tick);
          }
        };
        requestAnimationFrame(tick);
      }),
    ms,
  );

/** Bounding box of the pixels that differ from the background, as fractions of the canvas. */
async function drawnBox(page) {
  await page.waitForFunction(() => !window.syngrasp.draft());
  return page.evaluate(() => {
    window.syngrasp.draw();
    const src = document.getElementById('view');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(src, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const bg = [d[0], d[1], d[2]];
    let [x0, x1, y0, y1] = [c.width, -1, c.height, -1];
    let link = 0;
    for (let y = 0; y < c.height; y += 1) {
      for (let x = 0; x < c.width; x += 1) {
        const i = 4 * (y * c.width + x);
        const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
        if (b > r + 15 && g > r && b > g && r > 60 && r < 200 && b - r < 60) link += 1;
        if (Math.abs(r - bg[0]) + Math.abs(g - bg[1]) + Math.abs(b - bg[2]) < 12) continue;
        x0 = Math.min(x0, x);
        x1 = Math.max(x1, x);
        y0 = Math.min(y0, y);
        y1 = Math.max(y1, y);
      }
    }
    return { w: (x1 - x0 + 1) / c.width, h: (y1 - y0 + 1) / c.height, link };
  });
}

/** The plan's candidates without what depends on timing. */
const candidates = (plan) => JSON.stringify(plan.candidates);

const tests = [];
const test = (name, fn) => tests.push({ name, fn });
const numbers = [];

test('the planner runs in a worker: the page keeps drawing, Cancel stops it, the result is the page thread’s', async () => {
  const measure = async (query) => {
    const page = await openReady(query);
    await page.evaluate((s) => window.syngrasp.load(s), PLAN_SCENE);
    await tab(page, 'planner');
    await page.fill('#plan-n', String(PLAN_N));
    await page.click('#plan-start');
    await page.waitForFunction(
      (n) => new RegExp(`Evaluated \\d+ of ${n}`).test(document.getElementById('plan-status').textContent),
      PLAN_N,
    );
    // Frames with the view in front (another tab: the progress bar's updates cost every
    // frame a repaint, which on a software renderer under load measures the machine).
    await page.click('#tab-hand');
    await page.waitForTimeout(100);
    const fps = 2 * (await framesIn(page, 500));
    const still = await page.locator('#plan-status').textContent();
    assert.match(
      still,
      new RegExp(`Evaluated \\d+ of ${PLAN_N}`),
      `the planner was still running while frames were counted: ${still}`,
    );
    await tab(page, 'planner');
    const visible = 2 * (await framesIn(page, 500));
    await page.click('#plan-cancel');
    await page.waitForFunction(() => /Cancelled/.test(document.getElementById('plan-status').textContent), null, {
      timeout: 20_000,
    });
    const rows = await page.locator('#plan-table tbody tr').count();
    assert.ok(rows > 0 && rows < PLAN_N, `${rows} candidates after cancelling`);
    const where = await page.evaluate(() => window.syngrasp.plannerThread());
    return { page, fps, visible, where };
  };
  const worker = await measure('');
  const main = await measure('?worker=0');
  numbers.push(
    `frames in 1 s while planning: ${worker.fps} (worker), ${main.fps} (page thread); with the progress bar in view ${worker.visible} (worker), ${main.visible} (page thread)`,
  );
  assert.equal(worker.where, 'worker');
  assert.equal(main.where, 'main');
  // The frame rate is recorded, not asserted (a timed test measures the machine: on two
  // loaded cores with a software renderer it varies tenfold); E2E_MIN_FPS=30 asserts it.
  if (MIN_FPS) assert.ok(worker.fps >= MIN_FPS, `only ${worker.fps} frames in a second while the worker planned`);
  // The same seed gives the same candidates on either thread.
  const opts = { pregrasps: 8, quality: 'gii', seed: 5 };
  const [a, b] = await Promise.all(
    [worker.page, main.page].map((p) => p.evaluate((o) => window.syngrasp.plan(o), opts)),
  );
  assert.equal(a.candidates.length, 8);
  assert.equal(candidates(a), candidates(b), 'the worker’s candidates are the page thread’s');
  // A row of the worker's result loads its grasp, as on the page's thread.
  const row = worker.page.locator('#plan-table tbody tr[data-rank="0"]');
  const nc = Number(await row.locator('td:nth-child(10)').textContent());
  await row.click();
  assert.equal((await report(worker.page)).nc, nc);
  assert.match((await report(worker.page)).hand.name, /pregrasp offset/);
  for (const p of [worker.page, main.page]) {
    noErrors(p);
    await p.context().close();
  }
});

test('“Grasp it” plans on the object in the worker and loads the best grasp', async () => {
  const page = await openReady();
  await page.evaluate(() => window.syngrasp.load({ version: 1, hand: { model: 'three_fingered' } }));
  await tab(page, 'planner');
  await page.fill('#plan-n', '6');
  await tab(page, 'grasp');
  await page.selectOption('#object-shape', 'sphere');
  const before = await page.evaluate(() => window.syngrasp.scene());
  await page.click('#grasp-it');
  await page.waitForFunction(() => /Loaded the best/.test(document.getElementById('grasp-it-note').textContent), null, {
    timeout: 60_000,
  });
  const r = await report(page);
  assert.match(r.hand.name, /three_fingered \(pregrasp offset\)/);
  assert.ok(r.nc >= 2, `${r.nc} contacts`);
  assert.equal(await page.evaluate(() => window.syngrasp.plannerThread()), 'worker');
  // The loaded grasp is the planner's best for these settings.
  const best = await page.evaluate(async (s) => {
    await window.syngrasp.load(s);
    const p = await window.syngrasp.plan({ pregrasps: 6, quality: 'gii', seed: 1 });
    return p.candidates.find((c) => c.rank === 0);
  }, before);
  assert.equal(r.nc, best.contacts.length);
  assert.equal(r.wrench_space?.force_closure ?? false, best.force_closure);
  await shot(page, 'grasp-it');
  noErrors(page);
  await page.context().close();
});

test('presentation mode: key P fills the window with the view and the key numbers, Esc restores the layout', async () => {
  const page = await openReady();
  const vw = await page.evaluate(() => document.documentElement.clientWidth);
  const before = await page.locator('#view').boundingBox();
  assert.ok(before.width < 0.9 * vw, 'the usual layout has the panels beside the view');
  // P typed into a number field is text, not the shortcut.
  await tab(page, 'planner');
  await page.click('#plan-seed');
  await page.keyboard.press('p');
  assert.equal(await page.evaluate(() => document.body.classList.contains('present')), false);
  await page.click('h1'); // out of the field
  await page.keyboard.press('p');
  await page.waitForFunction(() => document.body.classList.contains('present'));
  await frames(page);
  const box = await page.locator('#view').boundingBox();
  const vw2 = await page.evaluate(() => window.innerWidth);
  assert.ok(box.width >= 0.9 * vw2, `the view is ${box.width} of ${vw2} px wide`);
  assert.equal(await page.locator('.controls').isVisible(), false, 'the panels are hidden');
  assert.equal(await page.locator('#card-quality').isVisible(), true, 'the quality indices are shown');
  assert.equal(await page.locator('#card-forces').isVisible(), false);
  const font = await page.evaluate(() => Number.parseFloat(getComputedStyle(document.documentElement).fontSize));
  assert.ok(font >= 20, `type ${font} px`);
  assert.ok((await page.evaluate(() => window.syngrasp.drawingInfo())).linkThickness > 1, 'thicker links');
  await shot(page, 'presentation');
  await page.keyboard.press('Escape');
  await page.waitForFunction(() => !document.body.classList.contains('present'));
  await frames(page);
  const after = await page.locator('#view').boundingBox();
  assert.ok(
    Math.abs(after.width - before.width) < 2 && Math.abs(after.height - before.height) < 2,
    'the layout is back',
  );
  assert.equal(await page.locator('.controls').isVisible(), true);
  assert.equal((await page.evaluate(() => window.syngrasp.drawingInfo())).linkThickness, 1);
  // The button does the same.
  await page.click('#present');
  await page.waitForFunction(() => document.body.classList.contains('present'));
  await page.keyboard.press('Escape');
  await page.waitForFunction(() => !document.body.classList.contains('present'));
  noErrors(page);
  await page.context().close();
});

test('PNG export: twice the canvas resolution, a white corner when asked; the button saves it', async () => {
  const page = await openReady();
  const check = (opts) =>
    page.evaluate(async (opts) => {
      const url = await window.syngrasp.png(opts);
      const img = new Image();
      img.src = url;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(img, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      const colours = new Set();
      for (let i = 0; i < d.length; i += 4 * 97) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      const view = document.getElementById('view');
      return {
        prefix: url.slice(0, 22),
        size: [img.width, img.height],
        canvas: [view.width, view.height],
        corner: [d[0], d[1], d[2]],
        colours: colours.size,
      };
    }, opts);
  const white = await check({ scale: 2, background: 'white' });
  assert.equal(white.prefix, 'data:image/png;base64,');
  assert.deepEqual(white.size, [2 * white.canvas[0], 2 * white.canvas[1]]);
  assert.deepEqual(white.corner, [255, 255, 255], 'white background');
  assert.ok(white.colours > 30, `the picture has ${white.colours} colours: the hand is drawn`);
  const plain = await check({ scale: 2 });
  assert.notDeepEqual(plain.corner, [255, 255, 255], 'the page’s background by default');
  const blob = await page.evaluate(async () => {
    const b = await window.syngrasp.png({ as: 'blob' });
    return [b instanceof Blob, b.type];
  });
  assert.deepEqual(blob, [true, 'image/png']);
  assert.equal(
    await page.evaluate(() =>
      window.syngrasp.png({ scale: 0 }).then(
        () => 'resolved',
        (e) => e.message,
      ),
    ),
    'scale: choose a number from 0.25 to 4',
  );
  // The button, with the checkbox: a PNG file of twice the size (its IHDR).
  await page.check('#png-white');
  const [file] = await Promise.all([page.waitForEvent('download'), page.click('#export-png')]);
  const bytes = fs.readFileSync(await file.path());
  assert.deepEqual([...bytes.subarray(1, 4)], [80, 78, 71], 'a PNG');
  assert.deepEqual([bytes.readUInt32BE(16), bytes.readUInt32BE(20)], white.size);
  fs.copyFileSync(await file.path(), path.join(OUT, 'slide-view.png'));
  // The view is drawn at its own size again.
  assert.deepEqual(
    await page.evaluate(() => [document.getElementById('view').width, document.getElementById('view').height]),
    white.canvas,
  );
  noErrors(page);
  await page.context().close();
});

test('framing: the hand fills most of the view on load and after F; the palm is drawn; thick links', async () => {
  const page = await openReady();
  const home = await drawnBox(page);
  numbers.push(
    `framed on load: the drawing spans ${(100 * home.w).toFixed(0)}% x ${(100 * home.h).toFixed(0)}% of the canvas`,
  );
  assert.ok(Math.max(home.w, home.h) >= 0.8, `the scene spans ${home.w.toFixed(2)} x ${home.h.toFixed(2)}`);
  assert.ok(Math.min(home.w, home.h) >= 0.3);
  assert.ok((await page.evaluate(() => window.syngrasp.drawingInfo())).palmCorners >= 3, 'a palm polygon');
  // Zoom out with the wheel: the drawing shrinks; F frames it again.
  const v = await page.locator('#view').boundingBox();
  await page.mouse.move(v.x + v.width / 2, v.y + v.height / 2);
  for (let k = 0; k < 6; k += 1) await page.mouse.wheel(0, 300);
  await page.waitForTimeout(400);
  const out = await drawnBox(page);
  assert.ok(Math.max(out.w, out.h) < 0.7 * Math.max(home.w, home.h), 'zoomed out');
  await page.keyboard.press('f');
  await frames(page);
  const framed = await drawnBox(page);
  assert.ok(
    Math.max(framed.w, framed.h) >= 0.8,
    `after F the scene spans ${framed.w.toFixed(2)} x ${framed.h.toFixed(2)}`,
  );
  // Thick links: more link-coloured pixels.
  await page.check('#thick-links');
  await frames(page);
  const thick = await drawnBox(page);
  assert.ok(thick.link > 1.3 * framed.link, `link pixels ${framed.link} -> ${thick.link}`);
  await shot(page, 'framed-thick');
  noErrors(page);
  await page.context().close();
});

test('the 18 closings: every built-in hand on the sphere, cube and cylinder, by clicking', async () => {
  const page = await openReady();
  const hands = await page
    .locator('#hand-model option')
    .evaluateAll((os) => os.map((o) => o.value).filter((v) => v !== 'custom'));
  assert.equal(hands.length, 6);
  const rows = [];
  for (const hand of hands) {
    await tab(page, 'hand');
    if ((await page.inputValue('#hand-model')) !== hand) await page.selectOption('#hand-model', hand);
    await page.waitForFunction((h) => window.syngrasp.scene().hand.model === h, hand);
    for (const shape of ['sphere', 'cube', 'cylinder']) {
      await tab(page, 'grasp');
      await page.click('#open-hand');
      await page.selectOption('#object-shape', shape);
      await page.click('#close-hand');
      await page.waitForFunction(() =>
        /contacts on \d+ fingers/.test(document.getElementById('close-note').textContent),
      );
      const r = await report(page);
      const fingers = new Set(r.contacts.map((c) => c.finger)).size;
      rows.push({ hand, shape, fingers, nc: r.nc, fc: Boolean(r.wrench_space?.force_closure) });
      await page.evaluate(() => {
        document.getElementById('close-note').textContent = '';
      });
    }
  }
  numbers.push(
    `closings: ${rows.map((r) => `${r.hand}/${r.shape}: ${r.fingers} fingers, ${r.nc} contacts, FC ${r.fc ? 'yes' : 'no'}`).join('; ')}`,
  );
  const few = rows.filter((r) => r.fingers < 2).map((r) => `${r.hand} ${r.shape}`);
  assert.deepEqual(few, [], 'fewer than two fingers in contact');
  const fc = rows.filter((r) => r.fc).length;
  numbers.push(`force closure in ${fc} of ${rows.length}`);
  assert.ok(fc >= 12, `force closure in ${fc} of 18`);
  noErrors(page);
  await page.context().close();
});

const started = Date.now();
const { passed, failed } = await runTests(tests, { filter: FILTER, timeoutMs: TEST_TIMEOUT_MS });
for (const n of numbers) console.log(`  ${n}`);
await browser.close();
console.log(`${((Date.now() - started) / 1000).toFixed(1)} s; ${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
