// The 3D view: renderer, camera and controls, layers, picking, measuring and screenshots.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { WalkControls } from './walk.js';
import { Layer, bboxOf } from './layers.js';
import { LodLayer } from './lod.js';
import { sharedRanges } from './colors.js';

const BACKGROUND = 0x1b1d22;
const PICK_RADIUS_PX = 8;

export class Viewer {
  constructor(container, settings) {
    this.container = container;
    this.settings = settings;
    this.layers = [];
    this.renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.renderer.setClearColor(BACKGROUND);
    this.renderer.domElement.className = 'gl';
    container.prepend(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.01, 1000);
    this.camera.up.set(0, 0, 1); // scans and scenes are z-up
    this.scene.add(this.camera);
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.6));
    const headlight = new THREE.DirectionalLight(0xffffff, 1.6);
    headlight.position.set(0.3, 0.5, 1);
    this.camera.add(headlight);
    this.axes = new THREE.AxesHelper(1);
    this.scene.add(this.axes);
    this.measureGroup = new THREE.Group();
    this.scene.add(this.measureGroup);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    this.walk = new WalkControls(this.camera, this.renderer.domElement, () => this.requestRender());
    this.renderPending = false;
    this.frames = 0;
    this.onFrame = () => {};
    this.onLayerChange = () => {}; // a layer's shown geometry changed (a mesh's coarse -> full)
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth),
      h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.renderPending) return;
    this.renderPending = true;
    requestAnimationFrame(() => this.render());
  }

  render() {
    this.renderPending = false;
    this.camera.updateMatrixWorld();
    let busy = false;
    const height = this.renderer.domElement.height;
    for (const layer of this.layers) busy = layer.update(this.camera, height) || busy;
    this.renderer.render(this.scene, this.camera);
    this.frames++;
    this.onFrame();
    if (busy) setTimeout(() => this.requestRender(), 50);
  }

  // Adds a layer for the server's layer `id`; resolves once its first geometry is shown. A layer
  // that fails to load is removed again (and the error rethrown).
  async addLayer(id, info, pointBudget) {
    const layer = info.lod ? new LodLayer(id, info, pointBudget) : new Layer(id, info);
    layer.onChange = () => this.requestRender();
    layer.onLevelChange = () => {
      this.requestRender();
      this.onLayerChange(layer);
    };
    this.layers.push(layer);
    this.scene.add(layer.group);
    this.updateRanges(); // its info is known: colour it with the union from the start
    try {
      await layer.load(this.settings);
    } catch (e) {
      this.removeLayer(layer);
      throw e;
    }
    this.applySettings(); // the union may have grown: recolours the others if so
    return layer;
  }

  removeLayer(layer) {
    this.scene.remove(layer.group);
    layer.dispose();
    this.layers = this.layers.filter((l) => l !== layer);
    this.applySettings();
  }

  // settings.ranges: the colour ranges shared by the visible layers (height, same-named fields).
  updateRanges() {
    this.settings.ranges = sharedRanges(this.layers, this.settings.colorMode);
  }

  // After any setting or visibility change; layers recolour only when their colour key changed.
  applySettings() {
    this.updateRanges();
    for (const layer of this.layers) layer.apply(this.settings);
    this.axes.visible = this.settings.showAxes;
    this.requestRender();
  }

  sceneBox() {
    const box = new THREE.Box3();
    for (const layer of this.layers) if (layer.visible) box.union(bboxOf(layer.info));
    return box;
  }

  fitToView() {
    const box = this.sceneBox();
    if (box.isEmpty()) return;
    const center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
    const distance = radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov) / 2);
    this.camera.near = distance / 1000;
    this.camera.far = distance * 100;
    this.camera.updateProjectionMatrix();
    this.camera.position
      .copy(center)
      .add(new THREE.Vector3(0.6, -1.0, 0.7).normalize().multiplyScalar(distance));
    this.camera.up.set(0, 0, 1);
    this.controls.target.copy(center);
    this.controls.update();
    this.axes.position.copy(box.min);
    this.axes.scale.setScalar(radius * 0.5);
    this.requestRender();
  }

  setWalk(on) {
    if (on) {
      this.controls.enabled = false;
      this.walk.enable(Math.max(0.2, this.sceneBox().getSize(new THREE.Vector3()).length() * 0.15));
    } else {
      this.walk.disable();
      this.controls.enabled = true;
      const dir = new THREE.Vector3();
      this.camera.getWorldDirection(dir);
      this.controls.target
        .copy(this.camera.position)
        .addScaledVector(dir, this.controls.target.distanceTo(this.camera.position) || 1);
      this.controls.update();
    }
  }

  // The nearest shown point within PICK_RADIUS_PX of a client position (closest to the camera
  // among ties), or null: {layer, object, index, position, data}. `index` is the position in
  // the object's blob: the file's index only for a whole layer that dropped no points.
  pick(clientX, clientY) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const px = clientX - rect.left,
      py = clientY - rect.top;
    const m = new THREE.Matrix4().multiplyMatrices(
      this.camera.projectionMatrix,
      this.camera.matrixWorldInverse,
    ).elements;
    const w = rect.width,
      h = rect.height;
    let best = null,
      bestScore = Infinity;
    for (const layer of this.layers) {
      for (const object of layer.pointSets()) {
        const data = object.userData.data;
        const p = data.positions;
        for (let i = 0; i < data.count; ++i) {
          const x = p[3 * i],
            y = p[3 * i + 1],
            z = p[3 * i + 2];
          const cw = m[3] * x + m[7] * y + m[11] * z + m[15];
          if (cw <= 0) continue;
          const sx = (((m[0] * x + m[4] * y + m[8] * z + m[12]) / cw) * 0.5 + 0.5) * w;
          const sy = (0.5 - ((m[1] * x + m[5] * y + m[9] * z + m[13]) / cw) * 0.5) * h;
          const d2 = (sx - px) * (sx - px) + (sy - py) * (sy - py);
          if (d2 > PICK_RADIUS_PX * PICK_RADIUS_PX) continue;
          const score = d2 + cw * 1e-6; // nearer the click first, then nearer the camera
          if (score < bestScore) {
            bestScore = score;
            best = { layer, object, index: i, data, position: new THREE.Vector3(x, y, z) };
          }
        }
      }
    }
    return best;
  }

  // Client coordinates of a shown point (tests click there).
  screenPosition(position) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const v = position.clone().project(this.camera);
    return {
      x: rect.left + (v.x * 0.5 + 0.5) * rect.width,
      y: rect.top + (0.5 - v.y * 0.5) * rect.height,
    };
  }

  showMeasure(points) {
    for (const o of this.measureGroup.children) {
      o.geometry.dispose();
      o.material.dispose();
    }
    this.measureGroup.clear();
    const size = this.sceneBox().getSize(new THREE.Vector3()).length() * 0.004;
    for (const p of points) {
      const marker = new THREE.Mesh(
        new THREE.SphereGeometry(size, 12, 8),
        new THREE.MeshBasicMaterial({ color: 0xff4466 }),
      );
      marker.position.copy(p);
      this.measureGroup.add(marker);
    }
    if (points.length === 2) {
      const geometry = new THREE.BufferGeometry().setFromPoints(points);
      this.measureGroup.add(
        new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0xff4466 })),
      );
    }
    this.requestRender();
  }

  screenshot() {
    this.render();
    return this.renderer.domElement.toDataURL('image/png');
  }

  // The drawn sRGB colour [r, g, b] (0..255) at a client position (tests check label colours).
  pixelAt(clientX, clientY) {
    this.render();
    const rect = this.renderer.domElement.getBoundingClientRect();
    const gl = this.renderer.getContext();
    const x = Math.floor(((clientX - rect.left) / rect.width) * gl.drawingBufferWidth);
    const y = Math.floor((1 - (clientY - rect.top) / rect.height) * gl.drawingBufferHeight);
    const px = new Uint8Array(4);
    gl.readPixels(x, y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    return [px[0], px[1], px[2]];
  }

  // Pixels of the canvas that differ from the background (tests check the view is not blank).
  nonBackgroundPixels() {
    this.render();
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth,
      h = gl.drawingBufferHeight;
    const px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const ref = [(BACKGROUND >> 16) & 255, (BACKGROUND >> 8) & 255, BACKGROUND & 255];
    let count = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (
        Math.abs(px[i] - ref[0]) + Math.abs(px[i + 1] - ref[1]) + Math.abs(px[i + 2] - ref[2]) >
        24
      )
        count++;
    }
    return count;
  }
}
