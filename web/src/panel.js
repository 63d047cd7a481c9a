// The side panel: layer list, display controls, information, picked point and distance.
import {
  colorModesOf,
  colorRange,
  effectiveMode,
  labelFieldOf,
  modeLabel,
  sharedLabels,
} from './colors.js';
import { drawLegend, formatNumber } from './colormap.js';
import { labelCss } from './palette.js';

const LEGEND_SWATCHES = 12; // label colours listed; the count says how many there are

const $ = (id) => document.getElementById(id);

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function dl(pairs) {
  const list = el('dl');
  for (const [k, v] of pairs) list.append(el('dt', {}, k), el('dd', {}, v));
  return list;
}

function vec(v) {
  return v.map(formatNumber).join(', ');
}

// What a big mesh's layer shows: its coarse version while the full one loads, or the full one.
function levelText(layer) {
  if (layer.level !== 'coarse') return 'full mesh';
  const of = `coarse mesh, ${layer.shownTriangles()} of ${layer.info.triangles} triangles`;
  return layer.refineError
    ? `${of} (full mesh failed: ${layer.refineError})`
    : `${of} (full mesh loading)`;
}

export class Panel {
  constructor(viewer) {
    this.viewer = viewer;
    this.picks = [];
    this.measuring = false;
    this.errors = []; // shown after the status line until the page is reloaded
    viewer.onLayerChange = () => this.refresh();
    const s = viewer.settings;
    const bind = (id, key, parse = (v) => v) => {
      $(id).value = s[key];
      $(id).addEventListener('input', () => {
        s[key] = parse($(id).value);
        this.changed();
      });
    };
    bind('render-mode', 'renderMode');
    bind('shading', 'shading');
    bind('color-mode', 'colorMode');
    bind('color-map', 'colorMap');
    bind('point-size', 'pointSize', Number);
    for (const [id, key] of [
      ['show-normals', 'showNormals'],
      ['show-bbox', 'showBBox'],
      ['show-axes', 'showAxes'],
    ]) {
      $(id).checked = s[key];
      $(id).addEventListener('change', () => {
        s[key] = $(id).checked;
        this.changed();
      });
    }
    $('fit').addEventListener('click', () => viewer.fitToView());
    $('walk').addEventListener('click', () => {
      const on = $('walk').getAttribute('aria-pressed') !== 'true';
      $('walk').setAttribute('aria-pressed', String(on));
      viewer.setWalk(on);
    });
    $('measure').addEventListener('click', () => {
      this.measuring = !this.measuring;
      $('measure').setAttribute('aria-pressed', String(this.measuring));
      this.picks = [];
      $('distance').textContent = this.measuring ? 'Pick two points.' : '';
      viewer.showMeasure([]);
    });
    $('screenshot').addEventListener('click', () => {
      const a = el('a', { href: viewer.screenshot(), download: 'cloudforge.png' });
      document.body.append(a);
      a.click();
      a.remove();
    });
    viewer.onFrame = () => this.updateStatus();
    this.installPicking();
  }

  changed() {
    $('point-size-value').textContent = String(this.viewer.settings.pointSize);
    this.viewer.applySettings();
    this.updateLegend();
  }

