// Observers: every observer of the API (presets().methodDetails) on the
// paper's sensor sets, over seeds: accuracy against cost as a log-log
// scatter per sensor set, a table (RMSE at every level, whiteness of the
// first sensor, time per step) and its CSV. One job per (sensor set,
// method, seed) over the page's workers, as the Paper view does; a
// method that fails in one scenario is shown as failed, the others stay.
import { h, replace, download } from '../dom.js';
import { runPool, poolSize, CancelledError, WasmWorker } from '../api.js';
import { card, scatterChart, ChartSet, methodColor, settled } from '../plot.js';
import { num, seconds, asDofUnit, asDofsUnit } from '../format.js';
import { dofKindsOf } from '../meta.js';
import { segmented } from './common.js';
import { TunePanel } from '../tune.js';
import { MAX_DURATION, MAX_SEEDS, aggregate, minDuration, observerJobs, readObserverParams, studiedScenario, warmupFor } from './observers-study.js';
import { studyVerdicts } from '../observability.js';
import { NOT_ESTIMATED, isNotEstimated, notEstimatedBy, valueCell } from '../levels.js';

/** A table cell of a figure over seeds: the mean, and under it ± the std when there are several. */
function statCell(s, attrs = {}) {
  if (s == null) return h('td', { class: 'num', ...attrs, text: '–' });
  return h(
    'td',
    { class: 'num', ...attrs, 'data-value': String(s.mean) },
    h('div', { text: num(s.mean, 3) }),
    s.n > 1 ? h('div', { class: 'std', text: `± ${num(s.std, 2)}` }) : null,
  );
}

/** "m ± s" (the std only over several seeds). */
const pm = (s, digits = 3) => (s == null ? '–' : s.n > 1 ? `${num(s.mean, digits)} ± ${num(s.std, 2)}` : num(s.mean, digits));

