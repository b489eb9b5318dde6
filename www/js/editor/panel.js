// The linkage editor's dialog: the tools, the drawing (drawing.js), the
// side form of the selected point or bar (forms.js) or slider (sliders.js), the mobility and the core's
// problems (checkLinkage and validateScenario in the meta worker, at the
// element they name), the sensors placed by clicking, and "Use this
// mechanism", which writes the scenario's `mechanism` (and sensors) and
// runs. The data is model.js's; nothing here computes the linkage.
import { h, replace } from '../dom.js';
import { clone, isObject } from '../scenario.js';
import { metaWorker, state } from '../state.js';
import { setFormScenario, validate } from '../form.js';
import { Drawing, GRID, onGrid } from './drawing.js';
import { barLengthOf, sensorsPart, sideForm } from './forms.js';
import * as M from './model.js';
import { toggleSliderDof } from './slider-model.js';
import { newSliderForm, sliderForm, sliderToolClick, sliderToolHint } from './sliders.js';
import { SENSOR_KINDS, sensorLook } from '../sensor-kinds.js';
import { ObservabilityNote } from '../observability.js';

const CHECK_DELAY_MS = 120;
const show = (v) => (v == null ? '' : String(Number(Number(v).toPrecision(8))));

let editor = null;

/** Opens the editor on the form's current mechanism; `run(reason)` (app.js's command) runs what it hands to the form. */
export function openEditor({ run, offerTuning }) {
  editor ??= new Editor(run, offerTuning);
  editor.open();
}

class Editor {
  constructor(run, offerTuning) {
    this.run = run;
    this.offerTuning = offerTuning;
    this.meta = state.meta;
    this.dlg = h('dialog', { id: 'editor-dialog', class: 'dialog editor', 'aria-labelledby': 'editor-title' });
    document.body.append(this.dlg);
    this.dlg.addEventListener('cancel', () => this.close());
    this.svg = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
    this.svg.setAttribute('id', 'ed-svg');
    this.svg.setAttribute('role', 'group');
    this.svg.setAttribute(
      'aria-label',
      'The drawing: points, bars and sliders (Tab to each, arrows move a point, Enter selects, G grounds, D makes a DOF, Delete deletes)',
    );
    this.drawing = new Drawing(this.svg, {
      pick: (kind, name, e) => this.pick(kind, name, e),
      background: (x, y) => this.background(x, y),
      move: (name, x, y, done) => this.dragTo(name, x, y, done),
      key: (kind, name, e) => this.key(kind, name, e),
    });
    this.seq = 0;
    // The drawing's observability with the chosen sensors, before Use (kept across builds).
    this.verdict = new ObservabilityNote({ id: 'ed-observability' });
  }

  open() {
    const s = state.scenario;
    const base = JSON.stringify([s.mechanism, s.sensors]);
    // A drawing left unfinished (Cancel, Escape) comes back as it was while the form's mechanism is the one it started from.
    const resume = this.d && this.base === base;
    this.base = base;
    if (!resume) {
      this.fromPreset = isObject(s.mechanism) ? null : s.mechanism;
      this.d = M.normalize(this.startingPoint(s.mechanism));
      this.sensors = Array.isArray(s.sensors) ? clone(s.sensors) : null;
      this.namedSet = Array.isArray(s.sensors) ? null : s.sensors;
      this.tool = 'select';
      this.pendingSlider = null;
      this.selected = new Set();
      this.problems = new Map();
      this.general = [];
      this.check = null;
    }
    this.note = resume ? 'Your unfinished drawing, as you left it.' : '';
    this.build();
    this.drawing.fit(this.d.points);
    this.refresh();
    this.dlg.showModal();
    this.dlg.querySelector('#ed-tool-select')?.focus();
    this.runCheck();
  }

  /** The description of a preset (as written, not assembled) or the scenario's own object. */
  startingPoint(mechanism) {
    if (isObject(mechanism)) return mechanism;
    return this.meta.mechanisms.find((m) => m.name === mechanism)?.description ?? M.empty();
  }

  close() {
    clearTimeout(this.timer);
    if (this.dlg.open) this.dlg.close();
    document.getElementById('edit-mechanism')?.focus();
  }

