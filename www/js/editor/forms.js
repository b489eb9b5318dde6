// The editor's forms (panel.js holds the dialog; sliders.js a slider's):
// the side form of the one selected point, bar or body (names, coordinates, masses, lengths, a
// DOF's angle), adding a point by its coordinates, and the drawing's
// sensor list. Each form edits the editor's description `ed.d` and calls
// `ed.edited(note)`.
import { h } from '../dom.js';
import { parseNumber } from '../number.js';
import * as M from './model.js';

export const show = (v) => (v == null ? '' : String(Number(Number(v).toPrecision(8))));

/** The side form: the one selected point, bar or body, else the hint and a new point. */
export function sideForm(ed) {
  const pts = ed.selectedOf('point');
  const bars = ed.selectedOf('bar');
  const parts = [];
  if (ed.selected.size === 1 && pts.length === 1) parts.push(...pointForm(ed, M.findPoint(ed.d, pts[0])));
  else if (ed.selected.size === 1 && bars.length === 1) parts.push(...barForm(ed, M.findBar(ed.d, bars[0])));
  else if (ed.selected.size === 1 && ed.selectedOf('body').length === 1) parts.push(...bodyForm(ed, M.findBody(ed.d, ed.selectedOf('body')[0])));
  else {
    parts.push(
      h('p', {
        class: 'hint always',
        text: ed.selected.size
          ? `${ed.selected.size} selected: ${[...ed.selected].map((k) => k.split(':')[1]).join(', ')}. Join them, ground them or delete them.`
          : 'Add points (the Add point tool, or below), select two and Join them into a bar; Ground the fixed ones; make a bar hinged at a fixed point a DOF.',
      }),
      ...addPointForm(ed),
    );
  }
  return parts;
}

/** A labelled text input; `commit(text)` on change returns an error message or ''. */
export function input(id, label, value, commit, unit = '') {
  const input = h('input', { id, type: 'text', autocomplete: 'off', spellcheck: 'false', 'aria-describedby': `${id}-err`, props: { value } });
  const err = h('div', { class: 'field-error', id: `${id}-err`, role: 'alert' });
  input.addEventListener('change', () => {
    const msg = commit(input.value);
    err.textContent = msg || '';
    input.setAttribute('aria-invalid', msg ? 'true' : 'false');
  });
  return h(
    'div',
    { class: 'field' },
    h('label', { for: id }, h('span', { class: 'label-text', text: label }), unit ? h('span', { class: 'unit', text: unit }) : null),
    input,
    err,
  );
}

export function number(text, { optional = false, positive = false } = {}) {
  const v = parseNumber(text);
  if (v.empty) return optional ? { value: undefined } : { error: 'required: enter a number' };
  if (v.error) return v;
  if (positive && !(v.value > 0)) return { error: 'must be greater than 0' };
  return v;
}

function pointForm(ed, p) {
  const coord = (axis) =>
    input(
      `ed-point-${axis}`,
      axis,
      show(p[axis]),
      (t) => {
        const v = number(t);
        if (v.error) return v.error;
        M.movePoint(ed.d, p.name, axis === 'x' ? v.value : p.x, axis === 'y' ? v.value : p.y);
        ed.edited(`Moved ${p.name}.`);
        return '';
      },
      'm',
    );
  const fixed = h('input', { type: 'checkbox', id: 'ed-point-fixed', props: { checked: !!p.fixed } });
  fixed.addEventListener('change', () => {
    M.toggleFixed(ed.d, p.name);
    ed.edited(`${p.name} is ${p.fixed ? 'fixed to the ground' : 'moving'}.`);
  });
  return [
    h('h3', { text: `Point ${p.name}` }),
    input('ed-point-name', 'Name', p.name, (t) => {
      const name = t.trim();
      if (!M.renamePoint(ed.d, p.name, name)) return name ? `“${name}” is taken` : 'required';
      for (const s of ed.sensors ?? []) if (s.point === p.name) s.point = name;
      ed.selected = new Set([ed.keyOf('point', name)]);
      ed.edited(`Renamed to ${name}.`);
      return '';
    }),
    coord('x'),
    coord('y'),
    h('div', { class: 'check' }, fixed, h('label', { for: 'ed-point-fixed', text: 'Fixed to the ground' })),
  ];
}

