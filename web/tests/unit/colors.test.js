// Unit tests (node --test) of the colour modes, ranges and maps (src/colors.js, src/colormap.js)
// and of the label palette (src/palette.js).
import assert from 'node:assert/strict';
import test from 'node:test';

import { formatNumber, mapColor } from '../../src/colormap.js';
import {
  colorKey,
  colorModesOf,
  computeColors,
  effectiveMode,
  labelFieldOf,
  modeLabel,
  rangeOf,
  sharedLabels,
  sharedRanges,
} from '../../src/colors.js';
import { NOISE_GREY, labelColor, labelCss } from '../../src/palette.js';

const cloud = {
  kind: 'cloud',
  colors: true,
  normals: false,
  fields: [{ name: 'intensity', min: 0, max: 10 }],
  bbox: { min: [0, 0, -1], max: [1, 1, 3] },
};

test('modes a layer offers, best first, and the fallbacks', () => {
  assert.deepEqual(colorModesOf(cloud), ['rgb', 'height', 'field:intensity', 'solid']);
  assert.equal(effectiveMode(cloud, 'auto'), 'rgb');
  assert.equal(effectiveMode(cloud, 'normal'), 'rgb');
  assert.equal(effectiveMode(cloud, 'field:intensity'), 'field:intensity');
  assert.equal(effectiveMode({ ...cloud, kind: 'mesh', colors: false }, 'auto'), 'solid');
  assert.equal(modeLabel('height'), 'height (z)');
  assert.equal(modeLabel('field:height'), 'height');
});

test('visible layers share one range per mode', () => {
  const other = { ...cloud, fields: [{ name: 'intensity', min: -5, max: 4 }] };
  const layers = [
    { visible: true, info: cloud },
    { visible: true, info: other },
    { visible: false, info: { ...cloud, fields: [{ name: 'intensity', min: -99, max: 99 }] } },
  ];
  const ranges = sharedRanges(layers, 'field:intensity');
  assert.deepEqual(ranges['field:intensity'], {
    mode: 'field:intensity',
    name: 'intensity',
    min: -5,
    max: 10,
  });
  assert.equal(
    colorKey(cloud, { colorMode: 'field:intensity', colorMap: 'turbo', ranges }),
    'field:intensity|turbo|-5|10',
  );
  assert.equal(colorKey(cloud, { colorMode: 'rgb', colorMap: 'turbo', ranges }), 'rgb');
});

test('colour maps clamp to their ends and grey out non-finite values', () => {
  const out = [0, 0, 0];
  mapColor('gray', 0, out, 0);
  assert.deepEqual(out, [20 / 255, 20 / 255, 20 / 255]);
  mapColor('gray', 7, out, 0);
  assert.deepEqual(out, [235 / 255, 235 / 255, 235 / 255]);
  mapColor('gray', 0.5, out, 0);
  assert.deepEqual(out, [0.5, 0.5, 0.5]);
  mapColor('gray', NaN, out, 0);
  assert.deepEqual(out, [0.35, 0.35, 0.35]);
});

test('computed colours: sRGB file colours made linear, heights through the map', () => {
  const data = {
    count: 2,
    colors: new Uint8Array([0, 255, 0, 0, 0, 255]),
    positions: new Float32Array([0, 0, -1, 0, 0, 3]),
    fields: {},
  };
  assert.deepEqual(Array.from(computeColors(data, cloud, 'rgb', 'gray', {})), [0, 1, 0, 0, 0, 1]);
  const height = computeColors(data, cloud, 'height', 'gray', {});
  const lo = 20 / 255,
    hi = 235 / 255;
  const linear = (v) => Math.pow((v + 0.055) / 1.055, 2.4);
  for (let c = 0; c < 3; ++c) {
    assert.ok(Math.abs(height[c] - linear(lo)) < 1e-6);
    assert.ok(Math.abs(height[3 + c] - linear(hi)) < 1e-6);
  }
});

test('numbers for the legend', () => {
  assert.equal(formatNumber(0), '0');
  assert.equal(formatNumber(1.23456789), '1.23457');
  assert.equal(formatNumber(2.5e-4), '2.500e-4');
  assert.equal(formatNumber(12345678), '1.235e+7');
  assert.equal(formatNumber(Infinity), 'Infinity');
});

// A labelled cloud as the server describes it (layer_store.cpp: label, labels, label_count).
const labelled = {
  kind: 'cloud',
  colors: false,
  normals: false,
  fields: [
    { name: 'intensity', min: 0, max: 1 },
    { name: 'cluster_id', min: -1, max: 4, label: true, labels: [-1, 0, 1, 2, 3, 4] },
  ],
  bbox: { min: [0, 0, 0], max: [1, 1, 1] },
};
labelled.fields[1].label_count = 6;
labelled.fields[1].label_count_capped = false;

