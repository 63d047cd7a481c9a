// Unit tests (node --test) of the point-blob decoder against blobs laid out as
// src/viewer/geometry_encoding.hpp describes: a 16-byte header ("CFPT", version 1, count, flags),
// positions, then colours and normals (each padded to 4 bytes) when flagged, then float fields.
import assert from 'node:assert/strict';
import test from 'node:test';

import { decodePoints } from '../../src/decode.js';

function blob(count, { colors = false, normals = false, fields = 0 } = {}) {
  const pad = (n) => (n + 3) & ~3;
  const size =
    16 +
    12 * count +
    (colors ? pad(3 * count) : 0) +
    (normals ? pad(3 * count) : 0) +
    4 * count * fields;
  const buffer = new ArrayBuffer(size);
  const view = new DataView(buffer);
  view.setUint32(0, 0x54504643, true);
  view.setUint32(4, 1, true);
  view.setUint32(8, count, true);
  view.setUint32(12, (colors ? 1 : 0) | (normals ? 2 : 0), true);
  let at = 16;
  for (let i = 0; i < 3 * count; ++i, at += 4) view.setFloat32(at, i + 0.5, true);
  if (colors) {
    for (let i = 0; i < 3 * count; ++i) view.setUint8(at + i, 10 + i);
    at += pad(3 * count);
  }
  if (normals) {
    for (let i = 0; i < 3 * count; ++i) view.setInt8(at + i, -i);
    at += pad(3 * count);
  }
  for (let f = 0; f < fields; ++f) {
    for (let i = 0; i < count; ++i, at += 4) view.setFloat32(at, 100 * (f + 1) + i, true);
  }
  return buffer;
}

test('positions only', () => {
  const d = decodePoints(blob(2), []);
  assert.equal(d.count, 2);
  assert.deepEqual(Array.from(d.positions), [0.5, 1.5, 2.5, 3.5, 4.5, 5.5]);
  assert.equal(d.colors, null);
  assert.equal(d.normals, null);
  assert.deepEqual(d.fields, {});
});

test('colours and normals padded to 4 bytes, then named fields', () => {
  const d = decodePoints(blob(3, { colors: true, normals: true, fields: 2 }), ['a', 'b']);
  assert.equal(d.count, 3);
  assert.deepEqual(Array.from(d.colors), [10, 11, 12, 13, 14, 15, 16, 17, 18]);
  assert.deepEqual(Array.from(d.normals), [0, -1, -2, -3, -4, -5, -6, -7, -8]);
  assert.deepEqual(Array.from(d.fields.a), [100, 101, 102]);
  assert.deepEqual(Array.from(d.fields.b), [200, 201, 202]);
});

test('views the buffer without copying', () => {
  const buffer = blob(1, { colors: true });
  const d = decodePoints(buffer, []);
  assert.equal(d.positions.buffer, buffer);
  assert.equal(d.colors.buffer, buffer);
});

test('refuses a wrong magic or version, and a truncated blob', () => {
  const bad = blob(1);
  new DataView(bad).setUint32(0, 0x12345678, true);
  assert.throws(() => decodePoints(bad, []), /not a cloudforge point blob/);
  const version = blob(1);
  new DataView(version).setUint32(4, 2, true);
  assert.throws(() => decodePoints(version, []), /not a cloudforge point blob/);
  // Claims a field the blob does not hold.
  assert.throws(() => decodePoints(blob(4), ['missing']), RangeError);
  // Ends inside the colours' padding.
  assert.throws(() => decodePoints(blob(1, { colors: true }).slice(0, 31), []), /truncated/);
});
