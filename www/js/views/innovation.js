// Innovation: the normalized cumulative periodogram of each method's
// innovation per sensor with its 95% Kolmogorov-Smirnov band (paper
// Figure 14), and the lag-1 autocorrelation and KS distance (Tables 4-5).
import { h, replace } from '../dom.js';
import { card, lineChart, ChartSet, methodColor, BAND_FILL } from '../plot.js';
import { num, fixed } from '../format.js';
import { segmented } from './common.js';

export const innovationView = {
  id: 'innovation',
  title: 'Innovation',
  render(el, ctx) {
    const { result } = ctx;
    const sensors = result.labels.sensors;
    const charts = new ChartSet();
    const grid = h('div', { class: 'plot-grid periodograms' });
    // Rows: methods, columns: sensors (one sensor: the methods side by side).
    const nMethods = result.history.methods.length;
    const cols = sensors.length === 1 ? nMethods : sensors.length <= 4 ? sensors.length : 0;
    if (cols) grid.style.gridTemplateColumns = `repeat(${cols}, minmax(0, 1fr))`;
    // The plot mode outlives a result: kept by the page (ctx.saved / ctx.save).
    let mode = ctx.saved.periodogramMode ?? 'cumulative';
    const toggle = segmented(
      'Plot',
      [
        ['cumulative', 'Cumulative periodogram'],
        ['deviation', 'Deviation from white noise'],
      ],
      mode,
      (v) => {
        mode = v;
        ctx.save({ periodogramMode: v });
        build();
      },
    );
    const build = () => {
      charts.clear();
      grid.replaceChildren();
      const dev = mode === 'deviation';
      for (const mh of result.history.methods) {
        mh.periodograms.forEach((p, j) => {
          const title = `${mh.method} · ${sensors[j]}`;
          const {
            card: c,
            body,
            setPng,
          } = card(title, {
            subtitle: p ? `KS distance ${fixed(p.ksDistance, 3)}, 95% band ${fixed(p.band, 3)}${p.ksDistance > p.band ? ': not white' : ''}` : 'no readings',
          });
          grid.append(c);
          if (!p) return;
          const f = p.frequencies;
          const ideal = Float64Array.from(f, (x) => (dev ? 0 : x / 0.5));
          const hi = Float64Array.from(ideal, (x) => x + p.band);
          const lo = Float64Array.from(ideal, (x) => x - p.band);
          const values = dev ? Float64Array.from(p.values, (v, i) => v - f[i] / 0.5) : p.values;
          const lim = Math.max(p.band * 1.6, ...Array.from(values, Math.abs));
          charts.add(body, () => {
            const chart = lineChart(body, {
              columns: [Float64Array.from(f), hi, lo, ideal, values],
              series: [
                { label: '95% band', color: 'rgba(86,180,233,0.9)', width: 0.5 },
                { label: '', color: 'rgba(86,180,233,0.9)', width: 0.5 },
                { label: 'white noise', color: '#555', width: 1, dash: [4, 3] },
                { label: 'periodogram', color: methodColor(mh.method), width: 1.8 },
              ],
              bands: [{ series: [1, 2], fill: BAND_FILL }],
              xLabel: 'frequency (cycles/sample)',
              yLabel: dev ? 'deviation (–)' : 'cumulative (–)',
              height: 200,
              yRange: dev ? [-lim * 1.05, lim * 1.05] : [-0.05, 1.05],
              legend: false,
              title,
            });
            setPng((kind) => chart.save(kind, `mbkf-periodogram${dev ? '-deviation' : ''}-${mh.method}-${j}`, title));
            return chart;
          });
        });
      }
    };
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: `A well-tuned observer leaves white innovations: the normalized cumulative periodogram then follows the straight line and stays inside the 95% band (blue). ${sensors.length > 1 ? 'Rows: methods; columns: sensors.' : 'One plot per method.'} Lag-1 autocorrelation: 0 for white noise, |ρ| < 1.96/√N at 95%.`,
        }),
      ),
      whitenessTable(result),
      h('div', { class: 'toolbar' }, toggle.el),
      grid,
    );
    build();
    return { destroy: () => charts.destroy() };
  },
};

function whitenessTable(result) {
  const sensors = result.labels.sensors;
  return h(
    'table',
    { class: 'data', 'data-testid': 'whiteness-table' },
    h('caption', { text: 'Whiteness of the innovations over the evaluation window (outside the 95% band in italics)' }),
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        h('th', { rowspan: 2, text: 'method' }),
        sensors.map((s) => h('th', { colspan: 2, text: s })),
      ),
      h(
        'tr',
        {},
        sensors.map(() => [h('th', { text: 'lag-1 ρ' }), h('th', { text: 'KS distance' })]),
      ),
    ),
    h(
      'tbody',
      {},
      result.methods.map((m) => {
        const n = m.innovation.samples;
        const rhoBand = n > 0 ? 1.96 / Math.sqrt(n) : NaN;
        return h(
          'tr',
          {},
          h('th', { scope: 'row' }, h('span', { class: `swatch method-${m.method}`, 'aria-hidden': 'true' }), m.method),
          sensors.map((_, j) => {
            const rho = m.innovation.lag1Autocorrelation[j];
            const ks = m.innovation.ksDistance[j];
            const band = m.innovation.band[j];
            return [
              h('td', { class: Math.abs(rho) > rhoBand ? 'num outside' : 'num', title: `95% band ±${fixed(rhoBand, 4)}`, text: num(rho, 3) }),
              h('td', { class: ks > band ? 'num outside' : 'num', title: `95% band ${fixed(band, 4)}`, text: num(ks, 3) }),
            ];
          }),
        );
      }),
    ),
  );
}
