// End-to-end test of the page: Debian's Chromium (headless, software WebGL2 through
// SwiftShader) driven by playwright-core. scripts/e2e.sh serves www/ and sets BASE_URL.
//
//   BASE_URL=http://127.0.0.1:8000/ node e2e/page.test.mjs [name filter]
//
// Environment: BASE_URL (required), CHROMIUM (default /usr/bin/chromium), E2E_OUT
// (screenshots; default target/e2e), E2E_NO_DRAW=1 (negative control: the page's WebGL
// draw calls become no-ops, so the tests that look at the picture must fail).
// Prints one line per test and closes with "N passed, M failed"; exits 1 on a failure.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { dragSlider, frames, launch, runTests } from './lib.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const BASE_URL = process.env.BASE_URL;
const OUT = path.resolve(ROOT, process.env.E2E_OUT || 'target/e2e');
const NO_DRAW = process.env.E2E_NO_DRAW === '1';
const FILTER = process.argv[2] || '';
const TEST_TIMEOUT_MS = 60_000;

if (!BASE_URL) {
  console.error('BASE_URL is not set (scripts/e2e.sh serves www/ and sets it)');
  process.exit(2);
}
fs.mkdirSync(OUT, { recursive: true });

const MINIMAL_SCENE = { version: 1, hand: { model: 'paradigmatic' } };
const FLAT_TIPS = [
  [-37, 95, 0],
  [-24, 155, 0],
  [-8, 165, 0],
  [8, 155, 0],
  [24, 135, 0],
];
const GRASP_SCENE = {
  version: 1,
  hand: { model: 'paradigmatic' },
  q: [0.3, 0.2, 0.2, 0.1, 0, 0.5, 0.4, 0.3, 0, 0.6, 0.4, 0.3, 0, 0.5, 0.5, 0.3, 0, 0.4, 0.4, 0.3],
  contacts: [
    { finger: 0, tip: true, type: 'hard_finger' },
    { finger: 1, tip: true, type: 'hard_finger' },
    { finger: 2, tip: true, type: 'hard_finger' },
    { finger: 3, link: 2, alpha: 0.5, type: 'soft_finger' },
  ],
};
// The keys `syngrasp analyze` prints for a grasp with contacts (shared/scene-format.md and extensions).
const REPORT_KEYS = [
  'nq',
  'nz',
  'nc',
  'nl',
  'contacts',
  'object_center',
  'fingertips',
  'joints',
  'q',
  'q_ref',
  'S',
  'hand',
  'H',
  'G',
  'J',
  'maps',
  'internal_forces',
  'grasp_analysis',
  'controllable_internal_forces',
  'rigid_body_motions',
  'grasp_stiffness',
  'quality',
  'quality_JS',
  'kinematic_manipulability',
  'force_manipulability',
  'quasistatic_hsolution',
  'contact_forces',
  'wrench_space',
  'warnings',
];

// Negative control: every WebGL draw call does nothing (clears still happen).
const NO_DRAW_SCRIPT = () => {
  for (const proto of [WebGL2RenderingContext.prototype, WebGLRenderingContext.prototype]) {
    for (const name of [
      'drawArrays',
      'drawElements',
      'drawArraysInstanced',
      'drawElementsInstanced',
      'drawRangeElements',
    ]) {
      if (proto[name]) proto[name] = () => {};
    }
  }
};

const browser = await launch();

/** A fresh browser context and page, with page errors and console errors collected. */
async function newPage(initScripts = [], { viewport = { width: 1024, height: 680 }, clipboard = false } = {}) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1, acceptDownloads: true });
  if (clipboard)
    await context.grantPermissions(['clipboard-read', 'clipboard-write'], { origin: new URL(BASE_URL).origin });
  if (NO_DRAW) await context.addInitScript(NO_DRAW_SCRIPT);
  for (const s of initScripts) await context.addInitScript(s);
  const page = await context.newPage();
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') page.errors.push(`console.error: ${m.text()}`);
  });
  return page;
}

/** Opens the page (at `hash`) and waits for window.syngrasp.ready; returns the page. */
async function openReady(hash = '', initScripts = [], opts = {}) {
  const page = await newPage(initScripts, opts);
  await page.goto(BASE_URL + hash);
  await page.waitForFunction(() => window.syngrasp);
  await page.evaluate(() => window.syngrasp.ready);
  return page;
}

function noErrors(page) {
  assert.deepEqual(page.errors, [], 'the page logged errors');
}

const shot = (page, name, opts = {}) => page.screenshot({ path: path.join(OUT, `${name}.png`), ...opts });
const report = (page) => page.evaluate(() => window.syngrasp.report());
const scene = (page) => page.evaluate(() => window.syngrasp.scene());
const isVisible = (page, selector) => page.locator(selector).isVisible();
/** The exact number behind a shown value (its data-value). */
const shown = async (page, key) => {
  const v = await page.locator(`[data-key="${key}"]`).first().getAttribute('data-value');
  return v === 'null' ? null : v === 'true' ? true : v === 'false' ? false : Number(v);
};
const shownQuality = async (page) =>
  Object.fromEntries(
    await Promise.all(['mev', 'gii', 'msvg', 'dtsc', 'uot'].map(async (k) => [k, await shown(page, `quality.${k}`)])),
  );

/**
 * Waits until the view is at rest (no draft frames), draws it and, in the same task (the
 * WebGL canvas keeps its pixels only until the frame is shown), copies it into a 2-D
 * canvas and summarises its pixels.
 */
async function canvasStats(page) {
  await page.waitForFunction(() => !window.syngrasp.draft());
  return page.evaluate(() => {
    window.syngrasp.draw();
    const src = document.getElementById('view');
    const copy = document.createElement('canvas');
    copy.width = src.width;
    copy.height = src.height;
    const ctx = copy.getContext('2d');
    ctx.drawImage(src, 0, 0);
    const d = ctx.getImageData(0, 0, copy.width, copy.height).data;
    const counts = new Map();
    let hash = 2166136261;
    let orange = 0;
    let dark = 0;
    let red = 0;
    let link = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
      const key = (r << 16) | (g << 8) | b;
      counts.set(key, (counts.get(key) || 0) + 1);
      hash = Math.imul(hash ^ key, 16777619) >>> 0;
      if (r > 170 && g > 70 && g < 170 && b < 90 && r - b > 110) orange += 1; // fingertips
      if (r < 80 && g < 90 && b < 110) dark += 1; // joints
      if (r > 150 && g < 80 && b < 80) red += 1; // contact points
      if (b > r + 15 && g > r && b > g && r > 60 && r < 200 && b - r < 60) link += 1; // links (blue-grey)
    }
    let top = 0;
    let background = 0;
    for (const [k, v] of counts) if (v > top) [top, background] = [v, k];
    const pixels = d.length / 4;
    return {
      width: copy.width,
      height: copy.height,
      pixels,
      distinct: counts.size,
      hash,
      orange,
      dark,
      red,
      link,
      background: [background >> 16, (background >> 8) & 255, background & 255],
      drawnShare: 1 - top / pixels,
    };
  });
}

/** The hand is drawn: many colours, links and joints; `tips` or `contacts` marked. */
function assertHandDrawn(stats, { tips = false, contacts = false } = {}) {
  assert.ok(stats.width >= 300 && stats.height >= 300, `canvas is ${stats.width}x${stats.height}`);
  assert.ok(stats.distinct >= 50, `only ${stats.distinct} distinct colours: the canvas is blank`);
  assert.ok(
    stats.drawnShare > 0.01,
    `only ${(100 * stats.drawnShare).toFixed(2)}% of the canvas differs from the background`,
  );
  assert.ok(stats.dark >= 20, `only ${stats.dark} joint-coloured pixels`);
  assert.ok(stats.link >= 100, `only ${stats.link} link-coloured pixels`);
  if (tips) assert.ok(stats.orange >= 20, `only ${stats.orange} fingertip-coloured pixels`);
  if (contacts) assert.ok(stats.red >= 20, `only ${stats.red} contact-coloured pixels`);
}

function assertTipsClose(actual, expected, tol = 1e-9) {
  assert.equal(actual.length, expected.length, 'number of fingertips');
  actual.forEach((p, i) => {
    p.forEach((x, k) => {
      assert.ok(Math.abs(x - expected[i][k]) <= tol, `fingertip ${i}[${k}] = ${x}, expected ${expected[i][k]}`);
    });
  });
}

async function tab(page, name) {
  await page.click(`#tab-${name}`);
  assert.equal(await isVisible(page, `#panel-${name}`), true);
}

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

test('the page loads the wasm, draws the default grasp and shows its analysis', async () => {
  const page = await openReady();
  const stats = await canvasStats(page);
  await shot(page, 'default');
  await shot(page, 'default-full', { fullPage: true });
  assertHandDrawn(stats, { contacts: true });
  assert.deepEqual(stats.background, [246, 247, 249], 'background colour');
  const legend = (await page.locator('#legend li').allTextContents()).join(' | ');
  for (const item of [
    'link',
    'joint',
    'contact point',
    'contact normal',
    'contact force',
    'friction cone',
    'kinematic manipulability ellipsoid',
    'force manipulability ellipsoid',
  ]) {
    assert.ok(legend.includes(item), `legend lists ${item}: ${legend}`);
  }
  assert.match(legend, /semi-axes [\d.]+ × [\d.]+ × [\d.]+ mm/, 'the ellipsoid’s true semi-axes are in the legend');
  assert.equal(await isVisible(page, '#message'), false, 'no error message');
  assert.equal(await isVisible(page, '#status'), false, 'the loading note is gone');
  assert.equal(await page.locator('#summary-nq').textContent(), '20');
  assert.equal(await page.locator('#summary-nc').textContent(), '5');
  const r = await report(page);
  assert.deepEqual(await shownQuality(page), r.quality, 'the panel shows the report’s quality indices');
  assert.equal(await shown(page, 'wrench.force_closure'), r.wrench_space.force_closure);
  assert.equal(await shown(page, 'wrench.epsilon'), r.wrench_space.epsilon_l1);
  assert.equal(await shown(page, 'controllable_internal_forces'), r.controllable_internal_forces.nh);
  assert.equal(await shown(page, 'rigid_body_motions'), r.rigid_body_motions.Urb[0].length);
  assert.equal(await shown(page, 'grasp_stiffness.0.0'), r.grasp_stiffness[0][0]);
  assert.equal(await shown(page, 'contact_forces.feasible'), r.contact_forces.feasible);
  assert.equal(await page.locator('#synergy-sliders input[type=range]').count(), 15, 'one slider per Santello synergy');
  assert.equal(await page.locator('#joint-sliders input[type=range]').count(), 20, 'one slider per joint');
  noErrors(page);
  await page.context().close();
});

