// End-to-end tests of the plots: the sweep panel (run from the UI, hovered and clicked
// with the real mouse), window.syngrasp.sweep against separate analyses, the
// singular-value bar charts after a slider drag, and the planner's scatter.
//
//   BASE_URL=http://127.0.0.1:8000/ node e2e/sweep.test.mjs [name filter]
//
// scripts/e2e.sh serves www/ and runs it after page.test.mjs. Prints one line per test
// and "N passed, M failed"; exits 1 on a failure.

import assert from 'node:assert/strict';
import { dragSlider, frames, launch, runTests } from './lib.mjs';

const BASE_URL = process.env.BASE_URL;
const FILTER = process.argv[2] || '';
const TEST_TIMEOUT_MS = 120_000;
if (!BASE_URL) {
  console.error('BASE_URL is not set (scripts/e2e.sh serves www/ and sets it)');
  process.exit(2);
}

const browser = await launch();

async function openReady(query = '') {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, deviceScaleFactor: 1 });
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
const KEYS = ['mev', 'gii', 'msvg', 'dtsc', 'uot'];
const close = (a, b, rtol = 1e-9) => Math.abs(a - b) <= rtol * Math.max(Math.abs(a), Math.abs(b), 1e-300);

/** The report's quality and epsilon equal the sweep's entry `i`. */
function assertReportIs(r, sweep, i, what) {
  for (const k of KEYS) assert.equal(r.quality[k], sweep.quality[k][i], `${what}: quality.${k}`);
  assert.equal(r.wrench_space.force_closure, sweep.force_closure[i], `${what}: force closure`);
  assert.ok(
    close(r.wrench_space.epsilon_l1, sweep.epsilon_l1[i]),
    `${what}: epsilon ${r.wrench_space.epsilon_l1} vs the sweep's ${sweep.epsilon_l1[i]}`,
  );
}

/** The centre of an element's box (page coordinates). */
async function centre(page, selector) {
  const el = page.locator(selector).first();
  await el.scrollIntoViewIfNeeded();
  const b = await el.boundingBox();
  assert.ok(b, `${selector} has a box`);
  return [b.x + b.width / 2, b.y + b.height / 2];
}

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

test('a sweep run from the panel has n points; hovering shows the numbers; a click moves the slider and the report there', async () => {
  const page = await openReady();
  const n = 21;
  await page.click('#tab-sweep');
  assert.equal(await page.locator('#panel-sweep').isVisible(), true);
  await page.selectOption('#sweep-target', 'synergy:0');
  await page.fill('#sweep-n', String(n));
  await page.click('#sweep-start');
  await page.waitForSelector('[data-plot="sweep"]', { timeout: 60_000 });
  const plot = '[data-plot="sweep"]';
  assert.equal(await page.locator(`${plot} g.pt`).count(), n, 'one column per value');
  assert.equal(await page.locator(`${plot} circle[data-series="epsilon_l1"]`).count(), n, 'an epsilon point per value');
  // The same sweep through the API (the engine is deterministic).
  const sweep = await page.evaluate((n) => window.syngrasp.sweep({ synergy: 0, n }), n);
  const shownValues = await page.locator(`${plot} g.pt`).evaluateAll((els) => els.map((e) => Number(e.dataset.value)));
  assert.deepEqual(shownValues, sweep.values);
  // Every axis and row explains itself.
  for (const role of ['x-axis', ...KEYS.map((k) => `y-axis-${k}`), 'y-axis-epsilon_l1', 'current']) {
    const el = page.locator(`${plot} [data-role="${role}"]`);
    assert.ok((await el.getAttribute('data-explain'))?.length > 0, `${role} has data-explain`);
    assert.ok((await el.getAttribute('title'))?.length > 20, `${role} has a title`);
  }
  // The current value (z1 = 0 at Santello's mean posture) is marked.
  const z0 = Number(await page.locator(`${plot} [data-role="current"]`).getAttribute('data-value'));
  assert.ok(Math.abs(z0) < 1e-9, `current z1 ${z0}`);

  // Hover a point: the tip shows that column's numbers.
  const i = 15;
  const [x, y] = await centre(page, `${plot} circle[data-series="gii"][data-index="${i}"]`);
  await page.mouse.move(x, y);
  const tip = page.locator('[data-plot-tip="sweep"]');
  await tip.waitFor({ state: 'visible' });
  assert.equal(await tip.getAttribute('data-index'), String(i));
  for (const k of KEYS) {
    const v = await tip.locator(`[data-key="sweep.${k}"]`).getAttribute('data-value');
    assert.equal(v === 'null' ? null : Number(v), sweep.quality[k][i], `tip ${k}`);
    assert.ok((await tip.locator(`[data-key="sweep.${k}"]`).getAttribute('data-explain'))?.startsWith('quality.'));
  }
  assert.equal(
    Number(await tip.locator('[data-key="sweep.epsilon_l1"]').getAttribute('data-value')),
    sweep.epsilon_l1[i],
  );
  assert.equal(Number(await tip.locator('[data-key="sweep.value"]').getAttribute('data-value')), sweep.values[i]);

  // Click it: the slider and the report move to that value.
  const before = await page.evaluate(() => window.syngrasp.analysisCount());
  await page.mouse.click(x, y);
  await frames(page);
  assert.equal(await page.evaluate(() => window.syngrasp.analysisCount()), before + 1, 'one analysis');
  const state = await page.evaluate(() => window.syngrasp.state());
  assert.equal(state.synergies.z[0], sweep.values[i], 'the activation is the clicked value');
  const slider = await page.locator('#synergy-0').evaluate((e) => ({ v: Number(e.value), step: Number(e.step) }));
  assert.ok(Math.abs(slider.v - sweep.values[i]) <= slider.step, `slider at ${slider.v}, clicked ${sweep.values[i]}`);
  assertReportIs(await report(page), sweep, i, 'after the click');
  assert.equal(Number(await page.locator(`${plot} [data-role="current"]`).getAttribute('data-value')), sweep.values[i]);
  // The analysis panel shows the same numbers.
  const shownGii = await page.locator('[data-key="quality.gii"]').first().getAttribute('data-value');
  assert.equal(Number(shownGii), sweep.quality.gii[i]);
  noErrors(page);
  await page.context().close();
});

