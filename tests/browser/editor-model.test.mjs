// The linkage editor's data (www/js/editor/model.js), without a browser:
// Gruebler's count, joining points into bars and bodies (from/to in the
// order chosen), DOFs at the drawn angle, renames and deletes that keep
// the references consistent, every field the editor does not know kept,
// and problem paths mapped to the drawn element; sliders (slider-model.js)
// counted, renamed and deleted with their DOFs.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as M from '../../www/js/editor/model.js';
import * as S from '../../www/js/editor/slider-model.js';

/** The paper's four-bar drawn as a user would: points, then bars, then the DOF. */
function fourBar() {
  const d = M.empty();
  for (const [x, y, fixed] of [
    [0, 0, true],
    [10, 0, true],
    [0, 2, false],
    [10, 5, false],
  ])
    M.addPoint(d, x, y, fixed);
  M.join(d, ['P1', 'P3']);
  M.join(d, ['P3', 'P4']);
  M.join(d, ['P2', 'P4']);
  return d;
}

test('Gruebler: mobility = 2 x moving points - bars - (2P - 3) per body, with the sentence the status shows', () => {
  const d = fourBar();
  let m = M.mobility(d);
  assert.deepEqual([m.moving, m.bars, m.value, m.dofs, m.matches], [2, 3, 1, 0, false]);
  assert.equal(m.text, 'mobility 1 (2 × 2 moving points − 3 bars)');
  assert.match(M.mobilityAdvice(m), /choose 1 DOF/);
  M.toggleDof(d, 'bar1');
  m = M.mobility(d);
  assert.equal(m.matches, true);
  assert.equal(M.mobilityAdvice(m), '');
  // One bar too few: mobility 2 with 1 DOF.
  M.deleteBar(d, 'bar2');
  m = M.mobility(d);
  assert.deepEqual([m.value, m.dofs, m.matches], [2, 1, false]);
  assert.match(M.mobilityAdvice(m), /1 DOF chosen but the mobility is 2/);
  // One bar too many: over-constrained.
  M.join(d, ['P3', 'P4']);
  M.join(d, ['P1', 'P4']);
  m = M.mobility(d);
  assert.deepEqual([m.value, m.dofs], [0, 1]);
  assert.match(M.mobilityAdvice(m), /mobility is 0: the linkage is over-constrained, remove 1 bar/);
  // A rigid body of three moving points removes 2 x 3 - 3 = 3 coordinates.
  const t = M.empty();
  M.addPoint(t, 0, 0, true);
  for (const [x, y] of [
    [1, 0],
    [2, 0],
    [1, 1],
  ])
    M.addPoint(t, x, y);
  assert.deepEqual(M.join(t, ['P2', 'P3', 'P4']), { kind: 'body', name: 'body1' });
  assert.deepEqual(t.bodies, [{ name: 'body1', points: ['P2', 'P3', 'P4'], mass: 1 }]);
  assert.equal(M.mobility(t).value, 2 * 3 - 3);
  assert.equal(M.mobility(t).removed, 3);
  // A body hinged at a fixed point is a DOF about it: the angle of its first two points.
  assert.deepEqual(M.join(t, ['P1', 'P4', 'P3']), { kind: 'body', name: 'body2' });
  assert.equal(M.toggleDof(t, 'body2'), true);
  assert.deepEqual(t.dofs, [{ bar: 'body2', angle: Number((Math.PI / 4).toFixed(6)) }]);
  assert.deepEqual(M.targetOf(t, 'dofs[0].bar'), { kind: 'body', name: 'body2', field: 'dof' });
  assert.equal(M.renameBody(t, 'body2', 'plate'), true);
  assert.deepEqual(t.dofs[0].bar, 'plate');
  M.deleteBody(t, 'plate');
  assert.deepEqual(t.dofs, []);
  M.deletePoint(t, 'P2');
  assert.deepEqual(t.bodies, [{ name: 'body1', points: ['P3', 'P4'], mass: 1 }], 'a body keeps its other points');
});

