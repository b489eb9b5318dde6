// Results as files: CSV (histories, summary) and JSON. Pure functions with
// no DOM, so that the worker can format large files off the main thread.
import { asDofUnit } from './format.js';

/** The marker of a level a method does not estimate (levels.js; no DOM import here). */
const NOT_ESTIMATED = 'not estimated';

const csvCell = (v) => {
  if (typeof v === 'number') return Number.isFinite(v) ? String(v) : '';
  const s = String(v ?? '');
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
};
const csvRow = (cells) => cells.map(csvCell).join(',');

/**
 * Every recorded series of a run, one row per recorded time, under the
 * column names of `mbkf run --history` (`columns`: the API's
 * historyColumns(), each {name, path} with `path` the series' dotted path
 * in `result.history`). The CLI records every step; the page's history is
 * decimated by `history.stride`.
 */
export function historyCsv(result, columns) {
  const { history } = result;
  // A method without force states has no force columns (the core does not
  // list them).
  const at = (path) => path.split('.').reduce((v, k) => v?.[k], history);
  // Recorded readings without truth have empty truth series: no such columns.
  const cols = columns.map((c) => [c.name, at(c.path)]).filter((c) => c[1]?.length > 0);
  const rows = [csvRow(cols.map((c) => c[0]))];
  const n = history.time.length;
  for (let k = 0; k < n; k++) rows.push(csvRow(cols.map((c) => c[1]?.[k])));
  return `${rows.join('\n')}\n`;
}

/**
 * RMSE, whiteness and cost of each method, long format. `levels`: the
 * API's presets().levels, each {key, unit}, in the tables' order; each
 * DOF's row in its own unit (labels.dofKinds: m and N for a slider).
 */
export function summaryCsv(result, levels) {
  const { labels, methods } = result;
  const unitOf = (unit, i) => asDofUnit(unit, labels.dofKinds?.[i]);
  const rows = [csvRow(['section', 'method', 'item', 'quantity', 'value', 'unit'])];
  for (const m of methods) {
    for (const { key, unit } of levels) {
      // A level the method does not estimate: "not estimated" for each DOF.
      const values = m.rmse[key] === NOT_ESTIMATED ? labels.dofs.map(() => NOT_ESTIMATED) : (m.rmse[key] ?? []);
      values.forEach((v, i) => rows.push(csvRow(['rmse', m.method, labels.dofs[i], key, v, unitOf(unit, i)])));
    }
    labels.sensors.forEach((s, j) => {
      rows.push(csvRow(['innovation', m.method, s, 'lag-1 autocorrelation', m.innovation.lag1Autocorrelation[j], '']));
      rows.push(csvRow(['innovation', m.method, s, 'KS distance', m.innovation.ksDistance[j], '']));
      rows.push(csvRow(['innovation', m.method, s, 'KS 95% band', m.innovation.band[j], '']));
    });
    // The smoother's RMSE (scenario `smooth`), at every level as the filter's.
    if (m.smoothed) {
      for (const { key, unit } of levels) {
        const v = m.smoothed.rmse[key];
        const values = v === NOT_ESTIMATED ? labels.dofs.map(() => NOT_ESTIMATED) : (v ?? []);
        values.forEach((x, i) => rows.push(csvRow(['smoothed rmse', m.method, labels.dofs[i], key, x, unitOf(unit, i)])));
      }
    }
    rows.push(csvRow(['cost', m.method, 'observer', 'time', m.observerSeconds, 's']));
    if (m.smoothed) rows.push(csvRow(['cost', m.method, 'smoother', 'time', m.smoothed.seconds, 's']));
    if (m.costRatio != null) rows.push(csvRow(['cost', m.method, 'observer', 'ratio to errorEKF', m.costRatio, '']));
  }
  return `${rows.join('\n')}\n`;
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