export const observersView = {
  id: 'observers',
  title: 'Observers',
  needsResult: false,
  params: ['obs-mechanism', 'obs-sets', 'obs-methods', 'obs-seeds', 'obs-duration', 'obs-level'],
  render(el, ctx) {
    const { meta } = ctx;
    const charts = new ChartSet();
    const linked = readObserverParams(ctx.params(), meta);
    if (linked.problems.length)
      ctx.notice(`This link’s Observers settings could not all be used: ${linked.problems.join('; ')}. The rest of the link was used.`, 'warn');
    // What ran (choice, cells) and what is chosen now (the form).
    const store = { ran: null, cells: new Map(), cancel: null, xMode: 'time', level: linked.level, dof: 0 };
    const setLabel = (name) => meta.sensorSets.find((s) => s.name === name)?.label ?? name;
    const levelInfo = (key) => meta.levels.find((l) => l.key === key);

    // The choices
    const mechSelect = h(
      'select',
      { id: 'obs-mechanism', 'aria-label': 'Mechanism' },
      meta.mechanisms.map((m) => h('option', { value: m.name, text: m.label, props: { selected: m.name === linked.mechanism } })),
    );
    const setBoxes = meta.sensorSets.map((s) =>
      h(
        'label',
        { class: 'inline obs-check', title: s.text },
        h('input', { type: 'checkbox', name: 'obs-set', value: s.name, props: { checked: linked.sets.includes(s.name) } }),
        s.label,
      ),
    );
    const methodBoxes = meta.methods.map((m) =>
      h(
        'label',
        { class: 'inline obs-check', title: `${m.label}: ${m.text}${m.estimatesForce ? '' : ' (no force estimate)'}` },
        h('input', { type: 'checkbox', name: 'obs-method', value: m.name, props: { checked: linked.methods.includes(m.name) } }),
        h('span', { class: `swatch method-${m.name}`, 'aria-hidden': 'true' }),
        m.name,
      ),
    );
    const seedsInput = h('input', {
      id: 'obs-seeds',
      type: 'number',
      min: '1',
      max: String(MAX_SEEDS),
      step: '1',
      value: String(linked.seeds),
      'aria-label': 'Noise seeds',
      title: 'Noise seeds: runs with seeds 1..N, figures as mean ± std',
    });
    const durationInput = h('input', {
      id: 'obs-duration',
      type: 'number',
      min: String(minDuration(meta.defaults)),
      max: String(MAX_DURATION),
      step: 'any',
      value: String(linked.duration),
      'aria-label': 'Duration (s)',
      title: `Simulated time of each run (s), ${minDuration(meta.defaults)} to ${MAX_DURATION}: the filter’s windows must fit in the readings; the paper’s is ${meta.defaults.duration} s`,
    });
    const oneWorker = h('input', { type: 'checkbox', id: 'obs-one-worker' });
    const checked = (boxes) =>
      boxes
        .map((b) => b.querySelector('input'))
        .filter((i) => i.checked)
        .map((i) => i.value);
    const choice = () => ({
      mechanism: mechSelect.value,
      sets: checked(setBoxes),
      methods: checked(methodBoxes),
      seeds: Math.max(1, Math.min(MAX_SEEDS, Math.round(Number(seedsInput.value)) || 1)),
      duration: Math.max(minDuration(meta.defaults), Math.min(MAX_DURATION, Number(durationInput.value) || meta.defaults.duration)),
    });
    const keepInUrl = () => {
      const c = choice();
      // What runs is what the fields show (out-of-range entries are clamped).
      if (Number(durationInput.value) !== c.duration) durationInput.value = String(c.duration);
      if (Number(seedsInput.value) !== c.seeds) seedsInput.value = String(c.seeds);
      const all = (list, names) => list.length === names.length;
      ctx.setParams({
        'obs-mechanism': c.mechanism === meta.defaults.mechanism ? null : c.mechanism,
        'obs-sets': all(c.sets, meta.sensorSets) ? null : c.sets.join(','),
        'obs-methods': all(c.methods, meta.methods) ? null : c.methods.join(','),
        'obs-seeds': c.seeds === 1 ? null : String(c.seeds),
        'obs-duration': c.duration === meta.defaults.duration ? null : String(c.duration),
        'obs-level': store.level === meta.levels[0].key ? null : store.level,
      });
      const n = c.sets.length * c.methods.length * c.seeds;
      runBtn.disabled = !n || !!store.cancel;
      plan.textContent = n
        ? `${n} run${n > 1 ? 's' : ''} (${c.sets.length} sensor set${c.sets.length > 1 ? 's' : ''} × ${c.methods.length} method${c.methods.length > 1 ? 's' : ''} × ${c.seeds} seed${c.seeds > 1 ? 's' : ''}) of ${c.duration} s on ${oneWorker.checked ? 1 : poolSize()} worker${oneWorker.checked ? '' : 's'}`
        : 'Pick at least one sensor set and one method.';
    };

    const runBtn = h('button', { type: 'button', id: 'obs-run', class: 'primary', text: 'Run' });
    const cancelBtn = h('button', { type: 'button', id: 'obs-cancel', text: 'Cancel', props: { hidden: true } });
    const csvBtn = h('button', { type: 'button', id: 'obs-csv', class: 'small', text: 'Table CSV', props: { disabled: true } });
    const allMethods = h('button', { type: 'button', class: 'small ghost', text: 'all' });
    const noMethods = h('button', { type: 'button', class: 'small ghost', text: 'none' });
    const status = h('span', { class: 'status-text', role: 'status' });
    const plan = h('span', { class: 'note' });
    const bar = h('progress', { max: '1', props: { value: 0, hidden: true } });
    const out = h('div', { class: 'observers-out' });
    // Tuning the form's scenario; its values rerun these figures on request (once, by the next Run).
    const tune = new TunePanel({
      id: 'obs-tune',
      onRerun: (patch) => {
        store.tuned = patch.filter;
        runBtn.click();
      },
    });
    const controls = [mechSelect, seedsInput, durationInput, oneWorker, ...setBoxes, ...methodBoxes].map((x) =>
      x.tagName === 'LABEL' ? x.querySelector('input') : x,
    );
    for (const c of controls) c.addEventListener('change', keepInUrl);
    const setAll = (on) => {
      for (const b of methodBoxes) b.querySelector('input').checked = on;
      keepInUrl();
    };
    allMethods.addEventListener('click', () => setAll(true));
    noMethods.addEventListener('click', () => setAll(false));

    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: `Every observer of the library on the paper’s sensor sets: accuracy against cost. Each run is the paper’s default scenario (its model errors and filter settings) on the chosen mechanism and sensor set with one method, seeds 1..N; the statistics are over t ≥ the warm-up (${meta.defaults.warmup} s, at most a fifth of a shorter run). The time is the observer loop’s alone, per step, in this browser; the runs share the cores (unless on one worker), so compare ratios rather than absolute times.`,
        }),
        h(
          'div',
          { class: 'obs-choices' },
          h('div', { class: 'obs-row' }, h('span', { class: 'obs-key', text: 'Mechanism' }), mechSelect),
          h('div', { class: 'obs-row' }, h('span', { class: 'obs-key', text: 'Sensor sets' }), setBoxes),
          h('div', { class: 'obs-row' }, h('span', { class: 'obs-key', text: 'Methods' }), methodBoxes, allMethods, noMethods),
          h(
            'div',
            { class: 'obs-row' },
            h('span', { class: 'obs-key', text: 'Runs' }),
            h('label', { class: 'inline', text: 'Seeds ' }, seedsInput),
            h('label', { class: 'inline', text: 'Duration (s) ' }, durationInput),
            h(
              'label',
              {
                class: 'inline obs-check',
                title: 'The runs one after the other on a single worker: slower, but no two observers share the cores while they are timed',
              },
              oneWorker,
              'one worker (cleaner timings)',
            ),
            plan,
          ),
        ),
        h('div', { class: 'toolbar' }, runBtn, cancelBtn, bar, status, h('span', { class: 'spacer' }), csvBtn),
        h('details', { class: 'obs-tune' }, h('summary', { text: 'Tune for this scenario (the form’s)' }), tune.el),
      ),
      out,
    );
    keepInUrl();

    // The results
    const cellOf = (set, method) => store.cells.get(`${set}|${method}`);
    const figures = () => {
      const c = store.ran;
      return c.sets.map((set) => ({
        set,
        rows: c.methods.map((method) => {
          const cell = cellOf(set, method);
          return { method, ...aggregate(cell.runs, cell.failures) };
        }),
      }));
    };

    const draw = () => {
      charts.clear();
      if (!store.ran) {
        replace(out, h('p', { class: 'empty-view', text: 'Choose the runs and press Run: a scatter of accuracy against cost per sensor set, and a table.' }));
        return;
      }
      const figs = figures();
      const level = levelInfo(store.level);
      const anyEkf = figs.some((f) => f.rows.some((r) => r.method === 'errorEKF' && r.ratio));
      if (!anyEkf && store.xMode === 'ratio') store.xMode = 'time';
      const dofs = figs.flatMap((f) => f.rows).find((r) => r.dofs)?.dofs ?? [];
      const dof = Math.min(store.dof, Math.max(0, dofs.length - 1));
      // The level's unit for the DOF plotted (m, m/s, m/s², N for a slider DOF).
      const unit = asDofUnit(level.unit, dofKindsOf(meta, store.ran.mechanism)[dof]);
      const levelPick = segmented(
        'Level',
        meta.levels.map((l) => [l.key, l.label]),
        store.level,
        (v) => {
          store.level = v;
          keepInUrl();
          draw();
        },
      );
      const xPick = segmented(
        'Cost axis',
        [
          ['time', 'time per step'],
          ['ratio', 'ratio to errorEKF'],
        ],
        store.xMode,
        (v) => {
          store.xMode = v;
          draw();
        },
      );
      if (!anyEkf) for (const b of xPick.el.querySelectorAll('button')) if (b.textContent.startsWith('ratio')) b.disabled = true;
      const dofPick =
        dofs.length > 1
          ? h(
              'select',
              {
                'aria-label': 'DOF',
                on: {
                  change: (e) => {
                    store.dof = Number(e.target.value);
                    draw();
                  },
                },
              },
              dofs.map((d, i) => h('option', { value: String(i), text: d, props: { selected: i === dof } })),
            )
          : null;
      const grid = h('div', { class: 'plot-grid two', 'data-testid': 'obs-scatters' });
      const pending = [];
      for (const f of figs) {
        const skipped = f.rows.filter((r) => r.rmse && isNotEstimated(r.rmse[level.key])).map((r) => r.method);
        const failed = f.rows.filter((r) => !r.rmse && !r.lost.length).map((r) => r.method);
        const lost = f.rows.filter((r) => r.lost.length).map((r) => r.method);
        const title = setLabel(f.set);
        const notes = [
          skipped.length ? `${level.label}: ${notEstimatedBy(skipped.join(', '))}.` : null,
          failed.length ? `Failed: ${failed.join(', ')}.` : null,
          lost.length ? `Lost track: ${lost.join(', ')} (those runs are left out).` : null,
        ].filter(Boolean);
        const {
          card: c,
          body,
          setPng,
        } = card(title, {
          subtitle: `${level.label.toLowerCase()} RMSE${dofs.length > 1 ? ` (${dofs[dof]})` : ''} · ${store.ran.mechanism}`,
        });
        c.dataset.sensors = f.set;
        if (notes.length) c.append(h('p', { class: 'note obs-card-note', text: notes.join(' ') }));
        grid.append(c);
        const points = f.rows
          .filter((r) => r.rmse && !isNotEstimated(r.rmse[level.key]) && r.rmse[level.key][dof])
          .map((r) => {
            const y = r.rmse[level.key][dof];
            const x = store.xMode === 'ratio' ? r.ratio : r.perStep;
            return {
              label: r.method,
              color: methodColor(r.method),
              x: x?.mean,
              y: y.mean,
              detail: [
                `${level.label} RMSE ${pm(y)} ${unit}`,
                `${pm(r.perStep)} µs per step`,
                r.ratio ? `${pm(r.ratio)}× errorEKF` : null,
                r.seeds > 1 ? `${r.seeds} seeds` : null,
              ].filter(Boolean),
            };
          });
        pending.push(() =>
          charts.add(body, () => {
            const chart = scatterChart(body, {
              points,
              xLabel: store.xMode === 'ratio' ? 'observer time / errorEKF’s' : 'observer time per step (µs)',
              yLabel: `${level.label} RMSE (${unit})`,
              height: 270,
              title,
            });
            setPng((kind) => chart.save(kind, `mbkf-observers-${f.set}-${level.key}`, title));
            return chart;
          }),
        );
      }
      replace(
        out,
        h(
          'div',
          { class: 'toolbar' },
          h('span', { class: 'note', text: 'Plot' }),
          levelPick.el,
          dofPick,
          h('span', { class: 'note', text: 'against' }),
          xPick.el,
        ),
        grid,
        // Why a method fails: what each sensor set observes, next to the table.
        studyVerdicts(figs.map((f) => ({ label: setLabel(f.set), scenario: studiedScenario(meta, store.ran, f.set) }))),
        h('div', { class: 'paper-wide' }, tableOf(figs)),
        failureList(figs),
      );
      for (const p of pending) p();
      csvBtn.disabled = false;
    };

    /** The table: method × sensor set, the four levels, whiteness, cost, failures. */
    const tableOf = (figs) => {
      const dofs = figs.flatMap((f) => f.rows).find((r) => r.dofs)?.dofs ?? [''];
      const many = dofs.length > 1;
      const kinds = dofKindsOf(meta, store.ran.mechanism);
      const sensorOf = (f) => f.rows.find((r) => r.sensor)?.sensor ?? 'first sensor';
      const ncols = 1 + meta.levels.length * dofs.length + 5;
      return h(
        'table',
        { class: 'data obs-table', 'data-testid': 'obs-table' },
        h('caption', {
          text: `RMSE over t ≥ ${warmupFor(meta.defaults, store.ran.duration)} s${store.ran.seeds > 1 ? `, mean ± std over ${store.ran.seeds} seeds` : ''}; lag-1 autocorrelation and KS distance of the innovation of the first sensor; observer time per step (${store.ran.mechanism}, ${store.ran.duration} s runs)`,
        }),
        h(
          'thead',
          {},
          h(
            'tr',
            {},
            h('th', { rowspan: many ? 2 : 1, text: 'method' }),
            meta.levels.map((l) =>
              h('th', { colspan: many ? dofs.length : null, class: many ? 'center' : null, text: `${l.label} (${asDofsUnit(l.unit, kinds)})` }),
            ),
            h('th', { rowspan: many ? 2 : 1, text: 'lag-1 autocorr.' }),
            h('th', { rowspan: many ? 2 : 1, text: 'KS distance' }),
            h('th', { rowspan: many ? 2 : 1, text: 'time per step (µs)' }),
            h('th', { rowspan: many ? 2 : 1, text: '× errorEKF' }),
            h('th', { rowspan: many ? 2 : 1, text: 'failures' }),
          ),
          many
            ? h(
                'tr',
                {},
                meta.levels.flatMap(() => dofs.map((d) => h('th', { text: d }))),
              )
            : null,
        ),
        figs.map((f) =>
          h(
            'tbody',
            { 'data-sensors': f.set },
            h('tr', { class: 'group-row' }, h('th', { colspan: ncols, scope: 'rowgroup', text: `${setLabel(f.set)} (whiteness of ${sensorOf(f)})` })),
            f.rows.map((r) =>
              h(
                'tr',
                {
                  'data-method': r.method,
                  'data-sensors': f.set,
                  class: [r.rmse ? null : 'failed-row', r.lost.length ? 'lost-row' : null].filter(Boolean).join(' ') || null,
                },
                h(
                  'th',
                  { scope: 'row' },
                  h('span', { class: `swatch method-${r.method}`, 'aria-hidden': 'true' }),
                  r.method,
                  r.lost.length ? h('span', { class: 'flag bad', 'data-testid': 'lost-track-mark', text: ' (lost track)' }) : null,
                ),
                meta.levels.flatMap((l) =>
                  dofs.map((_, i) => {
                    const attrs = { 'data-level': l.key, 'data-dof': String(i) };
                    if (!r.rmse) return h('td', { class: 'num failed', ...attrs, text: '–' });
                    if (isNotEstimated(r.rmse[l.key])) return valueCell(null, r.method, { estimated: false, attrs: { ...attrs, class: 'num' } });
                    return statCell(r.rmse[l.key][i], attrs);
                  }),
                ),
                statCell(r.lag1, { 'data-col': 'lag1' }),
                statCell(r.ks, { 'data-col': 'ks' }),
                statCell(r.perStep, { 'data-col': 'per-step' }),
                statCell(r.ratio, { 'data-col': 'ratio' }),
                failuresCell(r),
              ),
            ),
          ),
        ),
      );
    };

    /** The failures column: the seeds that failed and those that lost track (left out of the figures). */
    const failuresCell = (r) => {
      const seeds = (xs) => xs.map((x) => x.seed).sort((a, b) => a - b);
      const parts = [];
      if (r.failures.length) parts.push(`${r.seeds || r.lost.length ? '' : 'all: '}seed${r.failures.length > 1 ? 's' : ''} ${seeds(r.failures).join(', ')}`);
      if (r.lost.length) parts.push(`lost track: seed${r.lost.length > 1 ? 's' : ''} ${seeds(r.lost).join(', ')}${r.seeds ? ' (left out)' : ''}`);
      const bad = r.failures.length || r.lost.length;
      return h('td', {
        class: bad ? 'failures bad' : 'failures',
        'data-col': 'failures',
        title: bad
          ? [...r.failures.map((x) => `seed ${x.seed}: ${x.message}`), ...r.lost.map((x) => `seed ${x.seed}: lost track: ${x.reason}`)].join('\n')
          : null,
        text: parts.length ? parts.join('; ') : r.seeds ? 'none' : 'not run',
      });
    };

    /** Every failed run with its message, and every run that lost track with its reason, under the table. */
    const failureList = (figs) => {
      const item = (f, r, seed, text) =>
        h(
          'li',
          { 'data-method': r.method, 'data-sensors': f.set },
          h('strong', { text: `${r.method}, ${setLabel(f.set).toLowerCase()}, seed ${seed}: ` }),
          text,
        );
      const failed = figs.flatMap((f) => f.rows.flatMap((r) => [...r.failures].sort((a, b) => a.seed - b.seed).map((x) => item(f, r, x.seed, x.message))));
      const lost = figs.flatMap((f) => f.rows.flatMap((r) => r.lost.map((x) => item(f, r, x.seed, x.reason))));
      return [
        failed.length ? h('div', { class: 'obs-failures', role: 'note' }, h('h2', { text: `Failed runs (${failed.length})` }), h('ul', {}, failed)) : null,
        lost.length
          ? h(
              'div',
              { class: 'obs-failures obs-lost', role: 'note', 'data-testid': 'obs-lost' },
              h('h2', { text: `Lost track (${lost.length}): left out of the figures and the plots` }),
              h('ul', {}, lost),
            )
          : null,
      ];
    };

    /** The table as CSV: one row per sensor set and method, mean and std columns. */
    const csvText = () => {
      const figs = figures();
      const dofs = figs.flatMap((f) => f.rows).find((r) => r.dofs)?.dofs ?? [];
      const esc = (v) => (v == null ? '' : /[",\n\r]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : String(v));
      const header = ['mechanism', 'sensors', 'method', 'seeds', 'first sensor'];
      const kinds = dofKindsOf(meta, store.ran.mechanism);
      for (const l of meta.levels)
        dofs.forEach((d, i) => {
          const unit = asDofUnit(l.unit, kinds[i]);
          header.push(`${l.key} RMSE ${d} mean (${unit})`, `${l.key} RMSE ${d} std (${unit})`);
        });
      header.push(
        'lag-1 autocorrelation mean',
        'lag-1 autocorrelation std',
        'KS distance mean',
        'KS distance std',
        'observer time per step mean (us)',
        'observer time per step std (us)',
        'ratio to errorEKF mean',
        'ratio to errorEKF std',
        'failures',
      );
      const ms = (s) => (s ? [s.mean, s.std] : ['', '']);
      const rows = [header];
      for (const f of figs)
        for (const r of f.rows) {
          const row = [store.ran.mechanism, f.set, r.method, r.seeds, r.sensor ?? ''];
          for (const l of meta.levels)
            for (let i = 0; i < dofs.length; i++) {
              if (!r.rmse) row.push('', '');
              else if (isNotEstimated(r.rmse[l.key])) row.push(NOT_ESTIMATED, NOT_ESTIMATED);
              else row.push(...ms(r.rmse[l.key][i]));
            }
          const failures = [...r.failures.map((x) => `seed ${x.seed}: ${x.message}`), ...r.lost.map((x) => `seed ${x.seed}: lost track: ${x.reason}`)];
          row.push(...ms(r.lag1), ...ms(r.ks), ...ms(r.perStep), ...ms(r.ratio), failures.join('; '));
          rows.push(row);
        }
      return `${rows.map((r) => r.map(esc).join(',')).join('\n')}\n`;
    };

    /** The core's cost ratios (costRatios) of each (sensor set, seed): every method's time over errorEKF's. */
    const ratios = async (worker) => {
      const c = store.ran;
      for (const set of c.sets)
        for (let seed = 1; seed <= c.seeds; seed++) {
          const got = c.methods.map((m) => ({ m, run: cellOf(set, m).runs[seed - 1] })).filter((x) => x.run);
          if (!got.some((x) => x.m === 'errorEKF')) continue;
          const rs = await worker.call('costRatios', { methods: got.map((x) => ({ method: x.m, observerSeconds: x.run.summary.observerSeconds })) });
          got.forEach((x, i) => {
            if (rs[i] != null) x.run.ratio = rs[i];
          });
        }
    };

    const setRunning = (on) => {
      for (const c of controls) c.disabled = on;
      allMethods.disabled = on;
      noMethods.disabled = on;
      runBtn.disabled = on;
      cancelBtn.hidden = !on;
      bar.hidden = !on;
    };
    runBtn.addEventListener('click', async () => {
      const c = choice();
      const tuned = store.tuned;
      store.tuned = null;
      const jobs = observerJobs(meta, c, tuned);
      if (!jobs.length) return;
      store.ran = c;
      store.cells = new Map();
      for (const set of c.sets) for (const m of c.methods) store.cells.set(`${set}|${m}`, { runs: new Array(c.seeds), failures: [] });
      setRunning(true);
      el.dataset.study = 'running';
      const t0 = performance.now();
      status.textContent = `Running ${jobs.length} runs${tuned ? ' with the tuned values' : ''}…`;
      let timer = 0;
      const soon = () => {
        if (!timer)
          timer = setTimeout(() => {
            timer = 0;
            draw();
          }, 700);
      };
      const [first] = jobs;
      const pool = runPool(jobs, {
        size: oneWorker.checked ? 1 : poolSize(),
        // A short run of every chosen method on each worker first, so that no method's time is a cold start.
        warmup: {
          op: 'summary',
          args: { scenario: { ...first.args.scenario, methods: c.methods, duration: Math.min(c.duration, minDuration(meta.defaults) + 1), warmup: 0 } },
        },
        onProgress: (f) => {
          bar.value = f;
          status.textContent = `Running ${jobs.length} runs… ${Math.round(f * 100)}%`;
        },
        onCell: (i, value) => {
          const { set, seed, method } = jobs[i].key;
          const sc = value.scenario;
          const summary = value.methods.find((m) => m.method === method);
          cellOf(set, method).runs[seed - 1] = { summary, labels: value.labels, steps: Math.round(sc.duration / sc.dt) };
          soon();
        },
        onError: (i, e) => {
          const { set, seed, method } = jobs[i].key;
          cellOf(set, method).failures.push({ seed, message: e.message });
          soon();
        },
      });
      store.cancel = () => pool.cancel();
      let end = 'done';
      const aux = new WasmWorker('mbkf-observers');
      try {
        await pool.done;
        const failed = [...store.cells.values()].reduce((a, x) => a + x.failures.length, 0);
        status.textContent = `Done: ${jobs.length} runs in ${seconds((performance.now() - t0) / 1000)}${failed ? `; ${failed} failed (see the table)` : ''}.`;
      } catch (e) {
        end = e instanceof CancelledError ? 'cancelled' : 'failed';
        status.textContent = e instanceof CancelledError ? 'Cancelled; the runs that finished are shown.' : `Failed: ${e.message}`;
      } finally {
        clearTimeout(timer);
        timer = 0;
        await ratios(aux).catch((err) => {
          status.textContent += ` (no cost ratios: ${err.message})`;
        });
        aux.terminate();
        store.cancel = null;
        setRunning(false);
        keepInUrl();
        draw();
        // For tests and the eye: the end, once the charts are drawn.
        settled().then(() => (el.dataset.study = end));
      }
    });
    cancelBtn.addEventListener('click', () => store.cancel?.());
    csvBtn.addEventListener('click', () => download(new Blob([csvText()], { type: 'text/csv' }), `mbkf-observers-${store.ran.mechanism}.csv`));
    draw();
    return {
      destroy: () => {
        charts.destroy();
        tune.destroy();
      },
    };
  },
};
