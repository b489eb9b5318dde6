// Paper: one button runs the paper's whole study (both mechanisms, the four
// sensor sets, the three methods, and the window grids of Tables 4-5) and
// puts our values next to the paper's (ALGORITHMS.md section 10).
import { h, replace, download } from '../dom.js';
import { runPool, poolSize, CancelledError, WasmWorker } from '../api.js';
import { card, barChart, ChartSet, methodColor, settled } from '../plot.js';
import { paperCost } from '../meta.js';
import { clone } from '../scenario.js';
import { num, fixed, seconds } from '../format.js';
import { LEVELS } from './common.js';
import { sweepJobs, mergeSweeps } from './sweep.js';

const SHORT_SET = { encoder: 'encoder', 'gyro-crank': 'gyro crank', 'gyro-coupler': 'gyro coupler', accelerometers: 'accel.' };
const TINY_SET = { encoder: 'enc.', 'gyro-crank': 'gyro cr.', 'gyro-coupler': 'gyro cp.', accelerometers: 'acc.' };
/** A two-line category label: the sensor set, and the DOF when there are several. */
const category = (set, dof, many) =>
  many ? `${(TINY_SET[set] ?? set).replace(' ', '\n')}\n${dof.replace(/-crank$/, '')}` : (SHORT_SET[set] ?? set).replace(' ', '\n');

/**
 * Every job of the study ({op, args, weight, key}): the comparison's
 * scenarios (the API's paperScenarios()) and the window grids of the
 * paper's tables (paperReference()), split over the workers.
 */
export function paperJobs(meta, quick = false, seeded = null) {
  const d = clone(meta.defaults);
  const short = (s) => (quick ? { ...s, duration: 30, warmup: 5 } : s);
  // Over seeds (seeded: the core's seededScenarios of the shortened
  // scenarios): the first seed's first-rule runs also draw the charts.
  const first = (s) => s.seed === seeded.seeds[0] && s.filter.shapingRule === seeded.rules[0] && s.methods.length > 1;
  const accuracy = seeded
    ? seeded.scenarios.map((s) => ({
        key: { kind: first(s) ? 'accuracy' : 'seeded', seeded: true, mechanism: s.mechanism, sensors: s.sensors },
        op: 'summary',
        args: { scenario: s },
        weight: (s.mechanism === 'five-bar' ? 2 : 1) * s.methods.length,
      }))
    : meta.paperScenarios.map(clone).map((s) => ({
        key: { kind: 'accuracy', mechanism: s.mechanism, sensors: s.sensors },
        op: 'summary',
        args: { scenario: short(s) },
        weight: (s.mechanism === 'five-bar' ? 2 : 1) * 4,
      }));
  const jobs = accuracy;
  for (const s of meta.paperReference.sweeps) {
    const parts = sweepJobs(short({ ...clone(d), mechanism: s.mechanism, sensors: s.sensors, methods: ['errorEKF', 'AerrorEKF_SH'] }), {
      sh: s.shWindows,
      ml: s.mlWindows,
    });
    parts.forEach((p, part) => jobs.push({ ...p, key: { kind: 'sweep', table: s.table, part }, weight: p.weight * (s.mechanism === 'five-bar' ? 2 : 1) }));
  }
  return jobs;
}

