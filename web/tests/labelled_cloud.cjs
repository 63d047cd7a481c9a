// A synthetic segmented cloud for the label colour tests and the screenshot tool: spheres on a
// row, each its own cluster_id (int32, as the clustering stages write it), scattered noise points
// with -1 and a plane under them with its own label. Deterministic (a fixed LCG, no Math.random).
const fs = require('fs');

// Returns {points, spheres: [{center, radius, label}], noiseLabel: -1}.
function writeLabelledCloud(file, { spheres = 5, perSphere = 1500, noise = 400 } = {}) {
  let seed = 12345;
  const random = () => {
    seed = (seed * 1103515245 + 12345) % 2147483648;
    return seed / 2147483648;
  };
  const lines = [];
  const list = [];
  for (let s = 0; s < spheres; ++s) {
    const center = [s * 1.2, 0, 0.5],
      radius = 0.45;
    list.push({ center, radius, label: s });
    for (let i = 0; i < perSphere; ++i) {
      // Uniform on the sphere: z uniform in [-1, 1], angle uniform.
      const z = 2 * random() - 1,
        t = 2 * Math.PI * random(),
        r = Math.sqrt(1 - z * z);
      const p = [center[0] + radius * r * Math.cos(t), radius * r * Math.sin(t), 0.5 + radius * z];
      lines.push(`${p.map((v) => v.toFixed(5)).join(' ')} ${s}`);
    }
  }
  // The table: a grid under the spheres, one label past theirs.
  const table = spheres;
  for (let i = 0; i <= 60; ++i)
    for (let j = 0; j <= 20; ++j)
      lines.push(
        `${(-0.6 + i * ((spheres * 1.2) / 60)).toFixed(5)} ${(-1 + j * 0.1).toFixed(5)} 0 ${table}`,
      );
  for (let i = 0; i < noise; ++i) {
    const p = [-0.6 + random() * spheres * 1.2, -1 + 2 * random(), random() * 1.2];
    lines.push(`${p.map((v) => v.toFixed(5)).join(' ')} -1`);
  }
  const header = [
    '# .PCD v0.7 - synthetic labelled spheres (cloudforge web tests)',
    'VERSION 0.7',
    'FIELDS x y z cluster_id',
    'SIZE 4 4 4 4',
    'TYPE F F F I',
    'COUNT 1 1 1 1',
    `WIDTH ${lines.length}`,
    'HEIGHT 1',
    'VIEWPOINT 0 0 0 1 0 0 0',
    `POINTS ${lines.length}`,
    'DATA ascii',
  ];
  fs.writeFileSync(file, [...header, ...lines, ''].join('\n'));
  return { points: lines.length, spheres: list, table, noiseLabel: -1 };
}

module.exports = { writeLabelledCloud };
