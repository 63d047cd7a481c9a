// The pipeline as a graph on a canvas: one box per stage (class `stage`, data-tag, its state,
// a progress bar and a detail line), edges drawn as curves from an output port to an input
// port. Laid out by graph_layout.js; in the editor boxes can be dragged and ports connected.
import { layeredLayout, NODE_WIDTH, NODE_HEIGHT } from './graph_layout.js';

const SVG = 'http://www.w3.org/2000/svg';

export class GraphView {
  // options: {editable, onSelect(id), onConnect(fromId, toId)}
  constructor(container, options = {}) {
    this.container = container;
    this.options = options;
    this.nodes = []; // [{id, type, inputs, takesInput}]
    this.positions = new Map();
    this.boxes = new Map();
    this.container.replaceChildren();
    this.container.classList.add('graph');
    this.container.classList.toggle('editable', Boolean(options.editable));
    this.edges = document.createElementNS(SVG, 'svg');
    this.edges.classList.add('edges');
    this.container.append(this.edges);
  }

  // Replaces the graph; stages already placed keep their place unless `relayout`.
  setGraph(nodes, { relayout = false } = {}) {
    this.nodes = nodes.map((n) => ({ ...n, inputs: n.inputs || [] }));
    const fresh = layeredLayout(this.nodes);
    const known = this.nodes.every((n) => this.positions.has(n.id));
    for (const n of this.nodes) {
      if (relayout || !known || !this.positions.has(n.id)) {
        this.positions.set(n.id, { x: fresh.get(n.id).x, y: fresh.get(n.id).y });
      }
    }
    const ids = new Set(this.nodes.map((n) => n.id));
    for (const [id, box] of this.boxes) {
      if (!ids.has(id)) {
        box.remove();
        this.boxes.delete(id);
        this.positions.delete(id);
      }
    }
    for (const n of this.nodes) {
      if (!this.boxes.has(n.id)) this.boxes.set(n.id, this.makeBox(n));
      const box = this.boxes.get(n.id);
      box.querySelector('.tag').textContent = n.id;
      box.querySelector('.type').textContent = n.type;
      box.querySelector('.inputs').textContent = n.inputs.length ? `← ${n.inputs.join(', ')}` : '';
      box.querySelector('.port.in').hidden = n.takesInput === false;
    }
    this.draw();
  }

  layout() {
    this.setGraph(this.nodes, { relayout: true });
  }

  box(id) {
    return this.boxes.get(id);
  }

  // Where a stage dropped at client coordinates (x, y) goes on the canvas.
  canvasPoint(clientX, clientY) {
    const r = this.container.getBoundingClientRect();
    return {
      x: clientX - r.left + this.container.scrollLeft - NODE_WIDTH / 2,
      y: clientY - r.top + this.container.scrollTop - 12,
    };
  }

  place(id, point) {
    this.positions.set(id, { x: Math.max(0, point.x), y: Math.max(0, point.y) });
  }

  makeBox(n) {
    const box = document.createElement('div');
    box.className = 'stage';
    box.dataset.tag = n.id;
    box.innerHTML =
      '<div class="port in" title="input"></div><div class="tag"></div><div class="type"></div>' +
      '<div class="inputs"></div><div class="state"></div><div class="bar"><div></div></div>' +
      '<div class="detail"></div><div class="port out" title="output: drag to an input"></div>';
    box.addEventListener('click', (e) => {
      if (box.dataset.dragged === 'yes') return;
      e.stopPropagation();
      if (this.options.onSelect) this.options.onSelect(n.id);
    });
    if (this.options.editable) {
      box.addEventListener('mousedown', (e) => this.startDrag(e, n.id, box));
      box.querySelector('.port.out').addEventListener('mousedown', (e) => this.startWire(e, n.id));
    }
    this.container.append(box);
    return box;
  }

  // Moves a box by hand; a press without movement stays a click (selection).
  startDrag(e, id, box) {
    if (e.button !== 0 || e.target.classList.contains('port')) return;
    const origin = { ...this.positions.get(id) };
    const sx = e.clientX,
      sy = e.clientY;
    box.dataset.dragged = 'no';
    const move = (m) => {
      const dx = m.clientX - sx,
        dy = m.clientY - sy;
      if (Math.abs(dx) + Math.abs(dy) > 3) box.dataset.dragged = 'yes';
      this.place(id, { x: origin.x + dx, y: origin.y + dy });
      this.draw();
    };
    const up = () => {
      document.removeEventListener('mousemove', move);
      document.removeEventListener('mouseup', up);
      // The click that ends a drag must not select.
      setTimeout(() => (box.dataset.dragged = 'no'), 0);
    };
    document.addEventListener('mousemove', move);
    document.addEventListener('mouseup', up);
  }

  // Drags a wire from an output port; released over another stage's input port, connects.
  startWire(e, fromId) {
    e.preventDefault();
    e.stopPropagation();
    const wire = document.createElementNS(SVG, 'path');
    wire.classList.add('wire');
    this.edges.append(wire);
    const from = this.portPoint(fromId, 'out');
    const move = (m) => {
      const r = this.container.getBoundingClientRect();
      const to = {
        x: m.clientX - r.left + this.container.scrollLeft,
        y: m.clientY - r.top + this.container.scrollTop,
      };
      wire.setAttribute('d', curve(from, to));
    };
    const up = (u) => {
      document.removeEventListener('mousemove', move);
      document.removeEventListener('mouseup', up);
      wire.remove();
      const target = document.elementFromPoint(u.clientX, u.clientY);
      const box = target && target.closest('.stage');
      if (box && box.dataset.tag !== fromId && this.options.onConnect) {
        this.options.onConnect(fromId, box.dataset.tag);
      }
    };
    document.addEventListener('mousemove', move);
    document.addEventListener('mouseup', up);
  }

  portPoint(id, side) {
    const p = this.positions.get(id);
    return { x: p.x + (side === 'out' ? NODE_WIDTH : 0), y: p.y + NODE_HEIGHT / 2 };
  }

  draw() {
    let width = 0,
      height = 0;
    for (const n of this.nodes) {
      const p = this.positions.get(n.id);
      const box = this.boxes.get(n.id);
      box.style.left = `${p.x}px`;
      box.style.top = `${p.y}px`;
      width = Math.max(width, p.x + NODE_WIDTH + 20);
      height = Math.max(height, p.y + NODE_HEIGHT + 20);
    }
    this.edges.setAttribute('width', width);
    this.edges.setAttribute('height', height);
    for (const old of this.edges.querySelectorAll('path.edge')) old.remove();
    for (const n of this.nodes) {
      for (const input of n.inputs) {
        if (!this.positions.has(input)) continue;
        const path = document.createElementNS(SVG, 'path');
        path.classList.add('edge');
        path.dataset.from = input;
        path.dataset.to = n.id;
        path.setAttribute('d', curve(this.portPoint(input, 'out'), this.portPoint(n.id, 'in')));
        this.edges.append(path);
      }
    }
  }
}

function curve(a, b) {
  const dx = Math.max(30, Math.abs(b.x - a.x) / 2);
  return `M${a.x},${a.y} C${a.x + dx},${a.y} ${b.x - dx},${b.y} ${b.x},${b.y}`;
}
