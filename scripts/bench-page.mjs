#!/usr/bin/env node
// How fast the page is in headless Chromium: a benchmark for
// docs/PERFORMANCE.md, not a test (nothing here asserts a time).
//
//   ./scripts/build-site.sh && node scripts/bench-page.mjs [--repeat 3] [--json] [--dir dist]
//
// Serves the built site (dist/, with scripts/serve.mjs), and in each repeat
// launches Debian's Chromium (playwright-core, headless, --no-sandbox, a
// fresh profile) and measures, in the page's own clock:
//  (a) the default run: from the click on Run to body[data-state="done"]
//      (www/js/runs.js sets it once the results are drawn), after the
//      page's automatic first run has finished;
//  (b) the Paper view's study as the page starts it (180 s runs, 1 seed,
//      the paper's rule, its default number of workers): from the click on
//      its button to #view-paper[data-study="done"] (www/js/views/paper.js
//      sets it once the tables and charts are drawn).
// Prints best and median of the repeats, and where the time went, from a
// wrapper around the page's Worker (each call's round trip, each worker's
// start to its first progress message, which includes fetching and
// instantiating the wasm). CHROMIUM overrides /usr/bin/chromium;
// CHROMIUM_ARGS adds switches (space-separated), e.g. CHROMIUM_ARGS=--js-flags=--no-wasm-dynamic-tiering
// to see what V8's baseline-then-optimized wasm tiers cost.
import { existsSync } from 'node:fs';
import { loadavg } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, serveInChild } from './browser-harness.mjs';

const ROOT = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const option = (name, fallback) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < argv.length ? argv[i + 1] : fallback;
};
const repeat = Number(option('repeat', '3'));
const dir = option('dir', join(ROOT, 'dist'));
const asJson = argv.includes('--json');
const EXTRA_ARGS = (process.env.CHROMIUM_ARGS ?? '').split(/\s+/).filter(Boolean);
const TIMEOUT_MS = 900_000;

if (!Number.isInteger(repeat) || repeat < 1) {
  console.error(`bench-page: --repeat ${option('repeat')} is not a whole number >= 1`);
  process.exit(2);
}
if (!existsSync(join(dir, 'pkg', 'mbkf_bg.wasm'))) {
  console.error(`bench-page: ${dir} has no pkg/mbkf_bg.wasm: build the site with ./scripts/build-site.sh`);
  process.exit(1);
}

// Runs in the page before its scripts: records every worker's creation,
// each call's send, first progress and answer, and its termination.
function recordWorkers() {
  const Native = window.Worker;
  const log = (window.__bench = { workers: [] });
  window.Worker = class extends Native {
    constructor(url, options) {
      super(url, options);
      const rec = { name: options?.name ?? '', created: performance.now(), terminated: null, calls: {} };
      log.workers.push(rec);
      const post = this.postMessage.bind(this);
      this.postMessage = (msg, transfer) => {
        if (msg?.id != null) {
          const sc = msg.scenario;
          const what = sc
            ? `${sc.mechanism} ${sc.sensors} ${sc.duration} s${msg.grid ? ` grid ${msg.grid.shWindows?.length}x${msg.grid.mlWindows?.length}` : ''}`
            : '';
          rec.calls[msg.id] = { op: msg.op, what, sent: performance.now(), progress: null, back: null };
        }
        return post(msg, transfer);
      };
      this.addEventListener('message', ({ data }) => {
        const c = rec.calls[data?.id];
        if (!c) return;
        if (data.progress) c.progress ??= performance.now();
        else {
          c.back = performance.now();
          // The wasm's own wall time of its observer loops (MethodSummary and SweepCell observerSeconds).
          const v = data.value ?? {};
          const timed = [...(v.methods ?? []), ...(v.cells ?? []), ...(v.errorEkf ? [v.errorEkf] : [])];
          c.observerMs = 1000 * timed.reduce((a, m) => a + (m.observerSeconds ?? 0), 0);
        }
      });
      const terminate = this.terminate.bind(this);
      this.terminate = () => {
        rec.terminated ??= performance.now();
        terminate();
      };
    }
  };
}

/** Opens `url` and waits until the page's automatic first run is drawn. */
async function openSettled(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  await page.addInitScript(recordWorkers);
  await page.goto(url);
  await page.waitForFunction(() => window.__mbkf?.runs.length >= 1 || ['failed', 'fatal'].includes(document.body.dataset.state), null, {
    timeout: TIMEOUT_MS,
    polling: 100,
  });
  if (!(await page.evaluate(() => window.__mbkf.runs.length))) throw new Error(`the page's first run failed: ${errors.join('; ')}`);
  return { page, errors };
}

/**
 * Clicks `button` and resolves when `target`'s `attr` becomes one of
 * `ends` (a MutationObserver in the page): {ms, end, t0} in the page's clock.
 */
