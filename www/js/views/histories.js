// Time histories: position, velocity, acceleration and force of each DOF:
// the estimates against the ground truth (force: against the reference
// force), paper Figures 11-13. Zoom by dragging (all plots follow),
// double-click to reset; cursors are synchronized.
import { h, replace } from '../dom.js';
import { card, lineChart, ChartSet, SyncGroup, TRUTH_COLOR, MODEL_COLOR, methodColor } from '../plot.js';
import { timeDecor, segmented, emptyNote } from './common.js';
import { levelValues, notEstimatedBy } from '../levels.js';
import { glossaryButton } from '../glossary.js';
import { resultDofKinds } from '../meta.js';
import { asDofUnit, dofUnits } from '../format.js';

export const historiesView = {
  id: 'histories',
  title: 'Time histories',
  render(el, ctx) {
    const { result } = ctx;
    const hist = result.history;
    const dofs = result.labels.dofs;
    const kinds = resultDofKinds(result.labels);
    const charts = new ChartSet();
    let mode = 'values';
    const grid = h('div', { class: 'plot-grid' });
    const dur = result.scenario.duration;
    const warm = result.scenario.warmup ?? 0;
    // Open on 10 s after the warm-up (as the paper's Figure 12, lower plot):
    // the whole run is tens of swings, too dense to read.
    const windowStart = Math.min(warm, Math.max(0, dur - 10));
    const initial = dur > 15 ? [windowStart, windowStart + 10] : null;
    const modeToggle = segmented(
      'Show',
      [
        ['values', 'Values'],
        ['errors', 'Errors (estimate − truth)'],
      ],
      mode,
      (v) => {
        mode = v;
        build();
      },
    );
    const zoomBtns = [
      ['Whole run', null],
      [`10 s from ${Math.round(windowStart)} s`, [windowStart, Math.min(dur, windowStart + 10)]],
      ['After warm-up', [warm, dur]],
    ].map(([text, r]) => {
      const b = h('button', { type: 'button', class: 'small', text });
      b.addEventListener('click', () => {
        const [lo, hi] = r ?? [hist.time[0], hist.time[hist.time.length - 1]];
        charts.first?.u.setScale('x', { min: lo, max: hi });
      });
      return b;
    });
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: `${
            result.readings
              ? `Your readings: the estimates at every level${result.readings.truthColumns.length ? ', against the truth columns the file gives' : ' (the file gives no truth)'}, and the model running on its own (dashed).`
              : 'Estimates against the ground truth at every level, and the estimated DOF force against the reference force (the force the model with errors needs to follow the truth).'
          }${hist.methods.some((m) => m.smoothed) ? ' Dashed in a method’s colour: its smoothed estimate (the fixed-interval smoother over the whole record).' : ''} Drag across a plot to zoom all of them, double-click to see the whole run; zoomed in, every recorded step is drawn. Grey: warm-up, not in the statistics. Click a legend entry to hide a series.`,
        }),
        h('div', { class: 'toolbar' }, modeToggle.el, h('span', { class: 'spacer' }), ...zoomBtns),
      ),
      grid,
    );

    const modelLabel = result.readings ? 'model' : 'model with errors';
    const diffCache = new Map();
    const minus = (a, b) => {
      const key = a;
      if (diffCache.has(key)) return diffCache.get(key);
      const out = new Float64Array(a.length);
      for (let i = 0; i < a.length; i++) out[i] = a[i] - b[i];
      diffCache.set(key, out);
      return out;
    };

    function build() {
      const keep = charts.first ? [charts.first.u.scales.x.min, charts.first.u.scales.x.max] : null;
      charts.clear();
      grid.replaceChildren();
      const group = new SyncGroup(`hist-${Math.random()}`);
      const win = keep && Number.isFinite(keep[0]) ? keep : initial;
      const decorate = timeDecor(result.scenario);
      const missing = [];
      dofs.forEach((dof, i) => {
        if (dofs.length > 1) grid.append(h('h2', { class: 'grid-heading', text: `DOF ${i + 1}: ${dof} ${dofUnits(kinds[i]).quantity}` }));
        for (const level of ctx.meta.levels) {
          // Recorded readings may give no truth at this level (observeReadings: empty arrays).
          const truth = hist.truth[level.key]?.[i]?.length ? hist.truth[level.key][i] : null;
          const errors = mode === 'errors';
          if (errors && !truth) {
            missing.push(`${level.label.toLowerCase()} · ${dof}`);
            continue;
          }
          const isForce = level.key === 'force';
          const series = [];
          const cols = [hist.time];
          if (!errors) {
            if (truth) {
              series.push({ label: isForce ? 'reference force' : 'ground truth', color: TRUTH_COLOR, width: 3 });
              cols.push(truth);
            }
            const model = hist.model[level.key]?.[i];
            if (model?.length) {
              series.push({ label: modelLabel, color: MODEL_COLOR, width: 1.2, dash: [6, 4], show: !isForce });
              cols.push(model);
            }
          } else if (!isForce) {
            const model = hist.model[level.key]?.[i];
            if (model?.length) {
              series.push({ label: modelLabel, color: MODEL_COLOR, width: 1.2, dash: [6, 4], show: false });
              cols.push(minus(model, truth));
            }
          }
          // Decreasing widths in drawing order: where the estimates agree,
          // each stays visible as a rim around the next.
          hist.methods.forEach((m, k) => {
            // A level the method does not estimate: no curve (motion.force is "not estimated").
            const s = levelValues(m.motion, level.key)?.[i];
            if (!s) return;
            series.push({ label: m.method, color: methodColor(m.method), width: Math.max(1, 2.3 - 0.6 * k) });
            cols.push(errors ? minus(s, truth) : s);
            // The smoother's estimate beside it (scenario `smooth`): same colour, dashed.
            const sm = levelValues(m.smoothed?.motion, level.key)?.[i];
            if (sm?.length) {
              series.push({ label: `${m.method} smoothed`, color: methodColor(m.method), width: 1.6, dash: [7, 4] });
              cols.push(errors ? minus(sm, truth) : sm);
            }
          });
          const title = `${level.label}${errors ? (isForce ? ' error (estimate − reference)' : ' error') : isForce ? ' (DOF force)' : ''} · ${dof}`;
          // The methods without this level (a force-free observer's force: the
          // marker, or no series) are named, not drawn.
          const without = hist.methods.filter((m) => !levelValues(m.motion, level.key)?.[i]?.length).map((m) => m.method);
          const { card: c, body, setPng } = card(title, { subtitle: without.length ? notEstimatedBy(without.join(', ')) : undefined });
          grid.append(c);
          if (isForce) for (const note of forgottenForceNotes(hist, dofs.length, i, result.scenario.warmup)) c.insertBefore(note, body);
          charts.add(body, () => {
            const chart = lineChart(body, {
              xWindow: win,
              columns: cols,
              series,
              xLabel: 'time (s)',
              yLabel: `${level.key}${errors ? ' error' : ''} (${asDofUnit(level.unit, kinds[i])})`,
              height: 210,
              group,
              decorate,
              title,
            });
            setPng((kind) => chart.save(kind, `mbkf-${level.key}${errors ? '-error' : ''}-${dof}`, title));
            return chart;
          });
        }
      });
      if (missing.length) grid.append(emptyNote(`No errors without the truth: the readings give none for ${missing.join(', ')}.`));
    }
    build();
    return { destroy: () => charts.destroy() };
  },
};

