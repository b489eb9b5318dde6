// The scenario form, generated from the API's presets and parameter list.
// The scenario object is the source of truth; every field writes into it
// and reports local problems (unparsable text). Problems from the API's
// validation are shown at the field whose path they name.
import { h, replace } from './dom.js';
import { clone, defaultWarmup, getPath, setPath, isObject } from './scenario.js';
import { linkageOf, barLength, elementsOf, dofKindsOf } from './meta.js';
import { unit as fmtUnit, asDofsUnit, dofUnits } from './format.js';
import { parseNumber, show } from './number.js';
import { sensorList } from './sensor-list.js';
import { glossaryButton, termOfField } from './glossary.js';
import { PER_METHOD_PATHS, perMethodField } from './per-method.js';

const CUSTOM = 'custom';

export class Controls {
  /**
   * root: the form element; meta: normalized presets; onChange(scenario,
   * localProblems, {structural}) after every edit; expandSensors(scenario)
   * resolves with the scenario's sensors as the core expands a named set
   * (rejects with the core's error); sensorNote, an element kept under the
   * sensor field across renders (the observability note).
   */
  constructor(root, meta, { onChange, onRandomSeed, expandSensors, onEditMechanism, sensorNote = null }) {
    this.onEditMechanism = onEditMechanism;
    this.sensorNote = sensorNote;
    this.root = root;
    this.meta = meta;
    this.onChange = onChange;
    this.onRandomSeed = onRandomSeed;
    this.expandSensors = expandSensors;
    this.fields = new Map(); // path -> {wrap, error, input?, exact?, shown?}
    this.local = new Map(); // path -> message
    this.params = new Map(meta.parameters.map((p) => [p.path, p]));
    this.scenario = clone(meta.defaults);
  }

  get linkage() {
    return linkageOf(this.meta, this.scenario.mechanism);
  }

  /**
   * A scenario field's unit as the core writes it for angle DOFs (the
   * initial-angle error in rad, the torque in N m, the plant noise in
   * rad²/s⁴) in the units of the mechanism's DOFs (m, N, m²/s⁴ for a
   * slider's); units without rad or N m are unchanged.
   */
  dofUnit(unit) {
    return asDofsUnit(unit, dofKindsOf(this.meta, this.scenario.mechanism));
  }

  /** Replaces the scenario and rebuilds the form. */
  setScenario(s) {
    this.scenario = clone(s);
    this.local.clear();
    this.render();
  }

  changed(structural = false) {
    if (structural) this.render();
    this.onChange(
      this.scenario,
      [...this.local].map(([path, message]) => ({ path, message })),
    );
  }

  render() {
    const active = document.activeElement?.id;
    this.fields.clear();
    replace(
      this.root,
      this.section('Mechanism and sensors', 'mech', [this.mechanismField(), this.sensorsField()]),
      this.section('Methods', 'methods', [this.methodsField(), this.smoothField()]),
      this.section('Filter', 'filter', this.filterFields()),
      this.section('Model errors', 'errors', [
        ...this.paramFields((p) => p.path.startsWith('modelErrors.') && !p.path.startsWith('modelErrors.onset') && !p.path.startsWith('modelErrors.bars')),
        this.barErrorsField(),
        this.onsetField(),
      ]),
      this.section('Simulation', 'sim', [...this.paramFields((p) => !p.path.includes('.'))]),
    );
    if (active) document.getElementById(active)?.focus();
  }

  section(title, key, children) {
    const open = this.openSections?.[key] ?? !['errors-closed'].includes(key);
    const d = h('details', { class: 'section', 'data-section': key, open }, h('summary', { text: title }), ...children);
    d.addEventListener('toggle', () => ((this.openSections ??= {})[key] = d.open));
    return d;
  }