test('the analysis panel follows every edit (its numbers are updated in place, not rebuilt)', async () => {
  const page = await openReady();
  const stiffness = (page) =>
    page.evaluate(() =>
      [...document.querySelectorAll('[data-key^="grasp_stiffness."]')].map((el) => [
        el.dataset.key,
        Number(el.dataset.value),
      ]),
    );
  const node0 = await page.evaluate(() => {
    window.__q0 = document.querySelector('[data-key="quality.gii"]');
    return !!window.__q0;
  });
  assert.ok(node0, 'the panel shows gii');
  let previous = null;
  for (const z of [0.3, -0.2, 0.45]) {
    const r = await page.evaluate((z) => window.syngrasp.setSynergy(0, z), z);
    assert.deepEqual(await shownQuality(page), r.quality, `z1 = ${z}: the panel shows the report’s quality indices`);
    assert.equal(await shown(page, 'wrench.epsilon'), r.wrench_space.epsilon_l1, `z1 = ${z}: epsilon`);
    const kmax = Math.max(...r.grasp_stiffness.flat().map(Math.abs));
    const k = await stiffness(page);
    assert.equal(k.length, 36, 'all of K is shown');
    for (const [key, v] of k) {
      const [, i, j] = key.split('.').map(Number);
      const want = r.grasp_stiffness[i][j];
      assert.equal(v, Math.abs(want) < 1e-12 * kmax ? 0 : want, `z1 = ${z}: ${key}`);
    }
    assert.notDeepEqual(r.quality, previous, 'each edit changed the indices');
    previous = r.quality;
  }
  assert.equal(
    await page.evaluate(() => window.__q0.isConnected),
    true,
    'the same node was updated (no rebuild for a same-shaped analysis)',
  );
  noErrors(page);
  await page.context().close();
});

test('the exact ε (L∞) box: ticked, every analysis finds it exactly (as syngrasp analyze --exact-linf) and the card shows it; unticked, the range is back', async () => {
  const page = await openReady();
  const box = page.locator('#card-wrench #exact-linf');
  assert.equal(await box.isChecked(), false, 'off by default');
  const plain = await report(page);
  assert.equal(plain.wrench_space.epsilon_linf.value, null, 'five contacts: the report brackets it');
  assert.equal('epsilon_linf_exact' in plain.wrench_space, false, 'the key is absent');
  assert.match(await page.locator('#card-wrench').innerText(), /…/, 'the card shows the range');
  await box.check();
  await page.waitForFunction(() => window.syngrasp.report().wrench_space.epsilon_linf_exact);
  for (const z of [null, 0.3]) {
    const r = z === null ? await report(page) : await page.evaluate((z) => window.syngrasp.setSynergy(0, z), z);
    const exact = r.wrench_space.epsilon_linf_exact;
    const bracket = r.wrench_space.epsilon_linf;
    assert.equal(exact.method, 'SupportSearch');
    assert.ok(exact.value >= bracket.lower && exact.value <= bracket.upper * (1 + 1e-9), `z1 = ${z}: in the bracket`);
    assert.equal(await shown(page, 'wrench.epsilon_linf_exact'), exact.value, `z1 = ${z}: the card shows it`);
    assert.equal(await page.locator('#card-wrench #exact-linf').isChecked(), true, 'the box stays ticked');
  }
  await page.locator('#card-wrench #exact-linf').uncheck();
  await page.waitForFunction(() => !('epsilon_linf_exact' in window.syngrasp.report().wrench_space));
  assert.equal(await page.locator('[data-key="wrench.epsilon_linf_exact"]').count(), 0, 'the exact value is gone');
  assert.match(await page.locator('#card-wrench').innerText(), /…/, 'the range is shown again');
  noErrors(page);
  await page.context().close();
});

test('the stiffness can be edited as full matrices (JSON); a wrong size is refused with the field named', async () => {
  const page = await openReady();
  const before = await report(page);
  await page.click('#tab-hand');
  await page.click('#stiffness-editor summary');
  const text = page.locator('#stiffness-json');
  assert.deepEqual(
    JSON.parse(await text.inputValue()),
    { contact: 1, joint: 1, synergy: 1 },
    'the editor starts from the scene’s stiffness',
  );
  // Kq: a full matrix (stiffer distal joints, coupled to their neighbours).
  const n = before.q.length;
  const kq = Array.from({ length: n }, (_, i) =>
    Array.from({ length: n }, (_, j) => (i === j ? 2 + (i % 4) : Math.abs(i - j) === 1 ? 0.25 : 0)),
  );
  await text.fill(JSON.stringify({ contact: 1, joint: kq, synergy: 1 }));
  await page.click('#stiffness-json-apply');
  await frames(page);
  const after = await report(page);
  assert.equal(await isVisible(page, '#message'), false, 'no error');
  assert.deepEqual(
    await page.evaluate(() => window.syngrasp.scene().stiffness.joint),
    kq,
    'the scene holds the matrix',
  );
  assert.notDeepEqual(after.grasp_stiffness, before.grasp_stiffness, 'K follows Kq');
  assert.equal(
    await page.locator('#stiffness-inputs input').first().isDisabled(),
    true,
    'the scalar inputs are off for a matrix',
  );
  assert.deepEqual(
    JSON.parse(await page.locator('#stiffness-json').inputValue()).joint,
    kq,
    'the editor shows the matrix',
  );
  await shot(page, 'stiffness-matrix');
  // A 3 x 3 Kq for a 20-joint hand: refused, with the field named; the scene is kept.
  await page.locator('#stiffness-json').fill(
    JSON.stringify({
      contact: 1,
      joint: [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ],
      synergy: 1,
    }),
  );
  await page.click('#stiffness-json-apply');
  await page.waitForFunction(() => !document.getElementById('message').hidden);
  assert.match(await page.locator('#message-text').textContent(), /stiffness\.joint: expected a 20x20 matrix, got 3x3/);
  assert.deepEqual((await report(page)).grasp_stiffness, after.grasp_stiffness, 'the scene is unchanged');
  await page.locator('#stiffness-json').fill('{"contact": 1, "joint": ');
  await page.click('#stiffness-json-apply');
  assert.match(await page.locator('#message-text').textContent(), /stiffness: not JSON/);
  noErrors(page);
  await page.context().close();
});

test('a bundled robot hand (URDF) and an inline mesh object load, analyse, draw and travel in a share link', async () => {
  const page = await openReady();
  const cube = [
    'v -15 -15 -15',
    'v 15 -15 -15',
    'v 15 15 -15',
    'v -15 15 -15',
    'v -15 -15 15',
    'v 15 -15 15',
    'v 15 15 15',
    'v -15 15 15',
    'f 1 4 3 2',
    'f 5 6 7 8',
    'f 1 2 6 5',
    'f 2 3 7 6',
    'f 3 4 8 7',
    'f 4 1 5 8',
  ].join('\n');
  const robot = {
    version: 1,
    hand: { urdf: 'models/hands/allegro_hand_urdf/allegro_hand_right.urdf' },
    contacts: [...[0, 1, 2, 3].map((finger) => ({ finger, tip: true })), { link: 'link_3.0_tip', point: [0, 0, 5] }],
    object: { shape: 'mesh', text: cube, format: 'obj', center: [0, 0, 120] },
  };
  const r = await page.evaluate((s) => window.syngrasp.load(s), robot);
  assert.equal(r.nq, 16);
  assert.equal(r.nc, 5);
  // The contact list shows the named-link contact.
  await tab(page, 'grasp');
  assert.match(await page.locator('#contacts-body tr[data-index="4"]').textContent(), /link_3\.0_tip/);
  assert.equal(r.units, 'mm');
  assert.equal(r.hand.joints.length, 16);
  assert.ok(
    r.contacts.every((c) => typeof c.link_name === 'string'),
    'contacts name their links',
  );
  const stats = await canvasStats(page);
  await shot(page, 'robot-hand-mesh');
  assert.ok(stats.link > 500 && stats.distinct > 100, `the robot hand is drawn: ${JSON.stringify(stats)}`);
  const url = await page.evaluate(() => window.syngrasp.shareUrl());
  const again = await openReady(new URL(url).hash);
  assert.deepEqual(await scene(again), await scene(page), 'the link reopens the scene');
  assert.deepEqual(await report(again), await report(page), 'and its numbers');
  // A wrong link name is refused with the field and the nearest name; the scene is kept.
  const err = await page.evaluate(
    async (s) => {
      try {
        await window.syngrasp.load(s);
        return null;
      } catch (e) {
        return String(e.message ?? e);
      }
    },
    { ...robot, contacts: [{ link: 'link_3_tipp', point: [0, 0, 10] }] },
  );
  assert.match(err, /contacts\[0\]\.link: .*did you mean 'link_3\.0_tip'/);
  assert.equal((await report(page)).nq, 16);
  noErrors(page);
  noErrors(again);
  await again.context().close();
  await page.context().close();
});