const rgb255 = (label) => labelColor(label, [0, 0, 0]).map((v) => v * 255);
const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

test('the label palette is a pure function of the value', () => {
  for (const label of [0, 1, 11, 12, 13, 250, 65535, 1e6]) {
    assert.deepEqual(rgb255(label), rgb255(label), `label ${label}`);
    assert.deepEqual(rgb255(label + 0.2), rgb255(label), 'float32 labels round to the value');
    for (const v of rgb255(label)) assert.ok(v >= 0 && v <= 255, `label ${label}: ${v}`);
  }
  assert.equal(labelCss(0), `rgb(${rgb255(0).map(Math.round).join(',')})`);
});

test('negative and non-finite labels are the neutral grey', () => {
  for (const label of [-1, -2, -1000, NaN, Infinity])
    assert.deepEqual(labelColor(label, [0, 0, 0]), NOISE_GREY, `label ${label}`);
  assert.equal(NOISE_GREY[0], NOISE_GREY[1]);
  assert.equal(NOISE_GREY[1], NOISE_GREY[2]);
});

test('nearby labels get distinct colours, none near the grey', () => {
  const grey = NOISE_GREY.map((v) => v * 255);
  for (let a = 0; a < 3000; ++a) {
    assert.ok(distance(rgb255(a), grey) > 70, `label ${a} is far from the noise grey`);
    assert.ok(distance(rgb255(a), rgb255(a + 1)) > 100, `labels ${a} and ${a + 1} differ`);
    for (let b = a + 2; b <= a + 5; ++b)
      assert.ok(distance(rgb255(a), rgb255(b)) > 60, `labels ${a} and ${b} differ`);
  }
  for (let a = 0; a < 12; ++a)
    for (let b = a + 1; b < 12; ++b)
      assert.ok(distance(rgb255(a), rgb255(b)) > 70, `base colours ${a} and ${b} differ`);
});

test('label fields: no range, a key without map or range, palette colours', () => {
  assert.equal(labelFieldOf(labelled, 'field:cluster_id').name, 'cluster_id');
  assert.equal(labelFieldOf(labelled, 'field:intensity'), null);
  assert.equal(rangeOf(labelled, 'field:cluster_id'), null);
  assert.deepEqual(sharedRanges([{ visible: true, info: labelled }], 'field:cluster_id'), {});
  const key = (colorMap) => colorKey(labelled, { colorMode: 'field:cluster_id', colorMap });
  assert.equal(key('turbo'), 'field:cluster_id|labels');
  assert.equal(key('gray'), key('turbo'));
  const data = {
    count: 4,
    positions: new Float32Array(12),
    fields: { intensity: new Float32Array(4), cluster_id: new Float32Array([3, 4, -1, 3]) },
  };
  const out = computeColors(data, labelled, 'field:cluster_id', 'turbo', {});
  const linear = (v) => (v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4));
  const expect = (label) => labelColor(label, [0, 0, 0]).map(linear);
  const at = (i) => Array.from(out.subarray(3 * i, 3 * i + 3));
  for (const [i, label] of [
    [0, 3],
    [1, 4],
    [2, -1],
    [3, 3],
  ]) {
    at(i).forEach((v, c) => assert.ok(Math.abs(v - expect(label)[c]) < 1e-6, `point ${i}`));
  }
  assert.notDeepEqual(at(0), at(1), 'clusters 3 and 4 differ');
  assert.deepEqual(at(0), at(3), 'the same cluster, the same colour');
});

test('the legend lists the labels of the visible layers', () => {
  const other = {
    ...labelled,
    fields: [
      {
        name: 'cluster_id',
        min: 0,
        max: 9,
        label: true,
        labels: [0, 7, 9],
        label_count: 3,
        label_count_capped: false,
      },
    ],
  };
  const hidden = { ...other, fields: [{ ...other.fields[0], labels: [100], label_count: 1 }] };
  const legend = sharedLabels(
    [
      { visible: true, info: labelled },
      { visible: true, info: other },
      { visible: false, info: hidden },
      { visible: true, info: cloud }, // no cluster_id: falls back to rgb, not listed
    ],
    'field:cluster_id',
  );
  assert.deepEqual(legend, {
    mode: 'field:cluster_id',
    name: 'cluster_id',
    count: 7,
    atLeast: false,
    noise: true,
    values: [0, 1, 2, 3, 4, 7, 9],
  });
  const truncated = { ...other, fields: [{ ...other.fields[0], label_count: 400 }] };
  const partial = sharedLabels([{ visible: true, info: truncated }], 'field:cluster_id');
  assert.equal(partial.count, 400);
  assert.equal(partial.atLeast, true);
  assert.equal(sharedLabels([{ visible: true, info: cloud }], 'field:cluster_id'), null);
});
