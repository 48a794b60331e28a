// End-to-end test of the page's robot hands and mesh objects, with the real mouse: the
// gallery, the joint sliders named after the model's joints, the visual meshes drawn,
// "Load object…", "Load hand…", closing the hand, the share link, ?hand=URL; and the
// frame time and import time of the Allegro hand with its meshes (printed, not asserted).
// scripts/e2e.sh serves www/ and sets BASE_URL.
//
//   BASE_URL=http://127.0.0.1:8000/ node e2e/robot-hands.test.mjs [name filter]

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { dragSlider, frames, launch, runTests } from './lib.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const BASE_URL = process.env.BASE_URL;
const OUT = path.resolve(ROOT, process.env.E2E_OUT || 'target/e2e');
const FILTER = process.argv[2] || '';
const TEST_TIMEOUT_MS = 120_000;
const ALLEGRO = path.join(ROOT, 'models/hands/allegro_hand_urdf');

if (!BASE_URL) {
  console.error('BASE_URL is not set (scripts/e2e.sh serves www/ and sets it)');
  process.exit(2);
}
fs.mkdirSync(OUT, { recursive: true });

const browser = await launch();

async function openReady(address = '') {
  const context = await browser.newContext({ viewport: { width: 1024, height: 680 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') page.errors.push(`console.error: ${m.text()}`);
  });
  await page.goto(BASE_URL + address);
  await page.waitForFunction(() => window.syngrasp);
  await page.evaluate(() => window.syngrasp.ready);
  return page;
}

const noErrors = (page) => assert.deepEqual(page.errors, [], 'the page logged errors');
const report = (page) => page.evaluate(() => window.syngrasp.report());
const scene = (page) => page.evaluate(() => window.syngrasp.scene());
const shot = (page, name) => page.screenshot({ path: path.join(OUT, `${name}.png`) });

/** Pixels of the view drawn now: how many differ from the background, and the link colour's. */
async function viewPixels(page) {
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
    const [r0, g0, b0] = [d[0], d[1], d[2]];
    let drawn = 0;
    let link = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
      if (Math.abs(r - r0) + Math.abs(g - g0) + Math.abs(b - b0) > 12) drawn += 1;
      if (b > r + 15 && g > r && b > g && r > 40 && r < 200 && b - r < 60) link += 1;
    }
    return { drawn, link, pixels: d.length / 4 };
  });
}

/** Waits until the view draws the hand's visual meshes (the note is gone). */
async function meshesDrawn(page) {
  await page.waitForFunction(() => document.getElementById('mesh-note').hidden, null, { timeout: 60_000 });
}

/** A binary STL of the icosahedron of circumradius `r` (mm), wound outward. */
function icosahedronStl(r) {
  const t = (1 + Math.sqrt(5)) / 2;
  const raw = [
    [-1, t, 0],
    [1, t, 0],
    [-1, -t, 0],
    [1, -t, 0],
    [0, -1, t],
    [0, 1, t],
    [0, -1, -t],
    [0, 1, -t],
    [t, 0, -1],
    [t, 0, 1],
    [-t, 0, -1],
    [-t, 0, 1],
  ];
  const v = raw.map((p) => p.map((x) => (x * r) / Math.hypot(...p)));
  const faces = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
  ];
  const buf = Buffer.alloc(84 + 50 * faces.length);
  buf.writeUInt32LE(faces.length, 80);
  faces.forEach((f, k) => {
    const at = 84 + 50 * k;
    f.forEach((i, c) => {
      v[i].forEach((x, d) => {
        buf.writeFloatLE(x, at + 12 + 12 * c + 4 * d);
      });
    });
  });
  return buf;
}

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length ? s[Math.floor(s.length / 2)] : NaN;
};

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