  build() {
    const tool = (id, text, title) => {
      const b = h('button', { type: 'button', id: `ed-tool-${id}`, class: 'small tool', title, text, 'aria-pressed': 'false' });
      b.addEventListener('click', () => {
        this.tool = id;
        this.pendingSlider = null;
        this.note = id === 'slider' ? sliderToolHint(null) : this.note;
        this.refresh();
      });
      return b;
    };
    const action = (id, text, title, fn) => {
      const b = h('button', { type: 'button', id: `ed-${id}`, class: 'small', title, text });
      b.addEventListener('click', fn);
      return b;
    };
    const start = h(
      'select',
      { id: 'ed-start', 'aria-label': 'Start the drawing from' },
      h('option', { value: '', text: 'Start from…' }),
      this.meta.mechanisms.map((m) => h('option', { value: m.name, text: `the ${m.name}` })),
      h('option', { value: '-empty', text: 'an empty drawing' }),
    );
    start.addEventListener('change', () => {
      const v = start.value;
      start.value = '';
      if (!v) return;
      this.d = M.normalize(v === '-empty' ? M.empty() : this.startingPoint(v));
      this.fromPreset ??= v === '-empty' ? this.lastPreset() : v;
      this.selected.clear();
      this.pendingSlider = null;
      this.drawing.fit(this.d.points);
      this.edited(`Started from ${v === '-empty' ? 'an empty drawing' : `the ${v}`}.`);
    });
    // Every kind the drawing can place (sensor-kinds.js: on a DOF's bar, a bar or a point).
    const kinds = this.meta.sensorKinds.filter((k) => sensorLook(k.kind) != null);
    this.kindSel = h(
      'select',
      { id: 'ed-sensor-kind', 'aria-label': 'Sensor kind to place' },
      kinds.map((k) => h('option', { value: k.kind, text: k.label, props: { selected: k.kind === 'gyroscope' } })),
    );
    this.status = h('p', { id: 'ed-status', class: 'ed-status', role: 'status', 'aria-live': 'polite' });
    this.problemList = h('ul', { id: 'ed-problems', class: 'ed-problems' });
    this.side = h('div', { class: 'ed-side', id: 'ed-side' });
    this.sensorBox = h('div', { class: 'ed-sensors', id: 'ed-sensors' });
    this.useBtn = h('button', { type: 'button', id: 'ed-use', class: 'primary', text: 'Use this mechanism' });
    this.useBtn.addEventListener('click', () => this.use());
    this.reason = h('span', { id: 'ed-use-reason', class: 'hint always' });
    const cancel = h('button', { type: 'button', id: 'ed-cancel', text: 'Cancel' });
    cancel.addEventListener('click', () => this.close());
    replace(
      this.dlg,
      h('h2', { id: 'editor-title', text: 'Draw the mechanism' }),
      h(
        'div',
        { class: 'ed-toolbar', role: 'toolbar', 'aria-label': 'Tools' },
        tool('select', 'Select / drag', 'Click a point or bar to select it (Shift: add to the selection); drag a point to move it'),
        tool('point', 'Add point', `Click on the drawing to add a point (on a ${GRID} m grid)`),
        tool('slider', 'Add slider', 'Click the point that slides, then a bar, or where its fixed guide passes and a second place for its direction'),
        tool('sensor', 'Place sensor', 'Click a bar or a point to put the chosen sensor there'),
        this.kindSel,
        h('span', { class: 'sep', 'aria-hidden': 'true' }),
        action('join', 'Join selected', 'Two selected points: a bar; three or more: a rigid body', () => this.joinSelected()),
        action('ground', 'Ground', 'Pin the selected points to the ground, or free them (key G)', () => this.groundSelected()),
        action('dof', 'DOF', 'Make the selected bar or slider a degree of freedom, or not (key D)', () => this.dofSelected()),
        action('delete', 'Delete', 'Delete the selection (key Delete)', () => this.deleteSelected()),
        start,
        action('fit', 'Fit', 'Fit the view to the drawing', () => {
          this.drawing.fit(this.d.points);
          this.refresh();
        }),
      ),
      h('div', { class: 'ed-main' }, h('div', { class: 'ed-canvas' }, this.svg), this.side),
      this.status,
      this.verdict.el,
      this.problemList,
      this.sensorBox,
      h('div', { class: 'dialog-actions' }, this.reason, cancel, this.useBtn),
    );
  }

