// A cloud streamed as LOD octree nodes (Potree's scheme): the root first, then, while the
// point budget allows, the children of the visible nodes whose point spacing covers the most
// pixels on screen.
import * as THREE from 'three';
import { decodePoints } from './decode.js';
import {
  Layer,
  bboxOf,
  fetchBinary,
  fetchJson,
  makeNormalLines,
  makePoints,
  recolor,
} from './layers.js';

const MAX_REQUESTS = 4; // nodes fetched at the same time
const MIN_SPACING_PX = 1.0; // refine while a node's point spacing covers more pixels than this
const NORMAL_LINES_PER_NODE = 1000; // decimated per node: a refined view shows more, never a flood

export class LodLayer extends Layer {
  constructor(id, info, pointBudget) {
    super(id, info);
    this.pointBudget = pointBudget;
    this.nodes = [];
    this.inFlight = 0;
    this.loadedPoints = 0;
    this.settings = null;
    this.onChange = () => {};
  }

  async load(settings) {
    this.settings = settings;
    const hierarchy = await fetchJson(`/api/layers/${this.id}/lod.json`);
    this.nodes = hierarchy.nodes.map((n, id) => ({
      id,
      ...n,
      state: 'idle',
      object: null,
      box: new THREE.Box3(
        new THREE.Vector3(...n.min),
        new THREE.Vector3(n.min[0] + n.size, n.min[1] + n.size, n.min[2] + n.size),
      ),
    }));
    await this.loadNode(this.nodes[0]);
  }

  async loadNode(node) {
    node.state = 'loading';
    this.inFlight++;
    try {
      const buffer = await fetchBinary(`/api/layers/${this.id}/lod/${node.id}.bin`);
      const data = decodePoints(
        buffer,
        this.info.fields.map((f) => f.name),
      );
      node.object = makePoints(data, this.info, this.settings);
      node.object.userData.node = node.id;
      node.object.visible = false;
      this.showNormals(node);
      node.state = 'loaded';
      this.loadedPoints += data.count;
      this.group.add(node.object);
    } catch (e) {
      node.state = 'failed';
      console.error(e);
    } finally {
      this.inFlight--;
      this.onChange();
    }
  }

  // Chooses the nodes to show for this camera, starts loading missing ones and frees the ones
  // not needed when far over budget. Returns true while more work is pending.
  update(camera, viewportHeight) {
    if (!this.nodes.length || !this.visible) return false;
    const frustum = new THREE.Frustum().setFromProjectionMatrix(
      new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse),
    );
    const pixelsPerRadian =
      viewportHeight / (2 * Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2));
    const wanted = new Set();
    const queue = [{ node: this.nodes[0], priority: Infinity }];
    let points = 0;
    const center = new THREE.Vector3();
    while (queue.length) {
      queue.sort((a, b) => b.priority - a.priority);
      const { node } = queue.shift();
      if (!frustum.intersectsBox(node.box)) continue;
      if (points + node.points > this.pointBudget && wanted.size > 0) break;
      points += node.points;
      wanted.add(node);
      if (node.state === 'idle' && this.inFlight < MAX_REQUESTS) this.loadNode(node);
      if (node.state !== 'loaded') continue;
      for (const childId of node.children) {
        const child = this.nodes[childId];
        child.box.getCenter(center);
        const distance = Math.max(camera.position.distanceTo(center) - child.size * 0.87, 1e-6);
        const spacingPx = (node.spacing / distance) * pixelsPerRadian;
        if (spacingPx > MIN_SPACING_PX) queue.push({ node: child, priority: spacingPx });
      }
    }
    let shown = 0;
    for (const node of this.nodes) {
      if (!node.object) continue;
      node.object.visible = wanted.has(node);
      if (node.object.visible) shown += node.points;
      if (!node.object.visible && this.loadedPoints > 1.5 * this.pointBudget) this.unload(node);
    }
    this.shown = shown;
    return this.inFlight > 0;
  }

  // Normal lines of a loaded node, children of its points so they follow its visibility.
  showNormals(node) {
    const data = node.object.userData.data;
    const wanted = Boolean(this.settings && this.settings.showNormals && data.normals);
    if (wanted && !node.normalLines) {
      const length = bboxOf(this.info).getSize(new THREE.Vector3()).length() * 0.01;
      node.normalLines = makeNormalLines(data, length, NORMAL_LINES_PER_NODE);
      node.object.add(node.normalLines);
    }
    if (node.normalLines) node.normalLines.visible = wanted;
  }

  unload(node) {
    this.group.remove(node.object);
    if (node.normalLines) {
      node.normalLines.geometry.dispose();
      node.normalLines.material.dispose();
      node.normalLines = null;
    }
    node.object.geometry.dispose();
    node.object.material.dispose();
    this.loadedPoints -= node.points;
    node.object = null;
    node.state = 'idle';
  }

  pointSets() {
    if (!this.visible) return [];
    return this.nodes.filter((n) => n.object && n.object.visible).map((n) => n.object);
  }

  shownPoints() {
    return this.shown || 0;
  }
  loadedNodes() {
    return this.nodes.filter((n) => n.state === 'loaded').length;
  }

  apply(settings) {
    this.settings = settings;
    for (const node of this.nodes) {
      if (!node.object) continue;
      node.object.material.size = settings.pointSize;
      recolor(node.object, node.object.userData.data, this.info, settings);
      this.showNormals(node);
    }
    this.box.visible = settings.showBBox;
    this.group.visible = this.visible;
  }
}