test('report() has the CLI’s keys; scene() round trips through load(); a bad scene is rejected with the field named', async () => {
  const page = await openReady();
  const r = await report(page);
  for (const k of REPORT_KEYS) assert.ok(k in r, `report has ${k}`);
  assert.equal(r.nq, 20);
  assert.equal(r.nz, 15);
  assert.equal(r.nc, 5);
  const s0 = await scene(page);
  assert.equal(s0.synergies, 'santello');
  const again = await page.evaluate(async (s) => {
    await window.syngrasp.load(s);
    return window.syngrasp.scene();
  }, s0);
  assert.deepEqual(again, s0, 'load(scene()) keeps scene()');
  const fromText = await page.evaluate(async (t) => {
    await window.syngrasp.load(t);
    return window.syngrasp.scene();
  }, JSON.stringify(s0));
  assert.deepEqual(fromText, s0, 'load(JSON text) gives the same scene');
  const loaded = await page.evaluate(async (s) => {
    const rep = await window.syngrasp.load(s);
    return { rep, scene: window.syngrasp.scene(), current: window.syngrasp.report() };
  }, GRASP_SCENE);
  assert.deepEqual(loaded.scene.q, GRASP_SCENE.q);
  assert.equal(loaded.rep.nc, 4);
  assert.deepEqual(loaded.current, loaded.rep, 'report() is what load() resolved with');
  assert.equal(await page.locator('#summary-nc').textContent(), '4');
  const minimal = await page.evaluate(async (s) => window.syngrasp.load(s), MINIMAL_SCENE);
  assertTipsClose(minimal.fingertips, FLAT_TIPS);
  assertHandDrawn(await canvasStats(page), { tips: true });
  // A bad scene: the core's message, and the scene stays.
  {
    const s0 = await scene(page);
    const messages = await page.evaluate(async () => {
      const out = [];
      for (const bad of [{ version: 1, hand: { model: 'paradigmatic' }, q: [1, 2] }, '{"version":1,', 42]) {
        try {
          await window.syngrasp.load(bad);
          out.push(null);
        } catch (e) {
          out.push(e.message);
        }
      }
      return out;
    });
    assert.ok(messages[0]?.includes('q: expected 20 values, got 2'), `message: ${messages[0]}`);
    assert.ok(messages[1], 'truncated JSON is rejected');
    assert.ok(messages[2], 'a number is rejected');
    assert.deepEqual(await scene(page), s0, 'the scene is unchanged');
    assert.equal((await report(page)).nc, 0);
  }
  noErrors(page);
  await page.context().close();
});

test('dragging a synergy slider with the mouse changes the indices shown and in report(), one analysis per frame', async () => {
  const page = await openReady();
  const before = await report(page);
  const shownBefore = await shownQuality(page);
  const count0 = await page.evaluate(() => window.syngrasp.analysisCount());
  await page.evaluate(() => window.syngrasp.timings()); // warm
  await dragSlider(page, '#synergy-0', 0.8, 8);
  await frames(page);
  await frames(page);
  const after = await report(page);
  const shownAfter = await shownQuality(page);
  await shot(page, 'synergy-drag');
  assert.notDeepEqual(after.quality, before.quality, 'the report’s indices changed');
  assert.notDeepEqual(shownAfter, shownBefore, 'the shown indices changed');
  assert.deepEqual(shownAfter, after.quality, 'the panel shows the report’s indices');
  const z = Number(await page.locator('#synergy-0').inputValue());
  assert.ok(z > 0.5, `the slider moved (z1 = ${z})`);
  const state = await page.evaluate(() => window.syngrasp.state());
  assert.ok(Math.abs(state.synergies.z[0] - z) < 1e-12, 'the session holds the slider’s z');
  const qDiff = after.q.map((q, i) => q - state.synergies.reference[i]);
  after.S.forEach((row, i) => {
    assert.ok(Math.abs(qDiff[i] - row[0] * z) < 1e-9, `q[${i}] = q_ref + S z`);
  });
  // One full analysis per frame that had an edit; the release only redraws at full size.
  const timings = await page.evaluate(() => window.syngrasp.timings());
  const count = (await page.evaluate(() => window.syngrasp.analysisCount())) - count0;
  assert.ok(timings.length >= 3, `${timings.length} frames`);
  assert.equal(
    count,
    timings.reduce((a, t) => a + t.analyses, 0),
    'every analysis happened in a frame',
  );
  assert.ok(
    timings.every((t) => t.analyses <= 1),
    'at most one analysis per slider frame',
  );
  const release = timings.find((t) => t.keys.includes('~end'));
  assert.ok(release, 'the release had its frame');
  assert.equal(release.analyses, release.keys.length - 1, 'the release analysed nothing of its own');
  assert.ok(
    after.wrench_space && typeof after.wrench_space.volume_l1 === 'number',
    'after the release the report has the wrench space',
  );
  // The ghost of the reference posture is drawn and listed.
  assert.ok((await page.locator('#legend li').allTextContents()).some((t) => t.includes('reference posture')));
  noErrors(page);
  await page.context().close();
});

/** The pixels of the wrench-space inset's panels in a full-size frame: per panel a hash and counts. */
async function insetPixels(page) {
  await page.waitForFunction(() => !window.syngrasp.draft());
  return page.evaluate(() => {
    window.syngrasp.draw();
    const src = document.getElementById('view');
    const { panels } = window.syngrasp.wrenchInset();
    const copy = document.createElement('canvas');
    copy.width = src.width;
    copy.height = src.height;
    const ctx = copy.getContext('2d');
    ctx.drawImage(src, 0, 0);
    return panels.map((p) => {
      const w = Math.round(p.size_x * src.width);
      const h = Math.round(p.size_y * src.height);
      const x = Math.round(p.left * src.width);
      const y = src.height - Math.round(p.bottom * src.height) - h;
      const d = ctx.getImageData(x, y, w, h).data;
      let hash = 2166136261;
      let background = 0;
      for (let i = 0; i < d.length; i += 4) {
        hash = Math.imul(hash ^ ((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]), 16777619) >>> 0;
        if (d[i] >= 250 && d[i + 1] >= 250 && d[i + 2] >= 250) background += 1;
      }
      return { hash, pixels: w * h, drawn: w * h - background };
    });
  });
}

/** A drag of `selector`'s thumb with the real mouse to `fraction`, `inside` running before the release. */
async function dragHolding(page, selector, fraction, inside) {
  const el = page.locator(selector);
  await el.scrollIntoViewIfNeeded();
  const box = await el.boundingBox();
  const { value, min, max } = await el.evaluate((e) => ({ value: +e.value, min: +e.min, max: +e.max }));
  const at = (f) => box.x + 8 + f * (box.width - 16);
  const y = box.y + box.height / 2;
  await page.mouse.move(at((value - min) / (max - min)), y);
  await page.mouse.down();
  await page.mouse.move(at(fraction), y, { steps: 10 });
  await frames(page);
  await frames(page);
  const seen = await inside();
  await page.mouse.up();
  await frames(page);
  await frames(page);
  return seen;
}

/** Median and largest of the drag frames' own time (analysis to drawn) and of its viewer part. */
function dragFrameTimes(timings) {
  const drag = timings.filter((t) => t.draft && t.keys.some((k) => !k.startsWith('~')));
  const stat = (xs) => {
    const s = [...xs].sort((a, b) => a - b);
    return { median: +s[Math.floor(s.length / 2)].toFixed(2), max: +s[s.length - 1].toFixed(2) };
  };
  return { frames: drag.length, total: stat(drag.map((t) => t.total)), viewer: stat(drag.map((t) => t.viewer)) };
}

test('the wrench-space view: two labelled sections drawn beside the hand that follow a drag, every frame of which is the full analysis', async () => {
  const page = await openReady();
  assert.equal((await report(page)).wrench_space.force_closure, true, 'the default grasp is force closure');
  // Baseline drag frame times with the layer off.
  await page.evaluate(() => window.syngrasp.clearTimings());
  await dragSlider(page, '#synergy-0', 0.7, 10);
  await frames(page);
  const off = dragFrameTimes(await page.evaluate(() => window.syngrasp.timings()));
  // The layer comes from the engine's list; turn it on with the mouse.
  await page.click('#layers-menu summary');
  await page.click('#layer-wrench_space');
  await page.click('#layers-menu summary');
  await frames(page);
  const inset = await page.evaluate(() => window.syngrasp.wrenchInset());
  assert.equal(inset.on, true);
  assert.equal(inset.force_closure, true);
  assert.deepEqual(
    inset.panels.map((p) => p.label),
    ['forces (τ = 0)', 'torques (f = 0)'],
  );
  assert.ok(Math.abs(inset.epsilon - (await report(page)).wrench_space.epsilon_l1) <= 1e-9 * inset.epsilon);
  assert.equal(await page.locator('#inset-label-0').textContent(), 'forces (τ = 0)');
  assert.ok((await page.locator('#inset-eps').textContent()).startsWith('ε = '));
  assert.equal(await page.locator('#inset-label-1').textContent(), 'torques (f = 0)');
  assert.equal(await isVisible(page, '#inset-label-1'), true);
  const before = await insetPixels(page);
  await shot(page, 'wrench-inset');
  for (const p of before) assert.ok(p.drawn > 0.05 * p.pixels, `a section is drawn: ${JSON.stringify(before)}`);

  // Drag the first synergy with the real mouse; look at the numbers before the release.
  await page.evaluate(() => window.syngrasp.clearTimings());
  const during = await dragHolding(page, '#synergy-0', 0.15, () =>
    page.evaluate(() => ({
      report: window.syngrasp.report(),
      scene: window.syngrasp.scene(),
      wrench: window.syngrasp.summary().wrench,
      inset: window.syngrasp.wrenchInset(),
      draft: window.syngrasp.draft(),
    })),
  );
  const on = dragFrameTimes(await page.evaluate(() => window.syngrasp.timings()));
  console.log(`    drag frame times (ms), wrench view off: ${JSON.stringify(off)}; on: ${JSON.stringify(on)}`);
  assert.equal(during.draft, true, 'the numbers were read during the drag');
  const after = await report(page);
  assert.deepEqual(await scene(page), during.scene, 'the release kept the scene of the drag');
  assert.deepEqual(after, during.report, 'the drag’s last frame analysed in full: the release changes nothing');
  assert.equal(during.wrench.force_closure, after.wrench_space.force_closure, 'force closure during the drag');
  const eps = after.wrench_space.epsilon_l1;
  assert.equal(during.wrench.epsilon, eps, 'epsilon during the drag');
  assert.equal(during.wrench.volume, after.wrench_space.volume_l1, 'the volume during the drag');
  assert.deepEqual(
    during.wrench.epsilon_linf,
    after.wrench_space.epsilon_linf,
    'the L-infinity epsilon during the drag',
  );
  assert.ok(Math.abs(during.inset.epsilon - eps) <= 1e-9 * eps, 'the drawn epsilon ball is the same epsilon');
  assert.notEqual(eps, inset.epsilon, 'the drag changed epsilon');
  const moved = await insetPixels(page);
  await shot(page, 'wrench-inset-moved');
  assert.ok(
    moved.every((p, i) => p.hash !== before[i].hash),
    `both sections changed on screen: ${JSON.stringify([before, moved])}`,
  );

  // Without force closure only a note is drawn.
  await page.evaluate(async () => {
    await window.syngrasp.load({
      version: 1,
      hand: { model: 'paradigmatic' },
      contacts: [
        { finger: 0, tip: true, type: 'hard_finger' },
        { finger: 1, tip: true, type: 'hard_finger' },
      ],
    });
  });
  await frames(page);
  const none = await page.evaluate(() => window.syngrasp.wrenchInset());
  assert.deepEqual([none.force_closure, none.panels.length], [false, 0]);
  assert.ok((await page.locator('#inset-note').textContent()).includes('not force closure'));
  assert.equal(await page.locator('#inset-label-0').count(), 0);
  noErrors(page);
  await page.context().close();
});