test('Allegro from the gallery: named joint sliders, visual meshes drawn, a mesh object loaded, closed, shared', async () => {
  const page = await openReady();
  const t0 = Date.now();
  await page.click('#robot-gallery button[data-name="allegro_right"]');
  const r0 = await report(page);
  assert.equal(r0.nq, 16);
  assert.equal(r0.hand.joints.length, 16);
  assert.equal(r0.nc, 4, 'a contact at every fingertip');
  // The sliders are named after the joints of the model, with their limits.
  const labels = await page.locator('#joint-sliders .slider label').allTextContents();
  for (const name of r0.hand.joints)
    assert.ok(
      labels.some((l) => l.includes(name)),
      `a slider is named ${name}`,
    );
  const state = await page.evaluate(() => window.syngrasp.state());
  assert.equal(state.hand.fingers.flatMap((f) => f.joints).length, 16, 'every joint has a slider under its finger');
  const s0 = page.locator('#joint-0');
  assert.ok(Number(await s0.getAttribute('min')) <= state.q[0] && state.q[0] <= Number(await s0.getAttribute('max')));
  await meshesDrawn(page);
  const loadMs = Date.now() - t0;
  const withMeshes = await viewPixels(page);
  await shot(page, 'robot-allegro-meshes');
  assert.ok(withMeshes.drawn > 0.03 * withMeshes.pixels, `the hand is drawn: ${JSON.stringify(withMeshes)}`);

  // Drag a joint slider with the mouse: the meshes move with it (frame timings).
  await page.evaluate(() => window.syngrasp.clearTimings());
  await dragSlider(page, '#joint-1', 0.8, 16);
  await frames(page);
  await frames(page);
  const timings = await page.evaluate(() => window.syngrasp.timings());
  assert.ok(timings.length >= 3, `${timings.length} frames`);
  const moved = await report(page);
  assert.notEqual(moved.q[1], r0.q[1], 'the slider moved joint 1');

  // Open the hand (the planner's open posture), then load a mesh object through
  // "Load object…": the engine places it where the open hand can close on it.
  await page.click('#tab-grasp');
  await page.click('#open-hand');
  assert.equal((await report(page)).nc, 0);
  await page.click('#tab-hand');
  await page.setInputFiles('#mesh-object-file', {
    name: 'icosahedron.stl',
    mimeType: 'model/stl',
    buffer: icosahedronStl(20),
  });
  await page.waitForFunction(() => window.syngrasp.scene().object.shape === 'mesh');
  const withObject = await scene(page);
  assert.equal(withObject.object.shape, 'mesh');
  assert.ok(withObject.object.scale > 0);
  // Close the hand with the button.
  await page.click('#tab-grasp');
  await page.click('#close-hand');
  const closed = await report(page);
  assert.ok(closed.nc >= 2, `contacts after closing: ${closed.nc}`);
  assert.ok(closed.kinematic_manipulability, `ellipsoids are defined (warnings: ${JSON.stringify(closed.warnings)})`);
  const legend = await page.locator('#legend').textContent();
  assert.match(legend, /manipulability ellipsoid/, 'and drawn');
  assert.ok(closed.contacts.every((c) => typeof c.link_name === 'string'));
  const after = await viewPixels(page);
  await shot(page, 'robot-allegro-closed');
  // The closed hand's meshes still fill a good part of the view (curled fingers cover less
  // of it than the open ones), with more drawn than the links: the object and the contacts.
  const seen = `${JSON.stringify(after)} after closing, ${JSON.stringify(withMeshes)} before`;
  assert.ok(after.link > 0.1 * after.pixels, `the hand's meshes drawn: ${seen}`);
  assert.ok(after.drawn > after.link + 0.01 * after.pixels, `the object and contacts drawn: ${seen}`);

  // Share the link; reopening it gives the same scene and report.
  const url = await page.evaluate(() => window.syngrasp.shareUrl());
  const again = await openReady(new URL(url).search + new URL(url).hash);
  assert.deepEqual(await scene(again), await scene(page), 'the link reopens the scene');
  assert.deepEqual(await report(again), await report(page), 'and its numbers');
  await meshesDrawn(again);

  // Measurements (printed): import of the bundled Allegro in the page, frames with meshes.
  const imports = await page.evaluate(async () => {
    const out = [];
    for (let k = 0; k < 7; k++) {
      const t = performance.now();
      await window.syngrasp.load({
        version: 1,
        hand: { urdf: 'models/hands/allegro_hand_urdf/allegro_hand_right.urdf' },
      });
      out.push(performance.now() - t);
    }
    return out;
  });
  const frame = timings.filter((t) => !t.keys.includes('~end'));
  console.log(
    `     measured: Allegro gallery click to meshes drawn ${loadMs} ms; import+analysis in the page median ${median(imports).toFixed(1)} ms (${imports.map((x) => x.toFixed(0)).join(', ')}); slider frames with ${withMeshes ? 'meshes' : ''}: total median ${median(frame.map((t) => t.total)).toFixed(1)} ms, render median ${median(frame.map((t) => t.render)).toFixed(1)} ms, viewer median ${median(frame.map((t) => t.viewer)).toFixed(1)} ms over ${frame.length} frames`,
  );
  noErrors(page);
  noErrors(again);
  await again.context().close();
  await page.context().close();
});

