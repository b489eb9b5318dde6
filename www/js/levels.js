// Levels a method does not estimate. A result marks such a level with the
// string "not estimated" in place of its per-DOF array (rmse.force of a
// force-free observer, its history's motion.force, a session state's
// force; src/experiment/result.rs NOT_ESTIMATED): the page shows a dash
// with a tooltip, writes "not estimated" in CSV files, and plots nothing.
import { h } from './dom.js';
import { num } from './format.js';

export const NOT_ESTIMATED = 'not estimated';

/** Whether `v` is the marker of a level that is not estimated. */
export const isNotEstimated = (v) => v === NOT_ESTIMATED;

/**
 * The per-DOF values (or series) of level `key` in `perLevel` (an rmse or
 * a motion), or null when the method does not estimate that level.
 */
export function levelValues(perLevel, key) {
  const v = perLevel?.[key];
  return v == null || isNotEstimated(v) ? null : v;
}

/** The tooltip of a level that `method` does not estimate. */
export const notEstimatedBy = (method) => `not estimated by ${method}`;

/**
 * A table cell for the value `v` of `method` at a level: a dash with a
 * tooltip when `estimated` is false, else the number (3 significant digits).
 */
export function valueCell(v, method, { estimated = true, digits = 3, attrs = {} } = {}) {
  if (!estimated)
    return h('td', { ...attrs, class: `${attrs.class ?? 'num'} not-estimated`, title: notEstimatedBy(method), 'data-value': NOT_ESTIMATED, text: '—' });
  return h('td', { class: 'num', ...attrs, 'data-value': String(v), text: num(v, digits) });
}
