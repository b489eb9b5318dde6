// The editor's sliders (docs/PLAYGROUND.md, "The linkage editor"): the
// Add slider tool (click the point, then a bar, or where its fixed guide
// passes and a second place for its direction), the form that does the
// same by keyboard under a selected point, and the side form of a selected
// slider (name, mass, guide, DOF and its initial displacement). Each edits
// `ed.d` through slider-model.js and calls `ed.edited(note)`.
import { h } from '../dom.js';
import { input, number, show } from './forms.js';
import * as M from './model.js';
import * as S from './slider-model.js';

/** Two numbers "x, y" as typed, or {error}. */
function pair(text) {
  const parts = String(text)
    .split(',')
    .map((x) => number(x));
  if (parts.length !== 2) return { error: 'two numbers: x, y' };
  const bad = parts.find((v) => v.error);
  return bad ? { error: bad.error } : { value: parts.map((v) => v.value) };
}

const showPair = (v) => (v ? `${show(v[0])}, ${show(v[1])}` : '');

/** What the Add slider tool asks for next, by what it has. */
export function sliderToolHint(pending) {
  if (!pending) return 'Add slider: click the point that slides.';
  if (!pending.through) return `Slider of ${pending.point}: click a bar (it slides along the bar), or where its fixed guide passes (a point or anywhere).`;
  return `Slider of ${pending.point}: click a second place for the guide’s direction (or give its angle in the point’s form).`;
}

/**
 * A click with the Add slider tool: on a point, a bar or body, or the
 * background at world (x, y). `ed.pendingSlider` holds what the clicks so
 * far chose.
 */
export function sliderToolClick(ed, kind, name, x, y) {
  const pending = ed.pendingSlider;
  if (!pending) {
    if (kind !== 'point') return ed.say(sliderToolHint(null));
    return step(ed, { point: name });
  }
  if (!pending.through && (kind === 'bar' || kind === 'body')) return finish(ed, pending.point, { bar: name });
  // A point gives its own coordinates; elsewhere, the grid point clicked.
  const p = kind === 'point' ? M.findPoint(ed.d, name) : null;
  const at = p ? [p.x, p.y] : [x, y];
  if (!pending.through) return step(ed, { ...pending, through: at });
  // The second place sets the direction; the same place twice gives a zero one, which the core names.
  finish(ed, pending.point, { through: pending.through, direction: [at[0] - pending.through[0], at[1] - pending.through[1]] });
}

/** The tool's next step: what it holds so far, drawn (the first place's mark) and said. */
function step(ed, pending) {
  ed.pendingSlider = pending;
  ed.note = sliderToolHint(pending);
  ed.refresh();
}

function finish(ed, point, guide) {
  ed.pendingSlider = null;
  const r = S.addSlider(ed.d, point, guide);
  if (r.error) return ed.say(r.error);
  ed.selected = new Set([ed.keyOf('slider', r.name)]);
  ed.edited(`${point} slides ${guide.bar != null ? `on bar ${guide.bar}` : 'on a fixed guide'}: slider ${r.name}.`);
}

/** Under a selected moving point: puts it on a guide or a bar, by keyboard. */
export function newSliderForm(ed, p) {
  const guides = [...ed.d.bars, ...(ed.d.bodies ?? [])].map((b) => b.name);
  const on = h(
    'select',
    { id: 'ed-new-slider-on' },
    h('option', { value: '', text: 'a fixed guide' }),
    guides.map((n) => h('option', { value: n, text: `bar ${n}` })),
  );
  const through = input('ed-new-slider-through', 'Fixed guide through x, y', `${show(p.x)}, ${show(p.y)}`, () => '', 'm');
  const angle = input('ed-new-slider-angle', 'Fixed guide direction', '0', () => '', '° from +x');
  const mass = input('ed-new-slider-mass', 'Block mass', '1', () => '', 'kg');
  const add = h('button', { type: 'button', id: 'ed-add-slider', class: 'small', text: 'Add slider' });
  add.addEventListener('click', () => {
    const m = number(mass.querySelector('input').value);
    if (m.error || m.value < 0) return ed.say(`slider mass: ${m.error ?? 'must be 0 or more'}`);
    let guide = { bar: on.value };
    if (!on.value) {
      const t = pair(through.querySelector('input').value);
      const a = number(angle.querySelector('input').value);
      if (t.error || a.error) return ed.say(`slider guide: ${t.error ?? a.error}`);
      guide = { through: t.value, direction: S.directionOf(a.value) };
    }
    const r = S.addSlider(ed.d, p.name, guide, m.value);
    if (r.error) return ed.say(r.error);
    ed.selected = new Set([ed.keyOf('slider', r.name)]);
    ed.edited(`${p.name} slides ${guide.bar != null ? `on bar ${guide.bar}` : 'on a fixed guide'}: slider ${r.name}.`);
  });
  // Folded, so that selecting a point does not grow the side form (the dialog is centred: it would move the drawing).
  const box = h(
    'details',
    { class: 'ed-new-slider', id: 'ed-new-slider', open: !!ed.newSliderOpen },
    h('summary', { text: `Make ${p.name} slide…` }),
    h('div', { class: 'field' }, h('label', { for: 'ed-new-slider-on', text: 'On' }), on),
    through,
    angle,
    mass,
    add,
  );
  // Open stays open across the side form's redraws.
  box.addEventListener('toggle', () => {
    ed.newSliderOpen = box.open;
  });
  return box;
}

