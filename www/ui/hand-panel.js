// The Hand panel: hand model (built-in or custom JSON), synergies and their sliders
// (q = q_ref + S z, with the reference posture drawn as a ghost hand), joint sliders
// grouped by finger within their limits, wrist pose and compliance.

import { fill, fmt, h, numberInput, row, select, setText } from './dom.js';
import { createRobotHands } from './robot-hands.js';

const DEG = 180 / Math.PI;

/** Keys with which a range input steps its value. */
const STEP_KEYS = new Set(['ArrowLeft', 'ArrowRight', 'ArrowUp', 'ArrowDown', 'PageUp', 'PageDown', 'Home', 'End']);

/** A range slider with an <output>; calls onInput(value) on every input event. */
function slider({ label, min, max, step, value, onInput, unit = '', id, app }) {
  const input = h('input', {
    type: 'range',
    min: String(min),
    max: String(max),
    step: String(step),
    value: String(value),
    id,
    'aria-valuetext': `${fmt(value, 3)} ${unit}`.trim(),
  });
  const out = h('output', { for: input.id }, fmt(value, 3));
  input.addEventListener('input', () => {
    const v = Number(input.value);
    out.textContent = fmt(v, 3);
    input.setAttribute('aria-valuetext', `${fmt(v, 3)} ${unit}`.trim());
    onInput(v);
  });
  // A drag draws draft frames until it ends (see SyngraspApp); every edit is analysed in full.
  input.addEventListener('pointerdown', () => app.beginInteraction());
  input.addEventListener('change', () => app.endInteraction());
  // Arrow, page and home/end keys step the slider: the same draft frames until they stop.
  input.addEventListener('keydown', (e) => {
    if (STEP_KEYS.has(e.key)) app.keyStep();
  });
  const r = row(label, input, out);
  r.classList.add('slider');
  return { row: r, input, out };
}

function setSlider(s, v, unit = '') {
  if (!Number.isFinite(v)) return;
  // Called for every slider on every frame: write only what changed.
  if (Number(s.input.value) !== v) s.input.value = String(v);
  const text = fmt(v, 3);
  if (s.out.textContent === text) return;
  setText(s.out, text);
  s.input.setAttribute('aria-valuetext', `${text} ${unit}`.trim());
}

