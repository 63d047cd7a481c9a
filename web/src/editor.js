// The pipeline editor (`cloudforge serve --root WS`): a palette of stages dragged onto the
// canvas, ports wired together, a form per stage checked by the server's validation, pipelines
// opened from and saved to the workspace, and runs whose monitor takes over the same canvas.
import { fetchJson } from './layers.js';
import { GraphView } from './graph_view.js';
import { Monitor } from './monitor.js';
import { RunEvent } from './run_events.js';
import { buildPalette } from './stage_palette.js';
import { renderForm, showFieldProblems } from './param_form.js';
import { toPipeline, fromPipeline } from './pipeline_json.js';

const $ = (id) => document.getElementById(id);

export class Editor {
  constructor(viewer, panel, errors) {
    this.viewer = viewer;
    this.panel = panel;
    this.errors = errors;
    // The token `serve` printed in the page's URL: every save and run sends it back.
    this.token = new URLSearchParams(location.search).get('token') || '';
    this.nodes = [];
    this.problems = [];
    this.selected = null;
    this.monitor = null;
    this.checks = 0; // validations answered (the tests wait on it)
  }

  async start() {
    for (const id of ['workbench', 'palette', 'editor-tools']) $(id).hidden = false;
    const stages = await fetchJson('/api/stages');
    this.defs = new Map(stages.map((s) => [s.name, s]));
    buildPalette($('palette-list'), $('palette-search'), stages);
    this.graph = new GraphView($('stage-graph'), {
      editable: true,
      onSelect: (tag) => this.select(tag),
      onConnect: (from, to) => this.connect(from, to),
    });
    const canvas = $('stage-graph');
    canvas.addEventListener('dragover', (e) => e.preventDefault());
    canvas.addEventListener('drop', (e) => {
      e.preventDefault();
      const type = e.dataTransfer.getData('application/x-cloudforge-stage');
      if (type) this.add(type, this.graph.canvasPoint(e.clientX, e.clientY));
    });
    $('new-pipeline').addEventListener('click', () => this.load([]));
    $('save-pipeline').addEventListener('click', () => this.save());
    $('run-pipeline').addEventListener('click', () => this.run());
    $('auto-layout').addEventListener('click', () => this.graph.layout());
    $('pipeline-list').addEventListener(
      'change',
      (e) => e.target.value && this.open(e.target.value),
    );
    $('reopen-run').addEventListener('click', () => this.reopen($('run-list').value));
    await this.refreshLists();
  }

  say(text, isError = false) {
    $('editor-message').textContent = text;
    $('editor-message').className = isError ? 'failure' : '';
    if (isError) this.errors.push(text);
  }

  node(tag) {
    return this.nodes.find((n) => n.tag === tag);
  }

  // The graph after a change of the model; problems are checked again.
  changed() {
    this.graph.setGraph(
      this.nodes.map((n) => ({
        id: n.tag,
        type: n.type,
        inputs: n.inputs,
        takesInput: this.defs.get(n.type).inputs.length > 0,
      })),
    );
    for (const n of this.nodes) this.graph.box(n.tag).dataset.type = n.type;
    return this.validate();
  }

  add(type, point) {
    const base = type.split('.').pop();
    let tag = base;
    for (let i = 2; this.node(tag); ++i) tag = `${base}${i}`;
    this.nodes.push({ tag, type, inputs: [], params: {} });
    this.graph.place(tag, point);
    this.changed();
    this.select(tag);
  }

  connect(from, to) {
    const node = this.node(to);
    const ports = this.defs.get(node.type).inputs;
    if (!ports.length) return this.say(`${to} takes no input`, true);
    if (node.inputs.includes(from)) return;
    if (ports[ports.length - 1].variadic || node.inputs.length < ports.length) {
      node.inputs.push(from);
    } else {
      node.inputs[node.inputs.length - 1] = from; // a full single port is rewired
    }
    this.changed();
  }

  select(tag) {
    const node = this.node(tag);
    if (this.monitor) this.monitor.select(tag);
    if (!node) return;
    this.selected = tag;
    renderForm($('stage-form'), node, this.defs.get(node.type), {
      change: (param, value) => {
        if (value === undefined) delete node.params[param];
        else node.params[param] = value;
        this.validate();
      },
      rename: (name) => this.rename(node, name),
      disconnect: (input) => {
        node.inputs = node.inputs.filter((i) => i !== input);
        this.changed();
        this.select(node.tag);
      },
      remove: () => this.remove(node.tag),
    });
    this.showProblems();
  }

  remove(tag) {
    this.nodes = this.nodes.filter((n) => n.tag !== tag);
    for (const n of this.nodes) n.inputs = n.inputs.filter((i) => i !== tag);
    this.selected = null;
    $('stage-form').hidden = true;
    this.changed();
  }

