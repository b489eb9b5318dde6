// The Observers view's study (observers.js draws it): its URL parameters,
// its jobs (one per sensor set, method and seed) and their aggregation over
// seeds, without the DOM.
import { clone } from '../scenario.js';
import { NOT_ESTIMATED, isNotEstimated } from '../levels.js';

export const MAX_SEEDS = 20;
export const MAX_DURATION = 600;

/**
 * The shortest run the default filter allows: its ML and shaping windows
 * must fit in the run's readings (validateScenario), whole seconds.
 */
export function minDuration(d) {
  const f = d.filter ?? {};
  const window = Math.max(f.mlWindow ?? 0, f.shWindow ?? 0, 1);
  return Math.max(1, Math.ceil(window * d.dt * (d.sampleEvery ?? 1)));
}

/** Mean and sample standard deviation (0 for one value) of finite `xs`; null without any. */
export function meanStd(xs) {
  const v = xs.filter(Number.isFinite);
  if (!v.length) return null;
  const mean = v.reduce((a, b) => a + b, 0) / v.length;
  const std = v.length > 1 ? Math.sqrt(v.reduce((a, b) => a + (b - mean) ** 2, 0) / (v.length - 1)) : 0;
  return { mean, std, n: v.length };
}

/**
 * The view's choices from the link's parameters: the values to use and
 * what could not be used. `meta`: the page's metadata (the presets).
 */
export function readObserverParams(p, meta) {
  const d = meta.defaults;
  const sets = meta.sensorSets.map((s) => s.name);
  const methods = meta.methods.map((m) => m.name);
  const out = {
    mechanism: typeof d.mechanism === 'string' ? d.mechanism : meta.mechanisms[0].name,
    sets: [...sets],
    methods: [...methods],
    seeds: 1,
    duration: d.duration,
    level: meta.levels[0].key,
    problems: [],
  };
  if (p['obs-mechanism'] != null) {
    if (meta.mechanisms.some((m) => m.name === p['obs-mechanism'])) out.mechanism = p['obs-mechanism'];
    else out.problems.push(`obs-mechanism=${p['obs-mechanism']} is not a mechanism: using ${out.mechanism}`);
  }
  const list = (key, known, what) => {
    if (p[key] == null) return null;
    const names = p[key].split(',').filter(Boolean);
    const bad = names.filter((n) => !known.includes(n));
    if (bad.length) out.problems.push(`${key}: ${bad.join(', ')} ${bad.length > 1 ? 'are not' : 'is not a'} ${what}`);
    const good = known.filter((n) => names.includes(n));
    return good.length ? good : null;
  };
  out.sets = list('obs-sets', sets, 'sensor set') ?? out.sets;
  out.methods = list('obs-methods', methods, 'method') ?? out.methods;
  if (p['obs-seeds'] != null) {
    const n = Number(p['obs-seeds']);
    if (/^\s*\d+\s*$/.test(p['obs-seeds']) && n >= 1 && n <= MAX_SEEDS) out.seeds = n;
    else out.problems.push(`obs-seeds=${p['obs-seeds']} is not a number of seeds (1 to ${MAX_SEEDS}): using 1`);
  }
  if (p['obs-duration'] != null) {
    const t = Number(p['obs-duration']);
    if (Number.isFinite(t) && t >= minDuration(d) && t <= MAX_DURATION) out.duration = t;
    else out.problems.push(`obs-duration=${p['obs-duration']} is not a duration (${minDuration(d)} to ${MAX_DURATION} s): using ${out.duration} s`);
  }
  if (p['obs-level'] != null) {
    if (meta.levels.some((l) => l.key === p['obs-level'])) out.level = p['obs-level'];
    else out.problems.push(`obs-level=${p['obs-level']} is not a level: using ${out.level}`);
  }
  return out;
}

/** The warm-up of a run of `duration` s: the default's, at most a fifth of the run. */
export const warmupFor = (defaults, duration) => Math.min(defaults.warmup ?? 0, Math.floor(duration / 5));

/**
 * The scenario a sensor set of a choice studies, with every chosen method
 * (the jobs run them one at a time): what its observability is asked of.
 */
export function studiedScenario(meta, choice, set) {
  const d = meta.defaults;
  return {
    ...clone(d),
    mechanism: choice.mechanism,
    sensors: set,
    methods: [...choice.methods],
    duration: choice.duration,
    warmup: warmupFor(d, choice.duration),
  };
}

/**
 * The default filter with `method`'s values of `tuned` (a tuning's
 * `patch.filter`: per-method objects), each as that method's number.
 */
export function filterWith(filter, tuned, method) {
  const out = { ...filter };
  for (const [key, values] of Object.entries(tuned ?? {})) if (Number.isFinite(values?.[method])) out[key] = values[method];
  return out;
}

/**
 * Every job ({op, args, weight, key}) of a choice: one per sensor set,
 * seed and method; with `tuned` (a tuning's `patch.filter`), each method
 * runs at its tuned values.
 */
export function observerJobs(meta, choice, tuned = null) {
  const d = meta.defaults;
  const jobs = [];
  for (const set of choice.sets)
    for (let seed = 1; seed <= choice.seeds; seed++)
      for (const method of choice.methods)
        jobs.push({
          key: { set, seed, method },
          op: 'summary',
          args: {
            scenario: {
              ...clone(d),
              mechanism: choice.mechanism,
              sensors: set,
              methods: [method],
              filter: filterWith(d.filter, tuned, method),
              seed,
              duration: choice.duration,
              warmup: warmupFor(d, choice.duration),
            },
          },
          weight: (choice.mechanism === 'five-bar' ? 2 : 1) * choice.duration,
        });
  return jobs;
}

/**
 * The figures of one (sensor set, method) over its seeds (`runs[seed - 1]`):
 * per level the per-DOF mean ± std (or NOT_ESTIMATED), the first sensor's
 * lag-1 autocorrelation and KS distance, the time per step (µs), the ratio
 * to errorEKF (when it ran), the failures, and the seeds on which the
 * method lost track (`lost`: {seed, dof, time, reason}). A lost run's
 * figures are left out of every statistic (docs/ALGORITHMS.md, "Lost
 * track"): without a run that kept track, `rmse` is null and the row is
 * not ranked.
 */
export function aggregate(runs, failures) {
  const lost = [];
  runs.forEach((r, i) => {
    const l = r?.summary.flags?.lostTrack;
    if (l) lost.push({ seed: i + 1, ...l });
  });
  const ok = runs.filter((r) => r && !r.summary.flags?.lostTrack);
  if (!ok.length) return { seeds: 0, failures, lost, rmse: null };
  const first = ok[0];
  const dofs = first.labels.dofs;
  const rmse = {};
  for (const key of Object.keys(first.summary.rmse)) {
    if (ok.some((r) => isNotEstimated(r.summary.rmse[key]))) rmse[key] = NOT_ESTIMATED;
    else rmse[key] = dofs.map((_, i) => meanStd(ok.map((r) => r.summary.rmse[key][i])));
  }
  return {
    seeds: ok.length,
    failures,
    lost,
    dofs,
    sensor: first.labels.sensors[0] ?? '',
    rmse,
    lag1: meanStd(ok.map((r) => r.summary.innovation.lag1Autocorrelation[0])),
    ks: meanStd(ok.map((r) => r.summary.innovation.ksDistance[0])),
    perStep: meanStd(ok.map((r) => (r.summary.observerSeconds / r.steps) * 1e6)),
    ratio: meanStd(ok.map((r) => r.ratio)),
  };
}
