// Paper: one button runs the paper's whole study (both mechanisms, the four
// sensor sets, the three methods, and the window grids of Tables 4-5) and
// puts our values next to the paper's (docs/ALGORITHMS.md, "What the paper reports").
import { h, replace, download } from '../dom.js';
import { runPool, poolSize, CancelledError, WasmWorker } from '../api.js';
import { card, barChart, ChartSet, methodColor, settled } from '../plot.js';
import { clone } from '../scenario.js';
import { num, fixed, seconds } from '../format.js';
import { sweepJobs } from './sweep.js';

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

/** The Rules choices (the value of #paper-rules and of the URL's `rules`). */
const RULE_CHOICES = ['paper', 'robust', 'paper,robust'];
const MAX_SEEDS = 50;

/**
 * The Seeds and Rules of a link (`#seeds=N&rules=...`): the values to
 * use, and what could not be used, each with what is used instead.
 */
export function readStudyParams({ seeds, rules }) {
  const out = { seeds: 1, rules: 'paper', problems: [] };
  if (seeds != null) {
    if (/^\s*\d+\s*$/.test(seeds) && Number(seeds) >= 1 && Number(seeds) <= MAX_SEEDS) out.seeds = Number(seeds);
    else out.problems.push(`seeds=${seeds} is not a number of seeds (a whole number 1 to ${MAX_SEEDS}): using 1 seed`);
  }
  if (rules != null) {
    if (RULE_CHOICES.includes(rules)) out.rules = rules;
    else out.problems.push(`rules=${rules} is not one of ${RULE_CHOICES.join(', ')}: using the paper’s rule`);
  }
  return out;
}

export const paperView = {
  id: 'paper',
  title: 'Paper',
  needsResult: false,
  // Seeds and Rules, kept in the page's URL (a shared link reproduces the study).
  params: ['seeds', 'rules'],
  render(el, ctx) {
    // The view's own state (drawn once, kept for the page's life): the
    // study's length, its results and the core's tables of them.
    const store = { quick: false, results: null, ranQuick: false, tables: null, cancel: null };
    const charts = new ChartSet();
    const ref = ctx.meta.paperReference;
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
      max: String(MAX_SEEDS),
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
    const seedCount = () => Math.max(1, Math.min(MAX_SEEDS, Math.round(Number(seedsInput.value)) || 1));
    // The link's settings; what cannot be used is said, the rest of the link is kept.
    const linked = readStudyParams(ctx.params());
    seedsInput.value = String(linked.seeds);
    rulesSelect.value = linked.rules;
    if (linked.problems.length)
      ctx.notice(`This link’s Paper settings could not all be used: ${linked.problems.join('; ')}. The rest of the link was used.`, 'warn');
    const keepInUrl = () =>
      ctx.setParams({ seeds: seedCount() === 1 ? null : String(seedCount()), rules: rulesSelect.value === 'paper' ? null : rulesSelect.value });
    keepInUrl();
    seedsInput.addEventListener('change', keepInUrl);
    rulesSelect.addEventListener('change', keepInUrl);
    const seedOptions = () => {
      const n = seedCount();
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

    // The tables come from the core (paperTables, src/study/tables/): the
    // view hands over the finished runs and renders what comes back.
    const tablesInput = (seeded) => ({
      runs: store.results.filter((r) => r.key.kind === 'accuracy' && r.value).map((r) => r.value),
      sweeps: store.results.filter((r) => r.key.kind === 'sweep' && r.value).map((r) => r.value),
      seeded: seeded ? { seeds: seeded.seeds, runs: store.results.filter((r) => r.key.seeded).map((r) => r.value) } : null,
    });
    let asked = 0;
    /** Asks `worker` for the tables of the results so far; the last answer asked for wins. */
    const refresh = async (worker, seeded = null) => {
      const mine = ++asked;
      const tables = await worker.call('paperTables', tablesInput(seeded));
      if (mine === asked) {
        store.tables = tables;
        draw();
      }
    };

    const draw = () => {
      charts.clear();
      if (!store.tables) {
        replace(out, h('p', { class: 'empty-view', text: 'Press “Run the paper’s study” to compute every figure and table of Section 3.' }));
        return;
      }
      const sections = [];
      if (store.ranQuick)
        sections.push(h('p', { class: 'notice warn', text: 'These are 30 s runs (statistics over 5–30 s): a quick look, not the paper’s 180 s set-up.' }));
      const pending = [];
      // Accuracy (Figures 10 and 15)
      for (const sec of store.tables.accuracy) {
        const grid = h('div', { class: 'plot-grid two' });
        const many = sec.dofs.length > 1;
        const cats = sec.categories.map((c) => category(c.sensors, c.dof, many));
        for (const chart of sec.charts) {
          const title = `${sec.mechanism}: ${chart.label} RMSE`;
          const { card: c, body, setPng } = card(title, { subtitle: `${chart.unit}, log scale` });
          grid.append(c);
          if (!sec.methods.length) continue;
          pending.push(() =>
            charts.add(body, () => {
              const bars = barChart(body, {
                categories: cats,
                series: sec.methods.map((m) => ({ label: m, color: methodColor(m) })),
                values: chart.values,
                yLabel: `RMSE (${chart.unit})`,
                height: 250,
                title,
                log: true,
              });
              setPng((kind) => bars.save(kind, `mbkf-paper-${sec.mechanism}-rmse-${chart.level}`, title));
              return bars;
            }),
          );
        }
        sections.push(h('h2', { text: sec.title }), grid);
        if (sec.claims.claims.length) sections.push(claimsTable(sec.claims));
      }
      // Over seeds, Tables 4 and 5, the cost (Figure 16)
      for (const g of store.tables.groups) {
        sections.push(h('h2', { text: g.title }));
        if (g.note) sections.push(h('p', { class: 'note', text: g.note }));
        // Wide tables (the five-bar over seeds: two DOFs per level) scroll on their own.
        sections.push(g.wide ? g.tables.map((t) => h('div', { class: 'paper-wide' }, tableOf(t))) : h('div', { class: 'paper-tables' }, g.tables.map(tableOf)));
        if (g.claims) sections.push(claimsTable(g.claims));
      }
      replace(out, sections);
      for (const f of pending) f();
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
      const seeded = seedOptions();
      // The core splits the study into seeded scenarios (src/study/seeds.rs)
      // and makes the tables of the runs (src/study/tables/); this worker
      // only does those calls.
      const aux = new WasmWorker('mbkf-tables');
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
              // A draw of the runs so far (a later one replaces it).
              refresh(aux).catch(() => {});
            }, 600);
        },
      });
      store.cancel = () => pool.cancel();
      let end = 'done';
      try {
        await pool.done;
        clearTimeout(timer);
        // With the statistics over seeds (the core's SeedsStudy) once every run is in.
        await refresh(aux, seeded);
        status.textContent = `Done: ${jobs.length} jobs in ${seconds((performance.now() - t0) / 1000)}.`;
      } catch (e) {
        end = e instanceof CancelledError ? 'cancelled' : 'failed';
        status.textContent = e instanceof CancelledError ? 'Cancelled; the runs that finished are shown.' : `Failed: ${e.message}`;
        clearTimeout(timer);
        // The runs that finished, without the statistics over seeds.
        await refresh(aux).catch((err) => {
          status.textContent = `Failed: ${err.message}`;
        });
      } finally {
        aux.terminate();
        setRunning(false);
        // For tests and the eye: the study's end, once its charts are drawn.
        settled().then(() => (el.dataset.study = end));
      }
    });
    cancelBtn.addEventListener('click', () => store.cancel?.());
    csvBtn.addEventListener('click', () => {
      // The core's rows; a figure over seeds is written as the tables show it.
      const cell = (v) => (v != null && typeof v === 'object' ? `${num(v.mean)} ± ${num(v.std)}` : v);
      const esc = (v) => (v == null ? '' : /[",\n]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : String(v));
      const t = store.tables;
      const text = `${[t.csvHeader, ...t.csv].map((r) => r.map((v) => esc(cell(v))).join(',')).join('\n')}\n`;
      download(new Blob([text], { type: 'text/csv' }), 'mbkf-paper-comparison.csv');
    });
    draw();
    return { destroy: () => charts.destroy() };
  },
};

