// The page's scenario coding (www/js/scenario.js), without a browser: the
// `#s=` value round-trips, holds only what differs from the default, and
// malformed or hostile input is refused or defused.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { diff, merge, encodeScenario, decodeScenario, toBase64Url, fromBase64Url, canonical, setPath, getPath } from '../../www/js/scenario.js';

const defaults = {
  mechanism: 'four-bar',
  sensors: 'encoder',
  methods: ['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'],
  modelErrors: { gravity: 1, initialAngle: Math.PI / 16, initialVelocity: 0, bars: [], damping: 0, torque: 0 },
  dt: 0.005,
  duration: 180,
  warmup: 20,
  seed: 1,
  sampleEvery: 1,
  filter: { initialCovariance: 7.6154e-3, mlWindow: 500, shWindow: 500, initialPsi: 0, shThreshold: 1.96 },
};

test('the default encodes to nothing; a change encodes to just that change', () => {
  assert.equal(encodeScenario(defaults, defaults), '');
  const s = merge(defaults, { sensors: 'gyro-crank', filter: { mlWindow: 250 } });
  assert.deepEqual(diff(s, defaults), { sensors: 'gyro-crank', filter: { mlWindow: 250 } });
  const value = encodeScenario(s, defaults);
  assert.match(value, /^[A-Za-z0-9_-]+$/);
  assert.deepEqual(decodeScenario(value, defaults), s);
});

test('arrays and objects replace as a whole; unicode survives base64url', () => {
  const s = merge(defaults, { sensors: [{ kind: 'gyroscope', bar: 'cräñk ✓', std: 1e-3 }], modelErrors: { onset: { time: 60, torque: 5 } } });
  assert.deepEqual(decodeScenario(encodeScenario(s, defaults), defaults), s);
  assert.equal(fromBase64Url(toBase64Url('π/16 ✓')), 'π/16 ✓');
});

test('malformed values are refused with a reason', () => {
  for (const [value, why] of [
    ['%%%', /base64url/],
    ['eyJh', /JSON/],
    [toBase64Url('[1,2]'), /object/],
    [toBase64Url('null'), /object/],
    [toBase64Url('"four-bar"'), /object/],
    ['A'.repeat(70_000), /too long/],
    [Buffer.from([0xff, 0xfe, 0x00]).toString('base64url'), /base64url/],
  ])
    assert.throws(() => decodeScenario(value, defaults), why, value.slice(0, 20));
});

test('prototype keys from a link are dropped', () => {
  const s = decodeScenario(toBase64Url('{"__proto__":{"polluted":1},"filter":{"constructor":{"prototype":{"x":1}},"mlWindow":50}}'), defaults);
  assert.equal({}.polluted, undefined);
  assert.equal(Object.prototype.x, undefined);
  assert.equal(s.filter.mlWindow, 50);
  assert.equal(Object.hasOwn(s.filter, 'constructor'), false);
  setPath(s, '__proto__.evil', 1);
  assert.equal({}.evil, undefined);
});

test('paths and canonical JSON', () => {
  const s = merge(defaults, {});
  setPath(s, 'modelErrors.bars[0].massScale', 1.2);
  assert.equal(getPath(s, 'modelErrors.bars.0.massScale'), 1.2);
  setPath(s, 'filter.plantNoise', undefined);
  assert.equal('plantNoise' in s.filter, false);
  assert.equal(canonical({ b: 1, a: { d: 2, c: 3 } }), canonical({ a: { c: 3, d: 2 }, b: 1 }));
});