  installPicking() {
    const canvas = this.viewer.renderer.domElement;
    let down = null;
    canvas.addEventListener('pointerdown', (e) => {
      down = [e.clientX, e.clientY];
    });
    canvas.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4 || e.button !== 0)
        return;
      this.pickAt(e.clientX, e.clientY);
    });
  }

  pickAt(x, y) {
    const hit = this.viewer.pick(x, y);
    if (!hit) {
      $('pick').textContent = 'No point there.';
      return null;
    }
    const { layer, object, index, data, position } = hit;
    // The blob position is the file's index only when the whole layer was sent.
    const node = object.userData.node;
    const indexLabel =
      node !== undefined
        ? `point # in LOD node ${node}`
        : layer.level === 'coarse'
          ? 'vertex # in the coarse mesh'
          : layer.info.points_in_file !== layer.info.points
            ? 'point # (finite points only)'
            : 'index';
    const pairs = [
      ['layer', layer.info.name],
      [indexLabel, String(index)],
      ['x, y, z', vec(position.toArray())],
    ];
    if (data.colors)
      pairs.push(['rgb', Array.from(data.colors.subarray(3 * index, 3 * index + 3)).join(', ')]);
    if (data.normals)
      pairs.push([
        'normal',
        vec(Array.from(data.normals.subarray(3 * index, 3 * index + 3), (v) => v / 127)),
      ]);
    for (const [name, values] of Object.entries(data.fields))
      pairs.push([name, formatNumber(values[index])]);
    $('pick').replaceChildren(dl(pairs));
    $('pick').dataset.picked = position.toArray().join(',');
    if (this.measuring) {
      if (this.picks.length === 2) this.picks = [];
      this.picks.push(position);
      this.viewer.showMeasure(this.picks);
      if (this.picks.length === 2) {
        const d = this.picks[0].distanceTo(this.picks[1]);
        $('distance').textContent =
          `distance: ${formatNumber(d)} (Δ ${vec(this.picks[1].clone().sub(this.picks[0]).toArray())})`;
        $('distance').dataset.distance = String(d);
      } else {
        $('distance').textContent = 'Pick a second point.';
      }
    }
    return hit;
  }

  // Re-lists layers, colour modes and information after a layer was added or removed.
  refresh() {
    const list = $('layers');
    list.replaceChildren();
    for (const layer of this.viewer.layers) {
      const box = el('input', { type: 'checkbox', 'data-layer': String(layer.id) });
      box.checked = layer.visible;
      box.addEventListener('change', () => {
        layer.visible = box.checked;
        this.changed();
      });
      list.append(el('li', {}, box, el('span', {}, layer.info.name)));
    }
    const modes = new Set(['auto']);
    for (const layer of this.viewer.layers) for (const m of colorModesOf(layer.info)) modes.add(m);
    // `--color` on a page with no layer yet (serve): kept for the files opened later.
    const requested = this.viewer.settings.requestedColorMode;
    if (requested && this.viewer.layers.length === 0) modes.add(requested);
    const select = $('color-mode');
    select.replaceChildren(...[...modes].map((m) => el('option', { value: m }, modeLabel(m))));
    if (!modes.has(this.viewer.settings.colorMode)) {
      this.viewer.settings.colorMode = 'auto';
      this.viewer.applySettings(); // the layers showed a fallback of the mode asked for
    }
    select.value = this.viewer.settings.colorMode;
    const info = $('info');
    info.replaceChildren();
    for (const layer of this.viewer.layers) {
      const i = layer.info;
      const pairs = [
        ['file', i.name],
        ['kind', `${i.kind} (${i.format} ${i.encoding})`],
        [i.kind === 'mesh' ? 'vertices' : 'points', String(i.points)],
      ];
      if (i.points_in_file !== i.points)
        pairs.push(['in file', `${i.points_in_file} (non-finite dropped)`]);
      if (i.kind === 'mesh') pairs.push(['triangles', String(i.triangles)]);
      if (i.coarse) pairs.push(['shown', levelText(layer)]);
      if (i.organized) pairs.push(['organized', `${i.organized[0]} x ${i.organized[1]}`]);
      pairs.push(['fields', i.file_fields.join(' ')]);
      pairs.push(['bbox min', vec(i.bbox.min)], ['bbox max', vec(i.bbox.max)]);
      if (i.lod) pairs.push(['LOD', `${i.lod.nodes} nodes, streamed by screen-space error`]);
      const block = el('div', {
        class: 'layer-info',
        'data-layer': String(layer.id),
        'data-points': String(i.points),
        'data-level': layer.level || '',
        'data-triangles': String(layer.shownTriangles()),
      });
      block.append(dl(pairs));
      info.append(block);
    }
    this.updateLegend();
    this.updateStatus();
  }

  // The first visible layer's mode, over the range all visible layers share for it; for a label
  // field its colours (the first few) and how many labels there are.
  updateLegend() {
    const s = this.viewer.settings;
    const layer = this.viewer.layers.find((l) => l.visible);
    const mode = layer ? effectiveMode(layer.info, s.colorMode) : null;
    const labels =
      layer && labelFieldOf(layer.info, mode)
        ? sharedLabels(this.viewer.layers, s.colorMode)
        : null;
    const range = layer && !labels ? colorRange(layer.info, mode, s.ranges) : null;
    $('legend').hidden = !range && !labels;
    $('legend-ramp').hidden = !range;
    $('legend-labels').hidden = !labels;
    if (labels) this.showLabelLegend(labels);
    if (!range) return;
    drawLegend($('legend-bar'), s.colorMap);
    $('legend-min').textContent = formatNumber(range.min);
    $('legend-max').textContent = formatNumber(range.max);
    $('legend-name').textContent = range.name;
  }

  showLabelLegend({ name, values, count, atLeast, noise }) {
    const box = $('legend-labels');
    const swatch = (value, text) =>
      el(
        'li',
        { 'data-label': String(value) },
        el('span', { class: 'swatch', style: `background: ${labelCss(value)}` }),
        text,
      );
    const items = values.slice(0, LEGEND_SWATCHES).map((v) => swatch(v, String(v)));
    if (values.length > LEGEND_SWATCHES) items.push(el('li', {}, '…'));
    if (noise) items.push(swatch(-1, 'unlabelled'));
    const title = `${name}: ${count}${atLeast ? '+' : ''} label${count === 1 ? '' : 's'}`;
    box.replaceChildren(el('div', { class: 'legend-title' }, title), el('ul', {}, ...items));
    box.dataset.count = String(count);
  }

  // Shows an error (a failed open, a layer that did not load) in the status line.
  showError(message) {
    this.errors.push(message);
    this.updateStatus();
  }

  updateStatus() {
    let points = 0,
      triangles = 0,
      streamed = false;
    for (const layer of this.viewer.layers) {
      if (!layer.visible) continue;
      points += layer.shownPoints();
      triangles += layer.shownTriangles();
      if (layer.info.lod) streamed = true;
    }
    const status = $('status');
    status.dataset.points = String(points);
    status.textContent =
      `${points.toLocaleString('en')} points${triangles ? `, ${triangles.toLocaleString('en')} triangles` : ''} shown` +
      (streamed ? ' (LOD)' : '') +
      (this.errors.length ? ` — error: ${this.errors.join('; ')}` : '');
    status.classList.toggle('error', this.errors.length > 0);
  }
}
