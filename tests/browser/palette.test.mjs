// The methods' palette (www/js/palette.js), checked without a browser:
// twelve methods, no two with the same colour and line style, and inside
// each line style every two colours apart (CIE76 ΔE in CIELAB) for normal
// vision and under simulated protanopia, deuteranopia and tritanopia
// (Machado, Oliveira and Fernandes 2009, severity 1, applied in linear RGB).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { DOTTED, SOLID, methodDash, methodStyle } from '../../www/js/palette.js';

const METHODS = [
  'errorEKF',
  'AerrorEKF',
  'AerrorEKF_SH',
  'errorEKF_SHaug',
  'AerrorEKF_SHaug',
  'errorEKF_CF',
  'errorEKF_EJ',
  'DEKF',
  'UKF',
  'CEKF',
  'CEKF_TR',
  'SCKF',
];
const SIMULATIONS = {
  normal: [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
  ],
  protanopia: [
    [0.152286, 1.052583, -0.204868],
    [0.114503, 0.786281, 0.099216],
    [-0.003882, -0.048116, 1.051998],
  ],
  deuteranopia: [
    [0.367322, 0.860646, -0.227968],
    [0.280085, 0.672501, 0.047413],
    [-0.01182, 0.04294, 0.968881],
  ],
  tritanopia: [
    [1.255528, -0.076749, -0.178779],
    [-0.078411, 0.930809, 0.147602],
    [0.004733, 0.691367, 0.3039],
  ],
};
/** The smallest ΔE the palette keeps between two colours of one line style. */
const MIN_DELTA_E = 15;

const linear = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
const rgb = (hex) => [1, 3, 5].map((i) => linear(Number.parseInt(hex.slice(i, i + 2), 16) / 255));
function lab([r, g, b]) {
  const f = (t) => (t > 0.008856 ? Math.cbrt(t) : 7.787 * t + 16 / 116);
  const [x, y, z] = [(0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047, 0.2126 * r + 0.7152 * g + 0.0722 * b, (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883];
  return [116 * f(y) - 16, 500 * (f(x) - f(y)), 200 * (f(y) - f(z))];
}
const seen = (hex, m) => {
  const v = rgb(hex);
  return lab(m.map((row) => Math.min(1, Math.max(0, row[0] * v[0] + row[1] * v[1] + row[2] * v[2]))));
};
const deltaE = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

test('the twelve methods have twelve different pairs of colour and line style; the paper’s three keep their colours', () => {
  const pairs = METHODS.map((m) => `${methodStyle(m).color} ${methodStyle(m).dotted}`);
  assert.equal(new Set(pairs).size, 12, pairs.join(', '));
  assert.deepEqual(
    ['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'].map((m) => methodStyle(m).color),
    ['#0072B2', '#E69F00', '#009E73'],
  );
  // The smoothed line differs from the filtered one in both groups.
  for (const m of METHODS) assert.notDeepEqual(methodDash(m, true), methodDash(m));
});

test('inside each line style, every two colours stay apart under each simulated colour deficiency', () => {
  for (const [style, colors] of [
    ['solid', SOLID],
    ['dotted', DOTTED],
  ]) {
    const used = METHODS.filter((m) => methodStyle(m).dotted === (style === 'dotted')).map((m) => methodStyle(m).color);
    assert.deepEqual([...used].sort(), [...colors].sort(), style);
    for (const [name, m] of Object.entries(SIMULATIONS))
      for (let i = 0; i < used.length; i++)
        for (let j = i + 1; j < used.length; j++) {
          const d = deltaE(seen(used[i], m), seen(used[j], m));
          assert.ok(d >= MIN_DELTA_E, `${style}, ${name}: ${used[i]} and ${used[j]} are ${d.toFixed(1)} apart`);
        }
  }
});
