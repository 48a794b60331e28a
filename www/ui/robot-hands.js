// Robot hands and mesh objects in the Hand panel: a gallery of the bundled real hands
// (from the engine's list), "Load hand…" (a URDF or MJCF with its mesh files, several
// files or a folder), "Load object…" (an OBJ or STL as the object, placed by the engine),
// a hand from the address (?hand=https://…, fetched with the engine's size limits), and
// the hand's visual meshes: fetched (bundled hands: from the page's models/, a fetched
// hand: beside its URL; an opened hand: from the files opened with it) and handed to the
// engine, which draws them. A hand without its meshes is drawn with its collision shapes
// and link segments, and a note says so. A failed load keeps the scene and shows the
// error, which names the file (and the element).

import { h } from './dom.js';

const MESH_EXTENSIONS = /\.(obj|stl)$/i;
const DESCRIPTION_EXTENSIONS = /\.(urdf|xml|mjcf)$/i;

/** The file's path inside the folder it was opened from (or its name). */
const pathOf = (file) => file.webkitRelativePath || file.name;
const baseName = (p) => p.split(/[\\/]/).pop();
const dirOf = (p) => (p.includes('/') ? p.slice(0, p.lastIndexOf('/') + 1) : '');

/** Reads a response's body, refusing more than `limit` bytes (the header first, then while reading). */
async function readLimited(response, limit, what) {
  const length = Number(response.headers.get('content-length'));
  if (length > limit) throw new Error(`${what} is ${length} bytes, at most ${limit} allowed`);
  if (!response.body) return new Uint8Array(await response.arrayBuffer());
  const reader = response.body.getReader();
  const chunks = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.length;
    if (total > limit) {
      reader.cancel();
      throw new Error(`${what} is more than ${limit} bytes (the limit)`);
    }
    chunks.push(value);
  }
  const out = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) {
    out.set(c, at);
    at += c.length;
  }
  return out;
}

async function fetchLimited(url, limit, what) {
  const response = await fetch(url, { credentials: 'omit', redirect: 'follow' });
  if (!response.ok) throw new Error(`${what}: HTTP ${response.status}`);
  return readLimited(response, limit, what);
}

/**
 * The mesh file among `files` (opened with the description at `descPath`) that a
 * description's mesh name means: by its path relative to the description, then by a
 * path ending in the name, then by the file name alone.
 */
