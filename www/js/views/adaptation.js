// Adaptation: the shaping filter's psi over time (paper Figures 6-7) and the
// plant noise each method uses (Figures 8-9: estimated by the adaptive
// methods, constant for the errorEKF).
import { h, replace } from '../dom.js';
import { card, lineChart, ChartSet, SyncGroup, methodColor } from '../plot.js';
import { methodMeta, resultDofKinds } from '../meta.js';
import { unit as fmtUnit, asDofUnit } from '../format.js';
import { timeDecor, emptyNote } from './common.js';

const DASHES = [undefined, [6, 3], [2, 3], [8, 3, 2, 3]];

export const adaptationView = {
  id: 'adaptation',
  title: 'Adaptation',
  render(el, ctx) {
    const { result } = ctx;
    const hist = result.history;
    const dofs = result.labels.dofs;
    const g = dofs.length;
    const charts = new ChartSet();
    const group = new SyncGroup(`adapt-${Math.random()}`);
    const decorate = timeDecor(result.scenario);
    const grid = h('div', { class: 'plot-grid' });
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: 'ψ weights how much of the estimated force carries over to the next step (AerrorEKF_SH; 1 = random walk of the errorEKF, 0 = forget). The plant noise is the variance of the acceleration noise each method assumes: hand-tuned and constant for the errorEKF, estimated by maximum likelihood for the adaptive methods.',
        }),
      ),
      grid,
    );
    // The methods with a shaping filter (presets().methodDetails: weights or augmented).
    const shaping = hist.methods.filter((m) => methodMeta(ctx.meta, m.method)?.shapes);
    // The weights methods move psi by filter.shapingRule; the augmented filter has its own rule.
    const rule = result.scenario.filter?.shapingRule ?? ctx.meta.shapingRules[0]?.name;
    for (const m of shaping) {
      const title = `ψ of ${m.method}`;
      const byRule = !methodMeta(ctx.meta, m.method)?.augmented && rule;
      const subtitle = `of the acceleration states (the ones that act)${byRule ? ` · rule: ${rule}` : ''}`;
      const { card: c, body, setPng } = card(title, { subtitle });
      grid.append(c);
      const series = [];
      const cols = [hist.time];
      m.psi.forEach((s, i) => {
        if (Math.floor(i / g) !== 2) return;
        series.push({ label: g > 1 ? `ψ ${dofs[i % g]}` : 'ψ', color: methodColor(m.method), width: 1.8, dash: DASHES[i % g] });
        cols.push(s);
      });
      charts.add(body, () => {
        const chart = lineChart(body, {
          columns: cols,
          series,
          xLabel: 'time (s)',
          yLabel: 'ψ (–)',
          height: 230,
          group,
          decorate,
          yRange: [-0.02, 1.02],
          title,
        });
        setPng((kind) => chart.save(kind, `mbkf-psi-${m.method}`, title));
        return chart;
      });
    }
    if (!shaping.length)
      grid.append(
        emptyNote(
          `ψ exists only for the methods with a shaping filter (${ctx.meta.methods
            .filter((m) => m.shapes)
            .map((m) => m.name)
            .join(', ')}): add one to the methods to see it.`,
        ),
      );
    // The plant noise of the errorEKF family is a random-walk variance, that
    // of the force-free filters an intensity (presets().methodDetails
    // plantNoiseUnit): one chart per unit, never two units on one axis.
    const unitOf = (m) => methodMeta(ctx.meta, m.method)?.plantNoiseUnit || 'rad^2/s^4';
    const units = [...new Set(hist.methods.map(unitOf))];
    const kinds = resultDofKinds(result.labels);
    for (let i = 0; i < g; i++)
      for (const u of units) {
        // In DOF i's units: m²/s⁴ for a slider DOF.
        const shown = fmtUnit(asDofUnit(u, kinds[i]));
        const title = `Plant noise · ${dofs[i]}${units.length > 1 ? ` · ${shown}` : ''}`;
        const { card: c, body, setPng } = card(title, { subtitle: 'log scale' });
        grid.append(c);
        const series = [];
        const cols = [hist.time];
        for (const m of hist.methods) {
          const s = m.plantNoise?.[i];
          if (!s || unitOf(m) !== u) continue;
          series.push({ label: m.method, color: methodColor(m.method), width: 1.6 });
          cols.push(positive(s));
        }
        charts.add(body, () => {
          const chart = lineChart(body, {
            columns: cols,
            series,
            xLabel: 'time (s)',
            yLabel: `plant noise (${shown})`,
            height: 230,
            group,
            decorate,
            log: true,
            title,
          });
          setPng((kind) => chart.save(kind, `mbkf-plant-noise-${dofs[i]}${units.length > 1 ? `-${units.indexOf(u) + 1}` : ''}`, title));
          return chart;
        });
      }
    return { destroy: () => charts.destroy() };
  },
};

/** Log axes need positive values: zeros and negatives become gaps. */
function positive(s) {
  let ok = true;
  for (let i = 0; i < s.length; i++)
    if (!(s[i] > 0)) {
      ok = false;
      break;
    }
  if (ok) return s;
  return Array.from(s, (v) => (v > 0 ? v : null));
}
