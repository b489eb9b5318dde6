// Paper: one button runs the paper's whole study (both mechanisms, the four
// sensor sets, the three methods, and the window grids of Tables 4-5) and
// puts our values next to the paper's (ALGORITHMS.md section 10).
import { h, replace, download } from '../dom.js';
import { runPool, poolSize, CancelledError } from '../api.js';
import { card, barChart, methodColor } from '../plot.js';
import { paperRef } from '../paperref.js';
import { clone } from '../scenario.js';
import { num, fixed, seconds } from '../format.js';
import { LEVELS } from './common.js';
import { sweepJobs, sweepWindows } from './sweep.js';

const MECHS = ['four-bar', 'five-bar'];
const ENCODER_STD = 1.745e-2;

/** Every run of the study, each with a key saying where its numbers go. */
export function paperJobs(meta, quick = false) {
  const d = clone(meta.defaults);
  if (quick) Object.assign(d, { duration: 30, warmup: 5 });
  const sets = meta.sensorSets.map((s) => s.name);
  const jobs = [];
  for (const mechanism of MECHS) for (const sensors of sets) jobs.push({ key: { kind: 'accuracy', mechanism, sensors }, scenario: { ...clone(d), mechanism, sensors } });
  const windows = sweepWindows(meta);
  for (const [table, mechanism, sensors] of [['table4', 'four-bar', 'encoder'], ['table5', 'five-bar', 'gyro-crank']]) {
    const { cells } = sweepJobs({ ...clone(d), mechanism, sensors }, windows);
    for (const c of cells) jobs.push({ key: { kind: table, sh: c.sh, ml: c.ml }, scenario: c.scenario });
  }
  return jobs;
}

