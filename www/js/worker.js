// A Web Worker holding one instance of the mbkf WebAssembly module. All
// computation of the page happens in workers like this one, so the page
// never freezes. Protocol: the page posts {id, op, ...}; the worker answers
// {id, ok, value} or {id, ok: false, error: {message, problems, fatal, kind}},
// and {id, progress: [fraction, stage]} while a run goes on.
import init, * as mbkf from '../pkg/mbkf.js';
import { historyCsv, summaryCsv, resultJson } from './export.js';

const ready = init();
const PROGRESS_INTERVAL_MS = 50;
// The tunings going on, by request id: their AbortControllers.
const tunings = new Map();

const ops = {
  meta() {
    return {
      defaultScenario: mbkf.defaultScenario(),
      presets: mbkf.presets(),
      sweepGrid: mbkf.sweepGrid(),
      version: mbkf.version(),
      paperScenarios: mbkf.paperScenarios(),
      paperReference: mbkf.paperReference(),
    };
  },
  /** The sensors of a scenario on its mechanism (a named set expanded by the core). */
  sensorSpecs({ scenario }) {
    return mbkf.sensorSpecs(scenario);
  },
  /** Cost ratios of method summaries (runs split over workers). */
  costRatios({ methods }) {
    return mbkf.costRatios(methods);
  },
  /** The paper's scenarios with every seed and rule (the core's seededScenarios). */
  seededScenarios({ base, seeds, rules }) {
    return mbkf.seededScenarios(base, seeds, rules);
  },
  /** The Paper view's tables of the runs so far (the core's paperTables). */
  paperTables({ runs, sweeps, seeded }) {
    return mbkf.paperTables(runs, sweeps, seeded);
  },
  /** A linkage description's problems, assembly and assembled points (the editor). */
  checkLinkage({ description }) {
    return mbkf.checkLinkage(description);
  },
  /** The sensor set's observability before a run, per DOF and method family (the core's observability). */
  observability({ scenario }) {
    return mbkf.observability(scenario);
  },
  validate({ scenario }) {
    return mbkf.validateScenario(scenario);
  },
  randomSeed() {
    return mbkf.randomSeed();
  },
  run({ scenario, openLoop = true }, progress) {
    return mbkf.runScenario(scenario, progress, { openLoop });
  },
  /** The observers on recorded readings (a CSV text; docs/READINGS.md). */
  observe({ scenario, csv }, progress) {
    return mbkf.observeReadings(scenario, csv, progress);
  },
  /** A run without its histories (the paper's study, cost measurements). */
  summary({ scenario }, progress) {
    const r = mbkf.runScenario(scenario, progress, { maxPoints: 2 });
    return { scenario: r.scenario, labels: r.labels, methods: r.methods };
  },
  /** AerrorEKF_SH over a grid of windows and the errorEKF, on one set of simulations. */
  sweep({ scenario, grid }, progress) {
    const r = mbkf.runSweep(scenario, progress, grid);
    delete r.markdown;
    return r;
  },
  /**
   * The core's tuning of the scenario's `methods` (tuneScenario, a Promise
   * that yields between runs, so messages are read meanwhile): an `abort`
   * message aborts its signal and it rejects with kind "cancelled".
   */
  async tune({ id, scenario, methods }, progress) {
    const controller = new AbortController();
    tunings.set(id, controller);
    try {
      return await mbkf.tuneScenario(scenario, { methods, onProgress: progress, signal: controller.signal });
    } finally {
      tunings.delete(id);
    }
  },
  /** Aborts every tuning of this worker (the signal of `tune`); how many there were. */
  abort() {
    for (const c of tunings.values()) c.abort();
    return tunings.size;
  },
  exportFile({ kind, result }) {
    if (kind === 'history-csv')
      return historyCsv(
        result,
        // With the smoothed columns of the methods that smoothed (the core names them, as `mbkf run --smooth --history`).
        mbkf.historyColumns({ labels: result.labels, methods: result.history.methods.map((m) => m.method), smooth: result.scenario.smooth === true }),
      );
    if (kind === 'summary-csv') return summaryCsv(result, mbkf.presets().levels);
    if (kind === 'json') return resultJson(result);
    throw new Error(`unknown export kind ${kind}`);
  },
};

self.onmessage = async ({ data }) => {
  const { id, op } = data;
  try {
    await ready;
    const fn = ops[op];
    if (!fn) throw new Error(`unknown operation ${op}`);
    let last = 0;
    const progress = (fraction, stage) => {
      const now = performance.now();
      if (now - last >= PROGRESS_INTERVAL_MS || fraction >= 1) {
        last = now;
        self.postMessage({ id, progress: [fraction, String(stage ?? '')] });
      }
      return true;
    };
    const value = await fn(data, progress);
    self.postMessage({ id, ok: true, value }, transferables(value));
  } catch (e) {
    self.postMessage({ id, ok: false, error: describe(e) });
  }
};

function describe(e) {
  const message = e instanceof Error ? e.message : typeof e === 'string' ? e : JSON.stringify(e);
  const problems = Array.isArray(e?.problems) ? e.problems.map((p) => ({ path: String(p.path ?? ''), message: String(p.message ?? '') })) : undefined;
  // A trap (Rust panic, out of memory) leaves the instance unusable.
  const fatal = e instanceof WebAssembly.RuntimeError || /unreachable|out of memory/i.test(message);
  // `kind` of the core's errors: "numerical" is one method's failure.
  const kind = typeof e?.kind === 'string' ? e.kind : undefined;
  return { message: message || 'unknown error', problems, fatal, kind };
}

/** The distinct ArrayBuffers of the typed arrays in `value` (moved, not copied, to the page). */
function transferables(value) {
  const seen = new Set();
  const walk = (v, depth) => {
    if (v == null || typeof v !== 'object' || depth > 12) return;
    if (ArrayBuffer.isView(v)) {
      if (v.buffer instanceof ArrayBuffer && v.byteLength === v.buffer.byteLength) seen.add(v.buffer);
      return;
    }
    for (const x of Array.isArray(v) ? v : Object.values(v)) walk(x, depth + 1);
  };
  walk(value, 0);
  return [...seen];
}
