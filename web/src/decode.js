// Decodes the server's point blobs (src/viewer/geometry_encoding.hpp describes the layout).
const MAGIC = 0x54504643; // "CFPT"

function aligned4(n) {
  return (n + 3) & ~3;
}

// Returns {count, positions: Float32Array, colors: Uint8Array|null, normals: Int8Array|null,
// fields: {name: Float32Array}} viewing `buffer` without copying.
export function decodePoints(buffer, fieldNames) {
  const header = new DataView(buffer, 0, 16);
  if (header.getUint32(0, true) !== MAGIC || header.getUint32(4, true) !== 1) {
    throw new Error('not a cloudforge point blob');
  }
  const count = header.getUint32(8, true);
  const flags = header.getUint32(12, true);
  let at = 16;
  const positions = new Float32Array(buffer, at, 3 * count);
  at += 12 * count;
  let colors = null,
    normals = null;
  if (flags & 1) {
    colors = new Uint8Array(buffer, at, 3 * count);
    at += aligned4(3 * count);
  }
  if (flags & 2) {
    normals = new Int8Array(buffer, at, 3 * count);
    at += aligned4(3 * count);
  }
  const fields = {};
  for (const name of fieldNames) {
    fields[name] = new Float32Array(buffer, at, count);
    at += 4 * count;
  }
  if (at > buffer.byteLength) throw new Error('truncated point blob');
  return { count, positions, colors, normals, fields };
}