function barForm(ed, b) {
  const dofIndex = ed.d.dofs.findIndex((x) => x.bar === b.name);
  const dof = ed.d.dofs[dofIndex];
  const isDof = h('input', { type: 'checkbox', id: 'ed-bar-dof', props: { checked: !!dof } });
  isDof.addEventListener('change', () => ed.toggleDof(b.name));
  const drawn = barLengthOf(ed.d, { ...b, length: undefined });
  return [
    h('h3', { text: `Bar ${b.name} (${b.from} → ${b.to})` }),
    input('ed-bar-name', 'Name', b.name, (t) => {
      const name = t.trim();
      if (!M.renameBar(ed.d, b.name, name)) return name ? `“${name}” is taken` : 'required';
      for (const s of ed.sensors ?? []) if (s.bar === b.name) s.bar = name;
      ed.selected = new Set([ed.keyOf('bar', name)]);
      ed.edited(`Renamed to ${name}.`);
      return '';
    }),
    input(
      'ed-bar-mass',
      'Mass',
      show(b.mass),
      (t) => {
        const v = number(t, { positive: true });
        if (v.error) return v.error;
        b.mass = v.value;
        ed.edited(`${b.name}: ${show(v.value)} kg.`);
        return '';
      },
      'kg',
    ),
    input(
      'ed-bar-length',
      `Length (empty: the drawn ${show(drawn.toFixed(4))} m)`,
      show(b.length),
      (t) => {
        const v = number(t, { optional: true, positive: true });
        if (v.error) return v.error;
        if (v.value === undefined) delete b.length;
        else b.length = v.value;
        ed.edited(`${b.name}: length ${v.value === undefined ? 'as drawn' : `${show(v.value)} m`}.`);
        return '';
      },
      'm',
    ),
    h('div', { class: 'check' }, isDof, h('label', { for: 'ed-bar-dof', text: 'A degree of freedom (hinged at its fixed end)' })),
    dof ? dofAngleInput(ed, b.name, dof, dofIndex) : null,
  ];
}

/** The initial angle of DOF `dofIndex` on the bar or body `name`. */
export function dofAngleInput(ed, name, dof, dofIndex) {
  return input(
    'ed-dof-angle',
    `DOF ${dofIndex} initial angle (empty: as drawn; pi/3 works)`,
    show(dof.angle),
    (t) => {
      const v = number(t, { optional: true });
      if (v.error) return v.error;
      if (v.value === undefined) delete dof.angle;
      else dof.angle = v.value;
      ed.edited(`${name}: initial angle ${v.value === undefined ? 'as drawn' : `${show(v.value)} rad`}.`);
      return '';
    },
    'rad',
  );
}

/**
 * A rigid body: name, mass, centre of mass and inertia (empty: the
 * outline's, docs/ALGORITHMS.md "Rigid bodies") and whether it is a DOF
 * (turning about its first or second point, the fixed one) with its angle.
 */
