// Accuracy: RMSE per level and method over t >= warm-up (paper Figures 10
// and 15), as grouped bars and as a table.
import { h, replace } from '../dom.js';
import { card, barChart, ChartSet, methodColor } from '../plot.js';
import { num } from '../format.js';
import { segmented } from './common.js';
import { resultDofKinds } from '../meta.js';
import { unit as fmtUnit, asDofUnit, asDofsUnit } from '../format.js';
import { levelValues, notEstimatedBy, valueCell } from '../levels.js';

export const accuracyView = {
  id: 'accuracy',
  title: 'Accuracy',
  render(el, ctx) {
    const { result } = ctx;
    const dofs = result.labels.dofs;
    const methods = result.methods;
    const smoothed = methods.some((m) => m.smoothed);
    const kinds = resultDofKinds(result.labels);
    let log = false;
    const grid = h('div', { class: 'plot-grid four' });
    const charts = new ChartSet();
    const scale = segmented(
      'Scale',
      [
        ['linear', 'Linear'],
        ['log', 'Log'],
      ],
      'linear',
      (v) => {
        log = v === 'log';
        build();
      },
    );
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: `Root-mean-square error against the ground truth over t ≥ ${result.scenario.warmup} s; force against the reference force. One bar per method${dofs.length > 1 ? ' in each DOF' : ''}${smoothed ? ', and beside it, pale with a dashed outline, the same method smoothed (the fixed-interval smoother over the whole record, over the same steps)' : ''}.${noiseNote(ctx)}`,
        }),
        h(
          'div',
          { class: 'toolbar' },
          scale.el,
          h(
            'span',
            { class: 'shared-legend', 'aria-hidden': 'true' },
            methods.map((m) => h('span', { class: 'legend-item' }, h('span', { class: `swatch method-${m.method}` }), m.method)),
            smoothed ? h('span', { class: 'legend-item' }, h('span', { class: 'swatch dashed' }), 'smoothed') : null,
          ),
        ),
      ),
      grid,
      rmseTable(result, ctx.meta.levels),
    );
    function build() {
      charts.clear();
      grid.replaceChildren();
      for (const level of ctx.meta.levels) {
        const title = `${level.label} RMSE`;
        const unit = asDofsUnit(level.unit, kinds);
        // The methods that estimate this level (a force-free observer has no force bar).
        const shown = methods.filter((m) => levelValues(m.rmse, level.key) != null);
        const missing = methods.filter((m) => levelValues(m.rmse, level.key) == null).map((m) => m.method);
        // Each filtered bar, followed by its smoothed one where the method smoothed.
        const bars = shown.flatMap((m) => {
          const filtered = { label: m.method, color: methodColor(m.method), values: levelValues(m.rmse, level.key) };
          const sm = levelValues(m.smoothed?.rmse, level.key);
          return sm
            ? [filtered, { label: `${m.method} smoothed`, color: methodColor(m.method), fill: `${methodColor(m.method)}55`, dash: [4, 3], values: sm }]
            : [filtered];
        });
        const { card: c, body, setPng } = card(title, { subtitle: `${unit}${missing.length ? ` · ${notEstimatedBy(missing.join(', '))}` : ''}` });
        grid.append(c);
        if (!shown.length) {
          body.append(h('p', { class: 'empty-view', text: `${level.label}: ${notEstimatedBy(missing.join(', '))}.` }));
          continue;
        }
        charts.add(body, () => {
          const chart = barChart(body, {
            categories: dofs,
            series: bars.map(({ label, color, fill, dash }) => ({ label, color, fill, dash })),
            values: bars.map((b) => dofs.map((_, i) => b.values[i])),
            yLabel: `RMSE (${unit})`,
            height: 230,
            title,
            log,
          });
          setPng((kind) => chart.save(kind, `mbkf-rmse-${level.key}`, title));
          return chart;
        });
      }
    }
    build();
    return { destroy: () => charts.destroy() };
  },
};