/** Below this mean ψ after the warm-up, a method's carried force is mostly forgotten at every step. */
const FORGETS = 0.1;

/**
 * A note for each method with a shaping filter whose ψ of DOF `i` (its
 * acceleration state's, m.psi[2 g + i]) stays near 0 after the warm-up: its
 * filtered force then stays near zero whatever the reference does, and the
 * note says why (docs/RESULTS.md, "Why the paper's rule is less accurate
 * than AerrorEKF").
 */
function forgottenForceNotes(hist, g, i, warmup) {
  const t = hist.time;
  const from = t.findIndex((v) => v >= (warmup ?? 0));
  return hist.methods.flatMap((m) => {
    const psi = m.psi?.[2 * g + i];
    if (!psi?.length || from < 0) return [];
    let sum = 0;
    for (let k = from; k < psi.length; k++) sum += psi[k];
    const mean = sum / (psi.length - from);
    if (!(mean < FORGETS)) return [];
    return [
      h(
        'p',
        { class: 'note psi-note', 'data-method': m.method },
        `${m.method}’s force stays near zero here: its ψ averages ${mean.toFixed(3)} after the warm-up, and ψ scales the carried force estimate before each step, so the force is forgotten step after step while the reference swings. The paper’s rule starts ψ at 0 and moves it only when the innovation is not white; the robust shaping rule (Filter, shaping rule) keeps the force. `,
        glossaryButton('psi', 'What is ψ?'),
      ),
    ];
  });
}