test('joining two points makes a bar from the first chosen to the second; a DOF gets the angle from its fixed end', () => {
  const d = fourBar();
  assert.deepEqual(
    d.bars.map((b) => [b.name, b.from, b.to, b.mass]),
    [
      ['bar1', 'P1', 'P3', 1],
      ['bar2', 'P3', 'P4', 1],
      ['bar3', 'P2', 'P4', 1],
    ],
  );
  assert.equal(M.join(d, ['P4', 'P3']).error, 'P4 and P3 are already joined by a bar');
  assert.match(M.join(d, ['P1']).error, /select two points/);
  M.toggleDof(d, 'bar3');
  // From B (fixed, 10, 0) to P4 (10, 5): straight up.
  assert.deepEqual(d.dofs, [{ bar: 'bar3', angle: Number((Math.PI / 2).toFixed(6)) }]);
  assert.equal(M.toggleDof(d, 'bar3'), false);
  assert.deepEqual(d.dofs, []);
});

test('renames and deletes keep every reference; fields the editor does not know are kept', () => {
  const d = M.normalize({
    name: 'mine',
    gravity: [0, -3.7],
    points: [
      { name: 'A', x: 0, y: 0, fixed: true },
      { name: 'P1', x: 0, y: 2 },
      { name: 'P2', x: 4, y: 2 },
      { name: 'B', x: 4, y: 0, fixed: true },
    ],
    bars: [
      { name: 'crank', from: 'A', to: 'P1', mass: 2, length: 2 },
      { name: 'coupler', from: 'P1', to: 'P2', mass: 8 },
      { name: 'rocker', from: 'B', to: 'P2', mass: 5 },
    ],
    dofs: [{ bar: 'crank', angle: 1, velocity: 0.5, damping: 0.1, torque: 2 }],
  });
  assert.equal(M.renamePoint(d, 'P1', 'C'), true);
  assert.equal(M.renamePoint(d, 'C', 'P2'), false, 'a taken name');
  assert.deepEqual(d.bars[0], { name: 'crank', from: 'A', to: 'C', mass: 2, length: 2 });
  assert.equal(d.bars[1].from, 'C');
  assert.equal(M.renameBar(d, 'crank', 'input'), true);
  assert.deepEqual(d.dofs, [{ bar: 'input', angle: 1, velocity: 0.5, damping: 0.1, torque: 2 }]);
  M.movePoint(d, 'P2', 4.0004, 2.5);
  assert.deepEqual([d.points[2].x, d.points[2].y], [4, 2.5]);
  assert.equal(d.name, 'mine');
  assert.deepEqual(d.gravity, [0, -3.7]);
  M.deletePoint(d, 'C');
  assert.deepEqual(
    d.bars.map((b) => b.name),
    ['rocker'],
  );
  assert.deepEqual(d.dofs, [], 'the DOF of a deleted bar goes with it');
});

test('a problem path names the drawn element: a point, a bar, a DOF at its bar; the whole drawing otherwise', () => {
  const d = fourBar();
  M.toggleDof(d, 'bar1');
  assert.deepEqual(M.targetOf(d, 'bars[2].from'), { kind: 'bar', name: 'bar3', field: 'from' });
  assert.deepEqual(M.targetOf(d, 'mechanism.points[1].x'), { kind: 'point', name: 'P2', field: 'x' });
  assert.deepEqual(M.targetOf(d, 'dofs[0].bar'), { kind: 'bar', name: 'bar1', field: 'dof' });
  assert.equal(M.targetOf(d, 'bars'), null);
  assert.equal(M.targetOf(d, ''), null);
  assert.equal(M.targetOf(d, 'bars[9]'), null);
});

/** The slider-crank drawn as a user would: O fixed, the crank O-A, the rod A-B, B on the line y = 0. */
function sliderCrank() {
  const d = M.empty();
  M.addPoint(d, 0, 0, true);
  M.addPoint(d, 0.25, 0.433);
  M.addPoint(d, 2.203, 0);
  M.join(d, ['P1', 'P2']);
  M.join(d, ['P2', 'P3']);
  return d;
}