  /** One labelled text input bound to `path` (number). */
  numberField(path, { label, unit, help, optional, placeholder, integer, min, max, id, spec } = {}) {
    const p = spec ?? this.params.get(path) ?? {};
    optional ??= p.optional && p.default == null;
    label ??= p.label ?? path;
    unit ??= this.dofUnit(p.unit);
    help ??= p.help;
    integer ??= p.integer;
    const inputId = id ?? `f-${path.replace(/[^a-zA-Z0-9]+/g, '-')}`;
    const hintId = `${inputId}-hint`;
    const errId = `${inputId}-err`;
    const value = getPath(this.scenario, path);
    const input = h('input', {
      id: inputId,
      type: 'text',
      inputmode: integer ? 'numeric' : 'decimal',
      autocomplete: 'off',
      spellcheck: 'false',
      'data-path': path,
      placeholder: placeholder ?? (optional ? 'default' : ''),
      'aria-describedby': `${hintId} ${errId}`,
      props: { value: show(value) },
    });
    const error = h('div', { class: 'field-error', id: errId, role: 'alert' });
    const rangeText = rangeHint({ ...p, min: min ?? p.min, max: max ?? p.max });
    const wrap = h(
      'div',
      { class: 'field' },
      h('label', { for: inputId }, h('span', { class: 'label-text', text: label }), unit ? h('span', { class: 'unit', text: fmtUnit(unit) }) : null),
      input,
      h('div', { class: 'hint', id: hintId, text: [help, rangeText].filter(Boolean).join(' ') }),
      h('div', { class: 'field-glossary' }, glossaryButton(termOfField(path))),
      error,
    );
    const f = { wrap, error, input, exact: value, shown: show(value) };
    this.fields.set(path, f);
    input.addEventListener('input', () => {
      const text = input.value;
      let v;
      if (text === f.shown && f.exact !== undefined) v = { value: f.exact };
      else v = parseNumber(text);
      if (v.empty && optional) {
        this.local.delete(path);
        setPath(this.scenario, path, undefined);
      } else if (v.empty) {
        this.local.set(path, 'required: enter a number');
      } else if (v.error) {
        this.local.set(path, v.error);
      } else if (integer && !Number.isInteger(v.value)) {
        this.local.set(path, 'must be a whole number');
      } else {
        this.local.delete(path);
        const before = this.scenario.duration;
        setPath(this.scenario, path, v.value);
        if (path === 'duration') this.followWarmup(before);
      }
      this.markLocal(path);
      this.changed();
    });
    return wrap;
  }

  /**
   * A warm-up on the default rule for the duration `before` follows the new
   * duration (defaultWarmup); one typed off the rule stays as typed.
   */
  followWarmup(before) {
    const f = this.fields.get('warmup');
    if (!f || this.local.has('warmup') || this.scenario.warmup !== defaultWarmup(before)) return;
    const w = defaultWarmup(this.scenario.duration);
    if (!Number.isFinite(w)) return;
    this.scenario.warmup = w;
    f.exact = w;
    f.shown = show(w);
    f.input.value = f.shown;
  }

  markLocal(path) {
    const f = this.fields.get(path);
    if (!f) return;
    const msg = this.local.get(path);
    f.error.textContent = msg ?? '';
    f.wrap.classList.toggle('invalid', !!msg);
    f.input?.setAttribute('aria-invalid', msg ? 'true' : 'false');
  }

  paramFields(pred) {
    return this.meta.parameters.filter(pred).map((p) => {
      if (p.path === 'filter.plantNoise') {
        const mech = this.meta.mechanisms.find((m) => m.name === this.scenario.mechanism);
        const tuned = mech?.plantNoise;
        return perMethodField(this, p.path, {
          optional: tuned != null,
          placeholder: tuned != null ? `${show(tuned)} (${mech.name} tuned)` : 'required for a custom linkage',
        });
      }
      if (PER_METHOD_PATHS.has(p.path)) return perMethodField(this, p.path, {});
      if (p.path === 'seed' && this.onRandomSeed) {
        const f = this.numberField(p.path);
        const btn = h('button', { type: 'button', class: 'small', text: 'New seed', title: 'Draw a random seed: new sensor noise, same everything else' });
        btn.addEventListener('click', async () => {
          const seed = await this.onRandomSeed();
          if (!Number.isInteger(seed)) return;
          this.scenario.seed = seed;
          this.local.delete('seed');
          this.changed(true);
        });
        f.querySelector('input').after(btn);
        f.classList.add('with-button');
        return f;
      }
      return this.numberField(p.path);
    });
  }