  lastPreset() {
    return this.meta.mechanisms[0]?.name ?? null;
  }

  keyOf = (kind, name) => `${kind}:${name}`;

  selectedOf(kind) {
    return [...this.selected].filter((k) => k.startsWith(`${kind}:`)).map((k) => k.slice(kind.length + 1));
  }

  // --- input --------------------------------------------------------------

  pick(kind, name, e) {
    if (this.tool === 'sensor') return this.placeSensor(kind, name);
    // A click (not a key) has a place on the drawing; a guide line under it is no target for these tools.
    const [x, y] = e?.clientX != null ? this.drawing.world(e) : [null, null];
    if (this.tool === 'slider') return sliderToolClick(this, kind, name, x, y);
    if (this.tool === 'point' && kind === 'slider' && x != null) return this.background(x, y);
    const key = this.keyOf(kind, name);
    if (e?.shiftKey || e?.ctrlKey || e?.metaKey || this.tool === 'point' || e?.type === 'keydown') {
      if (this.selected.has(key)) this.selected.delete(key);
      else this.selected.add(key);
    } else {
      const only = this.selected.size === 1 && this.selected.has(key);
      this.selected.clear();
      if (!only) this.selected.add(key);
    }
    this.refresh();
  }

  background(x, y) {
    if (this.tool === 'slider') sliderToolClick(this, null, null, x, y);
    else if (this.tool === 'point') {
      const name = M.addPoint(this.d, x, y);
      this.edited(`Added point ${name} at (${x}, ${y}) m.`);
    } else if (this.tool === 'select' && this.selected.size) {
      this.selected.clear();
      this.refresh();
    }
  }

  dragTo(name, x, y, done) {
    M.movePoint(this.d, name, x, y);
    if (done) this.edited(`Moved ${name} to (${x}, ${y}) m.`);
    else this.drawOnly();
  }

