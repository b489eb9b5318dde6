// The table under the Mechanism view's drawing: at the frame shown, each
// DOF's angle (rad) or, for a slider DOF, displacement (m; format.js
// dofUnits) of the truth, and the others' difference from it.
import { h, replace } from '../dom.js';
import { resultDofKinds } from '../meta.js';
import { num, fixed, dofUnits } from '../format.js';

/**
 * Fills `table` with a row per series (truth, model, each method) and a
 * column per DOF; returns `update()`, which writes the values at step
 * `step()` of `time`. `truthPos`: the true positions, or null (readings
 * without them: every row then shows its own value).
 */
export function readoutTable(table, { labels, hist, truthPos, hasTruth, time, step }) {
  const dofs = labels.dofs;
  const units = resultDofKinds(labels).map((kind) => dofUnits(kind));
  const cell = () => h('td', { class: 'num' });
  const vs = (x, i) => (truthPos ? `${signed(x - truthPos[i][step()])} ${units[i].position}` : `${fixed(x, 4)} ${units[i].position}`);
  const rows = [
    ...(truthPos ? [{ name: 'ground truth', get: (i) => `${fixed(truthPos[i][step()], 4)} ${units[i].position}`, cells: dofs.map(cell) }] : []),
    { name: hasTruth ? 'model with errors' : 'model', key: 'model', get: (i) => vs(hist.model.position[i][step()], i), cells: dofs.map(cell) },
    ...hist.methods.map((m) => ({
      name: m.method,
      method: m.method,
      get: (i) => vs(m.motion.position[i][step()], i),
      cells: dofs.map(cell),
    })),
  ];
  const caption = h('caption', {});
  replace(
    table,
    caption,
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        h('th', { scope: 'col' }, h('span', { class: 'visually-hidden', text: 'series' })),
        dofs.map((d, i) => {
          const what = `${d} ${units[i].quantity}`;
          return h('th', { text: i === 0 && dofs.length === 1 && truthPos ? `${what} (estimates: error)` : what });
        }),
      ),
    ),
    h(
      'tbody',
      {},
      rows.map((r) => h('tr', {}, h('th', {}, r.method ? h('span', { class: `swatch method-${r.method}`, 'aria-hidden': 'true' }) : null, r.name), r.cells)),
    ),
  );
  // "angle", "displacement", or both for a linkage with both kinds of DOF.
  const quantities = [...new Set(units.map((u) => u.quantity))];
  return () => {
    const at = `At t = ${fixed(time[step()], 2)} s`;
    caption.textContent = truthPos
      ? `${at}: ${quantities.join(' and ')} of the truth; the others’ difference from it`
      : `${at}: the estimated ${quantities.map((q) => `${q}s`).join(' and ')}`;
    for (const r of rows) r.cells.forEach((c, i) => (c.textContent = r.get(i)));
  };
}

function signed(v) {
  if (!Number.isFinite(v)) return '–';
  const s = num(v, 2);
  return v > 0 ? `+${s}` : s;
}