  selectField(path, label, options, value, onPick, { help, id } = {}) {
    const inputId = id ?? `f-${path.replace(/[^a-zA-Z0-9]+/g, '-')}`;
    const sel = h(
      'select',
      { id: inputId, 'data-path': path, 'aria-describedby': `${inputId}-err` },
      options.map(([v, text]) => h('option', { value: v, text, props: { selected: v === value } })),
    );
    const error = h('div', { class: 'field-error', id: `${inputId}-err`, role: 'alert' });
    const wrap = h(
      'div',
      { class: 'field' },
      label ? h('label', { for: inputId }, h('span', { class: 'label-text', text: label })) : null,
      sel,
      help ? h('div', { class: 'hint always', text: help }) : null,
      h('div', { class: 'field-glossary always' }, glossaryButton(termOfField(path))),
      error,
    );
    sel.addEventListener('change', () => onPick(sel.value));
    this.fields.set(path, { wrap, error, input: sel });
    return wrap;
  }

  /** The filter's numeric fields with the shaping rule after the other shaping fields. */
  filterFields() {
    const params = this.meta.parameters.filter((p) => p.path.startsWith('filter.'));
    const fields = this.paramFields((p) => p.path.startsWith('filter.'));
    const at = params.findIndex((p) => p.path === 'filter.shThreshold');
    fields.splice(at < 0 ? fields.length : at + 1, 0, this.shapingRuleField());
    return fields;
  }

  /** filter.shapingRule: a name of presets().shapingRules (not in the numeric parameter table). */
  shapingRuleField() {
    const rules = this.meta.shapingRules;
    if (!rules.length) return null;
    const s = this.scenario;
    const value = s.filter?.shapingRule ?? rules[0].name;
    const opts = rules.map((r, i) => [r.name, i === 0 ? `${r.name} (default)` : r.name]);
    // A name from a link or file that the core does not know stays visible; validation flags it.
    if (!rules.some((r) => r.name === value)) opts.push([String(value), `${value} (unknown)`]);
    return this.selectField(
      'filter.shapingRule',
      'Shaping rule (ψ)',
      opts,
      value,
      (v) => {
        setPath(s, 'filter.shapingRule', v);
        this.changed(true);
      },
      { help: rules.find((r) => r.name === value)?.text ?? '' },
    );
  }

  mechanismField() {
    const s = this.scenario;
    const custom = isObject(s.mechanism);
    const opts = this.meta.mechanisms.map((m) => [m.name, m.label || m.name]);
    if (custom) opts.push([CUSTOM, `custom: ${s.mechanism.name || 'linkage'}`]);
    const mech = this.meta.mechanisms.find((m) => m.name === s.mechanism);
    const field = this.selectField(
      'mechanism',
      'Mechanism',
      opts,
      custom ? CUSTOM : s.mechanism,
      (v) => {
        if (v === CUSTOM) return;
        s.mechanism = v;
        this.changed(true);
      },
      { help: custom ? `From the link, a file or the drawing. ${describeLinkage({ linkage: s.mechanism })}` : describeLinkage(mech) },
    );
    if (this.onEditMechanism) {
      const btn = h('button', { type: 'button', id: 'edit-mechanism', class: 'small', text: 'Draw / edit…', title: 'Draw the linkage or change this one' });
      btn.addEventListener('click', () => this.onEditMechanism());
      field.querySelector('select').after(btn);
      field.classList.add('with-button');
    }
    return field;
  }

