// The fields that take one number for every method or one per method
// (`filter.plantNoise`, `filter.readingTime`; docs/ALGORITHMS.md, "Values
// per method"): the number field as before, and under "each method" one
// field per method of the scenario with that method's unit. Each row is
// bound to `filter.plantNoise.<method>`, the path the core's problems
// name, so an unknown method's value is flagged at its own row.
import { h } from './dom.js';
import { isObject } from './scenario.js';
import { methodMeta } from './meta.js';

/** The fields with per-method values. */
export const PER_METHOD_PATHS = new Set(['filter.plantNoise', 'filter.readingTime']);

// Only the continuous-time filters read a reading time (docs/ALGORITHMS.md, "Values per method").
const READING_TIME_METHODS = ['CEKF', 'CEKF_TR'];

/** The scenario's methods that `path` applies to. */
function methodsOf(path, scenario) {
  const chosen = scenario.methods ?? [];
  return path === 'filter.readingTime' ? chosen.filter((m) => READING_TIME_METHODS.includes(m)) : chosen;
}

/**
 * The field of `path` on `controls` (controls.js): `numberField(path,
 * options)` while the value is a number (or absent), the rows of the
 * scenario's methods, and any other key the value holds, while it is an
 * object. The toggle keeps what was typed: a number becomes every row's
 * value, and rows that differ are kept aside (controls.perMethodKept) to
 * come back when the toggle is turned on again.
 */
export function perMethodField(controls, path, options) {
  const s = controls.scenario;
  const key = path.split('.').at(-1);
  const value = s.filter?.[key];
  const each = isObject(value);
  const inputId = `f-${path.replace(/[^a-zA-Z0-9]+/g, '-')}-each`;
  const toggle = h('input', { type: 'checkbox', id: inputId, 'data-each': path, props: { checked: each } });
  toggle.addEventListener('change', () => {
    const kept = (controls.perMethodKept ??= {});
    const f = (s.filter ??= {});
    if (toggle.checked) {
      // The number typed becomes every method's; with none, the rows kept aside come back.
      f[key] = Number.isFinite(f[key]) ? Object.fromEntries(methodsOf(path, s).map((m) => [m, f[key]])) : { ...kept[path] };
      delete kept[path];
    } else {
      const values = Object.values(f[key] ?? {});
      kept[path] = f[key];
      // One value shared by every row stays as the number; otherwise each method's default.
      if (values.length && values.every((v) => v === values[0])) f[key] = values[0];
      else delete f[key];
    }
    for (const p of [...controls.local.keys()]) if (p.startsWith(`${path}.`)) controls.local.delete(p);
    controls.changed(true);
  });
  const switcher = h('div', { class: 'check each-method' }, toggle, h('label', { for: inputId, text: 'each method' }));
  if (!each) {
    const field = controls.numberField(path, options);
    field.querySelector('label').after(switcher);
    return field;
  }
  const p = controls.params.get(path) ?? {};
  const names = [...methodsOf(path, s), ...Object.keys(value).filter((m) => !methodsOf(path, s).includes(m))];
  const rows = names.map((m) =>
    controls.numberField(`${path}.${m}`, {
      label: m,
      unit: controls.dofUnit(path === 'filter.plantNoise' ? methodMeta(controls.meta, m)?.plantNoiseUnit || p.unit : p.unit),
      help: methodsOf(path, s).includes(m) ? '' : `${m} is not a method of this scenario: remove it or add the method.`,
      optional: true,
      placeholder: 'default',
      spec: { ...p, optional: true, default: null, label: m },
    }),
  );
  for (const r of rows) r.classList.add('per-method-row');
  const error = h('div', { class: 'field-error', role: 'alert' });
  const wrap = h(
    'div',
    { class: 'field per-method', 'data-per-method': path },
    h('div', { class: 'label-text', text: p.label ?? path }),
    switcher,
    h('div', { class: 'hint always', text: 'One value per method of the scenario, in its unit (empty: its default).' }),
    rows,
    error,
  );
  controls.fields.set(path, { wrap, error });
  return wrap;
}
