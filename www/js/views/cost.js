// Cost: wall time of the observer loop per method (not the ground truth
// and model simulations) and its ratio to the errorEKF, next to the
// paper's MATLAB ratios (Figure 16).
import { h, replace } from '../dom.js';
import { card, barChart, ChartSet, methodColor } from '../plot.js';
import { num, fixed, seconds } from '../format.js';
import { paperCost } from '../meta.js';

export const costView = {
  id: 'cost',
  title: 'Cost',
  render(el, ctx) {
    const { result, meta } = ctx;
    // A measurement on one worker, for this result (the view is drawn anew for another).
    let measured = null;
    const sc = result.scenario;
    const steps = Math.round(sc.duration / sc.dt);
    const mech = typeof sc.mechanism === 'string' ? sc.mechanism : null;
    const paperRatio = (m) => (mech ? paperCost(meta, mech, m) : null);
    const paper = mech != null && paperCost(meta, mech, 'AerrorEKF') != null;
    const charts = new ChartSet();
    const body = h('div', {});
    const note = h('p', { class: 'note' });
    const measure = h('button', { type: 'button', class: 'small', text: 'Measure on one worker' });
    const status = h('span', { class: 'status-text', role: 'status' });
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: `Wall time of the observer loop alone (not the ground truth and model simulations) over ${steps.toLocaleString('en')} steps, in this browser (WebAssembly). The paper’s figures are MATLAB (MBDE), which its authors call a worst case: the ratio between methods is what compares. Times vary with the machine’s load, and the first run after the page loads is slower while the browser optimizes the code: measure again for steady figures.`,
        }),
        h('div', { class: 'toolbar' }, note, measure, status),
      ),
      body,
    );

    const draw = () => {
      charts.clear();
      const own = measured;
      const methods = own ?? result.methods;
      const parallel = !own && (result.workers ?? 1) > 1;
      note.textContent = own
        ? 'Measured on one worker, the methods one after the other (as the CLI does).'
        : parallel
          ? `The methods ran in parallel on ${result.workers} workers, which share the cores: for a clean comparison, measure them on one worker.`
          : 'Measured on one worker, the methods one after the other.';
      measure.textContent = own ? 'Measure again' : 'Measure on one worker';
      // The API's ratios to the errorEKF's time (absent without an errorEKF).
      const ratio = (m) => m.costRatio ?? Number.NaN;
      const grid = h('div', { class: 'plot-grid two' });
      replace(
        body,
        grid,
        h(
          'table',
          { class: 'data', 'data-testid': 'cost-table' },
          h('caption', { text: 'Observer cost' }),
          h(
            'thead',
            {},
            h(
              'tr',
              {},
              ['method', 'observer time', 'per step', 'faster than real time', 'ratio to errorEKF', 'paper (MATLAB)'].map((t) => h('th', { text: t })),
            ),
          ),
          h(
            'tbody',
            {},
            methods.map((m) =>
              h(
                'tr',
                {},
                h('th', { scope: 'row' }, h('span', { class: `swatch method-${m.method}`, 'aria-hidden': 'true' }), m.method),
                h('td', { class: 'num', text: seconds(m.observerSeconds) }),
                h('td', { class: 'num', text: `${num((m.observerSeconds / steps) * 1e6, 3)} µs` }),
                h('td', { class: 'num', text: `${num(sc.duration / m.observerSeconds, 3)}×` }),
                h('td', { class: 'num', text: Number.isFinite(ratio(m)) ? `${fixed(ratio(m), 2)}×` : '–' }),
                h('td', { class: 'num', text: paperRatio(m.method) != null ? `${fixed(paperRatio(m.method), 2)}×` : '–' }),
              ),
            ),
          ),
        ),
        h('p', {
          class: 'note',
          text: 'The paper’s windows are recomputed at every step; here they are kept with running sums (O(1) per step), so the adaptive methods cost little more than the errorEKF.',
        }),
      );
      {
        const title = 'Observer time per step';
        const { card: c, body: b, setPng } = card(title, { subtitle: 'µs' });
        grid.append(c);
        charts.add(b, () => {
          const chart = barChart(b, {
            categories: ['this browser'],
            series: methods.map((m) => ({ label: m.method, color: methodColor(m.method) })),
            values: methods.map((m) => [(m.observerSeconds / steps) * 1e6]),
            yLabel: 'time per step (µs)',
            height: 240,
            title,
          });
          setPng((kind) => chart.save(kind, 'mbkf-cost-time', title));
          return chart;
        });
      }
      if (methods.some((m) => m.costRatio != null)) {
        const title = 'Cost relative to errorEKF';
        const { card: c, body: b, setPng } = card(title, { subtitle: paper ? `ours and the paper’s (${mech})` : 'ours' });
        grid.append(c);
        charts.add(b, () => {
          const chart = barChart(b, {
            categories: paper ? ['mbkf (WebAssembly)', 'paper (MATLAB)'] : ['mbkf (WebAssembly)'],
            series: methods.map((m) => ({ label: m.method, color: methodColor(m.method) })),
            values: methods.map((m) => (paper ? [ratio(m), paperRatio(m.method)] : [ratio(m)])),
            yLabel: 'ratio to errorEKF (–)',
            height: 240,
            title,
          });
          setPng((kind) => chart.save(kind, 'mbkf-cost-ratio', title));
          return chart;
        });
      }
    };
    measure.addEventListener('click', async () => {
      measure.disabled = true;
      status.textContent = 'Measuring…';
      try {
        const r = await ctx.runOnOneWorker(ctx.submitted);
        if (!ctx.isCurrent(result)) return;
        measured = r.methods;
        status.textContent = '';
        draw();
      } catch (e) {
        status.textContent = `Failed: ${e.message}`;
      } finally {
        measure.disabled = false;
      }
    });
    draw();
    return { destroy: () => charts.destroy() };
  },
};
