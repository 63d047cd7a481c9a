// The categorical palette of label fields (cluster_id, segment_id, classification, ...): one
// fixed colour per value, a pure function of the value, so a label looks the same in every
// layer, every mode switch and every reload.

// sRGB 0..255; picked to stay apart from each other, from the noise grey and from the dark
// background (no near-black, no grey).
const BASE = [
  [66, 135, 245], // blue
  [245, 130, 48], // orange
  [60, 180, 75], // green
  [230, 50, 70], // red
  [170, 100, 230], // violet
  [255, 215, 40], // yellow
  [70, 220, 230], // cyan
  [240, 90, 200], // magenta
  [160, 110, 60], // brown
  [180, 230, 80], // lime
  [0, 150, 140], // teal
  [255, 170, 190], // pink
];

// Negative labels (-1: noise, unlabelled) and non-finite values: neutral, recedes on the dark
// background, and no palette colour is near it.
export const NOISE_GREY = [0.5, 0.5, 0.5];

// Past the base: hues stepped by the golden ratio (each new hue lands in the widest gap left,
// so neighbours differ by ~138 degrees), saturation and lightness cycling so that labels whose
// hues come close again still differ.
const GOLDEN = 0.618033988749895;
const SATURATION = [0.8, 0.6, 0.95];
const LIGHTNESS = [0.55, 0.68, 0.45];

function hslToRgb(h, s, l, out, offset) {
  const a = s * Math.min(l, 1 - l);
  for (let c = 0; c < 3; ++c) {
    const k = ((((c === 0 ? 0 : c === 1 ? 8 : 4) + h * 12) % 12) + 12) % 12;
    out[offset + c] = l - a * Math.max(-1, Math.min(k - 3, 9 - k, 1));
  }
}

// Writes the sRGB colour (0..1) of `label` into out[offset..offset+2]; values are rounded to the
// nearest integer (labels arrive as float32).
export function labelColor(label, out, offset = 0) {
  if (!Number.isFinite(label) || label < 0) {
    out[offset] = NOISE_GREY[0];
    out[offset + 1] = NOISE_GREY[1];
    out[offset + 2] = NOISE_GREY[2];
    return out;
  }
  const v = Math.round(label);
  if (v < BASE.length) {
    for (let c = 0; c < 3; ++c) out[offset + c] = BASE[v][c] / 255;
    return out;
  }
  const k = v - BASE.length;
  const hue = (0.05 + k * GOLDEN) % 1;
  hslToRgb(hue, SATURATION[k % 3], LIGHTNESS[Math.floor(k / 3) % 3], out, offset);
  return out;
}

// The CSS colour of a label (legend swatches).
export function labelCss(label) {
  const rgb = labelColor(label, [0, 0, 0]);
  return `rgb(${rgb.map((v) => Math.round(v * 255)).join(',')})`;
}