  sensorsField() {
    const s = this.scenario;
    const custom = Array.isArray(s.sensors);
    // A named set the preset cannot carry (the pendulum has no coupler) is left out.
    const mech = this.meta.mechanisms.find((m) => m.name === s.mechanism);
    const carried = (x) => !mech || x.name in mech.sensorSets || x.name === s.sensors;
    const opts = this.meta.sensorSets.filter(carried).map((x) => [x.name, x.label]);
    opts.push([CUSTOM, 'custom list…']);
    const set = this.meta.sensorSets.find((x) => x.name === s.sensors);
    const field = this.selectField(
      'sensors',
      'Sensors',
      opts,
      custom ? CUSTOM : s.sensors,
      (v) => {
        if (v !== CUSTOM) {
          s.sensors = v;
          this.local.delete('sensors');
          this.changed(true);
          return;
        }
        // The named set as the core expands it on this mechanism.
        this.expandSensors(clone(s)).then(
          (list) => {
            s.sensors = list;
            this.local.delete('sensors');
            this.changed(true);
          },
          (e) => {
            this.local.set('sensors', e.message);
            this.render();
            this.markLocal('sensors');
            this.changed();
          },
        );
      },
      { help: custom ? 'Add, remove and place sensors below; noise σ per sensor.' : set?.text },
    );
    return h('div', {}, field, custom ? sensorList(this) : null, this.sensorNote);
  }

  methodsField() {
    const s = this.scenario;
    const err = h('div', { class: 'field-error', role: 'alert' });
    const boxes = this.meta.methods.map((m) => {
      const id = `f-method-${m.name}`;
      const cb = h('input', { type: 'checkbox', id, value: m.name, props: { checked: s.methods.includes(m.name) } });
      cb.addEventListener('change', () => {
        const chosen = new Set(s.methods);
        if (cb.checked) chosen.add(m.name);
        else chosen.delete(m.name);
        s.methods = this.meta.methods.map((x) => x.name).filter((n) => chosen.has(n));
        // With smoothing on, the smooth field's note depends on the methods; so do the per-method rows.
        this.changed(s.smooth === true || isObject(s.filter?.plantNoise) || isObject(s.filter?.readingTime));
      });
      const swatch = h('span', { class: `swatch method-${m.name}`, 'aria-hidden': 'true' });
      // With smoothing on, a method without a smoother says so at its name.
      const noSmoother = s.smooth === true && !m.smooths;
      return h(
        'div',
        { class: 'check' },
        cb,
        h(
          'label',
          { for: id, title: m.text },
          swatch,
          h('span', { text: m.name }),
          noSmoother ? h('span', { class: 'tag no-smoother', 'data-testid': 'no-smoother', text: 'filtered only: no smoother' }) : null,
        ),
        h('div', { class: 'hint', text: m.text }),
      );
    });
    const wrap = h('div', { class: 'field methods' }, boxes, err);
    this.fields.set('methods', { wrap, error: err });
    return wrap;
  }

  /** `smooth`: the fixed-interval smoother after each forward pass (the methods with `smooths`). */
  smoothField() {
    const s = this.scenario;
    const on = s.smooth === true;
    const cb = h('input', {
      type: 'checkbox',
      id: 'f-smooth',
      'data-path': 'smooth',
      'aria-describedby': 'f-smooth-hint f-smooth-err',
      props: { checked: on },
    });
    cb.addEventListener('change', () => {
      s.smooth = cb.checked;
      // Re-rendered: the methods without a smoother say so while it is on.
      this.changed(true);
    });
    const smoothing = this.meta.methods.filter((m) => m.smooths).map((m) => m.name);
    const chosen = this.meta.methods.filter((m) => (s.methods ?? []).includes(m.name));
    const none = on && chosen.length > 0 && !chosen.some((m) => m.smooths);
    const err = h('div', { class: 'field-error', id: 'f-smooth-err', role: 'alert' });
    const wrap = h(
      'div',
      { class: 'field smooth' },
      h('div', { class: 'check' }, cb, h('label', { for: 'f-smooth', text: 'Smooth (offline)' })),
      h('div', {
        class: 'hint always',
        id: 'f-smooth-hint',
        text: `After each method's forward pass, a fixed-interval (Rauch–Tung–Striebel) smoother runs back over the whole record: estimates that use every reading, past and future, shown dashed beside the filtered ones. Only the error-state filters have one (${smoothing.join(', ')}).`,
      }),
      none
        ? h('div', { class: 'hint always warn', 'data-testid': 'smooth-none', text: 'None of the chosen methods has a smoother: nothing will be smoothed.' })
        : null,
      err,
    );
    this.fields.set('smooth', { wrap, error: err, input: cb });
    return wrap;
  }