const clickUntil = (page, button, target, attr, ends) =>
  page.evaluate(
    ([button, target, attr, ends]) =>
      new Promise((resolve) => {
        const el = document.querySelector(target);
        const name = `data-${attr}`;
        // A run ends with its record in window.__mbkf.runs (the page's state is already "done" before it).
        const runs = window.__mbkf.runs.length;
        let t0 = 0;
        const obs = new MutationObserver(() => {
          const v = el.getAttribute(name);
          if (!ends.includes(v) || (v === 'done' && target === 'body' && window.__mbkf.runs.length === runs)) return;
          obs.disconnect();
          resolve({ ms: performance.now() - t0, end: v, t0 });
        });
        obs.observe(el, { attributes: true, attributeFilter: [name] });
        t0 = performance.now();
        document.querySelector(button).click();
      }),
    [button, target, attr, ends],
  );

/** The calls answered by workers whose name starts with `prefix`, after `t0`. */
const callsOf = (workers, prefix, t0) =>
  workers
    .filter((w) => w.name.startsWith(prefix))
    .flatMap((w) => Object.values(w.calls).map((c) => ({ ...c, worker: w.name, created: w.created })))
    .filter((c) => c.sent >= t0 && c.back != null);

async function defaultRun(context, url) {
  const { page, errors } = await openSettled(context, url);
  const first = await page.evaluate(() => window.__mbkf.runs[0]);
  const click = await clickUntil(page, '#run', 'body', 'state', ['done', 'failed', 'fatal']);
  if (click.end !== 'done') throw new Error(`the default run ended ${click.end}: ${errors.join('; ')}`);
  const { record, workers } = await page.evaluate(() => ({ record: window.__mbkf.runs.at(-1), workers: window.__bench.workers }));
  const runs = callsOf(workers, 'mbkf-run-', click.t0).filter((c) => c.op === 'run');
  await page.close();
  return {
    ms: click.ms,
    firstRunMs: first.totalMs,
    workers: record.workers,
    computeMs: record.computeMs,
    drawMs: record.drawMs,
    // From the click to the page's run() starting its workers (the form's check).
    beforeWorkersMs: Math.min(...runs.map((c) => c.sent)) - click.t0,
    workerRunMs: runs.map((c) => c.back - c.sent),
    workerObserverMs: runs.map((c) => c.observerMs),
    scenario: record.scenario,
  };
}

async function paperStudy(context, url) {
  const { page, errors } = await openSettled(context, `${url}#view=paper`);
  const setup = await page.evaluate(() => ({
    length: document.querySelector('#paper-length').value,
    seeds: document.querySelector('#paper-seeds').value,
    rules: document.querySelector('#paper-rules').value,
    cores: navigator.hardwareConcurrency,
  }));
  if (setup.length !== 'paper' || setup.seeds !== '1' || setup.rules !== 'paper')
    throw new Error(`the Paper view does not start as the paper: ${JSON.stringify(setup)}`);
  const click = await clickUntil(page, '#view-paper button.primary', '#view-paper', 'study', ['done', 'failed', 'cancelled']);
  const status = await page.textContent('#view-paper .status-text');
  if (click.end !== 'done') throw new Error(`the study ended ${click.end}: ${status} ${errors.join('; ')}`);
  const workers = await page.evaluate(() => window.__bench.workers);
  const pool = workers.filter((w) => w.name.startsWith('mbkf-pool-') && w.created >= click.t0);
  const jobs = callsOf(pool, 'mbkf-pool-', click.t0);
  const tables = callsOf(workers, 'mbkf-tables', click.t0).filter((c) => c.op === 'paperTables');
  const lastJob = Math.max(...jobs.map((c) => c.back));
  const lastTables = tables.filter((c) => c.sent >= lastJob);
  await page.close();
  return {
    ms: click.ms,
    status,
    cores: setup.cores,
    workers: pool.length,
    jobs: jobs.length,
    // Each pool worker: from its creation to the first progress of its first job
    // (the worker's script, the wasm's fetch, compilation and instantiation).
    startupMs: pool.map((w) => {
      const first = Object.values(w.calls).sort((x, y) => x.sent - y.sent)[0];
      return (first?.progress ?? first?.back ?? Number.NaN) - w.created;
    }),
    // Each pool worker's time inside calls (sent to answered), and the span of the pool.
    busyMs: pool.map((w) => jobs.filter((c) => c.worker === w.name).reduce((a, c) => a + c.back - c.sent, 0)),
    observerMs: pool.map((w) => jobs.filter((c) => c.worker === w.name).reduce((a, c) => a + c.observerMs, 0)),
    poolMs: lastJob - click.t0,
    // The tables of the finished study (the core's paperTables) and their drawing.
    tablesMs: lastTables.length ? lastTables[0].back - lastTables[0].sent : Number.NaN,
    afterPoolMs: click.t0 + click.ms - lastJob,
    jobList: jobs.map((c) => ({ worker: c.worker, op: c.op, what: c.what, ms: c.back - c.sent, observerMs: c.observerMs })),
    interimTables: tables.length - lastTables.length,
  };
}