test('arrow keys step the sliders with draft frames, each analysed in full, until they settle; report() finishes them; the tabs work from the keyboard', async () => {
  // Steps settle after a minute here, so that report() is what finishes them.
  const page = await openReady('?keysettle=60000');
  const q0 = (await report(page)).q[5];
  const seen = (await page.evaluate(() => window.syngrasp.timings())).length;
  await page.focus('#joint-5');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  await frames(page);
  // Key steps are draft frames like a drag's, each analysed in full; report() then
  // finishes them.
  const steps = (await page.evaluate(() => window.syngrasp.timings()))
    .slice(seen)
    .filter((t) => t.keys.some((k) => !k.startsWith('~')));
  assert.ok(steps.length >= 1, 'the key steps were applied in frames');
  assert.ok(
    steps.every((t) => t.draft && t.analyses === 1),
    `key-step frames are drafts with one analysis: ${JSON.stringify(steps)}`,
  );
  assert.equal(await page.evaluate(() => window.syngrasp.draft()), true, 'still stepping: draft frames');
  const shownVolume = await page.locator('[data-key="wrench.volume"]').getAttribute('data-value');
  assert.ok(Number(shownVolume) > 0, `still stepping: the volume is shown (${shownVolume})`);
  const r = await report(page);
  assert.ok(r.q[5] > q0, `joint 5 moved: ${q0} -> ${r.q[5]}`);
  assert.ok(
    r.wrench_space && typeof r.wrench_space.epsilon_l1 === 'number',
    'report() after key steps is the full analysis',
  );
  assert.equal(
    await page.evaluate(() => window.syngrasp.draft()),
    false,
    'full-size frames once the steps are finished',
  );
  // A rejected scene in the middle of key steps leaves a complete analysis behind.
  await page.focus('#joint-5');
  await page.keyboard.press('ArrowRight');
  const rejected = await page.evaluate(() =>
    window.syngrasp.load('{"version":1,"hand":{"model":"nope"}}').then(
      () => null,
      (e) => String(e.message ?? e),
    ),
  );
  assert.ok(rejected?.includes('nope'), `the bad scene is rejected: ${rejected}`);
  const after = await page.evaluate(() => window.syngrasp.setJoint(6, 0.1));
  assert.ok(
    after.wrench_space && typeof after.wrench_space.epsilon_l1 === 'number',
    'edits after the rejected scene analyse in full',
  );
  // A scene rejected while a slider is held by the mouse ends the drag, and its drafts.
  const heldDraft = await dragHolding(page, '#joint-5', 0.3, () =>
    page.evaluate(async () => {
      const drafting = window.syngrasp.draft();
      await window.syngrasp.load('{"version":1,"hand":{"model":"nope"}}').catch(() => {});
      return { drafting, after: window.syngrasp.draft() };
    }),
  );
  assert.deepEqual(heldDraft, { drafting: true, after: false }, 'a rejected scene ends the drag’s drafts');
  await page.focus('#tab-hand');
  await page.keyboard.press('ArrowRight');
  assert.equal(await isVisible(page, '#panel-grasp'), true, 'arrow keys move between tabs');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'tab-grasp');
  noErrors(page);
  await page.context().close();
});

test('a share link round-trip gives the identical scene, numbers and picture; a changed fragment opens its scene', async () => {
  const page = await openReady();
  await dragSlider(page, '#synergy-1', 0.7, 6);
  await frames(page);
  await frames(page);
  await page.click('#share');
  // The camera keeps its view while editing; the opened link frames the scene: compare at home.
  await page.click('#reset-view');
  await frames(page);
  const url = await page.evaluate(() => location.href);
  assert.ok(url.startsWith(`${BASE_URL}#s1.`), `share URL ${url}`);
  assert.equal(url, await page.evaluate(() => window.syngrasp.shareUrl()));
  const [s, r, q, stats] = [await scene(page), await report(page), await shownQuality(page), await canvasStats(page)];

  const other = await newPage();
  await other.goto(url);
  await other.waitForFunction(() => window.syngrasp);
  await other.evaluate(() => window.syngrasp.ready);
  assert.deepEqual(await scene(other), s);
  assert.deepEqual(await report(other), r, 'identical report');
  assert.deepEqual(await shownQuality(other), q, 'identical numbers shown');
  const otherStats = await canvasStats(other);
  assertHandDrawn(otherStats, { contacts: true });
  assert.equal(otherStats.hash, stats.hash, 'the shared page draws the same picture');
  assert.equal(await isVisible(other, '#message'), false);
  await shot(other, 'shared');
  // Changing the fragment of the open page opens that scene.
  const fragment = await other.evaluate(async (s) => {
    await window.syngrasp.load(s);
    const url = window.syngrasp.shareUrl();
    await window.syngrasp.load({ version: 1, hand: { model: 'paradigmatic' } });
    return url.slice(url.indexOf('#'));
  }, GRASP_SCENE);
  assert.equal((await report(other)).nc, 0);
  await other.evaluate((f) => {
    location.hash = f;
  }, fragment);
  await other.waitForFunction(() => window.syngrasp.report().nc === 4);
  assert.deepEqual((await scene(other)).q, GRASP_SCENE.q);
  assert.equal(await isVisible(other, '#message'), false);
  noErrors(page);
  noErrors(other);
  await page.context().close();
  await other.context().close();
});

test('bad links (malformed, truncated, hostile) show a clear message and open the default scene', async () => {
  const probe = await openReady();
  const defaultScene = await scene(probe);
  const good = await probe.evaluate(async (s) => {
    await window.syngrasp.load(s);
    return window.syngrasp.shareUrl();
  }, GRASP_SCENE);
  const hostile = await probe.evaluate(async () => {
    const hand = {
      name: '<img src=x onerror="window.__injected=1">',
      fingers: [
        {
          dh: [
            [0, 40, 0, 0],
            [0, 30, 0, 0],
          ],
          base: [
            [1, 0, 0, 0],
            [0, 1, 0, 0],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
          ],
        },
      ],
    };
    await window.syngrasp.load({ version: 1, hand, contacts: [{ finger: 0, link: 5 }] }).catch(() => {});
    return null;
  });
  assert.equal(hostile, null);
  await probe.context().close();
  const fragment = good.slice(good.indexOf('#') + 1);
  const cases = [
    ['#s1.garbage!', /invalid character/],
    [`#${fragment.slice(0, Math.floor(fragment.length / 2))}`, /share link/],
    ['#s9.AAAA', /share link/],
    [`#s1.${'A'.repeat(4000)}`, /share link/],
    ['#%3Cscript%3Ealert(1)%3C%2Fscript%3E', /share link/],
  ];
  const page = await newPage();
  for (const [k, [hash, reason]] of cases.entries()) {
    if (k < 2) {
      // Opening the page at the link...
      await page.goto('about:blank');
      await page.goto(BASE_URL + hash);
      await page.waitForFunction(() => window.syngrasp);
      await page.evaluate(() => window.syngrasp.ready);
    } else {
      // ... or changing the fragment of the open page.
      await page.evaluate(() => {
        document.getElementById('message').hidden = true;
      });
      await page.evaluate((s) => window.syngrasp.load(s), GRASP_SCENE);
      await page.evaluate((h) => {
        location.hash = h;
      }, hash);
      await page.waitForFunction(() => !document.getElementById('message').hidden);
    }
    assert.equal(await isVisible(page, '#message'), true, `the error is visible for ${hash.slice(0, 30)}`);
    const text = await page.locator('#message-text').textContent();
    assert.match(text, /share link could not be opened/);
    assert.match(text, reason, `the decoder’s reason is shown: ${text}`);
    assert.match(text, /Showing the default scene/);
    assert.deepEqual(await scene(page), defaultScene, 'the default scene is open');
    assert.equal(await page.locator('#message img, #message script').count(), 0);
    if (hash === cases[0][0]) {
      await shot(page, 'bad-link');
      assertHandDrawn(await canvasStats(page), { contacts: true });
      await page.click('#message-close');
      assert.equal(await isVisible(page, '#message'), false, 'the message can be dismissed');
    }
  }
  noErrors(page);
  await page.context().close();
});

