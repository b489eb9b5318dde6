// The page's drawing table (www/js/sensor-kinds.js) against the core's
// sensor catalogue (presets().sensorKinds), without a browser: a kind the
// core adds without its row here would be drawn by no one.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SENSOR_KINDS, sensorLook } from '../../www/js/sensor-kinds.js';
import { nodeApi } from './helpers.mjs';

const catalogue = async () => (await nodeApi()).presets().sensorKinds;

test('every kind of presets().sensorKinds has one row, and every row is a kind of the catalogue', async () => {
  const kinds = (await catalogue()).map((k) => k.kind);
  assert.ok(kinds.length >= 7, `the catalogue lists ${kinds.length} kinds`);
  assert.deepEqual(
    kinds.filter((k) => sensorLook(k) == null),
    [],
    'kinds without a row in www/js/sensor-kinds.js',
  );
  assert.deepEqual(
    Object.keys(SENSOR_KINDS).filter((k) => !kinds.includes(k)),
    [],
    'rows for kinds the core does not have',
  );
});

test("a row's place and glyph agree with the kind's fields", async () => {
  for (const k of await catalogue()) {
    const row = sensorLook(k.kind);
    if (!row) continue; // named by the test above
    const types = new Set(k.fields.map((f) => f.type));
    const names = new Set(k.fields.map((f) => f.name));
    const needs = { dof: names.has('dof'), bar: types.has('bar'), point: types.has('point'), slider: types.has('slider') }[row.place];
    assert.ok(needs, `${k.kind}: placed at a ${row.place} but it has no such field`);
    assert.ok(['hub', 'arc', 'ring', 'arrow'].includes(row.glyph), `${k.kind}: glyph ${row.glyph}`);
    // The hub is found from the DOF; a ring's label names the axis read.
    assert.equal(row.glyph === 'hub', row.place === 'dof', `${k.kind}: the hub glyph goes with a DOF`);
    if (row.glyph === 'ring') assert.ok(names.has('axis'), `${k.kind}: a ring's label names its axis`);
    if (row.glyph !== 'arrow') assert.ok(row.short, `${k.kind}: the Mechanism view labels it`);
    assert.match(row.badge, /^[A-Z]$/, `${k.kind}: the editor's badge is one letter`);
  }
});