test('clicking the Allegro in the view adds a contact on its surface, in the link’s frame', async () => {
  const page = await openReady();
  await page.click('#robot-gallery button[data-name="allegro_right"]');
  await meshesDrawn(page);
  const r0 = await report(page);
  // Aim at the first fingertip contact: the ray meets the fingertip's collision hull in
  // front of it, on the camera's side.
  const target = r0.contacts[0];
  const at = await page.evaluate((p) => window.syngrasp.project(p), target.point);
  const box = await page.locator('#view').boundingBox();
  assert.ok(at && at[0] > 0 && at[1] > 0 && at[0] < box.width && at[1] < box.height, `on screen: ${at}`);
  const pick = await page.evaluate(([x, y]) => window.syngrasp.pick(x, y), at);
  assert.ok(pick && typeof pick.link_name === 'string', `a surface is under that pixel: ${JSON.stringify(pick)}`);
  assert.ok(
    r0.hand.links.some((l) => (l.name ?? l) === pick.link_name),
    `${pick.link_name} is a link of the hand`,
  );
  // The surface point is not the contact behind it (which sits inside the fingertip).
  const gap = Math.hypot(...pick.world.map((x, k) => x - target.point[k]));
  assert.ok(gap > 0.1, `the pick is on the surface, ${gap} mm from the tip point`);
  await page.click('#pick-mode');
  await page.mouse.click(box.x + at[0], box.y + at[1]);
  await frames(page);
  const r = await report(page);
  assert.equal(r.nc, r0.nc + 1, 'a contact was added');
  const added = r.contacts[r.nc - 1];
  assert.equal(added.link_name, pick.link_name);
  const off = Math.hypot(...added.point.map((x, k) => x - pick.world[k]));
  assert.ok(off < 1e-2, `the contact is where the ray met the surface (${off} mm)`);
  const last = (await scene(page)).contacts.at(-1);
  assert.equal(last.link, pick.link_name, 'the scene names the link');
  assert.equal(last.point.length, 3);
  assert.match(await page.locator('#contacts-body').textContent(), new RegExp(pick.link_name.replace('.', '\\.')));
  noErrors(page);
  await page.context().close();
});

test('Load hand…: a URDF with its mesh files; a bad file keeps the scene and names the element', async () => {
  const page = await openReady();
  const files = [
    path.join(ALLEGRO, 'allegro_hand_right.urdf'),
    ...fs
      .readdirSync(path.join(ALLEGRO, 'meshes/visual'))
      .filter((f) => f.endsWith('.obj'))
      .map((f) => path.join(ALLEGRO, 'meshes/visual', f)),
    path.join(ALLEGRO, 'meshes/collision/link_tip.obj'),
  ];
  await page.setInputFiles('#robot-hand-files', files);
  await page.waitForFunction(() => window.syngrasp.report().nq === 16);
  await meshesDrawn(page);
  assert.match(await page.locator('#hand-source').textContent(), /allegro_hand_right\.urdf/);
  const s = await scene(page);
  assert.equal(s.hand.urdf, 'allegro_hand_right.urdf');
  assert.ok(s.hand.text.startsWith('<?xml') || s.hand.text.includes('<robot'), 'the scene carries the description');
  // The collision mesh opened with it is the fingertips' hull, whenever the scene is
  // parsed again: a ray at the first fingertip's contact meets the hull about it.
  const tipUnder = async (p) => {
    const tip = (await report(p)).contacts[0];
    const at = await p.evaluate((x) => window.syngrasp.project(x), tip.point);
    const picked = (await p.evaluate(([x, y]) => window.syngrasp.pick(x, y), at))?.link_name;
    // The Allegro's fingertip links (link_3.0_tip, ...) carry only the hull.
    return { picked, tip: picked === `${tip.link_name}_tip` };
  };
  let under = await tipUnder(page);
  assert.ok(under.tip, `the opened fingertip hull is picked: ${JSON.stringify(under)}`);
  await page.evaluate(() => window.syngrasp.load(window.syngrasp.scene()));
  under = await tipUnder(page);
  assert.ok(under.tip, `and when the scene is parsed again: ${JSON.stringify(under)}`);
  // The shared link carries the description, not the meshes: the same numbers, and the
  // view draws the collision primitives and segments, with a note; the fingertips have no hull.
  const url = await page.evaluate(() => window.syngrasp.shareUrl());
  const again = await openReady(new URL(url).hash);
  assert.deepEqual(await report(again), await report(page));
  under = await tipUnder(again);
  assert.ok(!under.tip, `the receiver has no fingertip hull: ${JSON.stringify(under)}`);
  await again.waitForFunction(() => !document.getElementById('mesh-note').hidden);
  assert.match(await again.locator('#mesh-note').textContent(), /collision shapes/);
  const fallback = await viewPixels(again);
  assert.ok(fallback.drawn > 0.01 * fallback.pixels, 'the collision shapes are drawn');
  await shot(again, 'robot-opened-collision');
  // A malformed description is refused with the file and the place; the scene stays.
  const bad = path.join(OUT, 'broken_hand.urdf');
  fs.writeFileSync(bad, '<robot name="x">\n  <link name="a"/>\n  <joint name="j" type="revolute">\n</robot>\n');
  await page.setInputFiles('#robot-hand-files', [bad]);
  await page.waitForFunction(() => !document.getElementById('message').hidden);
  assert.match(await page.locator('#message-text').textContent(), /broken_hand\.urdf:\d+:\d+/);
  assert.equal((await report(page)).nq, 16, 'the previous scene is kept');
  noErrors(page);
  noErrors(again);
  await again.context().close();
  await page.context().close();
});

