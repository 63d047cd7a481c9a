// First-person mode for rooms: drag to look around, WASD / arrows to walk, Q / E down / up.
import * as THREE from 'three';

export class WalkControls {
  constructor(camera, element, onChange) {
    this.camera = camera;
    this.element = element;
    this.onChange = onChange;
    this.enabled = false;
    this.speed = 1; // metres per second, set from the scene size
    this.keys = new Set();
    this.euler = new THREE.Euler(0, 0, 0, 'ZXY');
    this.last = 0;
    this.dragging = null;
    element.addEventListener('pointerdown', (e) => {
      if (this.enabled) this.dragging = [e.clientX, e.clientY];
    });
    window.addEventListener('pointerup', () => {
      this.dragging = null;
    });
    window.addEventListener('pointermove', (e) => this.look(e));
    window.addEventListener('keydown', (e) => {
      if (this.enabled && !e.target.closest('input,select')) {
        this.keys.add(e.code);
        if (!this.running) {
          this.running = true;
          this.tick();
        }
      }
    });
    window.addEventListener('keyup', (e) => this.keys.delete(e.code));
  }

  // Enters walk mode at the camera's position, looking where it looked, with z up.
  enable(speed) {
    this.enabled = true;
    this.speed = speed;
    const dir = new THREE.Vector3();
    this.camera.getWorldDirection(dir);
    this.yaw = Math.atan2(dir.y, dir.x);
    this.pitch = Math.asin(THREE.MathUtils.clamp(dir.z, -1, 1));
    this.orient();
  }

  disable() {
    this.enabled = false;
    this.keys.clear();
  }

  orient() {
    const dir = new THREE.Vector3(
      Math.cos(this.pitch) * Math.cos(this.yaw),
      Math.cos(this.pitch) * Math.sin(this.yaw),
      Math.sin(this.pitch),
    );
    this.camera.up.set(0, 0, 1);
    this.camera.lookAt(this.camera.position.clone().add(dir));
    this.onChange();
  }

  look(e) {
    if (!this.enabled || !this.dragging) return;
    const [x, y] = this.dragging;
    this.dragging = [e.clientX, e.clientY];
    this.yaw -= (e.clientX - x) * 0.004;
    this.pitch = THREE.MathUtils.clamp(this.pitch - (e.clientY - y) * 0.004, -1.5, 1.5);
    this.orient();
  }

  tick() {
    if (!this.enabled || this.keys.size === 0) {
      this.last = 0;
      this.running = false;
      return;
    }
    const now = performance.now();
    const dt = this.last ? Math.min(0.1, (now - this.last) / 1000) : 1 / 60;
    this.last = now;
    const forward = new THREE.Vector3(Math.cos(this.yaw), Math.sin(this.yaw), 0);
    const right = new THREE.Vector3(Math.sin(this.yaw), -Math.cos(this.yaw), 0);
    const move = new THREE.Vector3();
    const k = this.keys;
    if (k.has('KeyW') || k.has('ArrowUp')) move.add(forward);
    if (k.has('KeyS') || k.has('ArrowDown')) move.sub(forward);
    if (k.has('KeyD') || k.has('ArrowRight')) move.add(right);
    if (k.has('KeyA') || k.has('ArrowLeft')) move.sub(right);
    if (k.has('KeyE')) move.z += 1;
    if (k.has('KeyQ')) move.z -= 1;
    this.camera.position.addScaledVector(move, this.speed * dt);
    this.orient();
    requestAnimationFrame(() => this.tick());
  }
}