test('a sweep runs in the worker, on a copy anchored as the page: the page thread gives the same numbers', async () => {
  const pages = await Promise.all(['', '?worker=0'].map(openReady));
  const runs = [];
  for (const page of pages) {
    // Off the synergies' reference, with a joint moved by hand: the sliders' anchor is
    // the page session's own, which the worker's copy must take over.
    await page.evaluate(() => window.syngrasp.setSynergy(0, 0.3));
    await page.evaluate(() => window.syngrasp.setJoint(6, 0.2));
    await page.evaluate(() => window.syngrasp.setSynergy(1, -0.2));
    runs.push(await page.evaluate(() => window.syngrasp.sweep({ synergy: 1, n: 7 })));
  }
  const [worker, main] = runs;
  assert.equal(worker.thread, 'worker');
  assert.equal(main.thread, 'main');
  assert.deepEqual({ ...worker, thread: null }, { ...main, thread: null });
  // The worker's entry is the page's own analysis at that slider value.
  const r = await pages[0].evaluate((v) => window.syngrasp.setSynergy(1, v), worker.values[3]);
  assertReportIs(r, worker, 3, `synergy 1 = ${worker.values[3]} on the page`);
  for (const page of pages) {
    noErrors(page);
    await page.context().close();
  }
});

test('window.syngrasp.sweep gives arrays of length n equal to separate analyses; bad input names the field; n = 50 timed', async () => {
  const page = await openReady();
  const n = 9;
  const j = 6;
  const sweep = await page.evaluate(([j, n]) => window.syngrasp.sweep({ joint: j, n }), [j, n]);
  assert.equal(sweep.values.length, n);
  for (const k of KEYS) assert.equal(sweep.quality[k].length, n, k);
  assert.equal(sweep.epsilon_l1.length, n);
  assert.equal(sweep.force_closure.length, n);
  assert.ok(
    sweep.values.every((v, i) => i === 0 || v > sweep.values[i - 1]),
    'increasing',
  );
  const [lo, hi] = await page.evaluate((j) => {
    const st = window.syngrasp.state();
    const f = st.hand.fingers.find((f) => f.first_joint <= j && j < f.first_joint + f.n_joints);
    return f.limits[j - f.first_joint];
  }, j);
  assert.equal(sweep.values[0], Math.min(lo, (await page.evaluate(() => window.syngrasp.state().q))[j]));
  assert.ok(sweep.values[n - 1] >= hi - 1e-12);
  for (const i of [2, 7]) {
    const r = await page.evaluate(([j, v]) => window.syngrasp.setJoint(j, v), [j, sweep.values[i]]);
    assertReportIs(r, sweep, i, `joint ${j} = ${sweep.values[i]}`);
  }
  const err = (spec) =>
    page.evaluate(
      (spec) =>
        window.syngrasp.sweep(spec).then(
          () => null,
          (e) => e.message,
        ),
      spec,
    );
  assert.match(await err({ synergy: 0, n: 1 }), /^n: /);
  assert.match(await err({ synergy: 0, n: 201 }), /^n: /);
  assert.match(await err({ synergy: 99, n: 5 }), /^synergy\[99\]: /);
  assert.match(await err({ joint: 20, n: 5 }), /^joint\[20\]: /);
  assert.match(await err({ n: 5 }), /^target: /);
  // The time of a sweep of 50 postures in this page (printed, not asserted).
  const ms = await page.evaluate(async () => {
    const t0 = performance.now();
    const r = await window.syngrasp.sweep({ synergy: 0, n: 50 });
    if (r.values.length !== 50) throw new Error('length');
    return performance.now() - t0;
  });
  console.log(`     sweep of 50 postures (paradigmatic hand, 5 contacts): ${ms.toFixed(0)} ms`);
  noErrors(page);
  await page.context().close();
});