test('Load hand…: an MJCF with the file it includes, in either order; neither the included file nor a package.xml is taken for the hand', async () => {
  const page = await openReady();
  const main = path.join(OUT, 'two_part_hand.xml');
  const part = path.join(OUT, 'two_part_finger.xml');
  fs.writeFileSync(
    main,
    `<mujoco model="two_part"><compiler angle="radian"/>
  <worldbody><body name="palm"><include file="two_part_finger.xml"/></body></worldbody></mujoco>\n`,
  );
  fs.writeFileSync(
    part,
    `<mujoco><body name="prox" pos="0 0 0.05"><joint name="j0" axis="0 1 0" range="0 1.5"/>
  <geom type="capsule" size="0.008 0.02" pos="0 0 0.02"/>
  <body name="dist" pos="0 0 0.04"><joint name="j1" axis="0 1 0" range="0 1.5"/>
  <body name="tip" pos="0 0 0.03"/></body></body></mujoco>\n`,
  );
  // A ROS package.xml beside them is not a description either.
  const manifest = path.join(OUT, 'package.xml');
  fs.writeFileSync(manifest, '<?xml version="1.0"?>\n<package format="3"><name>two_part</name></package>\n');
  // The included file first: the description is still the one that includes it.
  await page.setInputFiles('#robot-hand-files', [manifest, part, main]);
  await page.waitForFunction(() => window.syngrasp.report().nq === 2);
  const s = await scene(page);
  assert.equal(s.hand.mjcf, 'two_part_hand.xml');
  const r = await report(page);
  assert.deepEqual(r.hand.joints, ['j0', 'j1']);
  // The fingertip where the included bodies put it: 50 mm up, then 40 and 30 mm links
  // turned about y by the page's opening posture.
  const [q0, q1] = r.q;
  const want = [40 * Math.sin(q0) + 30 * Math.sin(q0 + q1), 0, 50 + 40 * Math.cos(q0) + 30 * Math.cos(q0 + q1)];
  const tip = r.joints[0].at(-1);
  assert.ok(Math.hypot(...tip.map((x, k) => x - want[k])) < 1e-6, `the fingertip at ${tip}, expected ${want}`);
  noErrors(page);
  await page.context().close();
});

test('?hand=URL fetches the description with a notice naming the source; LEAP URDF sliders follow its joint order', async () => {
  const source = `${BASE_URL}models/hands/leap_hand_urdf/leap_hand_right.urdf`;
  const page = await openReady(`?hand=${encodeURIComponent(source)}`);
  await page.waitForFunction(() => window.syngrasp.report().nq === 16);
  assert.match(await page.locator('#hand-source').textContent(), /leap_hand_right\.urdf/);
  await meshesDrawn(page);
  const state = await page.evaluate(() => window.syngrasp.state());
  const r = await report(page);
  // Every slider is the joint of its name, with that joint's limits.
  for (const f of state.hand.fingers) {
    for (const [k, i] of f.joints.entries()) {
      const el = page.locator(`#joint-${i}`);
      const label = await page.locator(`label[for="joint-${i}"]`).textContent();
      assert.equal(label.trim(), r.hand.joints[i]);
      assert.ok(Number(await el.getAttribute('min')) <= f.limits[k][0] + 1e-12);
      assert.ok(Number(await el.getAttribute('max')) >= f.limits[k][1] - 1e-12);
    }
  }
  noErrors(page);
  await page.context().close();
});

const { passed, failed } = await runTests(tests, { filter: FILTER, timeoutMs: TEST_TIMEOUT_MS });
await browser.close();
console.log(`robot hands: ${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