test('each of the paper’s examples loads and shows its numbers beside the paper’s', async () => {
  const page = await openReady();
  await tab(page, 'examples');
  const expect = {
    tendon: { hand: 'underactuated1', paper: true },
    fourbar: { hand: 'underactuated1', paper: true },
    writing: { hand: 'paradigmatic', paper: false },
    mapping: { hand: 'paradigmatic', paper: false },
    planner: { hand: 'three_fingered (pregrasp offset)', paper: true },
  };
  for (const [name, want] of Object.entries(expect)) {
    const before = await scene(page);
    await page.click(`button[data-example="${name}"]`);
    await page.waitForSelector(`#example-${name}`, { timeout: 20_000 });
    const rows = await page.locator(`#example-${name} tbody tr`).count();
    assert.ok(rows >= 1, `${name}: ${rows} rows`);
    const ours = await page.locator(`#example-${name} td.ours`).allTextContents();
    assert.ok(
      ours.some((t) => /\d/.test(t)),
      `${name}: our numbers are shown`,
    );
    if (want.paper) {
      const paper = await page.locator(`#example-${name} td.paper`).allTextContents();
      assert.ok(
        paper.some((t) => /\d/.test(t)),
        `${name}: the paper's numbers are shown`,
      );
    }
    const r = await report(page);
    if (want.hand) assert.equal(r.hand.name, want.hand, `${name} opened its scene`);
    else assert.deepEqual(await scene(page), before, `${name} has no scene: the view keeps its own`);
    await shot(page, `example-${name}`);
  }
  // The tendon example's stiffness against the paper's (N/m).
  await page.click('button[data-example="tendon"]');
  await page.waitForSelector('#example-tendon');
  const cells = await page.locator('#example-tendon tbody tr').first().locator('td').allTextContents();
  assert.ok(Math.abs(Number(cells[0]) - Number(cells[1])) < 1, `Kt xx: ours ${cells[0]}, paper ${cells[1]}`);
  assert.equal(await page.locator('#example-tendon-P tbody tr').count(), 9, 'P beside the paper’s');
  // And through the API.
  const v = await page.evaluate(() => window.syngrasp.runExample('fourbar'));
  assert.equal(v.configs.length, 3);
  noErrors(page);
  await page.context().close();
});

test('the inspector copies a matrix as CSV (and JSON)', async () => {
  const page = await openReady('', [], { clipboard: true });
  await tab(page, 'inspector');
  await page.selectOption('#inspector-matrix', 'G');
  assert.match(await page.locator('#inspector-shape').textContent(), /^6 × 15$/);
  assert.match(await page.locator('#inspector-meaning').textContent(), /Grasp matrix/);
  await page.click('#copy-csv');
  await page.waitForFunction(() => /Copied/.test(document.getElementById('inspector-status').textContent));
  const csv = await page.evaluate(() => navigator.clipboard.readText());
  const rows = csv
    .trim()
    .split('\n')
    .map((l) => l.split(',').map(Number));
  assert.deepEqual(rows, (await report(page)).G, 'the CSV is G, full precision');
  await page.selectOption('#inspector-matrix', 'K');
  await page.click('#copy-json');
  await page.waitForFunction(() => /as JSON/.test(document.getElementById('inspector-status').textContent));
  assert.deepEqual(
    JSON.parse(await page.evaluate(() => navigator.clipboard.readText())),
    (await report(page)).grasp_stiffness,
  );
  await shot(page, 'inspector');
  noErrors(page);
  await page.context().close();
});

test('adding, editing and removing contacts from the list changes nc', async () => {
  const page = await openReady();
  await tab(page, 'grasp');
  assert.equal(await page.locator('#contacts-body tr').count(), 5);
  await page.selectOption('#add-finger', '2');
  await page.selectOption('#add-place', '1');
  await page.fill('#add-alpha', '0.5');
  await page.selectOption('#add-type', 'soft_finger');
  await page.click('#add-contact');
  let r = await report(page);
  assert.equal(r.nc, 6);
  assert.equal(r.nl, 19, 'a soft-finger contact constrains 4 components');
  assert.deepEqual(r.contacts[5].finger, 2);
  assert.equal(await page.locator('#summary-nc').textContent(), '6');
  assert.equal(await page.locator('#contacts-body tr').count(), 6);
  await page.locator('#contacts-body tr[data-index="5"] select.contact-type').selectOption('complete');
  assert.equal((await report(page)).nl, 21, 'a complete contact constrains 6');
  await page.click('#contacts-body tr[data-index="0"] button.remove');
  r = await report(page);
  assert.equal(r.nc, 5);
  assert.equal(r.contacts[0].finger, 1, 'the thumb’s contact is gone');
  assert.equal(await page.locator('#summary-nc').textContent(), '5');
  // A bad alpha is refused with a message; nothing changes.
  await page.fill('#add-alpha', '3');
  await page.click('#add-contact');
  assert.equal(await isVisible(page, '#message'), true);
  assert.equal((await report(page)).nc, 5);
  await page.click('#clear-contacts');
  assert.equal((await report(page)).nc, 0);
  noErrors(page);
  await page.context().close();
});

test('clicking a link in the view adds a contact there', async () => {
  const page = await openReady();
  const r0 = await report(page);
  // The middle of the ring finger's third link (finger 3: joints 3..4).
  const j = r0.joints[3];
  const mid = [0, 1, 2].map((k) => 0.5 * (j[3][k] + j[4][k]));
  const at = await page.evaluate((p) => window.syngrasp.project(p), mid);
  const box = await page.locator('#view').boundingBox();
  assert.ok(at && at[0] > 0 && at[1] > 0 && at[0] < box.width && at[1] < box.height, `on screen: ${at}`);
  assert.equal(
    (await page.evaluate(([x, y]) => window.syngrasp.pick(x, y), at))?.finger,
    3,
    'the link is under that pixel',
  );
  await page.click('#pick-mode');
  assert.equal(await page.locator('#pick-mode').getAttribute('aria-pressed'), 'true');
  await page.mouse.click(box.x + at[0], box.y + at[1]);
  await frames(page);
  const r = await report(page);
  assert.equal(r.nc, 6, 'a contact was added');
  assert.equal(r.contacts[5].finger, 3);
  assert.equal(r.contacts[5].link, 3);
  assert.ok(Math.abs(r.contacts[5].alpha - 0.5) < 0.15, `alpha ${r.contacts[5].alpha}`);
  assert.equal(await page.locator('#pick-mode').getAttribute('aria-pressed'), 'false', 'one pick per press');
  await shot(page, 'picked');
  noErrors(page);
  await page.context().close();
});

test('a solid object is drawn, and closing the hand on it finds contacts', async () => {
  const page = await openReady();
  await tab(page, 'grasp');
  const before = await canvasStats(page);
  await page.selectOption('#object-shape', 'sphere');
  await frames(page);
  const st = await page.evaluate(() => window.syngrasp.state());
  assert.equal(st.object.shape, 'sphere');
  assert.ok((await page.locator('#legend li').allTextContents()).includes('object'));
  const withObject = await canvasStats(page);
  assert.notEqual(withObject.hash, before.hash, 'the sphere is drawn');
  // Edit the size: the sphere follows.
  await page.fill('#object-size input >> nth=0', '12.5');
  await frames(page);
  assert.deepEqual((await page.evaluate(() => window.syngrasp.state())).object.size, [12.5]);
  await page.selectOption('#object-shape', 'cube');
  assert.equal((await page.evaluate(() => window.syngrasp.state())).object.shape, 'cube');
  assert.equal(await page.locator('#object-size input').count(), 3, 'a cube has three sides');
  await page.click('#open-hand');
  assert.equal((await report(page)).nc, 0);
  // Close from the mean posture on a sphere inside the hand.
  await page.evaluate(async () => {
    const s = window.syngrasp.scene();
    s.q = window.syngrasp.state().synergies.reference;
    s.contacts = [];
    s.object = { shape: 'sphere', center: [-9.26, 78.62, -55.35], size: 18.9 };
    await window.syngrasp.load(s);
  });
  await page.click('#close-hand');
  const r = await report(page);
  assert.ok(r.nc >= 3, `closing found ${r.nc} contacts`);
  assert.match(await page.locator('#close-note').textContent(), /contacts on \d fingers/);
  assert.equal(await page.locator('#contacts-body tr').count(), r.nc);
  await shot(page, 'closed');
  noErrors(page);
  await page.context().close();
});