  rename(node, name) {
    if (!name || this.node(name)) return this.say(`tag '${name}' is empty or taken`, true);
    const old = node.tag;
    for (const n of this.nodes) n.inputs = n.inputs.map((i) => (i === old ? name : i));
    node.tag = name;
    this.graph.positions.set(name, this.graph.positions.get(old));
    this.changed();
    this.select(name);
  }

  pipeline() {
    return toPipeline(this.nodes, this.defs);
  }

  // The server's validation (the library `cloudforge validate` runs), shown at the stages and
  // at the selected stage's fields.
  async validate() {
    const { pipeline, order } = this.pipeline();
    const seq = (this.seq = (this.seq || 0) + 1);
    const path = encodeURIComponent($('pipeline-path').value);
    const report = await fetchJson(`/api/validate?path=${path}`, {
      method: 'POST',
      body: JSON.stringify({ pipeline }),
    });
    if (seq !== this.seq) return report; // a later edit's answer will come
    this.problems = report.problems.map((p) => ({
      ...p,
      tag: p.stage_index === null ? '' : order[p.stage_index],
    }));
    this.showProblems();
    document.body.dataset.validation = report.ok ? 'ok' : 'problems';
    document.body.dataset.checks = String(++this.checks);
    return report;
  }

  showProblems() {
    for (const n of this.nodes) {
      const box = this.graph.box(n.tag);
      if (box)
        box.classList.toggle(
          'invalid',
          this.problems.some((p) => p.tag === n.tag),
        );
    }
    $('problems').replaceChildren(
      ...this.problems.map((p) => {
        const li = document.createElement('li');
        li.textContent = p.text || p.message;
        return li;
      }),
    );
    if (this.selected && $('stage-form').dataset.tag === this.selected) {
      showFieldProblems(
        $('stage-form'),
        this.problems.filter((p) => p.tag === this.selected),
      );
    }
  }

  load(nodes) {
    this.nodes = nodes;
    this.selected = null;
    $('stage-form').hidden = true;
    this.graph.positions.clear();
    return this.changed();
  }

  async open(path) {
    try {
      const file = await fetchJson(`/api/pipeline?path=${encodeURIComponent(path)}`);
      $('pipeline-path').value = path;
      await this.load(fromPipeline(file.pipeline, file.check.stages, this.defs));
      this.say(`opened ${path}`);
    } catch (e) {
      this.say(`${path}: ${e.message}`, true);
    }
  }

  async post(url, body) {
    const res = await fetch(url, {
      method: 'POST',
      headers: { 'X-Cloudforge-Token': this.token },
      body: JSON.stringify(body),
    });
    const answer = await res.json().catch(() => ({ error: res.statusText }));
    if (!res.ok) {
      const details = answer.check ? answer.check.problems.map((p) => p.text).join('; ') : '';
      throw new Error(`${answer.error}${details ? ': ' + details : ''}`);
    }
    return answer;
  }

  async save() {
    const path = $('pipeline-path').value;
    try {
      await this.post(`/api/pipeline?path=${encodeURIComponent(path)}`, {
        pipeline: this.pipeline().pipeline,
      });
      this.say(`saved ${path}`);
      document.body.dataset.saved = path;
      await this.refreshLists();
      return true;
    } catch (e) {
      this.say(`save: ${e.message}`, true);
      return false;
    }
  }

  async run() {
    if (!(await this.save())) return;
    try {
      const { run } = await this.post('/api/run', { path: $('pipeline-path').value });
      this.watch(run);
    } catch (e) {
      this.say(`run: ${e.message}`, true);
    }
  }

  // The monitor takes over the canvas for run `id`.
  watch(id) {
    if (this.monitor) this.monitor.stop();
    const monitor = new Monitor(this.viewer, this.panel, this.graph);
    const handle = monitor.handle.bind(monitor);
    monitor.handle = (e) => {
      handle(e);
      if (e.event === RunEvent.PIPELINE_FINISHED) this.refreshLists();
    };
    this.monitor = monitor;
    document.body.dataset.run = id;
    monitor.start(`/api/events?run=${encodeURIComponent(id)}`);
  }

  async reopen(id) {
    if (!id) return;
    const run = this.runs.find((r) => r.id === id);
    if (run && run.pipeline) await this.open(run.pipeline);
    this.watch(id);
  }

  async refreshLists() {
    const { pipelines } = await fetchJson('/api/pipelines');
    const fill = (select, items) => {
      select.replaceChildren(new Option('—', ''));
      for (const [value, text] of items) select.append(new Option(text, value));
    };
    fill(
      $('pipeline-list'),
      pipelines.map((p) => [p, p]),
    );
    this.runs = (await fetchJson('/api/runs')).runs;
    fill(
      $('run-list'),
      this.runs.map((r) => [r.id, `${r.id} ${r.pipeline || ''} ${r.status}`]),
    );
  }
}
