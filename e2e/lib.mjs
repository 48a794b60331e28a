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