/** A number in a table's or claim's format (src/study/report.rs `NumberFormat`). */
function formatter(f) {
  if (f.kind === 'sig3') return (v) => num(v);
  if (f.kind === 'fixed') return (v) => (Number.isFinite(v) ? `${fixed(v, f.decimals)}${f.suffix}` : '…');
  // The paper's own decimals, as it prints them.
  return (v) => (Number.isFinite(v) ? v.toFixed(f.decimals) : '…');
}

/** One of the core's tables (rows of header, text, value and ours/paper cells). */
function tableOf(t) {
  const fmt = formatter(t.format);
  const cell = (c) => {
    if (c.kind === 'head') return h('th', { scope: 'row', text: c.text });
    if (c.kind === 'text') return h('td', { text: c.text });
    if (c.kind === 'value')
      return c.std == null
        ? h('td', { class: 'num', text: fmt(c.value) })
        : h('td', { class: 'num', 'data-mean': String(c.value), text: `${fmt(c.value)} ± ${fmt(c.std)}` });
    // ours over the paper's
    return h(
      'td',
      { class: c.rowspan > 1 ? 'num ref-col' : 'num', rowspan: c.rowspan > 1 ? c.rowspan : null },
      h('div', { class: 'ours', text: fmt(c.value) }),
      h('div', { class: 'theirs', text: `paper ${c.paper == null ? '–' : fmt(c.paper)}` }),
    );
  };
  return h(
    'table',
    { class: 'data paper-table', 'data-testid': t.id },
    t.caption ? h('caption', { text: t.caption }) : null,
    h(
      'thead',
      {},
      t.header.map((row) =>
        h(
          'tr',
          {},
          row.map((c) =>
            // An empty corner is no header (a header names its column).
            h(c.text ? 'th' : 'td', {
              text: c.text,
              colspan: c.colspan > 1 ? c.colspan : null,
              rowspan: c.rowspan > 1 ? c.rowspan : null,
              class: c.colspan > 1 ? 'center' : null,
            }),
          ),
        ),
      ),
    ),
    h(
      'tbody',
      {},
      t.rows.map((row) => h('tr', {}, row.map(cell))),
    ),
  );
}

/** The paper's statements with the core's verdicts. */
function claimsTable({ caption, claims }) {
  const detail = (pieces) => pieces.map((p) => (p.text != null ? p.text : formatter(p.format)(p.value))).join('');
  return h(
    'table',
    { class: 'data claims' },
    h('caption', { text: caption }),
    h(
      'tbody',
      {},
      claims.map((c) =>
        h(
          'tr',
          {},
          h('td', { class: c.holds ? 'ok' : 'bad', text: c.holds ? '✓' : '✗', title: c.holds ? 'holds' : 'does not hold' }),
          h('th', { scope: 'row', text: c.statement }),
          h('td', { text: detail(c.detail) }),
        ),
      ),
    ),
  );
}
