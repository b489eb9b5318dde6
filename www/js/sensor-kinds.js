// How the page draws a sensor of each kind: one row per kind of the core's
// catalogue (presets().sensorKinds, src/wasm/presets.rs, which holds its
// label, unit, noise and fields). tests/browser/sensor-kinds.test.mjs
// fails when a kind of the catalogue has no row here.
//
//   place  where it sits: 'dof' (the fixed hub of its DOF's bar), 'bar'
//          (on a bar: its middle, or its place along and across the bar),
//          'point' (at a point, or placed on a bar), 'slider' (on a slider:
//          the editor lists it at its slider; the Mechanism view does
//          not mark it)
//   glyph  the Mechanism view's mark: 'hub' a ring round the hub, 'arc' an
//          open ring at the bar's middle, 'ring' a ring at its place,
//          'arrow' a square with its measuring axis
//   short  the Mechanism view's label (with the axis for a 'ring'; null: none)
//   badge  the letter of the editor's badge on a bar
export const SENSOR_KINDS = Object.freeze({
  encoder: { place: 'dof', glyph: 'hub', short: 'encoder', badge: 'E' },
  gyroscope: { place: 'bar', glyph: 'arc', short: 'gyro', badge: 'G' },
  accelerometer: { place: 'bar', glyph: 'arrow', short: null, badge: 'A' },
  inclinometer: { place: 'bar', glyph: 'arc', short: 'incl', badge: 'I' },
  marker: { place: 'point', glyph: 'ring', short: 'marker', badge: 'M' },
  markerVelocity: { place: 'point', glyph: 'ring', short: 'marker v', badge: 'M' },
  angularAccelerometer: { place: 'bar', glyph: 'arc', short: 'ang. acc.', badge: 'A' },
  linearEncoder: { place: 'slider', glyph: 'arrow', short: 'lin. enc.', badge: 'L' },
  sliderAccelerometer: { place: 'slider', glyph: 'arrow', short: null, badge: 'A' },
});

/** The row of sensor kind `kind`, or null for a kind the page does not know. */
export const sensorLook = (kind) => (Object.hasOwn(SENSOR_KINDS, kind) ? SENSOR_KINDS[kind] : null);