test('the planner runs in chunks with progress, cancels, sorts, and a row loads its grasp', async () => {
  const page = await openReady();
  await page.evaluate(() =>
    window.syngrasp.load({
      version: 1,
      hand: { model: 'three_fingered' },
      object: { shape: 'cube', center: [-10, 60, -40], size: 50 },
    }),
  );
  await tab(page, 'planner');
  await page.fill('#plan-n', '12');
  await page.selectOption('#plan-quality', 'uot');
  // The page keeps drawing frames while the planner runs.
  await page.evaluate(() => {
    window.__frames = 0;
    const tick = () => {
      window.__frames += 1;
      if (window.__frames < 1e6) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  });
  await page.click('#plan-start');
  await page.waitForSelector('#plan-table', { timeout: 30_000 });
  const progress = await page.evaluate(() => [
    document.getElementById('plan-progress').value,
    document.getElementById('plan-progress').max,
  ]);
  assert.deepEqual(progress, [12, 12], 'the progress bar is full');
  assert.ok((await page.evaluate(() => window.__frames)) > 1, 'frames were drawn while planning');
  assert.equal(await page.locator('#plan-table tbody tr').count(), 12);
  assert.match(await page.locator('#plan-status').textContent(), /Done: 12 pregrasps/);
  // Sort by UOT (smaller first) by clicking its header.
  await page.click('#plan-table th[data-key="uot"] button');
  let uots = (
    await page.locator('#plan-table tbody tr td:nth-child(7)').evaluateAll((tds) => tds.map((t) => t.dataset.value))
  )
    .filter((v) => v !== 'null')
    .map(Number);
  const sortedUp = [...uots].sort((a, b) => a - b);
  assert.deepEqual(uots, sortedUp, 'ascending by UOT');
  await page.click('#plan-table th[data-key="uot"] button');
  uots = (
    await page.locator('#plan-table tbody tr td:nth-child(7)').evaluateAll((tds) => tds.map((t) => t.dataset.value))
  )
    .filter((v) => v !== 'null')
    .map(Number);
  assert.deepEqual(uots, [...sortedUp].reverse(), 'descending on a second click');
  // Click the row of rank 0: its grasp loads.
  const row = page.locator('#plan-table tbody tr[data-rank="0"]');
  const pregrasp = Number(await row.getAttribute('data-pregrasp'));
  const contacts = Number(await row.locator('td:nth-child(10)').textContent());
  await row.click();
  const r = await report(page);
  assert.equal(r.nc, contacts, `the grasp of pregrasp ${pregrasp} is loaded`);
  assert.match(r.hand.name, /three_fingered/);
  await shot(page, 'planner', { fullPage: true });
  // Planning again from the loaded grasp plans the same scene (the offset is not applied twice).
  const first = await page.locator('#plan-table tbody tr').evaluateAll((trs) => trs.map((t) => t.dataset.pregrasp));
  const again = await page.evaluate(() => window.syngrasp.plan({ pregrasps: 12, quality: 'uot', seed: 1 }));
  assert.equal(again.hand.name, 'three_fingered (pregrasp offset)');
  assert.equal(again.candidates.length, 12);
  assert.deepEqual(
    again.candidates.map((c) => c.quality.uot).sort(),
    (
      await page
        .locator('#plan-table tbody tr td:nth-child(7)')
        .evaluateAll((tds) => tds.map((t) => (t.dataset.value === 'null' ? null : Number(t.dataset.value))))
    ).sort(),
    'the same grasps',
  );
  assert.equal(first.length, 12);
  // Cancel a long run (10000: in the worker a few thousand pregrasps take only seconds).
  await page.fill('#plan-n', '10000');
  await page.click('#plan-start');
  await page.waitForFunction(() => /of 10000/.test(document.getElementById('plan-status').textContent));
  await page.click('#plan-cancel', { timeout: 5000 });
  await page.waitForFunction(() => /Cancelled/.test(document.getElementById('plan-status').textContent), null, {
    timeout: 10_000,
  });
  const n = await page.locator('#plan-table tbody tr').count();
  assert.ok(n > 0 && n < 10000, `${n} candidates after cancelling`);
  // Through the API.
  const plan = await page.evaluate(() => window.syngrasp.plan({ pregrasps: 3, quality: 'gii', seed: 2 }));
  assert.equal(plan.candidates.length, 3);
  noErrors(page);
  await page.context().close();
});

test('export and import the scene as JSON, export the view as PNG', async () => {
  const page = await openReady();
  await page.evaluate((s) => window.syngrasp.load(s), GRASP_SCENE);
  const [json] = await Promise.all([page.waitForEvent('download'), page.click('#export-json')]);
  const text = fs.readFileSync(await json.path(), 'utf8');
  assert.deepEqual(JSON.parse(text), await scene(page), 'the exported file is the scene');
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#export-png')]);
  const bytes = fs.readFileSync(await png.path());
  assert.deepEqual([...bytes.subarray(1, 4)], [80, 78, 71], 'a PNG');
  assert.ok(bytes.length > 5000, `a picture (${bytes.length} bytes)`);
  fs.copyFileSync(await png.path(), path.join(OUT, 'exported-view.png'));
  await page.evaluate(() => window.syngrasp.load({ version: 1, hand: { model: 'modular' } }));
  await page.setInputFiles('#import-file', {
    name: 'grasp.json',
    mimeType: 'application/json',
    buffer: Buffer.from(text),
  });
  await page.waitForFunction(() => window.syngrasp.report().nc === 4);
  assert.deepEqual(await scene(page), JSON.parse(text), 'the imported file is open');
  await page.setInputFiles('#import-file', {
    name: 'broken.json',
    mimeType: 'application/json',
    buffer: Buffer.from('{"version": 1, "hand": '),
  });
  await page.waitForSelector('#message:not([hidden])');
  assert.match(await page.locator('#message-text').textContent(), /broken\.json could not be opened/);
  assert.equal((await report(page)).nc, 4, 'a broken file keeps the scene');
  noErrors(page);
  await page.context().close();
});

test('choosing another hand and a custom hand file', async () => {
  const page = await openReady();
  const count0 = await page.evaluate(() => window.syngrasp.analysisCount());
  await page.selectOption('#hand-model', 'three_fingered');
  let r = await report(page);
  assert.equal(r.nq, 8);
  assert.equal(r.nc, 3, 'a fingertip contact per finger');
  assert.equal(
    (await page.evaluate(() => window.syngrasp.analysisCount())) - count0,
    1,
    'the hand opens with its fingertip contacts in one analysis',
  );
  assert.equal(await page.locator('#joint-sliders input[type=range]').count(), 8);
  assert.equal(await page.locator('#summary-nq').textContent(), '8');
  const hand = {
    name: 'two-finger gripper',
    fingers: [
      {
        dh: [
          [0, 40, 0, 0],
          [0, 30, 0, 0],
        ],
        base: [
          [1, 0, 0, -20],
          [0, 1, 0, 0],
          [0, 0, 1, 0],
          [0, 0, 0, 1],
        ],
      },
      {
        dh: [
          [0, 40, 0, 0],
          [0, 30, 0, 0],
        ],
        base: [
          [-1, 0, 0, 20],
          [0, 1, 0, 0],
          [0, 0, -1, 0],
          [0, 0, 0, 1],
        ],
      },
    ],
  };
  await page.setInputFiles('#hand-file', {
    name: 'gripper.json',
    mimeType: 'application/json',
    buffer: Buffer.from(JSON.stringify(hand)),
  });
  await page.waitForFunction(() => window.syngrasp.report().nq === 4);
  r = await report(page);
  assert.equal(r.hand.name, 'two-finger gripper');
  assert.match(await page.locator('#hand-name').textContent(), /custom hand “two-finger gripper”/);
  assert.equal(await page.locator('#hand-model').inputValue(), 'custom');
  // The wrist pose moves the hand.
  const tip = r.fingertips[0];
  await page.fill('#pose-inputs input >> nth=0', '15');
  await frames(page);
  assert.ok(Math.abs((await report(page)).fingertips[0][0] - tip[0] - 15) < 1e-9, 'wrist x moved the hand 15 mm');
  noErrors(page);
  await page.context().close();
});

/**
 * Where the view is drawn in a screenshot of the canvas element (what the user sees, after
 * the page's compositing): the pixels away from the background colour, their count,
 * centroid and bounding box (CSS pixels).
 */
async function seenPicture(page) {
  const png = (await page.locator('#view').screenshot()).toString('base64');
  return page.evaluate(async (data) => {
    const img = new Image();
    img.src = `data:image/png;base64,${data}`;
    await img.decode();
    const c = document.createElement('canvas');
    [c.width, c.height] = [img.width, img.height];
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const bg = [246, 247, 249];
    let n = 0;
    let sx = 0;
    let sy = 0;
    const box = [Infinity, Infinity, -Infinity, -Infinity];
    // Skip the toolbar along the top (the same in every screenshot) and the border.
    for (let y = 48; y < c.height - 2; y++) {
      for (let x = 2; x < c.width - 2; x++) {
        const i = 4 * (y * c.width + x);
        if (Math.max(Math.abs(d[i] - bg[0]), Math.abs(d[i + 1] - bg[1]), Math.abs(d[i + 2] - bg[2])) <= 24) continue;
        n += 1;
        sx += x;
        sy += y;
        [box[0], box[1], box[2], box[3]] = [
          Math.min(box[0], x),
          Math.min(box[1], y),
          Math.max(box[2], x),
          Math.max(box[3], y),
        ];
      }
    }
    return { n, centroid: [sx / Math.max(1, n), sy / Math.max(1, n)], box };
  }, png);
}

/**
 * The draft frames of a page opened at `query`: a slider drag, an orbit and the wheel draw
 * half-resolution drafts, the drawing buffer is never resized (a resize makes the browser
 * wait for the GPU, at the start and at the release), the frame after the release is full
 * size, and a draft is seen where the full frame is, at the same scale (`inPlace`: the
 * canvas shows the drawing buffer's corner the draft is drawn in).
 */
async function checkDrafts(query, { inPlace }) {
  // The wheel's drafts last 1.5 s here (150 ms by default), so that a slow machine still
  // draws one before they end.
  const page = await openReady(`${query}${query ? '&' : '?'}wheelsettle=1500`);
  await frames(page);
  const size = () =>
    page.evaluate(() => {
      const c = document.getElementById('view');
      return {
        width: c.width,
        height: c.height,
        css: [c.clientWidth, c.clientHeight],
        draft: window.syngrasp.draft(),
        viewBox: getComputedStyle(c).objectViewBox,
      };
    });
  const { css } = await size();
  const half = css.map((v) => Math.round(v / 2));
  // Every change of the canvas's width or height attribute (each resizes the drawing buffer).
  await page.evaluate(() => {
    window.bufferResizes = [];
    new MutationObserver((records) => window.bufferResizes.push(...records.map((r) => r.attributeName))).observe(
      document.getElementById('view'),
      { attributes: true, attributeFilter: ['width', 'height'] },
    );
  });
  const atRest = async (what) => {
    const s = await size();
    assert.equal(s.draft, false, `${what}: no draft frames at rest`);
    assert.deepEqual([s.width, s.height], css, `${what}: the drawing buffer is full size`);
    if (inPlace) assert.equal(s.viewBox, 'none', `${what}: the canvas shows its whole drawing buffer`);
  };
  const isDraft = async (what) => {
    const s = await size();
    assert.equal(s.draft, true, `${what}: draft frames`);
    assert.deepEqual([s.width, s.height], css, `${what}: the drawing buffer keeps its size during a draft`);
    if (inPlace) {
      const corner = `inset(${css[1] - half[1]}px ${css[0] - half[0]}px 0px 0px)`;
      assert.equal(s.viewBox, corner, `${what}: the canvas shows the corner the half-size draft is drawn in`);
    }
  };
  await atRest('after loading');
  const rest = await seenPicture(page);
  assert.ok(rest.n > 2000, `the hand is seen at rest (${rest.n} pixels)`);
  // A synergy slider, held down mid-drag.
  const slider = page.locator('#synergy-0');
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  const at = (f) => box.x + 8 + f * (box.width - 16);
  await page.evaluate(() => window.syngrasp.clearTimings());
  // The view now (drawn whole, with the meshes of the moment), as a hash of its pixels.
  const drawnHash = () =>
    page.evaluate(() => {
      window.syngrasp.draw();
      const src = document.getElementById('view');
      const copy = document.createElement('canvas');
      [copy.width, copy.height] = [src.width, src.height];
      const ctx = copy.getContext('2d');
      ctx.drawImage(src, 0, 0);
      const d = ctx.getImageData(0, 0, copy.width, copy.height).data;
      let hash = 2166136261;
      for (let i = 0; i < d.length; i += 4)
        hash = Math.imul(hash ^ ((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]), 16777619) >>> 0;
      return hash;
    });
  await page.mouse.move(at(0.5), y);
  await page.mouse.down();
  await page.mouse.move(at(0.52), y);
  await frames(page);
  const heldAt = await drawnHash();
  await page.mouse.move(at(0.75), y, { steps: 6 });
  await frames(page);
  await isDraft('slider held');
  assert.notEqual(await drawnHash(), heldAt, 'the hand moves in the draft frames while the slider is dragged');
  await page.mouse.up();
  await frames(page);
  await frames(page);
  await atRest('after the slider is released');
  const t = await page.evaluate(() => window.syngrasp.timings());
  const moves = t.filter((x) => !x.keys.includes('~end'));
  assert.ok(
    moves.length >= 2 && moves.every((x) => x.draft),
    `every frame of the drag was a draft (${moves.map((x) => x.draft)})`,
  );
  assert.ok(
    moves.every((x) => String(x.size) === String(half)),
    `the drafts were drawn at half size (${moves.map((x) => x.size).join(' ')})`,
  );
  const release = t.find((x) => x.keys.includes('~end'));
  assert.ok(release && !release.draft, 'the release frame is not a draft');
  assert.deepEqual(release.size, css, 'the release frame is drawn full size');
  assert.ok(
    t.every((x) => String(x.buffer) === String(css)),
    `every frame had the full-size drawing buffer (${t.map((x) => x.buffer).join(' ')})`,
  );
  assertHandDrawn(await canvasStats(page), { contacts: true });
  // The camera, orbiting.
  const view = await page.locator('#view').boundingBox();
  const [cx, cy] = [view.x + view.width / 2, view.y + view.height / 2];
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 80, cy + 20, { steps: 6 });
  await frames(page);
  await isDraft('orbit held');
  await page.mouse.up();
  await frames(page);
  await atRest('after the orbit');
  const home = await seenPicture(page);
  // The wheel, barely turned: draft frames of (nearly) the view at rest, until it has been
  // still for a moment. The draft is seen where the full frame was, as large.
  await page.mouse.move(cx, cy);
  await page.mouse.wheel(0, -1);
  await frames(page);
  await isDraft('wheel turning');
  const draft = await seenPicture(page);
  const off = Math.hypot(draft.centroid[0] - home.centroid[0], draft.centroid[1] - home.centroid[1]);
  assert.ok(off < 4, `the draft is seen where the full frame is (centroids ${draft.centroid} and ${home.centroid})`);
  assert.ok(
    draft.box.every((v, k) => Math.abs(v - home.box[k]) <= 6),
    `and as large (boxes ${draft.box} and ${home.box})`,
  );
  assert.ok(draft.n > 0.8 * home.n && draft.n < 1.25 * home.n, `with as many drawn pixels (${draft.n} and ${home.n})`);
  await page.waitForFunction(() => !window.syngrasp.draft(), null, { timeout: 10000 });
  await frames(page);
  await atRest('after the wheel');
  assertHandDrawn(await canvasStats(page), { contacts: true });
  assert.deepEqual(await page.evaluate(() => window.bufferResizes), [], 'the drawing buffer was never resized');
  noErrors(page);
  await page.context().close();
}

