// Unit tests (node --test) of the editor's graph <-> pipeline JSON conversion.
import assert from 'node:assert/strict';
import test from 'node:test';

import { fromPipeline, toPipeline } from '../../src/pipeline_json.js';

const stage = (name, kind, inputs, extensions = []) => [
  name,
  { name, kind, extensions, inputs: inputs.map((variadic) => ({ name: 'in', variadic })) },
];
const defs = new Map([
  stage('readers.pcd', 'reader', [], ['pcd']),
  stage('readers.ply', 'reader', [], ['ply']),
  stage('filters.voxel', 'filter', [false]),
  stage('filters.merge', 'filter', [true]),
  stage('writers.ply', 'writer', [false], ['ply']),
]);

// Untagged stages get tags a pipeline may spell (the parser's writers.ply may not be written).
test('a hand-written pipeline: file names typed by extension, implicit chaining', () => {
  const nodes = fromPipeline(
    [
      'a.pcd',
      'b.ply',
      { type: 'filters.merge' },
      { type: 'filters.voxel', voxel_size: 0.1 },
      'out.ply',
    ],
    null,
    defs,
  );
  assert.deepEqual(
    nodes.map((n) => [n.tag, n.type, n.inputs]),
    [
      ['pcd', 'readers.pcd', []],
      ['ply', 'readers.ply', []],
      ['merge', 'filters.merge', ['pcd', 'ply']],
      ['voxel', 'filters.voxel', ['merge']],
      ['ply2', 'writers.ply', ['voxel']],
    ],
  );
  assert.deepEqual(nodes[0].params, { filename: 'a.pcd' });
  assert.deepEqual(nodes[3].params, { voxel_size: 0.1 });
});

test('tags and inputs as a string or a list are kept', () => {
  const nodes = fromPipeline(
    {
      pipeline: [
        { type: 'readers.pcd', tag: 'r', filename: 'a.pcd' },
        { type: 'filters.voxel', tag: 'v', inputs: 'r' },
        { type: 'filters.merge', tag: 'm', inputs: ['r', 'v'] },
      ],
    },
    null,
    defs,
  );
  assert.deepEqual(
    nodes.map((n) => n.inputs),
    [[], ['r'], ['r', 'v']],
  );
});

test("the server's resolved stages win, and toPipeline writes inputs before their users", () => {
  const nodes = fromPipeline(
    ['a.pcd', 'out.ply'],
    [
      { tag: 'in', type: 'readers.pcd', inputs: [] },
      { tag: 'out', type: 'writers.ply', inputs: ['in'] },
    ],
    defs,
  );
  assert.deepEqual(
    nodes.map((n) => n.tag),
    ['in', 'out'],
  );
  const { pipeline, order } = toPipeline([nodes[1], nodes[0]], defs);
  assert.deepEqual(order, ['in', 'out']);
  assert.deepEqual(pipeline, [
    { type: 'readers.pcd', tag: 'in', filename: 'a.pcd' },
    { type: 'writers.ply', tag: 'out', inputs: ['in'], filename: 'out.ply' },
  ]);
});