export function createHandPanel(root, app, { onError }) {
  let joints = [];
  let synergies = [];
  let poseInputs = [];
  let stiffInputs = [];
  let residualNote;
  let last = null;

  const handSelect = select(
    app
      .hands()
      .map((n) => [n, n])
      .concat([['custom', 'custom hand (loaded)']]),
    'paradigmatic',
    { id: 'hand-model' },
  );
  handSelect.addEventListener('change', () => {
    const name = handSelect.value;
    if (name === 'custom') return;
    try {
      // The default scene, or the hand with a contact at every fingertip (from the engine).
      app.load(name === 'paradigmatic' ? app.defaultScene() : app.tipsScene(name));
    } catch (e) {
      onError(e);
    }
  });
  const fileInput = h('input', {
    type: 'file',
    accept: '.json,application/json',
    id: 'hand-file',
    class: 'visually-hidden',
  });
  fileInput.addEventListener('change', async () => {
    const file = fileInput.files?.[0];
    fileInput.value = '';
    if (!file) return;
    try {
      const text = await file.text();
      try {
        JSON.parse(text);
      } catch (e) {
        throw new Error(`${file.name} is not valid JSON: ${e.message}`);
      }
      // A hand ({"fingers": ...}) or a scene carrying one, with a contact at every fingertip.
      app.load(app.handFileScene(text));
    } catch (e) {
      onError(new Error(`The hand could not be loaded: ${e.message}`));
    }
  });
  const fileButton = h('label', { class: 'button', for: 'hand-file' }, 'Load hand JSON…');
  const robot = createRobotHands(app, { onError });

  const synSelect = select(
    [
      ['identity', 'none (fully actuated, S = I)'],
      ['santello', 'Santello (paradigmatic hand)'],
    ],
    'identity',
    { id: 'synergy-kind' },
  );
  synSelect.addEventListener('change', () => {
    try {
      app.edit((s) => s.set_synergies(synSelect.value));
    } catch (e) {
      onError(e);
    }
  });

  const synBox = h('div', { id: 'synergy-sliders' });
  const jointBox = h('div', { id: 'joint-sliders' });
  const poseBox = h('div', { class: 'grid3', id: 'pose-inputs' });
  const stiffBox = h('div', { class: 'grid3', id: 'stiffness-inputs' });

  const resetZ = h(
    'button',
    {
      type: 'button',
      onclick: () => {
        try {
          app.edit((s) => s.set_z(JSON.stringify(synergies.map(() => 0))), 'analysis');
        } catch (e) {
          onError(e);
        }
      },
    },
    'All z = 0',
  );
  const openButton = h(
    'button',
    {
      type: 'button',
      title: 'The open posture the planner starts from, and no contacts',
      onclick: () => {
        try {
          app.edit((s) => s.open_hand());
        } catch (e) {
          onError(e);
        }
      },
    },
    'Open hand',
  );

  fill(
    root,
    h('h2', {}, 'Hand'),
    row('Hand model', handSelect, fileButton, fileInput),
    h('p', { class: 'note', id: 'hand-name' }),
    robot.element,
    h(
      'fieldset',
      {},
      h('legend', {}, 'Synergies'),
      row('Synergy matrix S', synSelect),
      h(
        'p',
        { class: 'note' },
        'q = q_ref + S z. The pale hand is the reference posture q_ref (z = 0), the solid hand the moved one, as SGplotSyn draws them.',
      ),
      synBox,
      h('div', { class: 'buttons' }, resetZ),
    ),
    h('fieldset', {}, h('legend', {}, 'Joints (rad)'), jointBox, h('div', { class: 'buttons' }, openButton)),
    h(
      'fieldset',
      {},
      h('legend', {}, 'Wrist pose'),
      h('p', { class: 'note' }, 'Position (mm) and rotation (degrees, about the world x, then y, then z).'),
      poseBox,
    ),
    h(
      'fieldset',
      {},
      h('legend', {}, 'Compliance'),
      h(
        'p',
        { class: 'note' },
        'Stiffness of the contacts Kc (N/mm), the joints Kq (N·mm/rad) and the synergies Kz, as k·I.',
      ),
      stiffBox,
    ),
  );

  function rebuild(state) {
    last = state;
    const hand = state.hand;
    handSelect.value = hand.builtin ? hand.model : 'custom';
    root.querySelector('#hand-name').textContent = hand.builtin
      ? `${hand.name} (${hand.kind}), ${state.nq} joints, ${hand.fingers.length} fingers`
      : `${hand.robot ? 'robot' : 'custom'} hand “${hand.name}”, ${state.nq} joints, ${hand.fingers.length} fingers`;
    robot.rebuild(state);
    const syn = state.synergies;
    const opts = [['identity', 'none (fully actuated, S = I)']];
    if (syn.santello_available) opts.push(['santello', 'Santello (paradigmatic hand)']);
    if (syn.kind === 'matrix')
      opts.push([
        'matrix',
        hand.robot && !Array.isArray(app.scene()?.synergies)
          ? `the description's couplings (${state.nq} × ${state.nz})`
          : `from the scene (${state.nq} × ${state.nz})`,
      ]);
    fill(
      synSelect,
      opts.map(([v, l]) => h('option', { value: v }, l)),
    );
    synSelect.value = syn.kind;

    // The sliders' ranges and steps (from the engine).
    const ranges = app.sliderRanges();

    // Synergy sliders.
    synergies = [];
    resetZ.hidden = syn.kind === 'identity';
    if (syn.kind === 'identity') {
      fill(
        synBox,
        h(
          'p',
          { class: 'note' },
          'Fully actuated: every joint is its own input. Choose synergies above to move the joints together.',
        ),
      );
    } else {
      const list = syn.z.map((z, k) => {
        const [min, max, step] = ranges.synergies[k];
        const s = slider({
          app,
          label: `z${k + 1}`,
          id: `synergy-${k}`,
          min,
          max,
          step,
          value: z,
          onInput: (v) => app.schedule(`z${k}`, (session) => session.set_synergy(k, v)),
        });
        return s;
      });
      synergies = list;
      residualNote = h('p', { class: 'note', id: 'synergy-residual' });
      fill(
        synBox,
        list.map((s) => s.row),
        residualNote,
      );
    }

    // Joint sliders grouped by finger.
    joints = [];
    fill(
      jointBox,
      hand.fingers.map((f, fi) => {
        const rows = [];
        for (let k = 0; k < f.n_joints; k++) {
          // The joint's place in q (a robot description's q is in its document order).
          const i = f.joints[k];
          // A robot hand's sliders are named after its joints (the report's hand.joints).
          const name = hand.robot ? hand.joint_names?.[i] : null;
          const [min, max, step] = ranges.joints[i];
          const s = slider({
            app,
            label: name ?? `${k + 1}`,
            id: `joint-${i}`,
            min,
            max,
            step,
            value: state.q[i],
            unit: 'rad',
            onInput: (v) => app.schedule(`q${i}`, (session) => session.set_joint(i, v)),
          });
          s.input.setAttribute(
            'aria-label',
            `${f.name || `finger ${fi + 1}`} joint ${name ? `“${name}”` : k + 1} (${hand.robot ? 'rad or mm' : 'rad'})`,
          );
          joints[i] = s;
          rows.push(s.row);
        }
        return h(
          'details',
          { open: fi < 2 || hand.fingers.length <= 3, class: 'finger' },
          h('summary', {}, `${fi + 1}. ${f.name || 'finger'} (${f.n_joints} joints)`),
          rows,
        );
      }),
    );

    // Wrist pose.
    const pose = [...state.pose.position, ...state.pose.euler_deg];
    const labels = ['x', 'y', 'z', 'about x', 'about y', 'about z'];
    poseInputs = pose.map((v, k) =>
      numberInput(Number(v.toFixed(6)), { step: k < 3 ? 1 : 5, label: `wrist ${labels[k]}` }),
    );
    const applyPose = () => {
      const vals = poseInputs.map((el) => Number(el.value));
      if (vals.some((v, k) => !Number.isFinite(v) || poseInputs[k].value === '')) return;
      app.schedule('pose', (session) => session.set_pose(...vals));
    };
    for (const el of poseInputs) el.addEventListener('input', applyPose);
    fill(
      poseBox,
      poseInputs.map((el, k) =>
        h('label', { class: 'cell' }, h('span', {}, k < 3 ? `${labels[k]} (mm)` : `${labels[k]} (°)`), el),
      ),
    );

    // Compliance.
    const st = state.stiffness;
    const values = [st.contact, st.joint, st.synergy];
    stiffInputs = values.map((v, k) =>
      numberInput(v ?? '', {
        min: 0,
        step: 'any',
        label: ['contact stiffness', 'joint stiffness', 'synergy stiffness'][k],
      }),
    );
    const scalar = values.every((v) => v !== null);
    stiffInputs.forEach((el) => {
      el.disabled = !scalar;
      el.addEventListener('change', () => {
        const vals = stiffInputs.map((x) => Number(x.value));
        if (vals.some((v) => !(v > 0))) {
          onError(new Error('stiffness: every stiffness must be a positive number'));
          return;
        }
        try {
          app.edit((s) => s.set_stiffness(...vals), 'analysis');
        } catch (e) {
          onError(e);
        }
      });
    });
    // Scalars or full matrices, as the scene format writes them (validated by the core,
    // whose message names the field).
    const matrixText = h('textarea', {
      id: 'stiffness-json',
      rows: '4',
      spellcheck: 'false',
      'aria-label': 'stiffness as JSON: contact, joint and synergy, each a number or a full matrix',
    });
    matrixText.value = app.stiffnessJson();
    const applyMatrix = h('button', { type: 'button', id: 'stiffness-json-apply' }, 'Apply');
    applyMatrix.addEventListener('click', () => {
      try {
        app.edit((s) => s.set_stiffness_json(matrixText.value));
      } catch (e) {
        onError(e);
      }
    });
    const editor = h(
      'details',
      { id: 'stiffness-editor', open: !scalar },
      h('summary', {}, 'Edit as JSON (scalars or full matrices)'),
      h(
        'p',
        { class: 'note' },
        `Kc is nl x nl (${state.contacts.length} contacts), Kq nq x nq, Kz nz x nz; a number k means k I.`,
      ),
      matrixText,
      applyMatrix,
    );
    fill(
      stiffBox,
      stiffInputs.map((el, k) => h('label', { class: 'cell' }, h('span', {}, ['Kc', 'Kq', 'Kz'][k]), el)),
      scalar ? null : h('p', { class: 'note' }, 'This scene gives a stiffness as a full matrix: edit it below.'),
      editor,
    );
    update(state);
  }

  function update(state) {
    last = state;
    state.q.forEach((v, i) => {
      if (joints[i]) setSlider(joints[i], v, 'rad');
    });
    state.synergies.z.forEach((v, k) => {
      if (synergies[k]) setSlider(synergies[k], v);
    });
    if (residualNote) {
      const r = state.synergies.residual;
      residualNote.textContent =
        r > 1e-6
          ? `The posture is ${fmt(r, 3)} rad off the synergy subspace (a joint was moved on its own); moving a synergy slider puts it back on q = q_ref + S z.`
          : '';
    }
    const pose = [...state.pose.position, ...state.pose.euler_deg];
    poseInputs.forEach((el, k) => {
      if (document.activeElement !== el && Math.abs(Number(el.value) - pose[k]) > 1e-9)
        el.value = String(Number(pose[k].toFixed(6)));
    });
  }

  return { rebuild, update, state: () => last, DEG };
}