  barErrorsField() {
    const s = this.scenario;
    const e = (s.modelErrors ??= {});
    e.bars ??= [];
    const bars = elementsOf(this.linkage).map((b) => [b.name, b.name]);
    const rows = e.bars.map((b, i) => {
      const base = `modelErrors.bars[${i}]`;
      const barOpts = bars.some(([n]) => n === b.bar) ? bars : [...bars, [b.bar ?? '', `${b.bar ?? '?'} (not in this mechanism)`]];
      const remove = h('button', { type: 'button', class: 'small ghost remove', 'aria-label': `Remove bar error ${i + 1}`, title: 'Remove', text: '×' });
      remove.addEventListener('click', () => {
        e.bars.splice(i, 1);
        this.changed(true);
      });
      const row = h(
        'div',
        { class: 'row-item' },
        h('div', { class: 'row-head' }, h('span', { class: 'row-num', text: `${i + 1}` }), remove),
        h(
          'div',
          { class: 'row-fields' },
          this.selectField(
            `${base}.bar`,
            'Bar',
            barOpts,
            b.bar,
            (v) => {
              b.bar = v;
              this.changed();
            },
            { id: `f-barerr-${i}-bar` },
          ),
          this.barErrorParam(`${base}`, 'massScale', 'Mass factor', i),
          this.barErrorParam(`${base}`, 'lengthScale', 'Length factor', i),
        ),
      );
      this.fields.set(base, { wrap: row, error: row.querySelector('.field-error') });
      return row;
    });
    const add = h('button', { type: 'button', class: 'small', text: '+ bar with wrong mass or length' });
    add.addEventListener('click', () => {
      e.bars.push({ bar: bars[0]?.[0] ?? '', massScale: 1.1, lengthScale: 1 });
      this.changed(true);
    });
    const err = h('div', { class: 'field-error', role: 'alert' });
    const wrap = h(
      'div',
      { class: 'field' },
      h('div', { class: 'label-text', text: 'Bars of the model' }),
      h('div', { class: 'row-list' }, rows, h('div', { class: 'row-add' }, add)),
      err,
    );
    this.fields.set('modelErrors.bars', { wrap, error: err });
    return wrap;
  }

  barErrorParam(base, name, fallback, i) {
    const p = this.meta.barErrorParameters.find((x) => x.path === name) ?? {};
    return this.numberField(`${base}.${name}`, { label: p.label ?? fallback, spec: p, id: `f-barerr-${i}-${name}` });
  }

  onsetField() {
    const s = this.scenario;
    const e = (s.modelErrors ??= {});
    const on = isObject(e.onset);
    const cb = h('input', { type: 'checkbox', id: 'f-onset', props: { checked: on } });
    cb.addEventListener('change', () => {
      if (cb.checked) {
        const d = (p, fallback) => this.params.get(`modelErrors.onset.${p}`)?.default ?? fallback;
        e.onset = { time: Math.min(d('time', 90), (s.duration ?? 180) / 2), damping: d('damping', 0), torque: d('torque', 5) };
      } else delete e.onset;
      this.changed(true);
    });
    const fields = on
      ? this.meta.parameters.filter((p) => p.path.startsWith('modelErrors.onset.')).map((p) => this.numberField(p.path, { optional: false }))
      : [];
    const err = h('div', { class: 'field-error', role: 'alert' });
    const wrap = h(
      'div',
      { class: 'field onset' },
      h('div', { class: 'check' }, cb, h('label', { for: 'f-onset', text: 'A fault switches on during the run' })),
      h('div', {
        class: 'hint always',
        text: 'Extra damping or torque in the real mechanism from a given time: watch the adaptive methods react (Adaptation view).',
      }),
      fields,
      err,
    );
    this.fields.set('modelErrors.onset', { wrap, error: err });
    return wrap;
  }