function bodyForm(ed, b) {
  const dofIndex = ed.d.dofs.findIndex((x) => x.bar === b.name);
  const dof = ed.d.dofs[dofIndex];
  const isDof = h('input', { type: 'checkbox', id: 'ed-body-dof', props: { checked: !!dof } });
  isDof.addEventListener('change', () => ed.toggleDof(b.name));
  return [
    h('h3', { text: `Body ${b.name} (${(b.points ?? []).join(', ')})` }),
    input('ed-body-name', 'Name', b.name, (t) => {
      const name = t.trim();
      if (!M.renameBody(ed.d, b.name, name)) return name ? `“${name}” is taken` : 'required';
      ed.selected = new Set([ed.keyOf('body', name)]);
      ed.edited(`Renamed to ${name}.`);
      return '';
    }),
    input(
      'ed-body-mass',
      'Mass',
      show(b.mass),
      (t) => {
        const v = number(t, { positive: true });
        if (v.error) return v.error;
        b.mass = v.value;
        ed.edited(`${b.name}: ${show(v.value)} kg.`);
        return '';
      },
      'kg',
    ),
    input(
      'ed-body-centre',
      `Centre of mass: along, across from ${b.points?.[0]} towards ${b.points?.[1]} (empty: the outline's)`,
      b.centre ? `${show(b.centre[0])}, ${show(b.centre[1])}` : '',
      (t) => {
        if (!t.trim()) {
          delete b.centre;
          ed.edited(`${b.name}: centre of the outline.`);
          return '';
        }
        const parts = t.split(',').map((x) => number(x));
        if (parts.length !== 2) return 'two numbers: along, across';
        const bad = parts.find((v) => v.error);
        if (bad) return bad.error;
        b.centre = parts.map((v) => v.value);
        ed.edited(`${b.name}: centre (${show(b.centre[0])}, ${show(b.centre[1])}) m.`);
        return '';
      },
      'm',
    ),
    input(
      'ed-body-inertia',
      'Moment of inertia about the centre (empty: the outline’s)',
      show(b.inertia),
      (t) => {
        const v = number(t, { optional: true, positive: true });
        if (v.error) return v.error;
        if (v.value === undefined) delete b.inertia;
        else b.inertia = v.value;
        ed.edited(`${b.name}: inertia ${v.value === undefined ? 'of the outline' : `${show(v.value)} kg m²`}.`);
        return '';
      },
      'kg m²',
    ),
    h('div', { class: 'check' }, isDof, h('label', { for: 'ed-body-dof', text: 'A degree of freedom (about its first or second point, the fixed one)' })),
    dof ? dofAngleInput(ed, b.name, dof, dofIndex) : null,
  ];
}

function addPointForm(ed) {
  const x = input('ed-new-x', 'New point x', '0', () => '', 'm');
  const y = input('ed-new-y', 'New point y', '0', () => '', 'm');
  const btn = h('button', { type: 'button', id: 'ed-add-point', class: 'small', text: 'Add point' });
  btn.addEventListener('click', () => {
    const vx = number(x.querySelector('input').value);
    const vy = number(y.querySelector('input').value);
    if (vx.error || vy.error) return ed.say(`new point: ${vx.error ?? vy.error}`);
    const name = M.addPoint(ed.d, vx.value, vy.value);
    ed.edited(`Added point ${name} at (${show(vx.value)}, ${show(vy.value)}) m.`);
    ed.dlg.querySelector('#ed-add-point')?.focus();
  });
  return [x, y, btn];
}

/** The sensors of the drawing, each with its problems and a remove button. */
export function sensorsPart(ed) {
  if (ed.sensors == null) {
    return [
      h('p', {
        class: 'hint always',
        text: `Sensors: the set “${ed.namedSet}”. Place sensor (then click a bar or a point) starts an explicit list from it.`,
      }),
    ];
  }
  const problems = (ed.scenarioProblems ?? []).filter((p) => p.path.startsWith('sensors['));
  return [
    h('h3', { text: `Sensors (${ed.sensors.length})` }),
    h(
      'ul',
      { class: 'ed-sensor-list' },
      ed.sensors.map((s, i) => {
        const where =
          s.point != null ? `point ${s.point}` : s.bar != null ? `bar ${s.bar}` : s.slider != null ? `slider ${s.slider}` : s.dof != null ? `DOF ${s.dof}` : '';
        const remove = h('button', { type: 'button', class: 'small ghost', 'aria-label': `Remove sensor ${i + 1}`, text: '×' });
        remove.addEventListener('click', () => {
          ed.sensors.splice(i, 1);
          ed.edited(`Removed sensor ${i + 1}.`);
        });
        const msg = problems
          .filter((p) => p.path === `sensors[${i}]` || p.path.startsWith(`sensors[${i}].`))
          .map((p) => p.message)
          .join('; ');
        return h(
          'li',
          { 'data-sensor': String(i), class: msg ? 'invalid' : '' },
          h('span', { text: `${i + 1}. ${s.kind} on ${where}` }),
          remove,
          msg ? h('span', { class: 'field-error', text: ` ${msg}` }) : null,
        );
      }),
    ),
  ];
}

export function barLengthOf(d, bar) {
  if (bar.length != null) return bar.length;
  const a = M.findPoint(d, bar.from);
  const b = M.findPoint(d, bar.to);
  return a && b ? Math.hypot(b.x - a.x, b.y - a.y) : Number.NaN;
}
