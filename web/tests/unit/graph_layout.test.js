// Unit tests (node --test) of the layered DAG layout the editor and the monitor share.
import assert from 'node:assert/strict';
import test from 'node:test';

import { layeredLayout } from '../../src/graph_layout.js';

test('a chain goes left to right on one row', () => {
  const at = layeredLayout([
    { id: 'a', inputs: [] },
    { id: 'b', inputs: ['a'] },
    { id: 'c', inputs: ['b'] },
  ]);
  assert.deepEqual(
    ['a', 'b', 'c'].map((id) => at.get(id).layer),
    [0, 1, 2],
  );
  assert.ok(at.get('a').x < at.get('b').x && at.get('b').x < at.get('c').x);
  assert.equal(at.get('a').y, at.get('c').y);
});

test('a diamond puts its two branches in one layer, the join after both', () => {
  const at = layeredLayout([
    { id: 'read', inputs: [] },
    { id: 'left', inputs: ['read'] },
    { id: 'right', inputs: ['read'] },
    { id: 'join', inputs: ['left', 'right'] },
  ]);
  assert.equal(at.get('left').layer, 1);
  assert.equal(at.get('right').layer, 1);
  assert.notEqual(at.get('left').y, at.get('right').y);
  assert.equal(at.get('join').layer, 2);
});

test('a stage is one layer right of its deepest input; unknown inputs and cycles do not hang', () => {
  const at = layeredLayout([
    { id: 'a', inputs: [] },
    { id: 'b', inputs: ['a'] },
    { id: 'c', inputs: ['a', 'b', 'nobody'] },
    { id: 'x', inputs: ['y'] },
    { id: 'y', inputs: ['x'] },
  ]);
  assert.equal(at.get('c').layer, 2);
  assert.ok(at.has('x') && at.has('y'));
});
