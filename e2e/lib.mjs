// Shared by the page test and the bench: Debian's Chromium (headless, software WebGL2
// through SwiftShader) driven by playwright-core, and helpers to open the page.

import { chromium } from 'playwright-core';

// Chromium flags of shared/toolchain.md: closed network, no GPU, software WebGL2.
export const ARGS = [
  '--no-sandbox',
  '--disable-dev-shm-usage',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
  '--use-gl=angle',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
];

export function launch() {
  return chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true, args: ARGS });
}

/** Resolves after two animation frames of the page (a queued edit has been applied and drawn). */
export const frames = (page) =>
  page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

/** Drags a range input's thumb with the real mouse from its current value to `fraction` of its width, in `steps`. */
export async function dragSlider(page, selector, fraction, steps = 12) {
  const el = page.locator(selector);
  await el.scrollIntoViewIfNeeded();
  const box = await el.boundingBox();
  const { value, min, max } = await el.evaluate((e) => ({
    value: Number(e.value),
    min: Number(e.min),
    max: Number(e.max),
  }));
  // The thumb's centre (Chromium: the track is inset by half a thumb, ~8 px).
  const inset = 8;
  const at = (f) => box.x + inset + f * (box.width - 2 * inset);
  const y = box.y + box.height / 2;
  await page.mouse.move(at((value - min) / (max - min)), y);
  await page.mouse.down();
  await page.mouse.move(at(fraction), y, { steps });
  await page.mouse.up();
}

/**
 * Runs `tests` ([{name, fn}]) one after another, those whose name contains `filter`, each
 * within `timeoutMs`; prints "ok"/"FAIL" with the time of each and returns {passed, failed}.
 */
export async function runTests(tests, { filter = '', timeoutMs }) {
  let passed = 0;
  let failed = 0;
  for (const { name, fn } of tests.filter((t) => t.name.includes(filter))) {
    const t0 = Date.now();
    let timer;
    try {
      await Promise.race([
        fn(),
        new Promise((_, reject) => {
          timer = setTimeout(() => reject(new Error(`timed out after ${timeoutMs} ms`)), timeoutMs);
        }),
      ]);
      passed += 1;
      console.log(`ok   ${name} (${Date.now() - t0} ms)`);
    } catch (e) {
      failed += 1;
      console.log(`FAIL ${name} (${Date.now() - t0} ms)\n     ${String(e?.message).split('\n').join('\n     ')}`);
    } finally {
      clearTimeout(timer);
    }
  }
  return { passed, failed };
}