  key(kind, name, e) {
    const k = e.key;
    if (k === 'Enter' || k === ' ') {
      this.pick(kind, name, e);
      return true;
    }
    if (k === 'Delete' || k === 'Backspace') {
      if (kind === 'point') M.deletePoint(this.d, name);
      else if (kind === 'bar') M.deleteBar(this.d, name);
      else if (kind === 'body') M.deleteBody(this.d, name);
      else if (kind === 'slider') M.deleteSlider(this.d, name);
      this.selected.delete(this.keyOf(kind, name));
      this.edited(`Deleted ${kind} ${name}.`);
      this.svg.querySelector('[data-kind]')?.focus();
      return true;
    }
    if (kind === 'point' && (k === 'g' || k === 'G')) {
      M.toggleFixed(this.d, name);
      this.edited(`${name} is ${M.findPoint(this.d, name)?.fixed ? 'fixed to the ground' : 'moving'}.`);
      return true;
    }
    if ((kind === 'bar' || kind === 'body') && (k === 'd' || k === 'D')) {
      this.toggleDof(name);
      return true;
    }
    if (kind === 'slider' && (k === 'd' || k === 'D')) {
      this.toggleSliderDof(name);
      return true;
    }
    const step = e.shiftKey ? 1 : GRID;
    const dir = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] }[k];
    if (kind === 'point' && dir) {
      const p = M.findPoint(this.d, name);
      M.movePoint(this.d, name, onGrid(p.x + dir[0] * step), onGrid(p.y + dir[1] * step));
      this.edited(`Moved ${name} to (${show(p.x)}, ${show(p.y)}) m.`);
      return true;
    }
    return false;
  }

  async joinSelected() {
    // Points in the order they were selected: a bar goes from the first to the second.
    const pts = this.selectedOf('point');
    if (pts.length > 2 && !(await this.coreHasBodies()))
      return this.say('this build of the core has no rigid bodies of three or more points yet: join them two at a time into bars');
    const r = M.join(this.d, pts);
    if (r.error) return this.say(r.error);
    this.selected = new Set([this.keyOf(r.kind, r.name)]);
    this.edited(`Joined into ${r.kind} ${r.name}.`);
  }

  /** Whether the core takes a description's `bodies` (asked once: an empty list is valid, or an unknown field). */
  async coreHasBodies() {
    if (this.bodiesSupported == null) {
      try {
        const probe = { points: [], bars: [], dofs: [], bodies: [] };
        const r = await metaWorker.call('checkLinkage', { description: probe });
        this.bodiesSupported = !r.problems.some((p) => p.path === 'bodies' && /unknown field/.test(p.message));
      } catch {
        this.bodiesSupported = false;
      }
    }
    return this.bodiesSupported;
  }

  groundSelected() {
    const pts = this.selectedOf('point');
    if (!pts.length) return this.say('select a point to pin to the ground');
    for (const n of pts) M.toggleFixed(this.d, n);
    this.edited(`${pts.join(', ')}: ground toggled.`);
  }

  dofSelected() {
    const bars = [...this.selectedOf('bar'), ...this.selectedOf('body')];
    const sliders = this.selectedOf('slider');
    if (bars.length + sliders.length !== 1) return this.say('select one bar or slider to make it a DOF');
    if (sliders.length) this.toggleSliderDof(sliders[0]);
    else this.toggleDof(bars[0]);
  }

  toggleDof(name) {
    const on = M.toggleDof(this.d, name);
    this.edited(on ? `${name} is a DOF.` : `${name} is no longer a DOF.`);
  }

  toggleSliderDof(name) {
    const on = toggleSliderDof(this.d, name);
    this.edited(on ? `${name}’s displacement is a DOF.` : `${name} is no longer a DOF.`);
  }

  deleteSelected() {
    if (!this.selected.size) return this.say('select what to delete');
    for (const n of this.selectedOf('slider')) M.deleteSlider(this.d, n);
    for (const n of this.selectedOf('bar')) M.deleteBar(this.d, n);
    for (const n of this.selectedOf('point')) M.deletePoint(this.d, n);
    for (const n of this.selectedOf('body')) M.deleteBody(this.d, n);
    this.selected.clear();
    this.edited('Deleted the selection.');
  }

  // --- sensors ------------------------------------------------------------

  async placeSensor(kind, name) {
    if (this.sensors == null) {
      // The named set as the core expands it on this drawing, so that placing one sensor keeps the others.
      try {
        this.sensors = await metaWorker.call('sensorSpecs', { scenario: this.candidate() });
      } catch (e) {
        this.sensors = [];
        this.note = `The sensor set “${this.namedSet}” could not be expanded on this drawing (${e.message}): the list starts empty.`;
      }
    }
    const sensor = this.newSensor(this.kindSel.value, kind, name);
    if (!sensor) return this.say(`a ${this.kindSel.value} cannot go on a ${kind}`);
    this.sensors.push(sensor);
    this.edited(`Placed a ${sensor.kind} on ${kind} ${name}.`);
  }

  newSensor(kindName, kind, name) {
    const info = this.meta.sensorKinds.find((k) => k.kind === kindName);
    if (!info) return null;
    const fields = info.fields ?? [];
    const onDof = sensorLook(kindName)?.place === 'dof';
    if (kind === 'point' && !fields.some((f) => f.type === 'point')) {
      // A point takes the first kind placed at a point (a marker) whatever kind is chosen for bars.
      const atPoint = Object.keys(SENSOR_KINDS).find((k) => SENSOR_KINDS[k].place === 'point');
      return kindName === atPoint ? null : this.newSensor(atPoint, kind, name);
    }
    const out = { kind: kindName };
    if (onDof) {
      // An encoder reads a bar's angle or a slider's displacement, when that is a DOF.
      const dof = this.d.dofs.findIndex((x) => (kind === 'slider' ? x.slider === name : x.bar === name && x.slider == null));
      if ((kind !== 'bar' && kind !== 'slider') || dof < 0) return null;
      out.dof = dof;
    }
    // A slider takes the kinds that name one (linearEncoder, sliderAccelerometer) and, when it is a DOF, the encoder.
    if (kind === 'slider' && !onDof && !fields.some((f) => f.type === 'slider')) return null;
    const bar = kind === 'bar' ? M.findBar(this.d, name) : null;
    if (kind === 'bar' && !onDof && !fields.some((f) => f.type === 'bar')) return null;
    for (const f of fields) {
      if (f.type === 'bar') {
        if (kind === 'bar') out.bar = name;
      } else if (f.type === 'point') {
        if (kind === 'point') out.point = name;
      } else if (f.type === 'slider') {
        if (kind !== 'slider') return null;
        out.slider = name;
      } else if (f.type === 'choice') out[f.name] = f.options?.[0];
      else if (f.name === 'distance') {
        if (bar) out.distance = Number((barLengthOf(this.d, bar) / 2).toFixed(6));
      } else if (f.name === 'axisAngle') out.axisAngle = Math.PI / 2;
      else if (f.type === 'number' && f.default != null && f.name !== 'offsetAcross') out[f.name] = f.default;
    }
    out.std ??= info.std;
    return out;
  }

  // --- state --------------------------------------------------------------

  say(text) {
    this.note = text;
    this.renderStatus();
  }

  /** After every change of the drawing: draw now, check soon. */
  edited(note = '') {
    this.note = note;
    // Pending from now: a reader (a test, the status) waits for this
    // check, not the last one.
    this.dlg.dataset.check = 'pending';
    this.refresh();
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.runCheck(), CHECK_DELAY_MS);
  }

  drawOnly() {
    this.drawing.render({
      d: this.d,
      tool: this.tool,
      selected: this.selected,
      problems: this.problems,
      assembled: null,
      sensors: this.sensors ?? [],
      pending: this.pendingSlider?.through ?? null,
    });
  }

  refresh() {
    for (const b of this.dlg.querySelectorAll('.tool')) b.setAttribute('aria-pressed', String(b.id === `ed-tool-${this.tool}`));
    this.drawing.render({
      d: this.d,
      tool: this.tool,
      selected: this.selected,
      problems: this.problems,
      assembled: this.check?.points ?? null,
      sensors: this.sensors ?? [],
      pending: this.pendingSlider?.through ?? null,
    });
    this.renderSide();
    this.renderSensors();
    this.renderStatus();
  }

  /** The scenario the drawing would make: the form's, with this mechanism and these sensors. */
  candidate() {
    const s = clone(state.scenario);
    s.mechanism = M.copy(this.d);
    if (this.sensors) s.sensors = clone(this.sensors);
    const tuned = this.meta.mechanisms.find((m) => m.name === this.fromPreset)?.plantNoise;
    if (s.filter?.plantNoise == null && Number.isFinite(tuned)) s.filter = { ...s.filter, plantNoise: tuned };
    return s;
  }

  async runCheck() {
    const seq = ++this.seq;
    this.dlg.dataset.check = 'checking';
    const description = M.copy(this.d);
    let check;
    let problems;
    try {
      [check, problems] = await Promise.all([metaWorker.call('checkLinkage', { description }), validate(this.candidate())]);
    } catch (e) {
      check = { problems: [{ path: '', message: e.message }], assembles: false, points: null };
      problems = [];
    }
    if (seq !== this.seq) return;
    this.check = check;
    this.problems = new Map();
    this.general = [];
    const add = (path, message) => {
      const t = M.targetOf(this.d, path);
      const key = t ? this.keyOf(t.kind === 'dof' ? 'bar' : t.kind, t.name) : null;
      if (key && ['point', 'bar', 'body', 'slider'].includes(t.kind)) {
        const prev = this.problems.get(key);
        this.problems.set(key, prev ? `${prev}; ${message}` : message);
      }
      this.general.push({ path, message, key });
    };
    for (const p of check.problems) add(p.path, p.message);
    // The scenario's other problems (sensors, model errors, filter); the mechanism's are the check's.
    this.scenarioProblems = problems.filter((p) => !/^mechanism(\.|\[|$)/.test(p.path));
    // A sensor on an element the drawing no longer has, also while the core stops at the linkage's problems.
    (this.sensors ?? []).forEach((x, i) => {
      const missing =
        x.bar != null && !M.findBar(this.d, x.bar)
          ? ['bar', x.bar]
          : x.point != null && !M.findPoint(this.d, x.point)
            ? ['point', x.point]
            : x.slider != null && !M.findSlider(this.d, x.slider)
              ? ['slider', x.slider]
              : null;
      const path = `sensors[${i}].${missing?.[0]}`;
      if (missing && !this.scenarioProblems.some((p) => p.path === path))
        this.scenarioProblems.push({ path, message: `no ${missing[0]} named "${missing[1]}" in the drawing` });
    });
    for (const p of this.scenarioProblems) this.general.push({ path: p.path, message: p.message, key: null });
    this.dlg.dataset.check = 'done';
    this.refresh();
    // Also for a wrong drawing: the core's error is the note's message.
    this.verdict.show(this.candidate());
  }

  /** Why the drawing cannot be used yet, or ''. */
  blocker() {
    const m = M.mobility(this.d);
    if (!this.check || this.dlg.dataset.check !== 'done') return 'checking…';
    if (!m.matches) return M.mobilityAdvice(m);
    if (this.check.problems.length) return this.check.problems[0].message;
    const sensor = this.scenarioProblems?.find((p) => p.path.startsWith('sensors'));
    if (sensor) return `${sensor.path}: ${sensor.message}`;
    return '';
  }

  renderStatus() {
    const m = M.mobility(this.d);
    const c = this.check;
    const assembly = !c
      ? 'checking…'
      : c.assembles
        ? 'assembles'
        : c.problems.some((p) => p.path === '')
          ? 'does not assemble'
          : `the core finds ${c.problems.length} problem${c.problems.length === 1 ? '' : 's'} (below)`;
    const advice = M.mobilityAdvice(m);
    replace(
      this.status,
      h('span', { class: m.matches ? 'ok' : 'bad', 'data-testid': 'mobility', 'data-mobility': String(m.value), text: m.text }),
      ` · ${m.dofs} DOF${m.dofs === 1 ? '' : 's'} chosen · `,
      h('span', { class: c?.assembles ? 'ok' : 'bad', 'data-testid': 'assembly', text: assembly }),
      advice ? h('span', { class: 'bad advice', 'data-testid': 'mobility-advice', text: ` — ${advice}` }) : null,
      this.note ? h('span', { class: 'note', text: ` ${this.note}` }) : null,
    );
    this.dlg.classList.toggle('mobility-mismatch', !m.matches);
    replace(
      this.problemList,
      this.general.map((p) => {
        const li = h('li', { class: 'field-error' });
        if (p.key) {
          const b = h('button', { type: 'button', class: 'linklike', text: `${p.key.replace(':', ' ')}: ${p.message}` });
          b.addEventListener('click', () => this.focusKey(p.key));
          li.append(b);
        } else li.textContent = `${p.path || 'the linkage'}: ${p.message}`;
        return li;
      }),
    );
    const why = this.blocker();
    this.useBtn.disabled = why !== '';
    this.reason.textContent = why ? `Can’t use it yet: ${why}` : '';
  }

  focusKey(key) {
    const [kind, ...rest] = key.split(':');
    const name = rest.join(':');
    [...this.svg.querySelectorAll(`[data-kind="${kind}"]`)].find((el) => el.dataset.name === name)?.focus();
  }

  renderSide() {
    const [slider] = this.selectedOf('slider');
    const [point] = this.selected.size === 1 ? this.selectedOf('point') : [];
    const p = point != null ? M.findPoint(this.d, point) : null;
    if (this.selected.size === 1 && slider != null) replace(this.side, sliderForm(this, M.findSlider(this.d, slider)));
    // A moving point on no guide yet can be put on one (the keyboard's way to the Add slider tool).
    else if (p && !p.fixed && !(this.d.sliders ?? []).some((s) => s.point === p.name)) replace(this.side, sideForm(this), newSliderForm(this, p));
    else replace(this.side, sideForm(this));
  }

  renderSensors() {
    replace(this.sensorBox, sensorsPart(this));
  }

  // --- use ----------------------------------------------------------------

  use() {
    if (this.blocker()) return;
    const s = this.candidate();
    // The form's own unparsable fields go with it; run() checks the rest.
    setFormScenario(s);
    this.d = null;
    this.close();
    this.run('editor');
    this.offerTuning?.();
  }
}
