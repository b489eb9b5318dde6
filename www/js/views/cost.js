// Cost: wall time of the observer loop per method (not the ground truth
// and model simulations) and its ratio to the errorEKF, next to the
// paper's MATLAB ratios (Figure 16).
import { h, replace } from '../dom.js';
import { card, barChart, methodColor } from '../plot.js';
import { num, fixed, seconds } from '../format.js';
import { paperRef } from '../paperref.js';

export const costView = {
  id: 'cost',
  title: 'Cost',
  render(el, ctx) {
    const { result, meta } = ctx;
    const sc = result.scenario;
    const steps = Math.round(sc.duration / sc.dt);
    const ref = paperRef(meta.paperReference);
    const mech = typeof sc.mechanism === 'string' ? sc.mechanism : null;
    const paper = mech ? ref.costRatios?.[mech] : null;
    const methods = result.methods;
    const base = methods.find((m) => m.method === 'errorEKF')?.observerSeconds;
    const ratio = (m) => m.costRatio ?? (base ? m.observerSeconds / base : NaN);
    const charts = [];
    const grid = h('div', { class: 'plot-grid two' });
    replace(el,
      h('div', { class: 'view-intro' }, h('p', { text: `Time of the observer loop alone over ${steps.toLocaleString('en')} steps, in this browser (WebAssembly, one core). The paper’s figures are MATLAB (MBDE), which the authors call a worst case; the ratio between methods is what compares. Times vary from run to run with the machine’s load.` })),
      grid,
      h('table', { class: 'data', 'data-testid': 'cost-table' },
        h('caption', { text: 'Observer cost' }),
        h('thead', {}, h('tr', {}, ['method', 'observer time', 'per step', 'faster than real time', 'ratio to errorEKF', 'paper (MATLAB)'].map((t) => h('th', { text: t })))),
        h('tbody', {}, methods.map((m) => h('tr', {},
          h('th', { scope: 'row' }, h('span', { class: `swatch method-${m.method}`, 'aria-hidden': 'true' }), m.method),
          h('td', { class: 'num', text: seconds(m.observerSeconds) }),
          h('td', { class: 'num', text: `${num((m.observerSeconds / steps) * 1e6, 3)} µs` }),
          h('td', { class: 'num', text: `${num(sc.duration / m.observerSeconds, 3)}×` }),
          h('td', { class: 'num', text: Number.isFinite(ratio(m)) ? `${fixed(ratio(m), 2)}×` : '–' }),
          h('td', { class: 'num', text: paper?.[m.method] != null ? `${fixed(paper[m.method], 2)}×` : '–' }))))));
    {
      const title = 'Observer time per step';
      const { card: c, body, setPng } = card(title, { subtitle: 'µs' });
      grid.append(c);
      const chart = barChart(body, {
        categories: ['this browser'],
        series: methods.map((m) => ({ label: m.method, color: methodColor(m.method) })),
        values: methods.map((m) => [(m.observerSeconds / steps) * 1e6]),
        yLabel: 'time per step (µs)',
        height: 240,
        title,
      });
      setPng(() => chart.png('mbkf-cost-time', title));
      charts.push(chart);
    }
    if (base) {
      const title = 'Cost relative to errorEKF';
      const { card: c, body, setPng } = card(title, { subtitle: paper ? `ours and the paper’s (${mech})` : 'ours' });
      grid.append(c);
      const cats = paper ? ['mbkf (wasm)', 'paper (MATLAB)'] : ['mbkf (wasm)'];
      const chart = barChart(body, {
        categories: cats,
        series: methods.map((m) => ({ label: m.method, color: methodColor(m.method) })),
        values: methods.map((m) => (paper ? [ratio(m), paper[m.method]] : [ratio(m)])),
        yLabel: 'ratio to errorEKF (–)',
        height: 240,
        title,
      });
      setPng(() => chart.png('mbkf-cost-ratio', title));
      charts.push(chart);
    }
    return { destroy() { for (const c of charts) c.destroy(); } };
  },
};
