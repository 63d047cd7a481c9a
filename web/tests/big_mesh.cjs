// A binary PLY height-field mesh of n x n vertices (2 (n-1)^2 triangles) with vertex colours:
// a big mesh for the streaming test and bench/viewer_mesh_first_frame.cjs, written in one pass.
const fs = require('fs');

// The header of a PLY mesh with float x y z, uchar colours and int faces, without the final newline.
function plyMeshHeader(format, vertices, faces) {
  return [
    'ply',
    `format ${format} 1.0`,
    `element vertex ${vertices}`,
    'property float x',
    'property float y',
    'property float z',
    'property uchar red',
    'property uchar green',
    'property uchar blue',
    `element face ${faces}`,
    'property list uchar int vertex_indices',
    'end_header',
  ].join('\n');
}

function writeGridMesh(file, n) {
  const faces = 2 * (n - 1) * (n - 1);
  const header = Buffer.from(plyMeshHeader('binary_little_endian', n * n, faces) + '\n');
  const vertices = Buffer.alloc(15 * n * n);
  for (let j = 0, at = 0; j < n; ++j) {
    for (let i = 0; i < n; ++i, at += 15) {
      const x = (4 * i) / (n - 1),
        y = (4 * j) / (n - 1);
      const z = 0.3 * Math.sin(2 * x) * Math.cos(3 * y);
      vertices.writeFloatLE(x, at);
      vertices.writeFloatLE(y, at + 4);
      vertices.writeFloatLE(z, at + 8);
      vertices[at + 12] = Math.round(60 * x);
      vertices[at + 13] = Math.round(60 * y);
      vertices[at + 14] = Math.round(127 + 400 * z);
    }
  }
  const triangles = Buffer.alloc(13 * faces);
  for (let j = 0, at = 0; j < n - 1; ++j) {
    for (let i = 0; i < n - 1; ++i) {
      const a = j * n + i;
      for (const [p, q, r] of [
        [a, a + 1, a + n],
        [a + 1, a + n + 1, a + n],
      ]) {
        triangles[at] = 3;
        triangles.writeInt32LE(p, at + 1);
        triangles.writeInt32LE(q, at + 5);
        triangles.writeInt32LE(r, at + 9);
        at += 13;
      }
    }
  }
  const fd = fs.openSync(file, 'w');
  for (const part of [header, vertices, triangles]) fs.writeSync(fd, part);
  fs.closeSync(fd);
  return { vertices: n * n, triangles: faces };
}

module.exports = { plyMeshHeader, writeGridMesh };