test('a slider removes one coordinate; its DOF is the drawn displacement along its fixed guide from the through point', () => {
  const d = sliderCrank();
  assert.deepEqual(S.addSlider(d, 'P3', { through: [0, 0], direction: S.directionOf(0) }, 3), { name: 'slider1' });
  assert.deepEqual(d.sliders, [{ name: 'slider1', point: 'P3', through: [0, 0], direction: [1, 0], mass: 3 }]);
  let m = M.mobility(d);
  assert.deepEqual([m.moving, m.bars, m.sliders, m.value], [2, 2, 1, 1]);
  assert.equal(m.text, 'mobility 1 (2 × 2 moving points − 2 bars − 1 slider)');
  assert.equal(M.mobilityAdvice(m), 'choose 1 DOF: a bar hinged at a fixed point or a slider on a fixed guide');
  // Its displacement as the DOF, not the crank's angle.
  assert.equal(S.toggleSliderDof(d, 'slider1'), true);
  assert.deepEqual(d.dofs, [{ slider: 'slider1', position: 2.203 }]);
  assert.equal(M.isDof(d, 'slider1'), false, 'an angle DOF is a bar’s');
  assert.equal(S.isSliderDof(d, 'slider1'), true);
  assert.equal(M.mobility(d).matches, true);
  // A guide at 90 degrees through (1, -1): the displacement is along +y from there.
  d.sliders[0].through = [1, -1];
  d.sliders[0].direction = S.directionOf(90);
  assert.deepEqual(d.sliders[0].direction, [0, 1]);
  S.toggleSliderDof(d, 'slider1');
  S.toggleSliderDof(d, 'slider1');
  assert.deepEqual(d.dofs, [{ slider: 'slider1', position: 1 }]);
  assert.deepEqual(S.directionOf(180), [-1, 0], 'no -0 at a quarter turn');
  assert.equal(S.degreesOf([0, -2]), -90);
  assert.equal(S.degreesOf([0, 0]), null);
  // On a bar instead: the same count, no through point, no direction.
  m = M.mobility(d);
  const t = sliderCrank();
  assert.deepEqual(S.addSlider(t, 'P3', { bar: 'bar1' }), { name: 'slider1' });
  assert.deepEqual(t.sliders, [{ name: 'slider1', point: 'P3', bar: 'bar1', mass: 1 }]);
  assert.equal(M.mobility(t).value, m.value);
  assert.deepEqual(S.guideLine(t, t.sliders[0]).at, [0, 0]);
  assert.match(S.addSlider(t, 'P9', { bar: 'bar1' }).error, /no point named/);
  assert.match(S.addSlider(t, 'P3', { bar: 'nope' }).error, /no bar or body named/);
});

test('renames follow a slider, its point and its guide bar; deleting the point or the bar deletes the slider and its DOF', () => {
  const d = sliderCrank();
  S.addSlider(d, 'P3', { through: [0, 0], direction: [1, 0] });
  S.addSlider(d, 'P2', { bar: 'bar2' });
  S.toggleSliderDof(d, 'slider1');
  assert.equal(S.renameSlider(d, 'slider1', 'piston'), true);
  assert.equal(S.renameSlider(d, 'piston', 'bar1'), false, 'a taken name');
  assert.deepEqual(
    d.dofs.map((x) => x.slider),
    ['piston'],
  );
  M.renamePoint(d, 'P3', 'B');
  M.renameBar(d, 'bar2', 'rod');
  assert.deepEqual(
    d.sliders.map((s) => [s.name, s.point, s.bar]),
    [
      ['piston', 'B', undefined],
      ['slider2', 'P2', 'rod'],
    ],
  );
  assert.equal(M.freshName(d, 'piston'), 'piston1');
  assert.equal(M.freshName(d, 'slider'), 'slider1');
  M.deleteBar(d, 'rod');
  assert.deepEqual(
    d.sliders.map((s) => s.name),
    ['piston'],
    'a slider on a deleted bar goes with it',
  );
  M.deletePoint(d, 'B');
  assert.equal(d.sliders, undefined, 'no empty list left behind');
  assert.deepEqual(d.dofs, [], 'nor the slider’s DOF');
});

test('a slider’s problem paths name the slider, and a slider DOF’s its slider', () => {
  const d = sliderCrank();
  S.addSlider(d, 'P3', { through: [0, 0], direction: [0, 0] });
  S.toggleSliderDof(d, 'slider1');
  assert.deepEqual(d.dofs, [{ slider: 'slider1' }], 'no displacement along a zero direction');
  assert.deepEqual(M.targetOf(d, 'sliders[0].direction'), { kind: 'slider', name: 'slider1', field: 'direction' });
  assert.deepEqual(M.targetOf(d, 'mechanism.sliders[0]'), { kind: 'slider', name: 'slider1', field: null });
  assert.deepEqual(M.targetOf(d, 'dofs[0].slider'), { kind: 'slider', name: 'slider1', field: 'dof' });
  d.dofs[0].slider = 'gone';
  assert.deepEqual(M.targetOf(d, 'dofs[0].slider'), { kind: 'dof', name: 'gone', field: 'slider' });
});