export const paperView = {
  id: 'paper',
  title: 'Paper',
  needsResult: false,
  render(el, ctx) {
    // The view's own state (drawn once, kept for the page's life): the
    // study's length, its results and its CSV rows.
    const store = { quick: false, results: null, ranQuick: false, rows: null, cancel: null, seedsStudy: null };
    const charts = new ChartSet();
    const ref = ctx.meta.paperReference;
    // The mechanisms of the comparison, in the API's order.
    const MECHS = [...new Set(ctx.meta.paperScenarios.map((s) => s.mechanism))];
    let jobs = paperJobs(ctx.meta, store.quick);
    const length = h(
      'select',
      { id: 'paper-length', 'aria-label': 'Length of each run' },
      h('option', { value: 'paper', text: '180 s runs (as the paper)', props: { selected: !store.quick } }),
      h('option', { value: 'quick', text: '30 s runs (a quick look)', props: { selected: !!store.quick } }),
    );
    // Over seeds (mbkf paper --seeds N --shaping-rule ...): 1 seed with the
    // paper's rule is the single study.
    const seedsInput = h('input', {
      id: 'paper-seeds',
      type: 'number',
      min: '1',
      max: '50',
      step: '1',
      value: '1',
      'aria-label': 'Noise seeds',
      title: 'Noise seeds: runs with seeds 1..N, figures as mean ± std',
    });
    const rulesSelect = h(
      'select',
      { id: 'paper-rules', 'aria-label': 'Shaping rules of AerrorEKF_SH' },
      h('option', { value: 'paper', text: 'paper rule' }),
      h('option', { value: 'robust', text: 'robust rule' }),
      h('option', { value: 'paper,robust', text: 'both rules' }),
    );
    const seedOptions = () => {
      const n = Math.max(1, Math.min(50, Math.round(Number(seedsInput.value)) || 1));
      const rules = rulesSelect.value.split(',');
      return n === 1 && rules.length === 1 && rules[0] === 'paper' ? null : { seeds: Array.from({ length: n }, (_, i) => i + 1), rules };
    };
    const runBtn = h('button', { type: 'button', class: 'primary', text: 'Run the paper’s study' });
    const cancelBtn = h('button', { type: 'button', text: 'Cancel', props: { hidden: true } });
    const csvBtn = h('button', { type: 'button', class: 'small', text: 'Comparison CSV', props: { disabled: true } });
    const status = h('span', { class: 'status-text', role: 'status' });
    const bar = h('progress', { max: '1', props: { value: 0, hidden: true } });
    const out = h('div', { class: 'paper-out' });
    const intro = h('p', {});
    const setIntro = () =>
      (intro.textContent = `The paper’s Section 3 in one go: both mechanisms with the four sensor sets and the three methods (Figures 10, 15 and 16), and AerrorEKF_SH over the window grids of Tables 4 and 5 (${ref.sweeps.reduce((a, w) => a + w.shWindows.length * w.mlWindows.length, 0)} observers): ${jobs.length} jobs spread over ${poolSize()} workers (${store.quick ? 'under a minute' : 'a few minutes'}). Our numbers sit next to the paper’s.`);
    setIntro();
    length.addEventListener('change', () => {
      store.quick = length.value === 'quick';
      jobs = paperJobs(ctx.meta, store.quick);
      setIntro();
    });
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        intro,
        h(
          'div',
          { class: 'toolbar' },
          length,
          h('label', { text: 'Seeds ' }, seedsInput),
          rulesSelect,
          runBtn,
          cancelBtn,
          bar,
          status,
          h('span', { class: 'spacer' }),
          csvBtn,
        ),
      ),
      out,
    );

    const draw = () => {
      charts.clear();
      if (!store.results) {
        replace(out, h('p', { class: 'empty-view', text: 'Press “Run the paper’s study” to compute every figure and table of Section 3.' }));
        return;
      }
      const rows = [];
      const sections = [];
      if (store.ranQuick)
        sections.push(h('p', { class: 'notice warn', text: 'These are 30 s runs (statistics over 5–30 s): a quick look, not the paper’s 180 s set-up.' }));
      const acc = (mechanism, sensors) =>
        store.results.find((r) => r.key.kind === 'accuracy' && r.key.mechanism === mechanism && r.key.sensors === sensors)?.value;
      const sets = ctx.meta.sensorSets.map((s) => s.name);
      const pending = [];

      // Accuracy (Figures 10 and 15)
      for (const mechanism of MECHS) {
        const grid = h('div', { class: 'plot-grid two' });
        const first = sets.map((s) => acc(mechanism, s)).find(Boolean);
        const dofs = first?.labels.dofs ?? [];
        const cats = sets.flatMap((s) => dofs.map((d) => category(s, d, dofs.length > 1)));
        const methods = first?.methods.map((m) => m.method) ?? [];
        for (const level of LEVELS) {
          const title = `${mechanism}: ${level.label} RMSE`;
          const { card: c, body, setPng } = card(title, { subtitle: `${level.unit}, log scale` });
          grid.append(c);
          if (!first) continue;
          const values = methods.map((m) =>
            sets.flatMap((s) => dofs.map((_, i) => acc(mechanism, s)?.methods.find((x) => x.method === m)?.rmse[level.key]?.[i])),
          );
          pending.push(() =>
            charts.add(body, () => {
              const chart = barChart(body, {
                categories: cats,
                series: methods.map((m) => ({ label: m, color: methodColor(m) })),
                values,
                yLabel: `RMSE (${level.unit})`,
                height: 250,
                title,
                log: true,
              });
              setPng(() => chart.png(`mbkf-paper-${mechanism}-rmse-${level.key}`, title));
              return chart;
            }),
          );
        }
        sections.push(h('h3', { text: `Accuracy, ${mechanism} (paper Figure ${mechanism === 'four-bar' ? 10 : 15})` }), grid);
        const claims = [];
        let wins = 0,
          cases = 0;
        const ratios = [];
        for (const s of sets) {
          const r = acc(mechanism, s);
          if (!r) continue;
          const get = (m) => r.methods.find((x) => x.method === m);
          const [e, a, sh] = [get('errorEKF'), get('AerrorEKF'), get('AerrorEKF_SH')];
          for (const level of LEVELS)
            r.labels.dofs.forEach((dof, i) => {
              if (a && sh) {
                cases++;
                if (sh.rmse[level.key][i] < a.rmse[level.key][i]) wins++;
              }
              if (e && sh) ratios.push(sh.rmse[level.key][i] / e.rmse[level.key][i]);
              rows.push([
                'rmse',
                mechanism,
                s,
                `${level.key} ${dof} (${level.unit})`,
                ...['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'].map((m) => get(m)?.rmse[level.key][i]),
                '',
              ]);
            });
        }
        const enc = acc(mechanism, 'encoder');
        if (enc) {
          const worst = Math.max(...enc.methods.flatMap((m) => m.rmse.position));
          claims.push([
            `Position RMSE with the encoder is below the encoder’s own noise (${ref.encoderStd} rad)`,
            `largest: ${num(worst)} rad`,
            worst < ref.encoderStd,
          ]);
        }
        if (cases) claims.push(['AerrorEKF_SH beats AerrorEKF in most cases', `${wins} of ${cases} (sensor set × level × DOF)`, wins > cases / 2]);
        if (ratios.length) {
          const med = [...ratios].sort((x, y) => x - y)[Math.floor(ratios.length / 2)];
          claims.push([
            'AerrorEKF_SH reaches about the errorEKF’s (hand-tuned) accuracy',
            `median RMSE ratio AerrorEKF_SH / errorEKF: ${fixed(med, 2)}`,
            med < 1.5,
          ]);
        }
        if (claims.length) sections.push(claimsTable(claims));
      }

      if (store.seedsStudy) sections.push(...seedsSections(store.seedsStudy, MECHS, ref, rows));

      // Tables 4 and 5
      for (const sw of ref.sweeps) {
        const merged = mergeSweeps(store.results.filter((r) => r.key.kind === 'sweep' && r.key.table === sw.table).map((r) => r.value));
        const e = merged?.errorEkf ?? acc(sw.mechanism, sw.sensors)?.methods.find((m) => m.method === 'errorEKF');
        const fmt = (v) => (Number.isFinite(v) ? v.toFixed(sw.decimals) : '…');
        const tables = sw.errorEkfLag1.map((paperE, j) => {
          const body = sw.shWindows.map((sh, a) =>
            h(
              'tr',
              {},
              h('th', { scope: 'row', text: String(sh) }),
              sw.mlWindows.map((ml, b) => {
                const c = merged?.cell(sh, ml);
                const ours = c?.innovation.lag1Autocorrelation[j];
                const theirs = sw.lag1[j]?.[a]?.[b];
                if (c) rows.push([sw.table, sw.mechanism, sw.sensors, `sensor ${j + 1} SH ${sh} ML ${ml}`, '', '', ours, theirs]);
                return pair(fmt(ours), fmt(theirs));
              }),
              a === 0
                ? h(
                    'td',
                    { class: 'num ref-col', rowspan: sw.shWindows.length },
                    h('div', { class: 'ours', text: fmt(e?.innovation.lag1Autocorrelation[j]) }),
                    h('div', { class: 'theirs', text: `paper ${fmt(paperE)}` }),
                  )
                : null,
            ),
          );
          if (e) rows.push([sw.table, sw.mechanism, sw.sensors, `sensor ${j + 1} errorEKF`, e.innovation.lag1Autocorrelation[j], '', '', paperE]);
          const label = (acc(sw.mechanism, sw.sensors)?.labels.sensors ?? [])[j] ?? `sensor ${j + 1}`;
          return h(
            'table',
            { class: 'data paper-table', 'data-testid': `paper-${sw.table.replace(/\s+/g, '').toLowerCase()}` },
            h('caption', { text: sw.errorEkfLag1.length > 1 ? `(${'ab'[j]}) ${label}` : label }),
            h(
              'thead',
              {},
              h(
                'tr',
                {},
                h('th', { rowspan: 2, text: 'SH ↓' }),
                h('th', { colspan: sw.mlWindows.length, class: 'center', text: 'AerrorEKF_SH, ML →' }),
                h('th', { rowspan: 2, text: 'errorEKF' }),
              ),
              h(
                'tr',
                {},
                sw.mlWindows.map((ml) => h('th', { text: String(ml) })),
              ),
            ),
            h('tbody', {}, body),
          );
        });
        sections.push(
          h('h3', { text: `Lag-1 autocorrelation of the innovation, ${sw.mechanism} with ${sw.sensors} (paper ${sw.table})` }),
          h('p', { class: 'note', text: 'Ours in bold, the paper’s below, with the paper’s decimals.' }),
          h('div', { class: 'paper-tables' }, tables),
        );
      }

      // Cost (Figure 16)
      {
        const lines = MECHS.map((mechanism) => {
          const runs = sets.map((s) => acc(mechanism, s)).filter(Boolean);
          // Each run's ratios are the API's (one worker, the methods in sequence).
          const mean = (m) => {
            const xs = runs.map((r) => r.methods.find((x) => x.method === m)?.costRatio).filter(Number.isFinite);
            return xs.length ? xs.reduce((a, b) => a + b, 0) / xs.length : NaN;
          };
          return [mechanism, ['AerrorEKF', 'AerrorEKF_SH'].map(mean), ['AerrorEKF', 'AerrorEKF_SH'].map((m) => paperCost(ctx.meta, mechanism, m))];
        });
        for (const [mech, ours, theirs] of lines)
          rows.push(['cost', mech, 'mean of the four sets', 'ratio to errorEKF: AerrorEKF, AerrorEKF_SH', '', ours[0], ours[1], `${theirs[0]} / ${theirs[1]}`]);
        sections.push(
          h('h3', { text: 'Cost relative to errorEKF (paper Figure 16; ours: mean over the four sensor sets)' }),
          h(
            'table',
            { class: 'data paper-table', 'data-testid': 'paper-cost' },
            h('thead', {}, h('tr', {}, h('th', { text: '' }), h('th', { text: 'AerrorEKF' }), h('th', { text: 'AerrorEKF_SH' }))),
            h(
              'tbody',
              {},
              lines.map(([mech, ours, theirs]) =>
                h(
                  'tr',
                  {},
                  h('th', { scope: 'row', text: mech }),
                  [0, 1].map((j) => pair(Number.isFinite(ours[j]) ? `${fixed(ours[j], 2)}×` : '…', theirs[j] != null ? `${fixed(theirs[j], 2)}×` : '–')),
                ),
              ),
            ),
          ),
          h('p', {
            class: 'note',
            text: 'Ours: WebAssembly, each run on one worker (several runs at once share the cores). The paper’s: MATLAB, whose windows are recomputed every step; here they are kept with running sums.',
          }),
        );
      }
      replace(out, sections);
      for (const f of pending) f();
      store.rows = rows;
      csvBtn.disabled = false;
    };

    const setRunning = (on) => {
      runBtn.disabled = on;
      length.disabled = on;
      seedsInput.disabled = on;
      rulesSelect.disabled = on;
      cancelBtn.hidden = !on;
      bar.hidden = !on;
    };
    runBtn.addEventListener('click', async () => {
      setRunning(true);
      el.dataset.study = 'running';
      store.seedsStudy = null;
      const seeded = seedOptions();
      // The core splits the study into seeded scenarios and aggregates the
      // runs (src/study/seeds.rs); this worker only does those two calls.
      const aux = seeded ? new WasmWorker('mbkf-seeds') : null;
      if (seeded) {
        const short = (sc) => (store.quick ? { ...sc, duration: 30, warmup: 5 } : sc);
        try {
          const scenarios = await aux.call('seededScenarios', { base: ctx.meta.paperScenarios.map(clone).map(short), ...seeded });
          jobs = paperJobs(ctx.meta, store.quick, { scenarios, ...seeded });
        } catch (e) {
          aux.terminate();
          status.textContent = `Failed: ${e.message}`;
          setRunning(false);
          el.dataset.study = 'failed';
          return;
        }
      } else jobs = paperJobs(ctx.meta, store.quick);
      store.results = jobs.map((j) => ({ key: j.key }));
      store.ranQuick = !!store.quick;
      const t0 = performance.now();
      status.textContent = `Running ${jobs.length} jobs…`;
      let timer = 0;
      const pool = runPool(jobs, {
        onProgress: (f) => {
          bar.value = f;
          status.textContent = `Running ${jobs.length} jobs… ${Math.round(f * 100)}%`;
        },
        onCell: (i, value) => {
          store.results[i].value = value;
          if (!timer)
            timer = setTimeout(() => {
              timer = 0;
              draw();
            }, 600);
        },
      });
      store.cancel = () => pool.cancel();
      let end = 'done';
      try {
        await pool.done;
        if (seeded) {
          const runs = store.results.filter((r) => r.key.seeded).map((r) => r.value);
          store.seedsStudy = await aux.call('seedsStudy', { seeds: seeded.seeds, runs });
        }
        status.textContent = `Done: ${jobs.length} jobs in ${seconds((performance.now() - t0) / 1000)}.`;
      } catch (e) {
        end = e instanceof CancelledError ? 'cancelled' : 'failed';
        status.textContent = e instanceof CancelledError ? 'Cancelled; the runs that finished are shown.' : `Failed: ${e.message}`;
      } finally {
        aux?.terminate();
        clearTimeout(timer);
        setRunning(false);
        draw();
        // For tests and the eye: the study's end, once its charts are drawn.
        settled().then(() => (el.dataset.study = end));
      }
    });
    cancelBtn.addEventListener('click', () => store.cancel?.());
    csvBtn.addEventListener('click', () => {
      const head = ['section', 'mechanism', 'sensors', 'item', 'errorEKF', 'AerrorEKF', 'AerrorEKF_SH', 'paper'];
      const esc = (v) => (v == null ? '' : /[",\n]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : String(v));
      const text = `${[head, ...(store.rows ?? [])].map((r) => r.map(esc).join(',')).join('\n')}\n`;
      download(new Blob([text], { type: 'text/csv' }), 'mbkf-paper-comparison.csv');
    });
    draw();
    return { destroy: () => charts.destroy() };
  },
};