test('the singular-value bar charts of G and J follow a slider drag', async () => {
  const page = await openReady();
  const bars = (name) =>
    page.locator(`[data-plot="sv-${name}"] rect.bar`).evaluateAll((els) => els.map((e) => Number(e.dataset.value)));
  const sp = await page.evaluate(() => window.syngrasp.spectra());
  const r = await report(page);
  assert.equal(sp.G.length, Math.min(6, r.nl));
  assert.equal(sp.J.length, Math.min(r.nl, r.nq));
  assert.deepEqual(await bars('G'), sp.G);
  assert.deepEqual(await bars('J'), sp.J);
  for (const name of ['G', 'J']) {
    const bar = page.locator(`[data-plot="sv-${name}"] rect.bar`).first();
    assert.equal(await bar.getAttribute('data-explain'), `singular_values_${name}`);
    assert.match(await bar.getAttribute('title'), /^σ1 = /);
    assert.equal(
      await page.locator(`[data-plot="sv-${name}"] [data-role="y-axis"]`).getAttribute('data-explain'),
      `singular_values_${name}`,
    );
  }
  // The value axis ends at a round number just above the largest bar.
  for (const name of ['G', 'J']) {
    const top = Math.max(
      ...(await page
        .locator(`[data-plot="sv-${name}"] [data-role="y-axis"] text`)
        .evaluateAll((els) => els.map((e) => Number(e.dataset.value)))),
    );
    const largest = Math.max(...sp[name]);
    assert.ok(top >= largest && top <= (4 / 3) * largest * (1 + 1e-9), `${name}: axis top ${top} for ${largest}`);
    const mantissa = top / 10 ** Math.floor(Math.log10(top));
    assert.ok(
      [1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8].some((f) => Math.abs(mantissa - f) < 1e-9),
      `${name}: ${top}`,
    );
  }
  // GII is sigma_min / sigma_max of G.
  assert.ok(close(sp.G.at(-1) / sp.G[0], r.quality.gii, 1e-9));
  await dragSlider(page, '#synergy-0', 0.8);
  await page.evaluate(() => window.syngrasp.report());
  await frames(page);
  const after = await page.evaluate(() => window.syngrasp.spectra());
  assert.notDeepEqual(after.J, sp.J, 'the posture changed J');
  assert.deepEqual(await bars('G'), after.G);
  assert.deepEqual(await bars('J'), after.J);
  noErrors(page);
  await page.context().close();
});

test('the planner results are drawn as a scatter of the chosen index against epsilon; a point loads its grasp', async () => {
  const page = await openReady();
  await page.evaluate(() =>
    window.syngrasp.load({
      version: 1,
      hand: { model: 'three_fingered' },
      object: { shape: 'cube', center: [-10, 60, -40], size: 50 },
    }),
  );
  const plan = await page.evaluate(() => window.syngrasp.plan({ pregrasps: 6, quality: 'gii', seed: 3 }));
  const usable = plan.candidates.filter((c) => Number.isFinite(c.quality.gii) && Number.isFinite(c.epsilon));
  await page.click('#tab-planner');
  const dots = page.locator('[data-plot="planner"] circle.dot');
  assert.equal(await dots.count(), usable.length);
  assert.ok(usable.length > 0, 'some grasp has a GII');
  const pts = await dots.evaluateAll((els) => els.map((e) => [Number(e.dataset.x), Number(e.dataset.y)]));
  assert.deepEqual(
    pts,
    usable.map((c) => [c.quality.gii, c.epsilon]),
  );
  assert.equal(
    await page.locator('[data-plot="planner"] [data-role="x-axis"]').getAttribute('data-explain'),
    'quality.gii',
  );
  assert.equal(
    await page.locator('[data-plot="planner"] [data-role="y-axis"]').getAttribute('data-explain'),
    'epsilon_l1',
  );
  const c = usable[0];
  const [x, y] = await centre(page, `[data-plot="planner"] circle[data-pregrasp="${c.pregrasp}"]`);
  await page.mouse.click(x, y);
  await frames(page);
  const r = await report(page);
  assert.equal(r.nc, c.contacts.length, 'the clicked grasp is loaded');
  assert.ok(close(r.quality.gii, c.quality.gii), `GII ${r.quality.gii} vs the planner's ${c.quality.gii}`);
  noErrors(page);
  await page.context().close();
});

const { passed, failed } = await runTests(tests, { filter: FILTER, timeoutMs: TEST_TIMEOUT_MS });
await browser.close();
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
