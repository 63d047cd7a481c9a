// The editor's graph to and from the pipeline JSON `cloudforge run` takes: stages written in
// an order where every input comes first, each with its tag, its inputs and the parameters set;
// a hand-written pipeline read with the server's resolved stages (tags, inputs), or, when it
// does not validate, by the same rules as the parser (implicit chaining, inputs as a string or
// a list, file names typed by extension).
const RESERVED = new Set(['type', 'tag', 'inputs']);

// nodes: [{tag, type, inputs, params}]; defs: Map type -> declaration.
export function toPipeline(nodes, defs) {
  const byTag = new Map(nodes.map((n) => [n.tag, n]));
  const done = new Set();
  const order = [];
  const visit = (n, path = new Set()) => {
    if (done.has(n.tag) || path.has(n.tag)) return;
    path.add(n.tag);
    for (const i of n.inputs) if (byTag.has(i)) visit(byTag.get(i), path);
    done.add(n.tag);
    order.push(n);
  };
  for (const n of nodes) visit(n);
  const stages = order.map((n) => {
    const def = defs.get(n.type);
    const stage = { type: n.type, tag: n.tag };
    if (def && def.inputs.length) stage.inputs = [...n.inputs];
    for (const [k, v] of Object.entries(n.params)) if (v !== undefined) stage[k] = v;
    return stage;
  });
  return { pipeline: stages, order: order.map((n) => n.tag) };
}

function byExtension(file, kind, defs) {
  const ext = file.slice(file.lastIndexOf('.') + 1).toLowerCase();
  for (const d of defs.values()) if (d.kind === kind && d.extensions.includes(ext)) return d.name;
  return `${kind}s.auto`;
}

// `json`: the file's content; `resolved`: the server's stages [{tag, type, inputs}] or null.
export function fromPipeline(json, resolved, defs) {
  const raw = Array.isArray(json) ? json : (json && json.pipeline) || [];
  const nodes = [];
  const used = new Set();
  let filterSeen = false;
  raw.forEach((s, i) => {
    const object = typeof s === 'string' ? { filename: s } : { ...s };
    let type = object.type;
    if (!type && typeof s === 'string') {
      const writer = filterSeen || (i === raw.length - 1 && raw.length > 1);
      type = byExtension(s, writer ? 'writer' : 'reader', defs);
    }
    const def = defs.get(type);
    if (def && def.kind !== 'reader') filterSeen = true;
    const params = {};
    for (const [k, v] of Object.entries(object)) if (!RESERVED.has(k)) params[k] = v;
    let tag = object.tag || type;
    for (let n = 2; used.has(tag); ++n) tag = `${object.tag || type}#${n}`;
    used.add(tag);
    let inputs = object.inputs === undefined ? null : [].concat(object.inputs);
    if (inputs === null) {
      inputs = [];
      if (def && def.inputs.length && i > 0) {
        // The previous stage, or every reader in the run of readers just before this one.
        let j = i - 1;
        const readers = [];
        while (j >= 0 && defs.get(nodes[j].type) && defs.get(nodes[j].type).kind === 'reader')
          readers.unshift(nodes[j--].tag);
        inputs = readers.length ? readers : [nodes[i - 1].tag];
      }
    }
    nodes.push({ tag, type, inputs, params });
  });
  if (resolved && resolved.length === nodes.length) {
    resolved.forEach((r, i) =>
      Object.assign(nodes[i], { tag: r.tag, type: r.type, inputs: r.inputs }),
    );
  }
  return withWritableTags(nodes);
}

// A stage without a tag is named after its type by the parser (writers.ply, filters.voxel#2),
// which a pipeline may not spell (the dot separates --set TAG.PARAM): such stages get a tag
// from the type's last part, and the inputs naming them follow.
function withWritableTags(nodes) {
  const taken = new Set(nodes.map((n) => n.tag));
  const renamed = new Map();
  for (const n of nodes) {
    if (!/[.#]/.test(n.tag)) continue;
    const base = n.type.split('.').pop();
    let tag = base;
    for (let i = 2; taken.has(tag); ++i) tag = `${base}${i}`;
    taken.add(tag);
    renamed.set(n.tag, tag);
    n.tag = tag;
  }
  for (const n of nodes) n.inputs = n.inputs.map((i) => renamed.get(i) || i);
  return nodes;
}
