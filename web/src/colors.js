// Per-point colours for every colour mode (RGB, normal, height, scalar field, label field,
// solid).
import { mapColor } from './colormap.js';
import { labelColor } from './palette.js';

const SRGB_TO_LINEAR = new Float32Array(256);
for (let i = 0; i < 256; ++i) {
  const c = i / 255;
  SRGB_TO_LINEAR[i] = c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
}
// three.js expects linear vertex colours; file colours and our ramps are sRGB.
function linear(v) {
  return v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4);
}

export const SOLID_POINT = [0.85, 0.85, 0.9];

// The modes a layer can show, best first.
export function colorModesOf(info) {
  const modes = [];
  if (info.colors) modes.push('rgb');
  modes.push('height');
  if (info.normals) modes.push('normal');
  for (const f of info.fields) modes.push('field:' + f.name);
  modes.push('solid');
  return modes;
}

// The mode a layer actually uses when `wanted` is asked for (falls back when it lacks the data).
export function effectiveMode(info, wanted) {
  const modes = colorModesOf(info);
  if (wanted !== 'auto' && modes.includes(wanted)) return wanted;
  if (wanted === 'auto' && info.kind === 'mesh' && !info.colors) return 'solid';
  return modes[0];
}

// The menu label of a mode: the built-in height is "height (z)", so a field named "height" differs.
export function modeLabel(mode) {
  return mode === 'height' ? 'height (z)' : mode.replace('field:', '');
}

// The field a mode colours by when the server marked it a label field (categories), else null.
export function labelFieldOf(info, mode) {
  if (!mode.startsWith('field:')) return null;
  const f = info.fields.find((x) => x.name === mode.slice(6));
  return f && f.label ? f : null;
}

// One layer's value range for a mode (keyed by the mode), or null for modes without one (label
// fields too: their colours do not depend on a range).
export function rangeOf(info, mode) {
  if (mode === 'height')
    return { mode, name: 'height (z)', min: info.bbox.min[2], max: info.bbox.max[2] };
  if (mode.startsWith('field:')) {
    const f = info.fields.find((x) => x.name === mode.slice(6));
    return f && !f.label ? { mode, name: f.name, min: f.min, max: f.max } : null;
  }
  return null;
}

// What the legend lists for a label mode over the visible layers: {mode, name, values (the
// non-negative labels listed, ascending), count (of non-negative labels), atLeast (a layer
// listed or counted only part of them), noise (some value is negative)}, or null.
export function sharedLabels(layers, wanted) {
  let out = null;
  const values = new Set();
  for (const layer of layers) {
    if (!layer.visible) continue;
    const mode = effectiveMode(layer.info, wanted);
    const f = labelFieldOf(layer.info, mode);
    if (!f || (out && out.mode !== mode)) continue;
    out ||= { mode, name: f.name, count: 0, atLeast: false, noise: false };
    const negatives = f.labels.filter((v) => v < 0).length;
    for (const v of f.labels) if (v >= 0) values.add(v);
    out.noise ||= negatives > 0;
    out.count = Math.max(out.count, f.label_count - negatives);
    out.atLeast ||= f.label_count_capped || f.labels.length < f.label_count;
  }
  if (!out) return null;
  out.values = [...values].sort((a, b) => a - b);
  out.count = Math.max(out.count, out.values.length);
  return out;
}

// The union of the visible layers' ranges, per mode: the same value gets the same colour in
// every layer (two scans coloured by height or intensity), and the legend tells the truth.
export function sharedRanges(layers, wanted) {
  const ranges = {};
  for (const layer of layers) {
    if (!layer.visible) continue;
    const r = rangeOf(layer.info, effectiveMode(layer.info, wanted));
    if (!r) continue;
    const u = ranges[r.mode];
    ranges[r.mode] = u ? { ...u, min: Math.min(u.min, r.min), max: Math.max(u.max, r.max) } : r;
  }
  return ranges;
}

// The range a layer is coloured with: the shared one when the viewer computed it.
export function colorRange(info, mode, ranges) {
  const own = rangeOf(info, mode);
  return own && ranges && ranges[mode] ? ranges[mode] : own;
}

// What a point set's colours depend on: recolour only when this changes.
export function colorKey(info, settings) {
  const mode = effectiveMode(info, settings.colorMode);
  const r = colorRange(info, mode, settings.ranges);
  if (r) return `${mode}|${settings.colorMap}|${r.min}|${r.max}`;
  return labelFieldOf(info, mode) ? `${mode}|labels` : mode;
}

// Fills and returns a Float32Array of 3 * count linear RGB values (`ranges`: sharedRanges()).
export function computeColors(data, info, mode, mapName, ranges) {
  const n = data.count;
  const out = new Float32Array(3 * n);
  if (mode === 'rgb' && data.colors) {
    for (let i = 0; i < 3 * n; ++i) out[i] = SRGB_TO_LINEAR[data.colors[i]];
    return out;
  }
  if (mode === 'normal' && data.normals) {
    for (let i = 0; i < 3 * n; ++i) out[i] = linear(data.normals[i] / 254 + 0.5);
    return out;
  }
  const labels = labelFieldOf(info, mode);
  if (labels) {
    const values = data.fields[labels.name];
    const cache = new Map(); // label -> linear colour: a few distinct values over many points
    for (let i = 0; i < n; ++i) {
      const v = Number.isFinite(values[i]) ? Math.max(-1, Math.round(values[i])) : -1;
      let rgb = cache.get(v);
      if (!rgb) {
        rgb = labelColor(v, [0, 0, 0]).map(linear);
        cache.set(v, rgb);
      }
      out.set(rgb, 3 * i);
    }
    return out;
  }
  const range = colorRange(info, mode, ranges);
  if (range) {
    const values = mode === 'height' ? null : data.fields[range.name];
    const span = range.max - range.min || 1;
    for (let i = 0; i < n; ++i) {
      const v = values ? values[i] : data.positions[3 * i + 2];
      mapColor(mapName, (v - range.min) / span, out, 3 * i);
      for (let c = 0; c < 3; ++c) out[3 * i + c] = linear(out[3 * i + c]);
    }
    return out;
  }
  const solid = info.kind === 'mesh' ? [0.7, 0.72, 0.75] : SOLID_POINT;
  for (let i = 0; i < n; ++i) out.set(solid, 3 * i);
  return out;
}
