// Results as files: CSV (histories, summary) and JSON. Pure functions with
// no DOM, so that the worker can format large files off the main thread.

const LEVELS = [
  ['position', 'rad'],
  ['velocity', 'rad/s'],
  ['acceleration', 'rad/s^2'],
  ['force', 'N m'],
];

const csvCell = (v) => {
  if (typeof v === 'number') return Number.isFinite(v) ? String(v) : '';
  const s = String(v ?? '');
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
};
const csvRow = (cells) => cells.map(csvCell).join(',');

/** Every recorded series of a run, one row per recorded time. */
export function historyCsv(result) {
  const { labels, history } = result;
  const cols = [['t (s)', history.time]];
  const motion = (prefix, m, withForce, forceName) => {
    for (const [level, u] of LEVELS) {
      if (level === 'force' && !withForce) continue;
      (m[level] ?? []).forEach((s, i) => cols.push([`${prefix} ${level === 'force' ? forceName : level} ${labels.dofs[i]} (${u})`, s]));
    }
  };
  motion('truth', history.truth, true, 'reference force');
  motion('model', history.model, false);
  for (const mh of history.methods) {
    const name = mh.method;
    motion(name, mh.motion, true, 'force');
    (mh.innovation ?? []).forEach((s, j) => cols.push([`${name} innovation ${labels.sensors[j]} (${labels.sensorUnits[j]})`, s]));
    (mh.plantNoise ?? []).forEach((s, i) => cols.push([`${name} plant noise ${labels.dofs[i]} (rad^2/s^4)`, s]));
    (mh.psi ?? []).forEach((s, i) => cols.push([`${name} psi ${stateLabel(i, labels.dofs)}`, s]));
  }
  const rows = [csvRow(cols.map((c) => c[0]))];
  const n = history.time.length;
  for (let k = 0; k < n; k++) rows.push(csvRow(cols.map((c) => c[1]?.[k])));
  return rows.join('\n') + '\n';
}

/** "position crank", "velocity crank", ... for the 3g filter states. */
export function stateLabel(i, dofs) {
  const g = dofs.length;
  return `${['position', 'velocity', 'acceleration'][Math.floor(i / g)] ?? 'state'} ${dofs[i % g]}`;
}

/** RMSE, whiteness and cost of each method, long format. */
export function summaryCsv(result) {
  const { labels, methods } = result;
  const rows = [csvRow(['section', 'method', 'item', 'quantity', 'value', 'unit'])];
  for (const m of methods) {
    for (const [level, u] of LEVELS) {
      (m.rmse[level] ?? []).forEach((v, i) => rows.push(csvRow(['rmse', m.method, labels.dofs[i], level, v, u])));
    }
    labels.sensors.forEach((s, j) => {
      rows.push(csvRow(['innovation', m.method, s, 'lag-1 autocorrelation', m.innovation.lag1Autocorrelation[j], '']));
      rows.push(csvRow(['innovation', m.method, s, 'KS distance', m.innovation.ksDistance[j], '']));
      rows.push(csvRow(['innovation', m.method, s, 'KS 95% band', m.innovation.band[j], '']));
    });
    rows.push(csvRow(['cost', m.method, 'observer', 'time', m.observerSeconds, 's']));
    if (m.costRatio != null) rows.push(csvRow(['cost', m.method, 'observer', 'ratio to errorEKF', m.costRatio, '']));
  }
  return rows.join('\n') + '\n';
}

/** Typed arrays as plain arrays (NaN becomes null) for JSON. */
export function plainData(v, depth = 0) {
  if (depth > 16) return null;
  if (ArrayBuffer.isView(v)) return Array.from(v, (x) => (Number.isFinite(x) ? x : null));
  if (Array.isArray(v)) return v.map((x) => plainData(x, depth + 1));
  if (v != null && typeof v === 'object') {
    const out = {};
    for (const [k, x] of Object.entries(v)) out[k] = plainData(x, depth + 1);
    return out;
  }
  return typeof v === 'number' && !Number.isFinite(v) ? null : v;
}

export const resultJson = (result) => JSON.stringify(plainData(result));