export const paperView = {
  id: 'paper',
  title: 'Paper',
  needsResult: false,
  render(el, ctx) {
    const store = (ctx.store.paper ??= {});
    let jobs = paperJobs(ctx.meta, store.quick);
    const length = h('select', { id: 'paper-length', 'aria-label': 'Length of each run' },
      h('option', { value: 'paper', text: '180 s runs (as the paper)', props: { selected: !store.quick } }),
      h('option', { value: 'quick', text: '30 s runs (a quick look)', props: { selected: !!store.quick } }));
    length.addEventListener('change', () => { store.quick = length.value === 'quick'; jobs = paperJobs(ctx.meta, store.quick); });
    const runBtn = h('button', { type: 'button', class: 'primary', text: 'Run the paper’s study' });
    const cancelBtn = h('button', { type: 'button', text: 'Cancel', props: { hidden: true } });
    const csvBtn = h('button', { type: 'button', class: 'small', text: 'Comparison CSV', props: { disabled: true } });
    const status = h('span', { class: 'status-text', role: 'status' });
    const bar = h('progress', { max: '1', props: { value: 0, hidden: true } });
    const out = h('div', { class: 'paper-out' });
    replace(el,
      h('div', { class: 'view-intro' },
        h('p', { text: `The paper’s Section 3 in one go: both mechanisms with the four sensor sets and the three methods (Figures 10, 15, 16), and AerrorEKF_SH over the window grid for Tables 4 and 5: ${jobs.length} runs, spread over ${poolSize()} workers (a few minutes). Our numbers sit next to the paper’s.` }),
        h('div', { class: 'toolbar' }, length, runBtn, cancelBtn, bar, status, h('span', { class: 'spacer' }), csvBtn)),
      out);

    const draw = () => {
      if (!store.results) {
        replace(out, h('p', { class: 'empty-view', text: 'Press “Run the paper’s study” to compute every figure and table of Section 3.' }));
        return;
      }
      const sections = [];
      if (store.ranQuick) sections.push(h('p', { class: 'notice warn', text: 'These are 30 s runs (statistics over 5–30 s): a quick look, not the paper’s 180 s set-up.' }));
      const ref = paperRef(ctx.meta.paperReference);
      const acc = (mechanism, sensors) => store.results.find((r) => r.key.kind === 'accuracy' && r.key.mechanism === mechanism && r.key.sensors === sensors)?.value;
      const sets = ctx.meta.sensorSets.map((s) => s.name);
      const rows = [];
      // Accuracy (Figures 10 and 15)
      for (const mechanism of MECHS) {
        const grid = h('div', { class: 'plot-grid four' });
        const first = sets.map((s) => acc(mechanism, s)).find(Boolean);
        const dofs = first?.labels.dofs ?? [];
        const cats = sets.flatMap((s) => dofs.map((d) => (dofs.length > 1 ? `${s} · ${d.replace(/-crank$/, '')}` : s)));
        const methods = first?.methods.map((m) => m.method) ?? [];
        for (const level of LEVELS) {
          const title = `${mechanism}: ${level.label} RMSE`;
          const { card: c, body, setPng } = card(title, { subtitle: level.unit });
          grid.append(c);
          if (!first) continue;
          const values = methods.map((m) => sets.flatMap((s) => dofs.map((_, i) => acc(mechanism, s)?.methods.find((x) => x.method === m)?.rmse[level.key]?.[i])));
          queueMicrotask(() => {
            const chart = barChart(body, { categories: cats, series: methods.map((m) => ({ label: m, color: methodColor(m) })), values, yLabel: `RMSE (${level.unit})`, height: 230, title, log: true });
            setPng(() => chart.png(`mbkf-paper-${mechanism}-rmse-${level.key}`, title));
            (store.charts ??= []).push(chart);
          });
        }
        sections.push(h('h3', { text: `Accuracy, ${mechanism} (paper Figure ${mechanism === 'four-bar' ? 10 : 15})` }), grid);
        // Qualitative claims of the paper, checked.
        const claims = [];
        let wins = 0, cases = 0;
        const ratios = [];
        for (const s of sets) {
          const r = acc(mechanism, s);
          if (!r) continue;
          const get = (m) => r.methods.find((x) => x.method === m);
          const [e, a, sh] = [get('errorEKF'), get('AerrorEKF'), get('AerrorEKF_SH')];
          for (const level of LEVELS) r.labels.dofs.forEach((_, i) => {
            if (a && sh) { cases++; if (sh.rmse[level.key][i] < a.rmse[level.key][i]) wins++; }
            if (e && sh) ratios.push(sh.rmse[level.key][i] / e.rmse[level.key][i]);
            if (e) rows.push(['accuracy', mechanism, s, `${level.key} ${r.labels.dofs[i]}`, ...['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'].map((m) => get(m)?.rmse[level.key][i]), '']);
          });
        }
        const enc = acc(mechanism, 'encoder');
        if (enc) {
          const worst = Math.max(...enc.methods.flatMap((m) => m.rmse.position));
          claims.push([`Position RMSE with the encoder is below the encoder’s own noise (${ENCODER_STD} rad)`, `largest: ${num(worst)} rad`, worst < ENCODER_STD]);
        }
        if (cases) claims.push(['AerrorEKF_SH beats AerrorEKF in most cases', `${wins} of ${cases} (sensor set × level × DOF)`, wins > cases / 2]);
        if (ratios.length) {
          const med = ratios.sort((x, y) => x - y)[Math.floor(ratios.length / 2)];
          claims.push(['AerrorEKF_SH reaches about the errorEKF’s (hand-tuned) accuracy', `median RMSE ratio ${fixed(med, 2)}`, med < 1.5]);
        }
        sections.push(claimsTable(claims));
      }
      // Table 4
      const cells = (kind) => store.results.filter((r) => r.key.kind === kind && r.value);
      const windows = sweepWindows(ctx.meta);
      const t4 = cells('table4');
      const e4 = acc('four-bar', 'encoder')?.methods.find((m) => m.method === 'errorEKF');
      const lag = (r, j = 0) => r.value.methods[0].innovation.lag1Autocorrelation[j];
      {
        const p = ref.table4;
        const body = windows.ml.map((ml) => h('tr', {}, h('th', { scope: 'row', text: `ML ${ml}` }), windows.sh.map((sh) => {
          const c = t4.find((r) => r.key.sh === sh && r.key.ml === ml);
          const paperV = p.shByMl?.[ml];
          const pv = Array.isArray(paperV) ? (paperV[0] === paperV[1] ? num(paperV[0]) : `${num(paperV[0])}–${num(paperV[1])}`) : paperV != null ? num(paperV) : '–';
          if (c) rows.push(['table4', 'four-bar', 'encoder', `SH ${sh} ML ${ml}`, '', '', lag(c), pv]);
          return h('td', { class: 'num' }, h('div', { class: 'ours', text: c ? num(lag(c), 3) : '…' }), h('div', { class: 'theirs', text: `paper ${pv}` }));
        })));
        if (e4) rows.push(['table4', 'four-bar', 'encoder', 'errorEKF', e4.innovation.lag1Autocorrelation[0], '', '', p.errorEKF]);
        sections.push(h('h3', { text: 'Lag-1 autocorrelation, four-bar with an encoder (paper Table 4)' }),
          h('table', { class: 'data paper-table', 'data-testid': 'paper-table4' },
            h('caption', { text: 'AerrorEKF_SH; ours above, the paper’s below' }),
            h('thead', {}, h('tr', {}, h('th', { text: '' }), windows.sh.map((sh) => h('th', { text: `SH ${sh}` })))),
            h('tbody', {}, body,
              h('tr', { class: 'ref-row' }, h('th', { scope: 'row', text: 'errorEKF' }), h('td', { colspan: windows.sh.length, class: 'num' }, h('span', { class: 'ours', text: e4 ? num(e4.innovation.lag1Autocorrelation[0], 3) : '…' }), h('span', { class: 'theirs', text: `  paper ${num(p.errorEKF)}` }))))));
      }
      // Table 5
      {
        const p = ref.table5;
        const t5 = cells('table5');
        const e5 = acc('five-bar', 'gyro-crank')?.methods.find((m) => m.method === 'errorEKF');
        const find = (sh, ml) => t5.find((r) => r.key.sh === sh && r.key.ml === ml);
        const lines = [
          ['errorEKF', e5 ? [0, 1].map((j) => e5.innovation.lag1Autocorrelation[j]) : null, p.errorEKF],
          ['AerrorEKF_SH, SH 500 ML 500', find(500, 500) ? [0, 1].map((j) => lag(find(500, 500), j)) : null, p.sh500ml500],
          ['AerrorEKF_SH, SH 50 ML 50', find(50, 50) ? [0, 1].map((j) => lag(find(50, 50), j)) : null, p.sh50ml50],
        ];
        for (const [name, ours, theirs] of lines) rows.push(['table5', 'five-bar', 'gyro-crank', name, ours?.[0], ours?.[1], '', `${theirs?.[0]} / ${theirs?.[1]}`]);
        sections.push(h('h3', { text: 'Lag-1 autocorrelation, five-bar with gyroscopes on the cranks (paper Table 5)' }),
          h('table', { class: 'data paper-table', 'data-testid': 'paper-table5' },
            h('thead', {}, h('tr', {}, h('th', { text: '' }), h('th', { text: 'sensor 1 (ours)' }), h('th', { text: 'sensor 1 (paper)' }), h('th', { text: 'sensor 2 (ours)' }), h('th', { text: 'sensor 2 (paper)' }))),
            h('tbody', {}, lines.map(([name, ours, theirs]) => h('tr', {}, h('th', { scope: 'row', text: name }),
              [0, 1].flatMap((j) => [h('td', { class: 'num ours', text: ours ? num(ours[j], 3) : '…' }), h('td', { class: 'num theirs', text: theirs ? num(theirs[j], 3) : '–' })]))))));
      }
      // Cost (Figure 16)
      {
        const lines = MECHS.map((mechanism) => {
          const runs = sets.map((s) => acc(mechanism, s)).filter(Boolean);
          const mean = (m) => {
            const xs = runs.map((r) => r.methods.find((x) => x.method === m)?.costRatio).filter(Number.isFinite);
            return xs.length ? xs.reduce((a, b) => a + b, 0) / xs.length : NaN;
          };
          return [mechanism, ['AerrorEKF', 'AerrorEKF_SH'].map(mean), ['AerrorEKF', 'AerrorEKF_SH'].map((m) => ref.costRatios?.[mechanism]?.[m])];
        });
        for (const [mech, ours, theirs] of lines) rows.push(['cost', mech, 'all sets', 'ratio to errorEKF (AerrorEKF, AerrorEKF_SH)', '', ours[0], ours[1], `${theirs[0]} / ${theirs[1]}`]);
        sections.push(h('h3', { text: 'Cost relative to errorEKF (paper Figure 16; ours: mean over the four sensor sets)' }),
          h('table', { class: 'data paper-table', 'data-testid': 'paper-cost' },
            h('thead', {}, h('tr', {}, ['', 'AerrorEKF (ours)', 'AerrorEKF (paper)', 'AerrorEKF_SH (ours)', 'AerrorEKF_SH (paper)'].map((t) => h('th', { text: t })))),
            h('tbody', {}, lines.map(([mech, ours, theirs]) => h('tr', {}, h('th', { scope: 'row', text: mech }),
              [0, 1].flatMap((j) => [h('td', { class: 'num ours', text: Number.isFinite(ours[j]) ? `${fixed(ours[j], 2)}×` : '…' }), h('td', { class: 'num theirs', text: theirs[j] != null ? `${fixed(theirs[j], 2)}×` : '–' })]))))),
          h('p', { class: 'note', text: 'The paper’s MATLAB windows are recomputed every step; here they are kept with running sums, so the adaptive methods cost little more than the errorEKF.' }));
      }
      for (const c of store.charts ?? []) c.destroy();
      store.charts = [];
      replace(out, sections);
      store.rows = rows;
      csvBtn.disabled = false;
    };

    const setRunning = (on) => { runBtn.disabled = on; cancelBtn.hidden = !on; bar.hidden = !on; };
    runBtn.addEventListener('click', async () => {
      setRunning(true);
      store.results = jobs.map((j) => ({ key: j.key }));
      store.ranQuick = !!store.quick;
      const t0 = performance.now();
      status.textContent = `Running ${jobs.length} runs…`;
      let pending = 0;
      const pool = runPool(jobs.map((j) => j.scenario), {
        onProgress: (f) => { bar.value = f; status.textContent = `Running ${jobs.length} runs… ${Math.round(f * 100)}%`; },
        onCell: (i, value) => {
          store.results[i].value = value;
          if (!pending) pending = setTimeout(() => { pending = 0; draw(); }, 400);
        },
      });
      store.cancel = () => pool.cancel();
      try {
        await pool.done;
        status.textContent = `Done: ${jobs.length} runs in ${seconds((performance.now() - t0) / 1000)}.`;
      } catch (e) {
        status.textContent = e instanceof CancelledError ? 'Cancelled; the runs that finished are shown.' : `Failed: ${e.message}`;
      } finally {
        clearTimeout(pending);
        setRunning(false);
        draw();
      }
    });
    cancelBtn.addEventListener('click', () => store.cancel?.());
    csvBtn.addEventListener('click', () => {
      const head = ['section', 'mechanism', 'sensors', 'item', 'errorEKF / ours 1', 'AerrorEKF / ours 2', 'AerrorEKF_SH / ours', 'paper'];
      const esc = (v) => (v == null ? '' : /[",\n]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : String(v));
      const text = [head, ...(store.rows ?? [])].map((r) => r.map(esc).join(',')).join('\n') + '\n';
      download(new Blob([text], { type: 'text/csv' }), 'mbkf-paper-comparison.csv');
    });
    draw();
    return {};
  },
};

function claimsTable(claims) {
  if (!claims.length) return null;
  return h('table', { class: 'data claims' },
    h('caption', { text: 'The paper’s statements, checked on our runs' }),
    h('tbody', {}, claims.map(([claim, detail, ok]) => h('tr', {},
      h('td', { class: ok ? 'ok' : 'bad', text: ok ? '✓' : '✗', 'aria-label': ok ? 'holds' : 'does not hold' }),
      h('th', { scope: 'row', text: claim }),
      h('td', { text: detail })))));
}
