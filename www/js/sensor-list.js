// The form's custom sensor list (controls.js): one row per sensor, its
// kind and the fields of that kind from the core's catalogue
// (presets().sensorKinds), a button per kind to add one, and the new
// sensor's starting place on the mechanism.
import { h } from './dom.js';
import { barLength, dofBars, elementsOf } from './meta.js';
import { show } from './number.js';

/** The rows of `form`'s custom sensors (form: the Controls of controls.js). */
export function sensorList(form) {
  const s = form.scenario;
  const l = form.linkage;
  const bars = elementsOf(l).map((b) => [b.name, b.name]);
  const points = (l?.points ?? []).map((p) => [p.name, p.name]);
  const sliders = (l?.sliders ?? []).map((x) => [x.name, x.name]);
  // A kind that sits on a slider is offered only where there is one.
  const offered = form.meta.sensorKinds.filter((k) => sliders.length || !k.fields.some((f) => f.type === 'slider'));
  const dofs = dofBars(l).map((b, i) => [String(i), `${i}: ${b}`]);
  const rows = s.sensors.map((sensor, i) => {
    const base = `sensors[${i}]`;
    const kind = form.meta.sensorKinds.find((k) => k.kind === sensor.kind);
    const kindOpts = offered.map((k) => [k.kind, k.label]);
    if (!kind) kindOpts.push([String(sensor.kind), `${sensor.kind} (unknown)`]);
    else if (!offered.includes(kind)) kindOpts.push([kind.kind, `${kind.label} (no slider here)`]);
    const parts = [
      form.selectField(
        `${base}.kind`,
        'Kind',
        kindOpts,
        sensor.kind,
        (v) => {
          s.sensors[i] = newSensor(form.meta, v, l);
          form.changed(true);
        },
        { id: `f-sensor-${i}-kind` },
      ),
    ];
    for (const f of kind?.fields ?? []) {
      const path = `${base}.${f.name}`;
      const id = `f-sensor-${i}-${f.name}`;
      if (f.type === 'bar') {
        const opts = bars.some(([b]) => b === sensor.bar) ? bars : [...bars, [String(sensor.bar ?? ''), `${sensor.bar ?? '?'} (not in this mechanism)`]];
        parts.push(
          form.selectField(
            path,
            f.label,
            opts,
            sensor.bar,
            (v) => {
              sensor.bar = v;
              form.changed(true);
            },
            { id },
          ),
        );
      } else if (f.type === 'point' || f.type === 'slider' || f.type === 'choice') {
        // A marker placed on a bar (JSON `bar`, `distance`, `offsetAcross`) keeps its place: the form shows no point then.
        if (f.type === 'point' && sensor.point == null && sensor.bar != null) continue;
        const list = { point: points, slider: sliders }[f.type] ?? (f.options ?? []).map((o) => [o, o]);
        const value = sensor[f.name];
        const opts = list.some(([v]) => v === value) ? list : [...list, [String(value ?? ''), `${value ?? '?'} (not in this mechanism)`]];
        parts.push(
          form.selectField(
            path,
            f.label,
            opts,
            value,
            (v) => {
              sensor[f.name] = v;
              form.changed(true);
            },
            { id },
          ),
        );
      } else if (f.type === 'boolean') {
        parts.push(
          form.selectField(
            path,
            f.label,
            [
              ['true', 'on'],
              ['false', 'off'],
            ],
            String(sensor[f.name] ?? true),
            (v) => {
              if (v === 'true') delete sensor[f.name];
              else sensor[f.name] = false;
              form.changed(true);
            },
            { id },
          ),
        );
      } else if (f.type === 'integer' && f.name === 'dof') {
        const opts = dofs.some(([d]) => d === String(sensor.dof)) ? dofs : [...dofs, [String(sensor.dof), `${sensor.dof} (not in this mechanism)`]];
        parts.push(
          form.selectField(
            path,
            f.label,
            opts,
            String(sensor.dof ?? 0),
            (v) => {
              sensor.dof = Number(v);
              form.changed();
            },
            { id },
          ),
        );
      } else {
        let help = f.help;
        if (f.name === 'distance') {
          const bar = elementsOf(l).find((b) => b.name === sensor.bar);
          const len = bar ? barLength(l, bar) : NaN;
          if (Number.isFinite(len)) help = `From the bar’s “${bar.from}” end: 0 to ${show(len)} m.`;
        }
        // offsetAcross may be left empty: 0, on the bar's line.
        parts.push(
          form.numberField(path, { label: f.label, unit: f.unit, help, min: f.min, integer: f.type === 'integer', optional: f.name === 'offsetAcross', id }),
        );
      }
    }
    const remove = h('button', {
      type: 'button',
      class: 'small ghost remove',
      'aria-label': `Remove sensor ${i + 1}`,
      title: 'Remove this sensor',
      text: '×',
    });
    remove.addEventListener('click', () => {
      s.sensors.splice(i, 1);
      form.changed(true);
    });
    const err = h('div', { class: 'field-error', role: 'alert' });
    const row = h(
      'div',
      { class: 'row-item' },
      h('div', { class: 'row-head' }, h('span', { class: 'row-num', text: `Sensor ${i + 1}` }), remove),
      h('div', { class: 'row-fields' }, parts),
      err,
    );
    form.fields.set(base, { wrap: row, error: err });
    return row;
  });
  const add = offered.map((k) => {
    const b = h('button', { type: 'button', class: 'small', text: `+ ${k.label}` });
    b.addEventListener('click', () => {
      s.sensors.push(newSensor(form.meta, k.kind, l));
      form.changed(true);
    });
    return b;
  });
  return h(
    'div',
    { class: 'row-list' },
    rows.length ? rows : h('p', { class: 'empty', text: 'No sensors: add at least one.' }),
    h('div', { class: 'row-add' }, add),
  );
}

/** The tip of the first DOF's bar (its moving end), else the first moving point. */
function movingPoint(l) {
  const crank = elementsOf(l).find((b) => b.name === l?.dofs?.[0]?.bar);
  const fixed = new Set((l?.points ?? []).filter((p) => p.fixed).map((p) => p.name));
  if (crank) return fixed.has(crank.from) ? crank.to : crank.from;
  return (l?.points ?? []).find((p) => !p.fixed)?.name ?? '';
}

function newSensor(meta, kind, l) {
  const crank = l?.dofs?.[0]?.bar ?? l?.bars?.[0]?.name ?? '';
  const info = meta.sensorKinds.find((k) => k.kind === kind);
  const out = { kind };
  for (const f of info?.fields ?? []) {
    if (f.type === 'bar') out[f.name] = crank;
    else if (f.type === 'point') out.point = movingPoint(l);
    else if (f.type === 'slider') out[f.name] = l?.sliders?.[0]?.name ?? '';
    else if (f.type === 'choice') out[f.name] = f.options?.[0];
    else if (f.type === 'boolean') continue;
    else if (f.name === 'offsetAcross') continue;
    else if (f.name === 'distance') {
      const bar = elementsOf(l).find((b) => b.name === crank);
      out.distance = bar ? barLength(l, bar) : 0;
    } else if (f.name === 'axisAngle') out.axisAngle = Math.PI / 2;
    else if (f.default != null) out[f.name] = f.default;
  }
  out.std ??= info?.std;
  return out;
}