const sorted = (xs) => [...xs].sort((a, b) => a - b);
const median = (xs) => {
  const s = sorted(xs);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};
const stats = (xs) => ({ best: Math.min(...xs), median: median(xs), all: xs });

const server = await serveInChild(dir);
const load = { before: loadavg() };
const samples = { default: [], paper: [] };
let version = null;
try {
  for (let k = 0; k < repeat; k++) {
    const browser = await launchChromium({ args: EXTRA_ARGS });
    version = browser.version;
    try {
      // The 1-minute load average around each measurement (the machine is shared).
      const timed = async (measure) => {
        const before = loadavg()[0];
        const r = await measure();
        return { ...r, load: [before, loadavg()[0]] };
      };
      samples.default.push(await timed(() => defaultRun(browser.context, server.url)));
      samples.paper.push(await timed(() => paperStudy(browser.context, server.url)));
    } finally {
      await browser.close();
    }
    if (!asJson) console.error(`bench-page: repeat ${k + 1}/${repeat} done`);
  }
} finally {
  await server.stop();
}
load.after = loadavg();

const pick = (list, f) => stats(list.map(f));
const report = {
  chromium: version,
  chromiumArgs: EXTRA_ARGS,
  node: process.version,
  repeat,
  load,
  default: {
    clickToDrawnMs: pick(samples.default, (s) => s.ms),
    computeMs: pick(samples.default, (s) => s.computeMs),
    drawMs: pick(samples.default, (s) => s.drawMs),
    firstRunMs: pick(samples.default, (s) => s.firstRunMs),
    workers: samples.default[0].workers,
    scenario: samples.default[0].scenario,
    runs: samples.default,
  },
  paper: {
    clickToDrawnMs: pick(samples.paper, (s) => s.ms),
    poolMs: pick(samples.paper, (s) => s.poolMs),
    afterPoolMs: pick(samples.paper, (s) => s.afterPoolMs),
    workers: samples.paper[0].workers,
    cores: samples.paper[0].cores,
    jobs: samples.paper[0].jobs,
    runs: samples.paper,
  },
};

if (asJson) {
  console.log(JSON.stringify(report, null, 2));
} else {
  const s = (ms) => (ms / 1000).toFixed(2);
  const row = (what, st) => `| ${what} | ${s(st.best)} | ${s(st.median)} | ${st.all.map(s).join(', ')} |`;
  const list = (xs) => xs.map((x) => s(x)).join(' / ');
  const d = report.default;
  const p = report.paper;
  console.log(
    `Page timings in headless Chromium ${version}${EXTRA_ARGS.length ? ` (${EXTRA_ARGS.join(' ')})` : ''}, ${repeat} repeat(s), seconds (page clock):\n`,
  );
  console.log('| measurement | best | median | all |');
  console.log('| --- | ---: | ---: | --- |');
  console.log(row(`(a) default run, click on Run to drawn (${d.workers} workers)`, d.clickToDrawnMs));
  console.log(row('    of which computing (run() start to results received)', d.computeMs));
  console.log(row('    of which drawing', d.drawMs));
  console.log(row('    the automatic first run after loading (run() start to drawn)', d.firstRunMs));
  console.log(row(`(b) Paper study, 180 s runs, click to drawn (${p.jobs} jobs, ${p.workers} workers)`, p.clickToDrawnMs));
  console.log(row('    of which the worker pool (click to last job answered)', p.poolMs));
  console.log(row('    of which the final tables and drawing', p.afterPoolMs));
  console.log(`\nScenario (a): ${d.scenario}. navigator.hardwareConcurrency ${p.cores}.`);
  for (const [i, r] of d.runs.entries())
    console.log(
      `(a) repeat ${i + 1} (load ${r.load.map((x) => x.toFixed(2)).join(' to ')}): click to workers started ${s(r.beforeWorkersMs)} s; each run worker's call ${list(r.workerRunMs)} s, of which observer loops ${list(r.workerObserverMs)} s`,
    );
  for (const [i, r] of p.runs.entries())
    console.log(
      `(b) repeat ${i + 1} (load ${r.load.map((x) => x.toFixed(2)).join(' to ')}): pool workers' start-up (to first progress) ${list(r.startupMs)} s; busy ${list(r.busyMs)} s of ${s(r.poolMs)}, of which observer loops ${list(r.observerMs)} s; final paperTables ${s(r.tablesMs)} s (${r.interimTables} interim); page: "${r.status}"`,
    );
  const l = (a) => a.map((x) => x.toFixed(2)).join(' ');
  console.log(`\nLoad average (1, 5, 15 min): before ${l(load.before)}, after ${l(load.after)}.`);
}
