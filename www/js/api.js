// The page's side of the workers: requests as promises, progress
// callbacks, cancellation (a synchronous wasm run cannot read messages, so
// cancelling ends the worker and starts a fresh one) and a pool that spreads
// independent runs (window-study cells, the paper's scenarios) over cores.

import { isObject, withMethods } from './scenario.js';

const WORKER_URL = new URL('./worker.js', import.meta.url);

export class CancelledError extends Error {
  constructor() {
    super('cancelled');
    this.name = 'CancelledError';
  }
}

/** An error from the wasm API, with its field problems when the input was invalid. */
export class ApiError extends Error {
  constructor({ message, problems, fatal, kind }) {
    super(message);
    this.name = 'ApiError';
    this.problems = problems ?? [];
    this.fatal = !!fatal;
    this.kind = kind;
  }
}

export class WasmWorker {
  constructor(name = 'mbkf') {
    this.name = name;
    this.pending = new Map();
    this.nextId = 1;
    this.spawn();
  }

  spawn() {
    this.worker = new Worker(WORKER_URL, { type: 'module', name: this.name });
    this.worker.onmessage = ({ data }) => this.receive(data);
    this.worker.onerror = (e) => {
      e.preventDefault?.();
      const err = new ApiError({ message: `the computation worker failed to start: ${e.message || 'see the console'}`, fatal: true });
      this.failAll(err);
    };
  }

  receive({ id, ok, value, error, progress }) {
    const p = this.pending.get(id);
    if (!p) return;
    if (progress) return p.onProgress?.(progress[0], progress[1]);
    this.pending.delete(id);
    if (ok) p.resolve(value);
    else {
      const err = new ApiError(error);
      if (err.fatal) this.restart(); // a trapped instance is not reused
      p.reject(err);
    }
  }

  /** Sends `op` with `args`; resolves with its value. */
  call(op, args = {}, { onProgress, transfer } = {}) {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress });
      this.worker.postMessage({ id, op, ...args }, transfer ?? []);
    });
  }

  get busy() {
    return this.pending.size > 0;
  }

  failAll(err) {
    const all = [...this.pending.values()];
    this.pending.clear();
    for (const p of all) p.reject(err);
  }

  /** Ends whatever runs and starts a fresh instance; pending calls reject with CancelledError. */
  restart() {
    this.worker.terminate();
    this.failAll(new CancelledError());
    this.spawn();
  }

  terminate() {
    this.worker.terminate();
    this.failAll(new CancelledError());
  }
}

/** How many workers a study may use: the cores, minus one for the page, at least 2, at most 6. */
export const poolSize = () => Math.max(2, Math.min(6, (navigator.hardwareConcurrency || 2) - 1));

/**
 * Runs `jobs` ({op, args, weight}) on `size` workers, largest first; calls
 * `onCell(index, value)` as each finishes and `onProgress(fraction)` over
 * the whole. `done` resolves with the results in order; `cancel()` stops.
 * With `onError(index, error)`, a job that fails is reported there (its
 * result stays undefined) and the others go on; without it, the first
 * failure rejects `done`. Cancelling rejects `done` with CancelledError
 * either way. With `warmup` ({op, args}), each worker first runs that
 * job and drops its result (a cold WebAssembly instance runs slower until
 * the browser has optimized its code: timings after it compare).
 */
export function runPool(jobs, { size = poolSize(), onCell, onProgress, onError, warmup } = {}) {
  const workers = Array.from({ length: Math.min(size, jobs.length) }, (_, i) => new WasmWorker(`mbkf-pool-${i}`));
  const results = new Array(jobs.length);
  const partial = new Array(jobs.length).fill(0);
  const weight = jobs.map((j) => j.weight ?? 1);
  const total = weight.reduce((a, b) => a + b, 0);
  const order = jobs.map((_, i) => i).sort((a, b) => weight[b] - weight[a]);
  let next = 0;
  let cancelled = false;
  const report = () => onProgress?.(partial.reduce((a, f, i) => a + f * weight[i], 0) / total);
  const loop = async (w) => {
    if (warmup)
      try {
        await w.call(warmup.op, warmup.args);
      } catch (e) {
        // Its failure is the jobs' to report (or cancelling's).
        if (cancelled || e instanceof CancelledError) throw e;
      }
    while (!cancelled && next < order.length) {
      const i = order[next++];
      try {
        results[i] = await w.call(jobs[i].op, jobs[i].args, {
          onProgress: (f) => {
            partial[i] = f;
            report();
          },
        });
      } catch (e) {
        if (!onError || cancelled || e instanceof CancelledError) throw e;
        partial[i] = 1;
        report();
        onError(i, e);
        continue;
      }
      partial[i] = 1;
      report();
      onCell?.(i, results[i]);
    }
  };
  const done = Promise.all(workers.map(loop)).finally(() => workers.forEach((w) => w.terminate()));
  return {
    done: done.then(() => results),
    cancel() {
      cancelled = true;
      workers.forEach((w) => w.terminate());
    },
  };
}

