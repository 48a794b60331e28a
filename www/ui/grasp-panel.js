// The Object & contacts panel: the object (none, sphere, cube, cylinder: size, position,
// orientation), closing the hand on it, the list of contacts (add, edit, remove; or add
// by clicking a link in the view) and friction.

import { fill, fmt, h, numberInput, row, select } from './dom.js';
import { createGraspIt } from './grasp-it.js';

const TYPES = [
  ['hard_finger', 'hard finger'],
  ['soft_finger', 'soft finger'],
  ['complete', 'complete'],
];
const SHORT_TYPES = [
  ['hard_finger', 'hard'],
  ['soft_finger', 'soft'],
  ['complete', 'complete'],
];
const SHAPES = [
  ['none', 'none (through the contacts)'],
  ['sphere', 'sphere'],
  ['cube', 'cube'],
  ['cylinder', 'cylinder'],
  ['mesh', 'mesh (from the scene)'],
];
const SIZE_LABELS = {
  sphere: ['radius'],
  cube: ['side x', 'side y', 'side z'],
  cylinder: ['radius', 'height'],
  mesh: ['scale'],
};

export function createGraspPanel(root, app, { onError, onStatus }) {
  let last = null;
  let contactsKey = '';
  let lastShape = null;

  const shapeSelect = select(SHAPES, 'none', { id: 'object-shape' });
  const sizeBox = h('div', { class: 'grid3', id: 'object-size' });
  const centerBox = h('div', { class: 'grid3', id: 'object-center' });
  const rotBox = h('div', { class: 'grid3', id: 'object-rotation' });
  const objectNote = h('p', { class: 'note', id: 'object-note' });
  let sizeInputs = [];
  let centerInputs = [];
  let rotInputs = [];

  const closeMode = select(
    [
      ['joints', 'joint by joint (SGcloseHand)'],
      ['synergy', 'along synergy 1 (+z1)'],
      ['synergy-', 'along synergy 1 (−z1)'],
    ],
    'joints',
    { id: 'close-mode' },
  );
  const closeButton = h('button', { type: 'button', id: 'close-hand' }, 'Close hand');
  const openButton = h('button', { type: 'button', id: 'open-hand' }, 'Open hand');
  const closeNote = h('p', { class: 'note', id: 'close-note', role: 'status' });
  const graspIt = createGraspIt(app, { onError, onStatus });

  const contactsBody = h('tbody', { id: 'contacts-body' });
  const contactsTable = h(
    'table',
    { class: 'contacts', id: 'contacts-table' },
    h('caption', {}, 'Contacts (0-based finger and link; alpha = position along the link, 1 = its end)'),
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        ['#', 'finger', 'link', 'alpha', 'type', ''].map((t) => h('th', { scope: 'col' }, t)),
      ),
    ),
    contactsBody,
  );

  const addFinger = select([], '0', { id: 'add-finger', 'aria-label': 'finger of the new contact' });
  const addPlace = select([], 'tip', { id: 'add-place', 'aria-label': 'link of the new contact' });
  const addAlpha = numberInput(1, { min: 0, max: 1, step: 0.05, label: 'alpha of the new contact' });
  addAlpha.id = 'add-alpha';
  const addType = select(TYPES, 'hard_finger', { id: 'add-type', 'aria-label': 'type of the new contact' });
  const addButton = h('button', { type: 'button', id: 'add-contact' }, 'Add contact');
  const clearButton = h('button', { type: 'button', id: 'clear-contacts' }, 'Remove all');

  const mu = numberInput(0.5, { min: 0, step: 0.05, label: 'friction coefficient mu' });
  const fmin = numberInput(1, { min: 0, step: 0.5, label: 'minimum normal force' });
  const fmax = numberInput(30, { min: 0, step: 1, label: 'maximum contact force' });
  [mu, fmin, fmax].forEach((el, k) => {
    el.id = ['friction-mu', 'friction-fmin', 'friction-fmax'][k];
  });

  fill(
    root,
    h('h2', {}, 'Object'),
    row('Shape', shapeSelect),
    h(
      'div',
      { id: 'object-fields' },
      h('p', { class: 'label' }, 'Size (mm)'),
      sizeBox,
      h('p', { class: 'label' }, 'Centre (mm)'),
      centerBox,
      h('p', { class: 'label' }, 'Rotation (degrees about x, then y, then z)'),
      rotBox,
    ),
    objectNote,
    h('div', { class: 'buttons' }, row('Close', closeMode), closeButton, openButton, graspIt.button),
    closeNote,
    graspIt.note,
    h('h2', {}, 'Contacts'),
    contactsTable,
    h(
      'fieldset',
      { class: 'add-contact' },
      h('legend', {}, 'Add a contact'),
      h(
        'div',
        { class: 'grid4' },
        h('label', { class: 'cell' }, h('span', {}, 'finger'), addFinger),
        h('label', { class: 'cell' }, h('span', {}, 'link'), addPlace),
        h('label', { class: 'cell' }, h('span', {}, 'alpha'), addAlpha),
        h('label', { class: 'cell' }, h('span', {}, 'type'), addType),
      ),
      h('div', { class: 'buttons' }, addButton, clearButton),
      h('p', { class: 'note' }, 'Or press “Add contact by clicking” above the view and click a link of the hand.'),
    ),
    h(
      'fieldset',
      {},
      h('legend', {}, 'Friction and force bounds'),
      h(
        'div',
        { class: 'grid3' },
        h('label', { class: 'cell' }, h('span', {}, 'μ'), mu),
        h('label', { class: 'cell' }, h('span', {}, 'f min (N)'), fmin),
        h('label', { class: 'cell' }, h('span', {}, 'f max (N)'), fmax),
      ),
      h(
        'p',
        { class: 'note' },
        'Friction cones have half-angle atan(μ); the best internal forces keep the normal force above f min and every force below f max.',
      ),
    ),
  );

  const run = (f, kind = 'structure') => {
    try {
      return app.edit(f, kind);
    } catch (e) {
      onError(e);
      return undefined;
    }
  };

  function readObject() {
    const shape = shapeSelect.value;
    const vals = (list) => list.map((el) => Number(el.value));
    return { shape, size: vals(sizeInputs), center: vals(centerInputs), euler_deg: vals(rotInputs) };
  }

  function applyObject() {
    const o = readObject();
    const all = [...o.size, ...o.center, ...o.euler_deg];
    if (all.some((v) => !Number.isFinite(v))) return;
    if (o.size.some((v) => !(v > 0))) {
      objectNote.textContent = 'Every size must be a positive number.';
      return;
    }
    app.schedule('object', (s) => s.set_object(JSON.stringify(o)));
  }

  shapeSelect.addEventListener('change', () => {
    const shape = shapeSelect.value;
    // A solid the open hand can close on, sized to its aperture (computed by the engine).
    try {
      const o = shape === 'none' ? { shape } : app.defaultObject(shape);
      run((s) => s.set_object(JSON.stringify(o)));
    } catch (e) {
      onError(e);
    }
  });

  closeButton.addEventListener('click', () => {
    const info = run((s) => JSON.parse(s.close_hand(closeMode.value)));
    if (info) {
      closeNote.textContent = `Closed in ${info.sweeps} sweeps (${info.stop === 'AllStopped' ? 'every joint stopped' : info.stop}): ${info.contacts} contacts on ${info.fingers_in_contact} fingers.`;
      onStatus?.(closeNote.textContent);
    }
  });
  openButton.addEventListener('click', () => {
    run((s) => s.open_hand());
    closeNote.textContent = 'Opened the hand and removed the contacts.';
  });

  function placesOf(finger) {
    const f = last?.hand.fingers[finger];
    if (!f) return [['tip', 'tip']];
    return [['tip', 'fingertip'], ...Array.from({ length: f.n_joints }, (_, k) => [String(k), `link ${k}`])];
  }

  function refreshAddPlaces() {
    const v = addPlace.value;
    fill(
      addPlace,
      placesOf(Number(addFinger.value)).map(([a, b]) => h('option', { value: a }, b)),
    );
    addPlace.value = [...addPlace.options].some((o) => o.value === v) ? v : 'tip';
    addAlpha.disabled = addPlace.value === 'tip';
  }
  addFinger.addEventListener('change', refreshAddPlaces);
  addPlace.addEventListener('change', () => {
    addAlpha.disabled = addPlace.value === 'tip';
  });

  function contactSpec(finger, place, alpha, type) {
    return place === 'tip' ? { finger, tip: true, type } : { finger, link: Number(place), alpha, type };
  }

  addButton.addEventListener('click', () => {
    const alpha = Number(addAlpha.value);
    if (addPlace.value !== 'tip' && !(alpha >= 0 && alpha <= 1)) {
      onError(new Error('alpha must be between 0 and 1'));
      return;
    }
    run((s) =>
      s.add_contact(JSON.stringify(contactSpec(Number(addFinger.value), addPlace.value, alpha, addType.value))),
    );
  });
  clearButton.addEventListener('click', () => run((s) => s.clear_contacts()));

  const applyFriction = () => {
    const v = [mu, fmin, fmax].map((el) => Number(el.value));
    if (v.some((x) => !Number.isFinite(x))) return;
    run((s) => s.set_friction(...v), 'analysis');
  };
  for (const el of [mu, fmin, fmax]) el.addEventListener('change', applyFriction);

  /** Adds the contact a click in the view picked (the add form's type). */
  function addPicked(pick) {
    if (!pick) {
      onStatus?.('No link under the pointer: click on a link of the hand.');
      return false;
    }
    const type = addType.value;
    if (pick.link_name !== undefined) {
      // A robot hand's surface: the contact where the ray met it, in the link's frame.
      const point = pick.point.map((x) => Math.round(x * 1000) / 1000);
      run((s) => s.add_contact(JSON.stringify({ link: pick.link_name, point, type })));
      onStatus?.(
        `Added a ${type.replace('_', ' ')} contact on ${pick.link_name} at [${point.map((x) => fmt(x, 3)).join(', ')}] (its frame, mm).`,
      );
      return true;
    }
    const alpha = Math.round(pick.alpha * 1000) / 1000;
    run((s) => s.add_contact(JSON.stringify({ finger: pick.finger, link: pick.link, alpha, type })));
    onStatus?.(
      `Added a ${type.replace('_', ' ')} contact on finger ${pick.finger}, link ${pick.link}, alpha ${fmt(alpha, 3)}.`,
    );
    return true;
  }

  function removeButton(i) {
    return h(
      'button',
      {
        type: 'button',
        class: 'remove',
        'aria-label': `remove contact ${i}`,
        title: 'Remove this contact',
        onclick: () => run((s) => s.remove_contact(i)),
      },
      '×',
    );
  }

  /** A contact on a robot hand's link by name, at a point of the link's frame (read only but for removal). */
  function namedContactRow(c, i) {
    const palm = c.palm ? ' (palm: no joint moves it)' : '';
    const where = `${c.link_name}${palm} at [${c.point.map((x) => Number(x.toFixed(2))).join(', ')}]`;
    return h(
      'tr',
      { dataset: { index: String(i) } },
      h('td', {}, String(i)),
      h('td', { colSpan: 3 }, where),
      h('td', {}, c.type),
      h('td', {}, removeButton(i)),
    );
  }

  function contactRow(c, i, state) {
    if (c.link_name !== undefined) return namedContactRow(c, i);
    const fingerSel = select(
      state.hand.fingers.map((f, k) => [String(k), `${k} ${f.name}`]),
      String(c.finger),
      { 'aria-label': `finger of contact ${i}`, class: 'contact-finger' },
    );
    const placeSel = select(placesOf(c.finger), c.tip ? 'tip' : String(c.link), {
      'aria-label': `link of contact ${i}`,
      class: 'contact-link',
    });
    const alpha = numberInput(Number(c.alpha.toFixed(4)), {
      min: 0,
      max: 1,
      step: 0.05,
      label: `alpha of contact ${i}`,
    });
    alpha.disabled = c.tip;
    const type = select(SHORT_TYPES, c.type, { 'aria-label': `type of contact ${i}`, class: 'contact-type' });
    const apply = () => {
      const a = Number(alpha.value);
      if (placeSel.value !== 'tip' && !(a >= 0 && a <= 1)) {
        onError(new Error(`contacts[${i}].alpha must be between 0 and 1`));
        return;
      }
      run((s) => s.set_contact(i, JSON.stringify(contactSpec(Number(fingerSel.value), placeSel.value, a, type.value))));
    };
    fingerSel.addEventListener('change', () => {
      fill(
        placeSel,
        placesOf(Number(fingerSel.value)).map(([a, b]) => h('option', { value: a }, b)),
      );
      placeSel.value = 'tip';
      apply();
    });
    for (const el of [placeSel, alpha, type]) el.addEventListener('change', apply);
    const remove = removeButton(i);
    return h(
      'tr',
      { dataset: { index: String(i) } },
      h('td', {}, String(i)),
      h('td', {}, fingerSel),
      h('td', {}, placeSel),
      h('td', {}, alpha),
      h('td', {}, type),
      h('td', {}, remove),
    );
  }

  function numberCells(values, labels, box, step, onInput) {
    const inputs = values.map((v, k) => {
      const el = numberInput(Number(Number(v).toFixed(4)), { step, label: labels[k] });
      el.addEventListener('input', onInput);
      return el;
    });
    fill(
      box,
      inputs.map((el, k) => h('label', { class: 'cell' }, h('span', {}, labels[k]), el)),
    );
    return inputs;
  }

  function rebuild(state) {
    last = state;
    const o = state.object;
    // A mesh comes from a scene (a file or inline text), never from this list.
    shapeSelect.querySelector('option[value="mesh"]').disabled = o.shape !== 'mesh';
    shapeSelect.value = o.shape;
    const fields = root.querySelector('#object-fields');
    fields.hidden = o.shape === 'none';
    closeButton.disabled = o.shape === 'none';
    closeMode.disabled = o.shape === 'none';
    closeMode.querySelectorAll('option[value^="synergy"]').forEach((opt) => {
      opt.disabled = state.synergies.kind === 'identity';
    });
    if (state.synergies.kind === 'identity' && closeMode.value !== 'joints') closeMode.value = 'joints';
    // Rebuild the object's inputs, except under the user's fingers while they type.
    const typing = [sizeBox, centerBox, rotBox].some((b) => b.contains(document.activeElement));
    if (o.shape !== 'none' && (!typing || o.shape !== lastShape)) {
      sizeInputs = numberCells(o.size, SIZE_LABELS[o.shape], sizeBox, 1, applyObject);
      centerInputs = numberCells(o.center, ['x', 'y', 'z'], centerBox, 1, applyObject);
      rotInputs = numberCells(o.euler_deg, ['about x', 'about y', 'about z'], rotBox, 5, applyObject);
      // A mesh's file and placement come from the scene; the page shows them only.
      for (const el of [...sizeInputs, ...centerInputs, ...rotInputs]) el.disabled = o.shape === 'mesh';
    }
    lastShape = o.shape;
    objectNote.textContent =
      o.shape === 'none'
        ? `The object is defined by the contacts: centre at their centroid${o.normals_given ? ', normals from the scene' : ', normals toward it'}. Choose a solid to close the hand on it or to plan grasps.`
        : `Contact normals are the ${o.shape}'s inward surface normals; its centre is the object centre of G.`;

    fill(
      addFinger,
      state.hand.fingers.map((f, k) => h('option', { value: String(k) }, `${k} ${f.name}`)),
    );
    refreshAddPlaces();

    const ckey = JSON.stringify([state.contacts, state.hand.name]);
    if (ckey !== contactsKey) {
      contactsKey = ckey;
      fill(
        contactsBody,
        state.contacts.length
          ? state.contacts.map((c, i) => contactRow(c, i, state))
          : h(
              'tr',
              {},
              h(
                'td',
                { colspan: '6', class: 'note' },
                'No contacts yet: add one below, click a link in the view, or close the hand on an object.',
              ),
            ),
      );
    }
    const f = state.friction;
    [
      [mu, f.mu],
      [fmin, f.fmin],
      [fmax, f.fmax],
    ].forEach(([el, v]) => {
      if (document.activeElement !== el) el.value = String(v);
    });
  }

  return {
    rebuild,
    update: (state) => {
      last = state;
    },
    addPicked,
    /** Plans on the object and loads the best grasp, as the "Grasp it" button does. */
    graspIt: () => graspIt.run(),
  };
}