export function findMeshFile(files, descPath, name) {
  const rel = name.replace(/^\.\//, '');
  const dir = dirOf(descPath);
  const paths = files.map((f) => [pathOf(f), f]);
  const exact = paths.find(([p]) => p === dir + rel || p === rel);
  if (exact) return exact[1];
  const suffix = paths.find(([p]) => p.endsWith(`/${rel}`));
  if (suffix) return suffix[1];
  const base = baseName(rel);
  return paths.find(([p]) => baseName(p) === base)?.[1] ?? null;
}

export function createRobotHands(app, { onError }) {
  const limits = app.robotLimits();
  /** The files opened with the current hand's description, by the description's path. */
  let opened = { source: null, descPath: '', files: [] };
  /** Increases with every hand shown: a mesh load of an earlier one is dropped. */
  let generation = 0;
  let shownKey = '';

  const note = h('p', { class: 'note', id: 'mesh-note', role: 'status', hidden: true });
  const source = h('p', { class: 'note', id: 'hand-source', hidden: true });

  const gallery = h(
    'div',
    { class: 'buttons robot-gallery', id: 'robot-gallery', role: 'group', 'aria-label': 'Real robot hands' },
    app.robotHands().map((r) =>
      h(
        'button',
        {
          type: 'button',
          class: 'robot-hand',
          'data-name': r.name,
          title: `${r.path}: ${r.nq} joints, ${r.fingers} fingers`,
          onclick: () => {
            try {
              app.load(app.bundledHandScene(r.name));
            } catch (e) {
              onError(new Error(`${r.label} could not be loaded: ${e.message}`));
            }
          },
        },
        `${r.label} · ${r.nq} joints`,
      ),
    ),
  );

  /** The texts of the opened files that are URDF or MJCF documents (by their root element). */
  async function descriptionsOf(list) {
    const out = [];
    for (const f of list) {
      if (!DESCRIPTION_EXTENSIONS.test(f.name) || f.size > limits.description_bytes) continue;
      const text = await f.text();
      const head = text.slice(0, 4096);
      if (/<robot[\s>]/.test(head) || /<mujoco[\s>]/.test(head)) out.push({ file: f, text });
    }
    return out;
  }

  /**
   * The description among opened files: of the URDF and MJCF documents (a ROS package's
   * package.xml and other XML files are not), the one no other includes (an MJCF's
   * <include file>), a .urdf first.
   */
  function descriptionOf(docs) {
    const included = new Set();
    for (const { text } of docs)
      for (const m of text.matchAll(/<include\s[^>]*file\s*=\s*["']([^"']+)["']/g)) included.add(baseName(m[1]));
    const roots = docs.filter((d) => !included.has(d.file.name));
    return roots.find((d) => /\.urdf$/i.test(d.file.name)) ?? roots[0] ?? docs[0] ?? null;
  }

  /**
   * Opens a description with its files (from an input), keeping the scene on an error.
   * The engine is given first the other files a description names (collision meshes, MJCF
   * includes; visual meshes too, which it only looks for), by their paths in the opened
   * folder; a file over the size limit is left out, and the import names it as missing.
   */
  async function openFiles(files) {
    const list = [...files];
    const tooBig = list.find((f) => DESCRIPTION_EXTENSIONS.test(f.name) && f.size > limits.description_bytes);
    const docs = await descriptionsOf(list);
    const desc = descriptionOf(docs);
    if (!desc) {
      if (tooBig)
        throw new Error(`${tooBig.name} is ${tooBig.size} bytes, at most ${limits.description_bytes} allowed`);
      throw new Error(`no URDF or MJCF among ${list.map((f) => f.name).join(', ') || 'the files'}`);
    }
    const { file, text } = desc;
    const descPath = pathOf(file);
    const named = (f) => docs.some((d) => d.text.includes(f.name));
    app.openHandFiles(file.name, text, dirOf(descPath));
    const skipped = [];
    for (const f of list) {
      if (f === file || f.size > limits.mesh_bytes || !named(f)) continue;
      if (!MESH_EXTENSIONS.test(f.name) && !DESCRIPTION_EXTENSIONS.test(f.name)) continue;
      try {
        app.addHandFile(pathOf(f), new Uint8Array(await f.arrayBuffer()));
      } catch (e) {
        skipped.push(e.message);
      }
    }
    const scene = app.openedHandScene(file.name, text);
    opened = { source: file.name, descPath, files: list.filter((f) => MESH_EXTENSIONS.test(f.name)) };
    app.load(scene);
    if (skipped.length) onError(new Error(`Some files were left out: ${skipped.join('; ')}`));
  }

  function handInput(id, extra) {
    const input = h('input', { type: 'file', id, class: 'visually-hidden', multiple: true, ...extra });
    input.addEventListener('change', async () => {
      const files = [...(input.files ?? [])];
      input.value = '';
      if (files.length === 0) return;
      try {
        await openFiles(files);
      } catch (e) {
        onError(new Error(`The hand could not be loaded: ${e.message}`));
      }
    });
    return input;
  }
  const filesInput = handInput('robot-hand-files', { accept: '.urdf,.xml,.mjcf,.obj,.stl' });
  const folderInput = handInput('robot-hand-folder', { webkitdirectory: '' });

  const objectInput = h('input', {
    type: 'file',
    id: 'mesh-object-file',
    class: 'visually-hidden',
    accept: '.obj,.stl',
  });
  objectInput.addEventListener('change', async () => {
    const file = objectInput.files?.[0];
    objectInput.value = '';
    if (!file) return;
    try {
      if (file.size > limits.mesh_bytes)
        throw new Error(`${file.name} is ${file.size} bytes, at most ${limits.mesh_bytes} allowed`);
      const bytes = new Uint8Array(await file.arrayBuffer());
      const object = app.meshObject(file.name, bytes);
      app.edit((s) => s.set_object_json(object));
    } catch (e) {
      onError(new Error(`The object could not be loaded: ${e.message}`));
    }
  });

  const element = h(
    'fieldset',
    { id: 'robot-hands' },
    h('legend', {}, 'Real robot hands'),
    gallery,
    h(
      'div',
      { class: 'buttons' },
      h(
        'label',
        { class: 'button', for: 'robot-hand-files', title: 'A URDF or MJCF file with its mesh files' },
        'Load hand…',
      ),
      filesInput,
      h(
        'label',
        { class: 'button', for: 'robot-hand-folder', title: 'A folder holding a URDF or MJCF and its meshes' },
        'Load hand folder…',
      ),
      folderInput,
      h(
        'label',
        { class: 'button', for: 'mesh-object-file', title: 'An OBJ or STL file as the object' },
        'Load object…',
      ),
      objectInput,
    ),
    source,
    note,
  );

  function setNote(text) {
    note.textContent = text;
    note.hidden = !text;
  }

  /** Where the meshes of hand source `src` come from: (name) => Promise<bytes>, or null. */
  function meshSource(src) {
    if (src.bundled) return (name) => fetchLimited(new URL(name, document.baseURI), limits.mesh_bytes, name);
    if (src.inline && src.path && /^https?:/i.test(src.path))
      return (name) => fetchLimited(new URL(name, src.path), limits.mesh_bytes, name);
    if (src.inline && src.path && src.path === opened.source && opened.files.length > 0) {
      return async (name) => {
        const f = findMeshFile(opened.files, opened.descPath, name);
        if (!f) throw new Error(`${name}: not among the opened files`);
        if (f.size > limits.mesh_bytes)
          throw new Error(`${f.name} is ${f.size} bytes, at most ${limits.mesh_bytes} allowed`);
        return new Uint8Array(await f.arrayBuffer());
      };
    }
    return null;
  }

  async function loadMeshes(src, missing, gen) {
    const fetchOne = meshSource(src);
    if (!fetchOne) {
      setNote(
        `The visual meshes of this hand are not available here (${missing.length} files; a shared hand carries its description, not its meshes): the view draws its collision shapes and link segments. Load the hand with its mesh files to see them.`,
      );
      return;
    }
    setNote(`Loading ${missing.length} visual meshes… (the view draws the collision shapes until then)`);
    const results = await Promise.allSettled(missing.map((name) => fetchOne(name)));
    if (gen !== generation) return;
    const files = [];
    const errors = [];
    results.forEach((r, k) => {
      if (r.status === 'fulfilled') files.push([missing[k], r.value]);
      else errors.push({ file: missing[k], message: r.reason?.message ?? String(r.reason) });
    });
    errors.push(...app.addVisualMeshes(files));
    const status = app.visualMeshes();
    if (status?.drawn) setNote('');
    else
      setNote(
        `${errors.length} of the hand's visual meshes could not be read, so the view draws its collision shapes and link segments: ${errors
          .map((e) => e.message)
          .join('; ')}`,
      );
  }

  /** Follows a new scene: the source note, and the meshes its hand still needs. */
  function rebuild(state) {
    const src = state.hand.robot;
    if (!src) {
      shownKey = '';
      source.hidden = true;
      setNote('');
      return;
    }
    const url = src.inline && src.path && /^https?:/i.test(src.path);
    source.textContent = url
      ? `This hand was fetched from ${src.path} (its description travels with the scene).`
      : src.inline
        ? `This hand's description (${src.path ?? 'inline'}) was opened here and travels with the scene; its meshes do not.`
        : `Bundled model ${src.path}.`;
    source.hidden = false;
    const status = app.visualMeshes();
    if (!status) {
      setNote('');
      return;
    }
    const missing = status.needed.filter((f) => !status.loaded.includes(f));
    const key = `${src.path}|${src.bundled}|${status.needed.join(',')}`;
    if (missing.length === 0) {
      setNote(
        status.needed.length
          ? ''
          : 'This hand names no visual meshes: the view draws its collision shapes and link segments.',
      );
      shownKey = key;
      return;
    }
    if (key === shownKey) return;
    shownKey = key;
    generation += 1;
    loadMeshes(src, missing, generation).catch((e) => onError(e));
  }

  /** Opens the hand of ?hand=URL (https:, or a path of this site), with a notice naming the source. */
  async function openFromAddress(address) {
    let url;
    try {
      url = new URL(address, document.baseURI);
    } catch {
      throw new Error(`?hand=${address} is not a URL`);
    }
    const sameSite = url.origin === location.origin;
    if (url.protocol !== 'https:' && !sameSite) throw new Error(`?hand=${address}: only https: addresses are fetched`);
    const bytes = await fetchLimited(url, limits.description_bytes, url.href);
    const text = new TextDecoder().decode(bytes);
    app.load(app.openedHandScene(url.href, text));
    source.textContent = `This hand was fetched from ${url.href}.`;
    source.hidden = false;
  }

  const fromAddress = new URLSearchParams(location.search).get('hand');
  if (fromAddress) {
    // After the page has opened its first scene (main.js, in the same task as this panel).
    setTimeout(() => {
      openFromAddress(fromAddress).catch((e) => onError(new Error(`The hand could not be fetched: ${e.message}`)));
    }, 0);
  }

  return { element, rebuild, openFiles };
}