test('while a slider or the camera is dragged the view draws half-resolution drafts in the same drawing buffer (never resized); at rest it is full size again', async () => {
  await checkDrafts('', { inPlace: true });
});

test('without object-view-box (?draftfit=stretch) the viewer stretches each draft over the drawing buffer itself', async () => {
  await checkDrafts('?draftfit=stretch', { inPlace: false });
});

test('the camera orbits (drag), zooms (wheel), pans (right-drag) and resets', async () => {
  const page = await openReady();
  const home = (await canvasStats(page)).hash;
  const box = await page.locator('#view').boundingBox();
  const cx = box.x + box.width / 2;
  const cy = box.y + box.height / 2;
  const drag = async (button) => {
    await page.mouse.move(cx, cy);
    await page.mouse.down({ button });
    await page.mouse.move(cx + 120, cy + 40, { steps: 8 });
    await page.mouse.up({ button });
    await frames(page);
  };
  const reset = async () => {
    await page.click('#reset-view');
    await frames(page);
    assert.equal((await canvasStats(page)).hash, home, 'reset view restores the first picture');
  };
  await drag('left');
  const orbited = await canvasStats(page);
  await shot(page, 'orbit');
  assert.notEqual(orbited.hash, home, 'a drag orbits');
  assertHandDrawn(orbited);
  assert.equal((await report(page)).nc, 5, 'a drag does not add contacts');
  await reset();
  await page.mouse.move(cx, cy);
  await page.mouse.wheel(0, -400);
  await frames(page);
  assert.notEqual((await canvasStats(page)).hash, home, 'the wheel zooms');
  await reset();
  await drag('right');
  assert.notEqual((await canvasStats(page)).hash, home, 'a right-drag pans');
  await reset();
  // Layers: frames on, ellipsoids off.
  await page.click('#layers-menu summary');
  await page.check('#layer-frames');
  await frames(page);
  assert.ok((await page.locator('#legend li').allTextContents()).includes('frame x'));
  await page.uncheck('#layer-kinematic_ellipsoid');
  await frames(page);
  assert.ok(!(await page.locator('#legend li').allTextContents()).some((t) => t.startsWith('kinematic')));
  await shot(page, 'frames');
  noErrors(page);
  await page.context().close();
});

test('text from a scene is shown as text, never as HTML', async () => {
  const page = await openReady();
  const name = '<img src=x onerror="window.__injected=1">';
  const hand = {
    name,
    fingers: [
      {
        name,
        dh: [
          [0, 40, 0, 0],
          [0, 30, 0, 0],
        ],
        base: [
          [1, 0, 0, 0],
          [0, 1, 0, 0],
          [0, 0, 1, 0],
          [0, 0, 0, 1],
        ],
      },
    ],
  };
  await page.evaluate((h) => window.syngrasp.load({ version: 1, hand: h, contacts: [{ finger: 0, tip: true }] }), hand);
  assert.equal(await page.locator('#summary-hand').textContent(), name);
  await tab(page, 'grasp');
  assert.equal(await page.locator('img').count(), 0, 'no element was made from the text');
  assert.equal(await page.evaluate(() => window.__injected), undefined);
  assert.equal((await report(page)).nq, 2);
  noErrors(page);
  await page.context().close();
});

test('the layout: panels beside the view on a laptop, below it on a tablet', async () => {
  const wide = await openReady();
  const v = await wide.locator('#view').boundingBox();
  const c = await wide.locator('.controls').boundingBox();
  assert.ok(c.x >= v.x + v.width - 1 && c.y < v.y + v.height, 'controls beside the view');
  await wide.context().close();
  const narrow = await openReady('', [], { viewport: { width: 800, height: 1100 } });
  const v2 = await narrow.locator('#view').boundingBox();
  const c2 = await narrow.locator('.controls').boundingBox();
  const a2 = await narrow.locator('#analysis').boundingBox();
  assert.ok(c2.y >= v2.y + v2.height - 1, 'controls below the view');
  assert.ok(a2.y >= c2.y + c2.height - 1, 'then the analysis');
  assert.ok(v2.width > 700, 'the view spans the width');
  const overflow = await narrow.evaluate(
    () => document.documentElement.scrollWidth - document.documentElement.clientWidth,
  );
  assert.ok(overflow <= 0, `no horizontal scrolling (${overflow} px)`);
  await shot(narrow, 'tablet', { fullPage: true });
  noErrors(narrow);
  await narrow.context().close();
});

/** Waits until the address bar holds the current scene (its share fragment, or its localStorage key). */
async function waitForAddress(page) {
  await page.waitForFunction(
    () => {
      const want = window.syngrasp.shareUrl().split('#')[1];
      const have = location.hash.slice(1);
      if (have.startsWith('local.')) return localStorage.getItem(`syngrasp.scene.${have.slice(6)}`) === want;
      return have === want;
    },
    null,
    { timeout: 5000 },
  );
}

/** Adds a soft-finger contact on the middle finger's first link with the real mouse. */
async function addContactByMouse(page) {
  await tab(page, 'grasp');
  await page.selectOption('#add-finger', '2');
  await page.selectOption('#add-place', '1');
  await page.fill('#add-alpha', '0.5');
  await page.selectOption('#add-type', 'soft_finger');
  await page.click('#add-contact');
}

test('nothing is lost: the address bar follows every edit, and a reload reopens the scene exactly', async () => {
  const page = await openReady();
  const url0 = await page.evaluate(() => location.href);
  await dragSlider(page, '#joint-5', 0.8, 8);
  await frames(page);
  await addContactByMouse(page);
  await waitForAddress(page);
  const sceneBefore = await scene(page);
  const reportBefore = await report(page);
  assert.equal(reportBefore.nc, 6, 'the contact was added');
  const url = await page.evaluate(() => location.href);
  assert.notEqual(url, url0, 'the address changed');
  assert.ok(url.includes('#s1.'), 'the address holds the share fragment');
  assert.equal(await isVisible(page, '#stored-notice'), false, 'a small scene needs no notice');
  // Only a few writes of the address: not one per drag frame.
  await page.reload();
  await page.waitForFunction(() => window.syngrasp);
  await page.evaluate(() => window.syngrasp.ready);
  assert.deepEqual(await scene(page), sceneBefore, 'the same scene after the reload');
  assert.deepEqual(await report(page), reportBefore, 'the same report after the reload');
  noErrors(page);
  await page.context().close();
});

test('the address bar is written at most once per 500 ms during a drag', async () => {
  const page = await openReady('', [
    () => {
      window.__writes = [];
      const orig = history.replaceState.bind(history);
      history.replaceState = (...a) => {
        window.__writes.push(performance.now());
        return orig(...a);
      };
    },
  ]);
  await page.evaluate(() => {
    window.__writes.length = 0;
  });
  await dragSlider(page, '#synergy-0', 0.9, 40);
  await waitForAddress(page);
  const writes = await page.evaluate(() => window.__writes);
  assert.ok(writes.length >= 1 && writes.length <= 2, `${writes.length} writes for one drag`);
  for (let i = 1; i < writes.length; i += 1) assert.ok(writes[i] - writes[i - 1] >= 450, 'at most one per 500 ms');
  noErrors(page);
  await page.context().close();
});

