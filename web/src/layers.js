// One file in the scene: points, mesh, wireframe, normal lines and bounding box, all built from
// the server's binary arrays and restyled when display settings change.
import * as THREE from 'three';
import { decodePoints } from './decode.js';
import { colorKey, computeColors, effectiveMode } from './colors.js';

const MAX_NORMAL_LINES = 20000;

export async function fetchBinary(url) {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: ${res.status} ${(await res.text()).slice(0, 200)}`);
  return res.arrayBuffer();
}

export async function fetchJson(url, init) {
  const res = await fetch(url, init);
  const body = await res.json();
  if (!res.ok) throw new Error(body.error || `${url}: ${res.status}`);
  return body;
}

// Builds a THREE.Points (with its own colour attribute) for one decoded point set.
export function makePoints(data, info, settings) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(data.positions, 3));
  geometry.setAttribute(
    'color',
    new THREE.BufferAttribute(
      computeColors(
        data,
        info,
        effectiveMode(info, settings.colorMode),
        settings.colorMap,
        settings.ranges,
      ),
      3,
    ),
  );
  geometry.computeBoundingSphere();
  const material = new THREE.PointsMaterial({
    size: settings.pointSize,
    vertexColors: true,
    sizeAttenuation: false,
  });
  const points = new THREE.Points(geometry, material);
  points.userData.data = data;
  points.userData.colorKey = colorKey(info, settings);
  return points;
}

// Recomputes and re-uploads the colours only when mode, map or range changed (not for the point
// size or a toggle: that would cost a full pass and upload per slider step).
export function recolor(object, data, info, settings) {
  const key = colorKey(info, settings);
  if (object.userData.colorKey === key) return;
  object.userData.colorKey = key;
  const attr = object.geometry.getAttribute('color');
  attr.array.set(
    computeColors(
      data,
      info,
      effectiveMode(info, settings.colorMode),
      settings.colorMap,
      settings.ranges,
    ),
  );
  attr.needsUpdate = true;
}

export function makeNormalLines(data, length, maxLines = MAX_NORMAL_LINES) {
  const stride = Math.max(1, Math.ceil(data.count / maxLines));
  const lines = [];
  for (let i = 0; i < data.count; i += stride) {
    const nx = data.normals[3 * i] / 127,
      ny = data.normals[3 * i + 1] / 127,
      nz = data.normals[3 * i + 2] / 127;
    if (nx === 0 && ny === 0 && nz === 0) continue;
    const x = data.positions[3 * i],
      y = data.positions[3 * i + 1],
      z = data.positions[3 * i + 2];
    lines.push(x, y, z, x + nx * length, y + ny * length, z + nz * length);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(lines, 3));
  return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: 0x66ccff }));
}

export function bboxOf(info) {
  return new THREE.Box3(new THREE.Vector3(...info.bbox.min), new THREE.Vector3(...info.bbox.max));
}

// A cloud or mesh sent whole.
export class Layer {
  constructor(id, info) {
    this.id = id;
    this.info = info;
    this.group = new THREE.Group();
    this.visible = true;
    this.loaded = false;
    this.data = null;
    this.points = null;
    this.mesh = null;
    this.wire = null;
    this.normalLines = null;
    this.level = null; // 'coarse' or 'full' for what is shown
    this.levels = []; // each level shown, in order: {level, triangles, vertices, frames}
    this.levelFrames = 0; // frames drawn with the shown level
    this.triangleCount = 0;
    this.pendingFull = null; // a big mesh's full geometry, fetched, not yet shown
    this.refineError = null;
    this.onChange = () => {};
    this.onLevelChange = () => {};
    this.box = new THREE.Box3Helper(bboxOf(info), 0xffaa33);
    this.group.add(this.box);
  }

  async load(settings) {
    if (this.info.kind === 'mesh' && this.info.coarse) {
      // A big mesh: the coarse version is drawn at once, the full one swapped in when it is here.
      this.build(await this.fetchGeometry('coarse/'), 'coarse', settings);
      this.refine(settings);
      return;
    }
    this.build(await this.fetchGeometry(''), 'full', settings);
  }

  // The points (and a mesh's triangles) at /api/layers/ID/PREFIXpoints.bin.
  async fetchGeometry(prefix) {
    const buffer = await fetchBinary(`/api/layers/${this.id}/${prefix}points.bin`);
    const data = decodePoints(
      buffer,
      this.info.fields.map((f) => f.name),
    );
    const indices =
      this.info.kind === 'mesh'
        ? new Uint32Array(await fetchBinary(`/api/layers/${this.id}/${prefix}triangles.bin`))
        : null;
    return { data, indices };
  }

  // Fetches the full mesh; update() swaps it in once the coarse one has been drawn.
  refine(settings) {
    this.settings = settings;
    this.fetchGeometry('')
      .then((full) => {
        this.pendingFull = full;
      })
      .catch((e) => {
        this.refineError = e.message;
        console.error(e);
        this.onLevelChange(this); // the panel says so
      })
      .finally(() => this.onChange());
  }

  // Makes the scene objects for `geometry` ('coarse' or 'full'), replacing any shown before.
  build({ data, indices }, level, settings) {
    this.disposeObjects();
    this.data = data;
    this.level = level;
    this.levelFrames = 0;
    this.triangleCount = indices ? indices.length / 3 : 0;
    this.points = makePoints(this.data, this.info, settings);
    this.group.add(this.points);
    if (indices) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', this.points.geometry.getAttribute('position'));
      geometry.setAttribute('color', this.points.geometry.getAttribute('color'));
      geometry.setIndex(new THREE.BufferAttribute(indices, 1));
      if (this.data.normals) {
        geometry.setAttribute('normal', new THREE.BufferAttribute(this.data.normals, 3, true));
      } else {
        geometry.computeVertexNormals();
      }
      this.mesh = new THREE.Mesh(
        geometry,
        new THREE.MeshStandardMaterial({
          vertexColors: true,
          side: THREE.DoubleSide,
          roughness: 0.8,
          metalness: 0.0,
        }),
      );
      this.wire = new THREE.Mesh(
        geometry,
        new THREE.MeshBasicMaterial({
          color: 0x99bbdd,
          wireframe: true,
        }),
      );
      this.group.add(this.mesh, this.wire);
    }
    this.levels.push({ level, triangles: this.triangleCount, vertices: data.count });
    this.loaded = true; // apply() from other layers' loads may run while this one awaits
    this.apply(settings);
  }

  // The points, mesh, wireframe and normal lines of the geometry shown (not the box).
  disposeObjects() {
    for (const o of [this.points, this.mesh, this.wire, this.normalLines]) {
      if (!o) continue;
      this.group.remove(o);
      if (o !== this.wire) o.geometry.dispose(); // the wireframe shares the mesh's geometry
      o.material.dispose();
    }
    this.points = this.mesh = this.wire = this.normalLines = null;
  }

  // Shown points (for the status line and picking).
  pointSets() {
    return this.points && this.visible ? [this.points] : [];
  }
  shownPoints() {
    return this.data ? this.data.count : 0;
  }
  shownTriangles() {
    return this.triangleCount;
  }

  apply(settings) {
    if (!this.loaded) return;
    const mode =
      settings.renderMode === 'auto'
        ? this.info.kind === 'mesh'
          ? 'mesh'
          : 'points'
        : settings.renderMode;
    const isMesh = this.info.kind === 'mesh';
    this.points.visible = !isMesh || mode === 'points' || mode === 'points+mesh';
    if (isMesh) {
      this.mesh.visible = mode === 'mesh' || mode === 'points+mesh';
      this.wire.visible = mode === 'wireframe';
      if (this.mesh.material.flatShading !== (settings.shading === 'flat')) {
        this.mesh.material.flatShading = settings.shading === 'flat';
        this.mesh.material.needsUpdate = true;
      }
    }
    this.points.material.size = settings.pointSize;
    recolor(this.points, this.data, this.info, settings);
    this.box.visible = settings.showBBox;
    if (settings.showNormals && this.data.normals && !this.normalLines) {
      this.normalLines = makeNormalLines(
        this.data,
        bboxOf(this.info).getSize(new THREE.Vector3()).length() * 0.01,
      );
      this.group.add(this.normalLines);
    }
    if (this.normalLines) this.normalLines.visible = settings.showNormals;
    this.group.visible = this.visible;
  }

  // Called before each frame: swaps in a fetched full mesh once its coarse one was drawn.
  update() {
    if (this.levels.length) this.levels[this.levels.length - 1].frames = ++this.levelFrames;
    if (!this.pendingFull || this.levelFrames < 2) return this.pendingFull !== null;
    const full = this.pendingFull;
    this.pendingFull = null;
    this.build(full, 'full', this.settings);
    this.onLevelChange(this);
    return true;
  }

  dispose() {
    this.group.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) o.material.dispose();
    });
  }
}