const pair = (ours, theirs) => h('td', { class: 'num' }, h('div', { class: 'ours', text: ours }), h('div', { class: 'theirs', text: `paper ${theirs}` }));

function claimsTable(claims, caption = 'The paper’s statements, checked on these runs') {
  return h(
    'table',
    { class: 'data claims' },
    h('caption', { text: caption }),
    h(
      'tbody',
      {},
      claims.map(([claim, detail, ok]) =>
        h(
          'tr',
          {},
          h('td', { class: ok ? 'ok' : 'bad', text: ok ? '✓' : '✗', title: ok ? 'holds' : 'does not hold' }),
          h('th', { scope: 'row', text: claim }),
          h('td', { text: detail }),
        ),
      ),
    ),
  );
}

const RULE_ROW = (r) => (r.shapingRule ? `${r.method} (${r.shapingRule})` : r.method);
const meanStd = (st) => `${num(st.mean)} ± ${num(st.std)}`;

/**
 * The study over seeds (the core's seedsStudy): per mechanism the RMSE as
 * mean ± std, and the paper's claims checked on the means for every rule.
 */
function seedsSections(study, mechs, ref, rows) {
  const out = [];
  const n = study.seeds.length;
  const rules = [...new Set(study.rows.map((r) => r.shapingRule).filter(Boolean))];
  for (const mechanism of mechs) {
    const mrows = study.rows.filter((r) => r.mechanism === mechanism);
    if (!mrows.length) continue;
    const dofs = mrows[0].dofs;
    const cols = LEVELS.flatMap((level) => dofs.map((dof, i) => ({ level, dof, i })));
    out.push(
      h('h3', { text: `${mechanism}: RMSE over ${n} seed${n > 1 ? 's' : ''} (mean ± std)` }),
      // Wide for the five-bar (two DOFs per level): scrolls on its own.
      h(
        'div',
        { class: 'paper-wide' },
        h(
          'table',
          { class: 'data paper-table', 'data-testid': `paper-seeds-${mechanism}` },
          h(
            'thead',
            {},
            h(
              'tr',
              {},
              h('th', { text: 'sensors' }),
              h('th', { text: 'method' }),
              cols.map((c) => h('th', { text: dofs.length > 1 ? `${c.level.label} ${c.dof} (${c.level.unit})` : `${c.level.label} (${c.level.unit})` })),
            ),
          ),
          h(
            'tbody',
            {},
            mrows.map((r) => {
              cols.forEach((c) =>
                rows.push([
                  'seeds',
                  mechanism,
                  r.sensors,
                  `${c.level.key} ${c.dof} (${c.level.unit}) mean ± std over ${n} seeds${r.shapingRule ? `, ${r.shapingRule} rule` : ''}`,
                  // In the method's column of the CSV.
                  ...['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'].map((m) => (m === r.method ? meanStd(r.rmse[c.level.key][c.i]) : '')),
                  '',
                ]),
              );
              return h(
                'tr',
                {},
                h('td', { text: r.sensors }),
                h('th', { scope: 'row', text: RULE_ROW(r) }),
                cols.map((c) => h('td', { class: 'num', 'data-mean': String(r.rmse[c.level.key][c.i].mean), text: meanStd(r.rmse[c.level.key][c.i]) })),
              );
            }),
          ),
        ),
      ),
    );
    const claims = [];
    const enc = mrows.filter((r) => r.sensors === 'encoder');
    if (enc.length) {
      const worst = Math.max(...enc.flatMap((r) => r.rmse.position.map((st) => st.mean)));
      claims.push([
        `Position RMSE with the encoder is below the encoder’s own noise (${ref.encoderStd} rad), mean over seeds`,
        `largest: ${num(worst)} rad`,
        worst < ref.encoderStd,
      ]);
    }
    for (const rule of rules) {
      const sh = mrows.filter((r) => r.method === 'AerrorEKF_SH' && r.shapingRule === rule);
      let wins = 0,
        cases = 0;
      const toE = [];
      for (const r of sh) {
        const a = r.ratios.find((x) => x.to === 'AerrorEKF');
        const e = r.ratios.find((x) => x.to === 'errorEKF');
        for (const level of LEVELS)
          dofs.forEach((_, i) => {
            if (a) {
              cases++;
              if (a.rmse[level.key][i].mean < 1) wins++;
            }
            if (e) toE.push(e.rmse[level.key][i].mean);
          });
      }
      if (cases)
        claims.push([`AerrorEKF_SH (${rule}) beats AerrorEKF in most cases`, `${wins} of ${cases} with a mean per-seed RMSE ratio below 1`, wins > cases / 2]);
      if (toE.length) {
        const med = [...toE].sort((x, y) => x - y)[Math.floor(toE.length / 2)];
        claims.push([
          `AerrorEKF_SH (${rule}) reaches about the errorEKF’s (hand-tuned) accuracy`,
          `median of the mean per-seed RMSE ratios to errorEKF: ${fixed(med, 2)}`,
          med < 1.5,
        ]);
      }
    }
    if (claims.length) out.push(claimsTable(claims, `The paper’s statements, checked on the means over ${n} seeds`));
  }
  return out;
}