  /** Shows API problems at their fields; returns the ones with no field. */
  showProblems(problems) {
    for (const [path, f] of this.fields) {
      if (this.local.has(path)) continue;
      f.error.textContent = '';
      f.wrap.classList.remove('invalid');
      f.input?.setAttribute('aria-invalid', 'false');
    }
    const unplaced = [];
    const byField = new Map();
    for (const p of problems) {
      const path = this.fieldFor(p.path);
      if (!path) unplaced.push(p);
      else byField.set(path, [...(byField.get(path) ?? []), p]);
    }
    for (const [path, ps] of byField) {
      const f = this.fields.get(path);
      const exact = ps.every((p) => p.path === path);
      f.error.textContent = ps.map((p) => (exact ? p.message : `${p.path}: ${p.message}`)).join('; ');
      f.wrap.classList.add('invalid');
      f.input?.setAttribute('aria-invalid', 'true');
    }
    return unplaced;
  }

  /** The registered field for a problem path: itself or its nearest parent. */
  fieldFor(path) {
    let p = path ?? '';
    while (p) {
      if (this.fields.has(p)) return p;
      const cut = Math.max(p.lastIndexOf('.'), p.lastIndexOf('['));
      if (cut <= 0) break;
      p = p.slice(0, cut);
    }
    return this.fields.has(p) ? p : null;
  }

  /** A short label for a path, for the run button's reason. */
  labelFor(path) {
    const f = this.fields.get(this.fieldFor(path) ?? '');
    const text = f?.wrap.querySelector('.label-text')?.textContent;
    return text || path || 'scenario';
  }

  focusField(path) {
    const f = this.fields.get(this.fieldFor(path) ?? '');
    if (!f) return;
    f.wrap.closest('details')?.setAttribute('open', '');
    (f.input ?? f.wrap.querySelector('input,select'))?.focus();
  }
}

function rangeHint(p) {
  const lo = p.min != null ? `${p.exclusiveMin ? '>' : '≥'} ${show(p.min)}` : '';
  const bound = p.maxField === 'readings' ? 'the number of readings' : (p.maxField ?? (p.max != null ? show(p.max) : null));
  const hi = bound != null ? `${p.exclusiveMax ? '<' : '≤'} ${bound}` : '';
  return lo || hi ? `Valid: ${[lo, hi].filter(Boolean).join(' and ')}.` : '';
}

function describeLinkage(mech) {
  if (!mech) return '';
  if (mech.text) return mech.text;
  const l = mech.linkage;
  const n = l.dofs?.length ?? 0;
  const bars = (l.bars ?? []).map((b) => `${b.name} ${show(barLength(l, b))} m, ${show(b.mass)} kg`).join('; ');
  const bodies = (l.bodies ?? []).map((b) => `${b.name} (${(b.points ?? []).join('-')}) ${show(b.mass)} kg`).join('; ');
  const dofs = (l.dofs ?? []).map((d) => (d.slider ? `${d.slider} ${dofUnits('slider').quantity}` : `${d.bar} ${dofUnits('angle').quantity}`));
  const sliders = (l.sliders ?? []).map((x) => `${x.name} (${show(x.mass ?? 0)} kg) on ${x.bar != null ? `the bar ${x.bar}` : 'a fixed guide'}`).join('; ');
  return `${n} DOF (${dofs.join(', ')}), moved by gravity alone. Bars: ${bars}.${bodies ? ` Bodies: ${bodies}.` : ''}${sliders ? ` Sliders: ${sliders}.` : ''}`;
}
