// "Grasp it": runs the planner on the current object (in the worker when the page has
// one) with the planner tab's settings, and loads the best grasp it finds.

import { fmt, h } from './dom.js';
import { sceneToPlan } from './planner-panel.js';

/** The planner tab's settings when its inputs exist, else the planner's defaults. */
function settings() {
  const value = (id, fallback) => {
    const el = document.getElementById(id);
    return el?.value === undefined || el.value === '' ? fallback : el.value;
  };
  return {
    pregrasps: Number(value('plan-n', 20)),
    quality: String(value('plan-quality', 'gii')),
    seed: Number(value('plan-seed', 1)),
  };
}

/** Returns {button, note, run()}: run() resolves with the loaded candidate (null when superseded). */
export function createGraspIt(app, { onError, onStatus }) {
  const button = h(
    'button',
    {
      type: 'button',
      id: 'grasp-it',
      class: 'primary',
      title: 'Plan grasps on this object (the planner tab’s number of pregrasps, index and seed) and load the best one',
    },
    'Grasp it',
  );
  const note = h('p', { class: 'note', id: 'grasp-it-note', role: 'status' });
  let running = null;
  /** The scene planned from last: a loaded result carries the pregrasp offset already. */
  let base = null;

  function run() {
    if (running) return running;
    const scene = sceneToPlan(app.scene(), base);
    const opts = settings();
    let handle;
    try {
      handle = app.plan(opts, {
        scene,
        onProgress: ({ done, total }) => {
          note.textContent = `Planning: ${done} of ${total} pregrasps…`;
        },
      });
    } catch (e) {
      throw new Error(
        `${e.message}${/^object/.test(e.message) ? ' — “Grasp it” needs a solid object: choose a sphere, cube or cylinder first.' : ''}`,
      );
    }
    base = scene;
    button.disabled = true;
    note.textContent = 'Planning…';
    running = handle.promise
      .then((p) => {
        if (p.superseded) {
          note.textContent = '';
          return null;
        }
        const best = p.candidates.find((c) => c.rank === 0);
        if (!best) throw new Error('The planner found no grasp on this object.');
        app.load(app.candidateScene(best.pregrasp));
        note.textContent = `Loaded the best of ${p.candidates.length} grasps (pregrasp ${best.pregrasp}, ${opts.quality.toUpperCase()} ${fmt(best.quality[opts.quality], 3)}): ${best.contacts.length} contacts, ${best.force_closure ? 'force closure' : 'not force closure'}.`;
        onStatus?.(note.textContent);
        return best;
      })
      .catch((e) => {
        note.textContent = '';
        throw e;
      })
      .finally(() => {
        running = null;
        button.disabled = false;
      });
    return running;
  }

  button.addEventListener('click', () => {
    try {
      run().catch(onError);
    } catch (e) {
      onError(e);
    }
  });
  return { button, note, run };
}
