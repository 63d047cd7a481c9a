// Entry point: asks the server what it serves (files, a folder, a pipeline run) and sets up the
// viewer, the folder browser with the pipeline editor, or the monitor.
import { Viewer } from './viewer.js';
import { Panel } from './panel.js';
import { Monitor } from './monitor.js';
import { Editor } from './editor.js';
import { fetchJson } from './layers.js';

const $ = (id) => document.getElementById(id);

const settings = {
  renderMode: 'auto',
  shading: 'smooth',
  colorMode: 'auto',
  colorMap: 'turbo',
  pointSize: 2,
  showNormals: false,
  showBBox: false,
  showAxes: true,
};

async function openLayer(viewer, panel, id, errors) {
  try {
    const info = await fetchJson(`/api/layers/${id}/info`);
    await viewer.addLayer(id, info, panel.pointBudget);
  } catch (e) {
    errors.push(`layer ${id}: ${e.message}`);
    panel.showError(`layer ${id}: ${e.message}`);
  }
}

async function browse(viewer, panel, path, errors) {
  let listing;
  try {
    listing = await fetchJson(`/api/files?path=${encodeURIComponent(path)}`);
  } catch (e) {
    errors.push(`${path || '/'}: ${e.message}`);
    panel.showError(`${path || '/'}: ${e.message}`);
    return;
  }
  $('browse-path').textContent = '/' + listing.path;
  const list = $('file-list');
  list.replaceChildren();
  const entry = (text, cls, onclick) => {
    const li = document.createElement('li');
    li.textContent = text;
    li.className = cls;
    li.addEventListener('click', onclick);
    list.append(li);
  };
  if (path)
    entry('..', 'dir', () => browse(viewer, panel, path.split('/').slice(0, -1).join('/'), errors));
  for (const d of listing.dirs)
    entry(d, 'dir', () => browse(viewer, panel, path ? `${path}/${d}` : d, errors));
  for (const f of listing.files) {
    entry(`${f.name} (${(f.bytes / 1e6).toFixed(1)} MB)`, 'file', async () => {
      const rel = path ? `${path}/${f.name}` : f.name;
      try {
        const { id } = await fetchJson(`/api/open?path=${encodeURIComponent(rel)}`, {
          method: 'POST',
        });
        if (viewer.layers.some((l) => l.id === id)) return;
        await openLayer(viewer, panel, id, errors);
        if (viewer.layers.length === 1) viewer.fitToView();
        panel.refresh();
      } catch (e) {
        // clicks happen after startup: nothing else would show this
        errors.push(`${rel}: ${e.message}`);
        panel.showError(`${rel}: ${e.message}`);
      }
    });
  }
}

async function main() {
  const viewer = new Viewer($('view'), settings);
  const panel = new Panel(viewer);
  const errors = [];
  const state = { viewer, panel, errors, ready: false };
  window.cloudforge = state;
  const config = await fetchJson('/api/config');
  panel.pointBudget = config.point_budget;
  state.config = config;
  // `--color MODE`: the first colour mode, before any layer is coloured.
  if (config.color_mode && config.color_mode !== 'auto') {
    settings.colorMode = settings.requestedColorMode = config.color_mode;
  }
  if (config.mode === 'monitor') {
    state.monitor = new Monitor(viewer, panel);
    state.monitor.start();
  } else if (config.mode === 'serve') {
    $('browser').hidden = false;
    await browse(viewer, panel, '', errors);
    if (config.editor) {
      state.editor = new Editor(viewer, panel, errors);
      await state.editor.start();
    }
  } else {
    const layers = await fetchJson('/api/layers');
    await Promise.all(layers.map((l) => openLayer(viewer, panel, l.id, errors)));
    viewer.layers.sort((a, b) => a.id - b.id);
    viewer.fitToView();
  }
  panel.refresh();
  state.ready = true;
}

main().catch((e) => {
  const panel = window.cloudforge && window.cloudforge.panel;
  if (panel) panel.showError(e.message);
  else $('status').textContent = `error: ${e.message}`;
  window.cloudforge = { ...(window.cloudforge || {}), fatal: e.message, ready: true };
});
