// The planner's results as a scatter: each candidate grasp at (the index it was ranked
// by, its L1 epsilon), force-closure grasps filled. Hovering a point shows its numbers
// (its <title>); clicking it loads the grasp, as a row of the results table does.

import { fill, fmt, h } from './dom.js';
import { explainSvg, extent, s, scale, xAxis, yAxis } from './svg-plot.js';

const W = 420;
const H = 240;
const LEFT = 64;
const RIGHT = 12;
const TOP = 10;
const BOTTOM = 40;

/** Draws `plan` (PlannerRun.result_json) into `box`; `onPick(candidate)` on a click. */
export function drawPlannerScatter(box, plan, { onPick = () => {} } = {}) {
  if (!plan || !Array.isArray(plan.candidates)) {
    fill(box);
    return;
  }
  const key = plan.quality;
  const shown = plan.candidates.filter((c) => Number.isFinite(c.quality?.[key]) && Number.isFinite(c.epsilon));
  const xs = extent(shown.map((c) => c.quality[key])) ?? [0, 1];
  const ys = extent([0, ...shown.map((c) => c.epsilon)]) ?? [0, 1];
  const x = scale(xs[0], xs[1], LEFT + 6, W - RIGHT - 6);
  const y = scale(ys[0], ys[1], H - BOTTOM - 6, TOP + 6);
  const svg = s('svg', {
    viewBox: `0 0 ${W} ${H}`,
    class: 'plot scatter',
    role: 'img',
    'aria-label': `the planner's ${shown.length} grasps: ${key.toUpperCase()} against epsilon`,
    dataset: { plot: 'planner', n: String(shown.length), quality: key },
  });
  svg.append(s('rect', { x: LEFT, y: TOP, width: W - LEFT - RIGHT, height: H - TOP - BOTTOM, class: 'frame' }));
  svg.append(
    xAxis({ x, lo: xs[0], hi: xs[1], y: H - BOTTOM, label: `${key.toUpperCase()} (ranked by)`, key: `quality.${key}` }),
  );
  svg.append(yAxis({ y, lo: ys[0], hi: ys[1], x0: LEFT, label: 'ε (L1)', key: 'epsilon_l1' }));
  for (const c of shown) {
    const dot = s('circle', {
      cx: x(c.quality[key]),
      cy: y(c.epsilon),
      r: 4,
      class: `dot ${c.force_closure ? 'fc' : 'no-fc'}`,
      dataset: { pregrasp: String(c.pregrasp), rank: String(c.rank), x: String(c.quality[key]), y: String(c.epsilon) },
      onclick: () => onPick(c),
    });
    explainSvg(
      dot,
      'planner_candidate',
      `rank ${c.rank}, pregrasp ${c.pregrasp}: ${key.toUpperCase()} ${fmt(c.quality[key], 4)}, ε ${fmt(c.epsilon, 4)}, ${c.force_closure ? 'force closure' : 'not force closure'}.`,
    );
    svg.append(dot);
  }
  const left = plan.candidates.length - shown.length;
  fill(
    box,
    svg,
    left > 0 ? h('p', { class: 'note' }, `${left} grasps without a defined ${key.toUpperCase()} are not drawn.`) : null,
  );
}