/**
 * For scale: the noise of the sensors the observers read, in each one's
 * unit as the run labels it (an encoder on a slider DOF reads metres).
 */
function noiseNote({ result }) {
  const seen = new Map();
  result.sensors.forEach((s, j) => {
    const key = `${s.kind} ${result.labels.sensorUnits[j]}`;
    if (!seen.has(key)) seen.set(key, `${s.kind} σ = ${num(s.std, 4)} ${fmtUnit(result.labels.sensorUnits[j])}`);
  });
  return seen.size ? ` For scale, the sensor noise: ${[...seen.values()].join(', ')}.` : '';
}

/**
 * RMSE table: methods in rows (a method that smoothed: its filtered row, then
 * its smoothed row), level x DOF in columns; the best filtered value of each
 * column in bold among the methods that kept track (the smoother sees future
 * readings: a different contest).
 */
export function rmseTable(result, levels) {
  const dofs = result.labels.dofs;
  const kinds = resultDofKinds(result.labels);
  // A linkage with angle and slider DOFs: each DOF's column says its unit.
  const mixed = new Set(kinds).size > 1;
  const cols = levels.flatMap((l) => dofs.map((d, i) => ({ l, d, i })));
  // A method that lost track keeps its row but never takes the bold: its
  // figures are not a ranking (docs/ALGORITHMS.md, "Lost track").
  const ranked = result.methods.filter((m) => !m.flags?.lostTrack);
  const best = cols.map(({ l, i }) => Math.min(...ranked.map((m) => levelValues(m.rmse, l.key)?.[i]).filter(Number.isFinite)));
  const smoothedRow = (m) =>
    h(
      'tr',
      { class: 'smoothed-row', 'data-method': m.method, 'data-kind': 'smoothed' },
      h('th', { scope: 'row' }, h('span', { class: `swatch dashed method-${m.method}`, 'aria-hidden': 'true' }), `${m.method} smoothed`),
      cols.map(({ l, i }) => {
        const values = levelValues(m.smoothed.rmse, l.key);
        return valueCell(values?.[i], m.method, { estimated: values != null, attrs: { class: 'num' } });
      }),
    );
  return h(
    'table',
    { class: 'data rmse-table', 'data-testid': 'rmse-table' },
    h('caption', { text: `RMSE over the evaluation window (best${result.methods.some((m) => m.smoothed) ? ' filtered' : ''} in bold)` }),
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        h('th', { rowspan: dofs.length > 1 ? 2 : 1, text: 'method' }),
        levels.map((l) => h('th', { colspan: dofs.length, text: mixed ? l.label : `${l.label} (${asDofsUnit(l.unit, kinds)})` })),
      ),
      dofs.length > 1
        ? h(
            'tr',
            {},
            cols.map(({ l, d, i }) => h('th', { text: mixed ? `${d} (${asDofUnit(l.unit, kinds[i])})` : d })),
          )
        : null,
    ),
    h(
      'tbody',
      {},
      result.methods.flatMap((m) => [
        h(
          'tr',
          { 'data-method': m.method, 'data-kind': 'filtered' },
          h(
            'th',
            { scope: 'row' },
            h('span', { class: `swatch method-${m.method}`, 'aria-hidden': 'true' }),
            m.method,
            m.flags?.lostTrack
              ? h('span', { class: 'flag bad', 'data-testid': 'rmse-lost-track', title: m.flags.lostTrack.reason, text: ' (lost track)' })
              : null,
          ),
          cols.map(({ l, i }, c) => {
            const values = levelValues(m.rmse, l.key);
            const v = values?.[i];
            const isBest = v === best[c] && ranked.length > 1 && !m.flags?.lostTrack;
            return valueCell(v, m.method, { estimated: values != null, attrs: { class: isBest ? 'best num' : 'num' } });
          }),
        ),
        m.smoothed ? smoothedRow(m) : null,
      ]),
    ),
  );
}