/** How many workers a single run may split its methods over. */
export const runWorkerCount = () => Math.max(1, Math.min(3, navigator.hardwareConcurrency || 1));

/**
 * Runs `scenario` with its methods spread over `workers` (each runs the
 * ground truth itself, then its share of the methods: the readings come
 * from the seed, so the numbers are those of one run with every method).
 * Only the first worker simulates the model open loop (the history's
 * "model" curves), so it takes the fewest methods. Merges the results in
 * the scenario's method order, with the cost ratios of the merged
 * summaries from the API (costRatios). A failure anywhere stops the
 * others and rethrows.
 */
export async function runSplit(workers, scenario, onProgress) {
  const methods = scenario.methods ?? [];
  const w = Math.min(workers.length, methods.length);
  if (w <= 1) return workers[0].call('run', { scenario }, { onProgress });
  // Each simulation costs about half a method (four-bar, 180 s): the first
  // worker's two count as one method, the others' truth as half of one.
  const groups = splitMethods(methods, w);
  const weight = groups.map((g, i) => (i === 0 ? 1 : 0.5) + g.length);
  const total = weight.reduce((a, b) => a + b, 0);
  const fractions = new Array(w).fill(0);
  let results;
  try {
    results = await Promise.all(
      groups.map((g, i) =>
        workers[i]
          .call(
            'run',
            { scenario: withMethods(scenario, g), openLoop: i === 0 },
            {
              onProgress: (f, stage) => {
                fractions[i] = f;
                onProgress?.(fractions.reduce((a, x, k) => a + x * weight[k], 0) / total, stage);
              },
            },
          )
          // A group whose every method failed numerically is their failure;
          // the other groups' results are kept (as the core keeps them).
          .catch((e) => {
            if (e instanceof CancelledError || e?.kind !== 'numerical') throw e;
            return { error: e, methods: g };
          }),
      ),
    );
  } catch (e) {
    for (const wk of workers.slice(0, w)) if (wk.busy) wk.restart();
    throw e;
  }
  const done = results.filter((r) => !r.error);
  if (done.length === 0) throw results[0].error;
  const by = new Map();
  const failures = [];
  for (const r of results) {
    if (r.error) {
      for (const m of r.methods) failures.push({ method: m, time: r.error.time ?? Number.NaN, reason: r.error.message });
      continue;
    }
    r.methods.forEach((m, j) => by.set(m.method, { summary: m, history: r.history.methods[j] }));
    failures.push(...(r.failures ?? []));
  }
  const kept = methods.filter((m) => by.has(m));
  const summaries = kept.map((m) => by.get(m).summary);
  // The ratios to the errorEKF's time, by the core's rule (run.rs cost_ratios).
  const ratios = await workers[0].call('costRatios', { methods: summaries.map((s) => ({ method: s.method, observerSeconds: s.observerSeconds })) });
  summaries.forEach((s, i) => {
    if (ratios[i] == null) delete s.costRatio;
    else s.costRatio = ratios[i];
  });
  const base = done[0];
  // Each share held only its own methods' per-method values: the scenario's are every method's.
  const filter = { ...base.scenario.filter };
  for (const key of ['plantNoise', 'readingTime']) if (isObject(scenario.filter?.[key])) filter[key] = scenario.filter[key];
  return {
    scenario: { ...base.scenario, methods, ...(base.scenario.filter ? { filter } : {}) },
    labels: base.labels,
    sensors: base.sensors,
    methods: summaries,
    failures,
    history: { ...base.history, methods: kept.map((m) => by.get(m).history) },
    workers: w,
  };
}

/**
 * `methods` in `w` groups of consecutive methods: the first worker (which
 * also simulates the model) gets `floor(n / w)` of them, the others share
 * the rest as evenly as they can (3 methods on 2 workers: 1 and 2).
 */
export function splitMethods(methods, w) {
  const first = Math.floor(methods.length / w);
  const rest = methods.length - first;
  const groups = [methods.slice(0, first)];
  for (let i = 1, at = first; i < w; i++) {
    const size = Math.ceil((rest - (at - first)) / (w - i));
    groups.push(methods.slice(at, at + size));
    at += size;
  }
  return groups;
}