test('a scene too large for the address is kept in localStorage, with a notice, and reopens on reload', async () => {
  const page = await openReady('?urlmax=100');
  await addContactByMouse(page);
  await waitForAddress(page);
  const hash = await page.evaluate(() => location.hash);
  assert.match(hash, /^#local\./, 'the fragment names the stored scene');
  assert.equal(await isVisible(page, '#stored-notice'), true, 'the page says so');
  assert.match(await page.locator('#stored-notice').textContent(), /too large for the address bar/);
  const sceneBefore = await scene(page);
  const reportBefore = await report(page);
  await page.reload();
  await page.waitForFunction(() => window.syngrasp);
  await page.evaluate(() => window.syngrasp.ready);
  assert.deepEqual(await scene(page), sceneBefore, 'the same scene after the reload');
  assert.deepEqual(await report(page), reportBefore, 'the same report after the reload');
  assert.equal(await isVisible(page, '#stored-notice'), true, 'the notice is shown again');
  noErrors(page);
  await page.context().close();
});

test('undo and redo: Ctrl+Z brings a removed contact back, Ctrl+Y removes it again; a drag is one step', async () => {
  const page = await openReady();
  assert.equal(await page.locator('#undo').isDisabled(), true, 'nothing to undo at first');
  assert.equal(await page.locator('#redo').isDisabled(), true, 'nothing to redo at first');
  const scene0 = await scene(page);
  await tab(page, 'grasp');
  await page.click('#contacts-body tr[data-index="0"] button.remove');
  const scene1 = await scene(page);
  assert.equal(scene1.contacts.length, scene0.contacts.length - 1, 'the contact is gone');
  await page.waitForFunction(() => !document.getElementById('undo').disabled);
  await page.locator('#view').click({ position: { x: 5, y: 5 } }); // focus outside any text field
  await page.keyboard.press('Control+z');
  assert.deepEqual(await scene(page), scene0, 'Ctrl+Z brings the contact back');
  assert.equal(await page.locator('#contacts-body tr').count(), scene0.contacts.length, 'and the list shows it');
  assert.equal(await page.locator('#redo').isDisabled(), false, 'redo is possible');
  await page.keyboard.press('Control+y');
  assert.deepEqual(await scene(page), scene1, 'Ctrl+Y removes it again');
  await page.keyboard.press('Control+z');
  assert.deepEqual(await scene(page), scene0);
  await page.keyboard.press('Control+Shift+z');
  assert.deepEqual(await scene(page), scene1, 'Ctrl+Shift+Z redoes too');
  // A slider drag of many frames undoes in one step.
  await tab(page, 'hand');
  const beforeDrag = await scene(page);
  await dragSlider(page, '#synergy-0', 0.85, 20);
  await frames(page);
  const afterDrag = await scene(page);
  assert.notDeepEqual(afterDrag, beforeDrag, 'the drag changed the scene');
  await page.click('#undo');
  assert.deepEqual(await scene(page), beforeDrag, 'one Undo takes the whole drag back');
  const r = await page.evaluate(() => window.syngrasp.undo());
  assert.deepEqual(await scene(page), scene0, 'undo() goes on to the removal');
  assert.equal(r.nc, scene0.contacts.length, 'undo() resolves with the report');
  const r2 = await page.evaluate(() => window.syngrasp.redo());
  assert.equal(r2.nc, scene1.contacts.length, 'redo() resolves with the report');
  await page.click('#redo');
  assert.deepEqual(await scene(page), afterDrag, 'Redo brings the drag back');
  assert.equal(await page.locator('#redo').isDisabled(), true, 'nothing more to redo');
  // In a text field Ctrl+Z is the field's own.
  await tab(page, 'grasp');
  await page.selectOption('#add-place', '1');
  await page.click('#add-alpha');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'add-alpha');
  await page.keyboard.press('Control+z');
  assert.deepEqual(await scene(page), afterDrag, 'Ctrl+Z in a text field does not undo the scene');
  noErrors(page);
  await page.context().close();
});

test('every number is explained: the analysis panel and the inspector carry data-explain and a title of 30+ characters', async () => {
  const page = await openReady();
  const required = [
    'quality.mev',
    'quality.gii',
    'quality.msvg',
    'quality.dtsc',
    'quality.uot',
    'force_closure',
    'epsilon_l1',
    'epsilon_linf',
    'epsilon_linf_exact',
    'dim_E',
    'dim_Es',
    'rigid_body_motions',
    'grasp_stiffness',
    'friction_check',
    'kinematic_ellipsoid',
    'force_ellipsoid',
    'nq',
    'nz',
    'nc',
    'nl',
  ];
  const check = () =>
    page.evaluate(() => {
      const bad = [];
      for (const el of document.querySelectorAll('[data-explain]')) {
        if ((el.title || '').length < 30) bad.push(`${el.dataset.explain}: title "${el.title}"`);
        const d = el.getAttribute('aria-describedby');
        if (d && (document.getElementById(d)?.textContent || '').length < 30)
          bad.push(`${el.dataset.explain}: describedby ${d}`);
      }
      // Every shown number of the analysis panel is inside (or is) an explained element.
      for (const el of document.querySelectorAll('#analysis [data-key], #analysis .counts dd')) {
        if (!el.closest('[data-explain]')) bad.push(`unexplained ${el.dataset.key ?? el.id}`);
      }
      return {
        bad,
        keys: [...new Set([...document.querySelectorAll('[data-explain]')].map((e) => e.dataset.explain))],
      };
    });
  const { bad, keys } = await check();
  assert.deepEqual(bad, [], 'every explained element has a text');
  for (const k of required) assert.ok(keys.includes(k), `${k} is explained`);
  // The texts are visible on hover as the title.
  const mev = page.locator('#card-quality [data-key="quality.mev"]');
  assert.match(await mev.getAttribute('title'), /larger is better/i);
  // The inspector: every matrix, selected in turn with the keyboard-reachable select.
  await tab(page, 'inspector');
  for (const name of ['G', 'J', 'E', 'Es', 'K', 'P', 'V', 'Q', 'Y', 'S', 'H', 'Urb']) {
    await page.selectOption('#inspector-matrix', name);
    const got = await page.evaluate(() => {
      const m = document.getElementById('inspector-meaning');
      const o = document.getElementById('inspector-matrix').selectedOptions[0];
      return { key: m.dataset.explain, title: m.title, option: o.dataset.explain, optionTitle: o.title };
    });
    assert.equal(got.key, `matrix.${name}`, `${name}: the meaning is explained`);
    assert.equal(got.option, `matrix.${name}`, `${name}: its option is explained`);
    assert.ok(got.title.length >= 30 && got.optionTitle.length >= 30, `${name}: a long enough text`);
  }
  const after = await check();
  assert.deepEqual(after.bad, [], 'still every explained element has a text');
  noErrors(page);
  await page.context().close();
});

test('the embed view (?embed=1) shows the view large with the legend and the key numbers, without the editing panels', async () => {
  const page = await openReady('?embed=1');
  const width = await page.evaluate(() => document.documentElement.clientWidth);
  const view = await page.locator('#view').boundingBox();
  assert.ok(view.width >= 0.6 * width, `the view is ${view.width} of ${width} px wide`);
  assert.equal(await isVisible(page, '#legend'), true, 'the legend is shown');
  assert.equal(await isVisible(page, '#card-quality'), true, 'the quality indices are shown');
  assert.equal(await isVisible(page, '#card-wrench'), true, 'the wrench-space quality is shown');
  assert.equal(await isVisible(page, '.controls'), false, 'no editing panels');
  assert.equal(await isVisible(page, '#share'), false, 'no scene buttons');
  assert.equal(await isVisible(page, '#pick-mode'), false, 'no contact picking');
  assert.deepEqual(await shownQuality(page), (await report(page)).quality, 'the numbers are the report’s');
  assertHandDrawn(await canvasStats(page), { contacts: true });
  await shot(page, 'embed');
  noErrors(page);
  await page.context().close();
});

test('without WebGL2 the page says so in plain words (and still analyses)', async () => {
  const noWebgl2 = () => {
    const get = HTMLCanvasElement.prototype.getContext;
    HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
      return kind === 'webgl2' ? null : get.call(this, kind, ...rest);
    };
  };
  const page = await newPage([noWebgl2]);
  await page.goto(BASE_URL);
  await page.waitForFunction(() => window.syngrasp);
  const err = await page.evaluate(() =>
    window.syngrasp.ready.then(
      () => null,
      (e) => e.message,
    ),
  );
  assert.ok(err?.includes('WebGL2'), `ready rejects: ${err}`);
  assert.equal(await isVisible(page, '#message'), true);
  assert.match(await page.locator('#message-text').textContent(), /needs WebGL2/);
  assert.equal((await report(page)).nq, 20);
  assert.equal(await page.locator('#summary-nc').textContent(), '5', 'the analysis panel works');
  await shot(page, 'no-webgl2');
  await page.context().close();
});

test('without WebAssembly the page says so in plain words', async () => {
  const page = await newPage([
    () => {
      delete window.WebAssembly;
    },
  ]);
  await page.goto(BASE_URL);
  await page.waitForFunction(() => window.syngrasp);
  const err = await page.evaluate(() =>
    window.syngrasp.ready.then(
      () => null,
      (e) => e.message,
    ),
  );
  assert.ok(err?.includes('WebAssembly'), `ready rejects: ${err}`);
  assert.equal(await isVisible(page, '#message'), true);
  assert.match(await page.locator('#message-text').textContent(), /needs WebAssembly/);
  await page.context().close();
});

const started = Date.now();
const { passed, failed } = await runTests(tests, { filter: FILTER, timeoutMs: TEST_TIMEOUT_MS });
await browser.close();
console.log(
  `screenshots in ${path.relative(process.cwd(), OUT) || '.'}; ${((Date.now() - started) / 1000).toFixed(1)} s${NO_DRAW ? ' (E2E_NO_DRAW=1: draw calls disabled)' : ''}`,
);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
