// Layered left-to-right layout of a pipeline DAG, shared by the editor and the run monitor:
// each stage one layer right of its deepest input, stages in a layer ordered by the mean row
// of their inputs (one barycentre sweep), so fan-outs and diamonds stay readable.
export const NODE_WIDTH = 150;
export const NODE_HEIGHT = 92;
const GAP_X = 48;
const GAP_Y = 18;
const MARGIN = 12;

// nodes: [{id, inputs: [ids]}] in declaration order; returns Map id -> {x, y, layer, row}.
// Inputs naming no node are ignored; a cycle is broken where it is first met.
export function layeredLayout(nodes) {
  const byId = new Map(nodes.map((n) => [n.id, n]));
  const layer = new Map();
  const visiting = new Set();
  const layerOf = (n) => {
    if (layer.has(n.id)) return layer.get(n.id);
    if (visiting.has(n.id)) return 0;
    visiting.add(n.id);
    let l = 0;
    for (const input of n.inputs || []) {
      const from = byId.get(input);
      if (from) l = Math.max(l, layerOf(from) + 1);
    }
    visiting.delete(n.id);
    layer.set(n.id, l);
    return l;
  };
  const layers = [];
  for (const n of nodes) (layers[layerOf(n)] ||= []).push(n);
  const row = new Map();
  const out = new Map();
  layers.forEach((members = [], l) => {
    const mean = (n) => {
      const rows = (n.inputs || []).filter((i) => row.has(i)).map((i) => row.get(i));
      return rows.length ? rows.reduce((a, b) => a + b, 0) / rows.length : -1;
    };
    const sorted = members
      .map((n, index) => ({ n, key: mean(n), index }))
      .sort((a, b) => a.key - b.key || a.index - b.index);
    sorted.forEach(({ n }, r) => {
      row.set(n.id, r);
      out.set(n.id, {
        x: MARGIN + l * (NODE_WIDTH + GAP_X),
        y: MARGIN + r * (NODE_HEIGHT + GAP_Y),
        layer: l,
        row: r,
      });
    });
  });
  return out;
}
