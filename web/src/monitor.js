// The live monitor: the pipeline as a graph of stages (graph_view.js, the editor's component)
// whose states follow the run's events (server-sent events), and each stage's preview shown in
// the viewer.
import { fetchJson } from './layers.js';
import { GraphView } from './graph_view.js';
import { formatNumber } from './colormap.js';
import { RunEvent } from './run_events.js';

const $ = (id) => document.getElementById(id);

function describe(summary) {
  if (!summary) return '';
  if (summary.type === 'mesh')
    return `${summary.vertices} vertices, ${summary.triangles} triangles`;
  return `${summary.points} points`;
}

export class Monitor {
  // `graph`: the editor's canvas when a run takes it over; else the page's own.
  constructor(viewer, panel, graph = null) {
    this.viewer = viewer;
    this.panel = panel;
    this.graph = graph || new GraphView($('stage-graph'), { onSelect: (tag) => this.select(tag) });
    this.stages = new Map();
    this.pinned = null; // a stage the user clicked: its preview stays shown
    this.shown = null; // {tag, layer}
    this.previewChain = Promise.resolve();
    this.fitted = false;
    this.finished = false;
  }

  start(url = '/api/events') {
    $('monitor').hidden = false;
    $('workbench').hidden = false;
    const source = new EventSource(url);
    this.source = source;
    source.onmessage = (m) => this.handle(JSON.parse(m.data));
    source.addEventListener('end', () => source.close()); // a finished run is not replayed
  }

  stop() {
    if (this.source) this.source.close();
  }

  // A click on a stage: its preview stays shown.
  select(tag) {
    const stage = this.stages.get(tag);
    if (!stage) return;
    this.pinned = stage;
    this.showPreview(stage);
  }

  handle(e) {
    const stage = this.stages.get(e.stage);
    switch (e.event) {
      case RunEvent.PIPELINE_STARTED:
        this.build(e.stages);
        break;
      case RunEvent.STAGE_STARTED:
        if (stage) this.setState(stage, 'running');
        break;
      case RunEvent.PROGRESS:
        if (stage) stage.bar.style.width = `${Math.round(100 * e.fraction)}%`;
        break;
      case RunEvent.STAGE_FINISHED:
        if (!stage) break;
        this.setState(stage, e.status);
        stage.bar.style.width = '100%';
        stage.detail.textContent =
          `${e.wall_s < 10 ? e.wall_s.toFixed(3) : e.wall_s.toFixed(1)} s · ` +
          `${Math.round(e.peak_rss_mb)} MB · ${describe(e.summary)}`;
        if (e.preview_layer !== undefined) {
          stage.previewLayer = e.preview_layer;
          if (!this.pinned) this.showPreview(stage);
        }
        break;
      case RunEvent.ERROR:
        if (stage) {
          this.setState(stage, 'failed');
          stage.detail.textContent = e.message;
        }
        break;
      case RunEvent.STAGE_CANCELLED:
        if (stage) this.setState(stage, 'cancelled');
        break;
      case RunEvent.PIPELINE_FINISHED:
        this.finished = true;
        $('run-status').textContent =
          `${e.status} (${formatNumber(e.wall_s)} s)${e.error ? ': ' + e.error : ''}`;
        $('run-status').dataset.status = e.status;
        break;
      default:
        break;
    }
  }

  // The run's stages as the DAG, every one waiting.
  build(stages) {
    this.graph.setGraph(stages.map((s) => ({ id: s.tag, type: s.type, inputs: s.inputs })));
    this.stages.clear();
    $('run-status').textContent = 'running';
    $('run-status').dataset.status = 'running';
    for (const s of stages) {
      const box = this.graph.box(s.tag);
      const stage = {
        tag: s.tag,
        box,
        bar: box.querySelector('.bar div'),
        detail: box.querySelector('.detail'),
        stateText: box.querySelector('.state'),
        history: [],
        previewLayer: undefined,
      };
      stage.bar.style.width = '0%';
      stage.detail.textContent = '';
      this.stages.set(s.tag, stage);
      this.setState(stage, 'waiting');
    }
  }

  setState(stage, state) {
    stage.box.dataset.state = state;
    stage.stateText.textContent = state;
    if (stage.history[stage.history.length - 1] !== state) stage.history.push(state);
    stage.box.dataset.history = stage.history.join(' ');
  }

  // Replaces the shown preview by this stage's (previews load one after another).
  showPreview(stage) {
    for (const s of this.stages.values()) s.box.classList.toggle('selected', s === stage);
    if (stage.previewLayer === undefined) return this.previewChain;
    this.previewChain = this.previewChain
      .then(async () => {
        // A preview queued automatically must not replace the one the user picked since.
        if (this.pinned && this.pinned !== stage) return;
        if (this.shown && this.shown.tag === stage.tag) return;
        const info = await fetchJson(`/api/layers/${stage.previewLayer}/info`);
        if (this.pinned && this.pinned !== stage) return; // picked while the info loaded
        // While the next preview loads, none is shown: the page must not name the old one.
        delete document.body.dataset.preview;
        if (this.shown) this.viewer.removeLayer(this.shown.layer);
        this.shown = null;
        const layer = await this.viewer.addLayer(
          stage.previewLayer,
          { ...info, name: `${stage.tag} (preview)` },
          this.panel.pointBudget,
        );
        this.shown = { tag: stage.tag, layer };
        if (!this.fitted) {
          this.viewer.fitToView();
          this.fitted = true;
        }
        this.panel.refresh();
        document.body.dataset.preview = stage.tag;
      })
      .catch((err) => {
        stage.detail.textContent = `preview: ${err.message}`;
      });
    return this.previewChain;
  }
}
