// Colour maps for scalar fields and the legend that explains them.
// Each map is a few control points interpolated linearly (enough for a legend-readable ramp).
const MAPS = {
  turbo: [
    [48, 18, 59],
    [70, 131, 249],
    [27, 207, 212],
    [98, 252, 108],
    [210, 233, 53],
    [254, 155, 45],
    [218, 57, 7],
    [122, 4, 3],
  ],
  viridis: [
    [68, 1, 84],
    [59, 82, 139],
    [33, 145, 140],
    [94, 201, 98],
    [253, 231, 37],
  ],
  gray: [
    [20, 20, 20],
    [235, 235, 235],
  ],
};

// Writes the colour of t in [0, 1] into out[offset..offset+2] as 0..1 floats.
export function mapColor(name, t, out, offset) {
  const stops = MAPS[name] || MAPS.turbo;
  if (!Number.isFinite(t)) {
    out[offset] = out[offset + 1] = out[offset + 2] = 0.35;
    return;
  }
  const x = Math.min(1, Math.max(0, t)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x));
  const f = x - i;
  for (let c = 0; c < 3; ++c) out[offset + c] = (stops[i][c] * (1 - f) + stops[i + 1][c] * f) / 255;
}

export function drawLegend(canvas, name) {
  const ctx = canvas.getContext('2d');
  const rgb = [0, 0, 0];
  for (let x = 0; x < canvas.width; ++x) {
    mapColor(name, x / (canvas.width - 1), rgb, 0);
    ctx.fillStyle = `rgb(${rgb[0] * 255},${rgb[1] * 255},${rgb[2] * 255})`;
    ctx.fillRect(x, 0, 1, canvas.height);
  }
}

export function formatNumber(v) {
  if (!Number.isFinite(v)) return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(3);
  return Number(v.toPrecision(6)).toString();
}