/** The side form of a selected slider. */
export function sliderForm(ed, s) {
  const fixed = S.onFixedGuide(s);
  const dofIndex = ed.d.dofs.findIndex((x) => x.slider === s.name);
  const dof = ed.d.dofs[dofIndex];
  const parts = [
    h('h3', { text: `Slider ${s.name} (${s.point} on ${fixed ? 'a fixed guide' : `bar ${s.bar}`})` }),
    input('ed-slider-name', 'Name', s.name, (t) => {
      const name = t.trim();
      if (!S.renameSlider(ed.d, s.name, name)) return name ? `“${name}” is taken` : 'required';
      for (const x of ed.sensors ?? []) if (x.slider === s.name) x.slider = name;
      ed.selected = new Set([ed.keyOf('slider', name)]);
      ed.edited(`Renamed to ${name}.`);
      return '';
    }),
    input(
      'ed-slider-mass',
      'Block mass',
      show(s.mass ?? 0),
      (t) => {
        const v = number(t);
        if (v.error) return v.error;
        if (v.value < 0) return 'must be 0 or more';
        if (v.value) s.mass = v.value;
        else delete s.mass;
        ed.edited(`${s.name}: ${show(v.value)} kg.`);
        return '';
      },
      'kg',
    ),
  ];
  if (fixed) parts.push(...fixedGuideInputs(ed, s));
  else
    parts.push(h('p', { class: 'hint always', text: `It slides along the line of ${s.bar}’s first two points; that bar’s angle is the DOF, not the slide.` }));
  if (fixed || dof) {
    const box = h('input', { type: 'checkbox', id: 'ed-slider-dof', props: { checked: !!dof } });
    box.addEventListener('change', () => ed.toggleSliderDof(s.name));
    parts.push(h('div', { class: 'check' }, box, h('label', { for: 'ed-slider-dof', text: 'A degree of freedom (its displacement along the guide)' })));
  }
  if (dof) parts.push(positionInput(ed, s, dof, dofIndex));
  return parts;
}

/** A fixed guide's point and direction, as x, y or as an angle. */
function fixedGuideInputs(ed, s) {
  const angle = S.degreesOf(s.direction);
  return [
    input(
      'ed-slider-through',
      'Guide through x, y',
      showPair(s.through),
      (t) => {
        const v = pair(t);
        if (v.error) return v.error;
        s.through = v.value;
        ed.edited(`${s.name}: guide through (${showPair(v.value)}) m.`);
        return '';
      },
      'm',
    ),
    input('ed-slider-direction', 'Guide direction x, y', showPair(s.direction), (t) => {
      const v = pair(t);
      if (v.error) return v.error;
      s.direction = v.value;
      ed.edited(`${s.name}: direction (${showPair(v.value)}).`);
      return '';
    }),
    input(
      'ed-slider-angle',
      'Guide direction as an angle',
      angle == null ? '' : show(angle),
      (t) => {
        const v = number(t);
        if (v.error) return v.error;
        s.direction = S.directionOf(v.value);
        ed.edited(`${s.name}: guide at ${show(v.value)}°.`);
        return '';
      },
      '° from +x',
    ),
  ];
}

/** The initial displacement of slider DOF `dofIndex` (m along the guide from its through point). */
function positionInput(ed, s, dof, dofIndex) {
  return input(
    'ed-slider-position',
    `DOF ${dofIndex} initial displacement (empty: as drawn)`,
    show(dof.position),
    (t) => {
      const v = number(t, { optional: true });
      if (v.error) return v.error;
      if (v.value === undefined) delete dof.position;
      else dof.position = v.value;
      ed.edited(`${s.name}: initial displacement ${v.value === undefined ? 'as drawn' : `${show(v.value)} m`}.`);
      return '';
    },
    'm',
  );
}
