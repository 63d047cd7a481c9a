// Unit tests (node --test) of the colour modes, ranges and maps (src/colors.js, src/colormap.js).
import assert from 'node:assert/strict';
import test from 'node:test';

import { formatNumber, mapColor } from '../../src/colormap.js';
import {
  colorKey,
  colorModesOf,
  computeColors,
  effectiveMode,
  modeLabel,
  sharedRanges,
} from '../../src/colors.js';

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
