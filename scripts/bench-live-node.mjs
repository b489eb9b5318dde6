#!/usr/bin/env node
// LiveObserver under Node against observeReadings on the same readings: the
// cost per reading of the streaming observer against the batch observer's
// per step. A figure for docs/PERFORMANCE.md ("The live observer"), not a
// test (nothing here asserts a time).
//
//   scripts/build-pkg.sh www/pkg && node scripts/bench-live-node.mjs [--seconds 120] [--repeat 7] [--pkg www/pkg]
//
// The example rig's scenario (examples/readings/rig.json) with errorEKF
// alone, and the five-bar with its preset sensors at dt = 1 ms: their
// simulated readings at every step (readingsCsv), so that readings and
// steps are one to one. The batch side is observeReadings on the CSV: its
// wall time, and its `observerSeconds` (the observer's loop alone, without
// parsing the text or building the result). The live side pushes the same
// readings, parsed to numbers beforehand, one `push` each, then `close()`,
// and again one `pushMany` per 40 readings (a message's worth);
// the ring keeps the default 10 s. The repeats alternate the sides so that
// a slow spell of this shared machine falls on both; the medians count.
import { readFileSync } from 'node:fs';
import { loadavg } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const option = (name, fallback) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < argv.length ? argv[i + 1] : fallback;
};
const seconds = Number(option('seconds', '120'));
const repeat = Number(option('repeat', '7'));
const pkg = resolve(ROOT, option('pkg', join('www', 'pkg')));
const api = await import(join(pkg, 'node.js'));

const rig = JSON.parse(readFileSync(join(ROOT, 'examples', 'readings', 'rig.json'), 'utf8'));
const cases = [
  { name: 'four-bar rig (encoder, coupler gyroscope), dt = 5 ms', scenario: { ...rig, methods: ['errorEKF'], duration: seconds } },
  { name: 'five-bar, preset sensors, dt = 1 ms', scenario: { mechanism: 'five-bar', methods: ['errorEKF'], dt: 0.001, duration: seconds, warmup: 1 } },
];

const median = (xs) => [...xs].sort((a, b) => a - b)[xs.length >> 1];

/** The readings as {t, values} (the CSV's reading columns), for push. */
function parsed(csv) {
  const [head, ...rows] = csv.trimEnd().split('\n');
  const keep = head
    .split(',')
    .map((c, i) => (c.startsWith('reading.') ? i : -1))
    .filter((i) => i >= 0);
  return rows.map((l) => {
    const cells = l.split(',');
    return { t: Number(cells[0]), values: Float64Array.from(keep, (i) => (cells[i] === '' ? Number.NaN : Number(cells[i]))) };
  });
}

function batch(scenario, csv) {
  const t0 = performance.now();
  const r = api.observeReadings(scenario, csv);
  const wall = (performance.now() - t0) / 1000;
  // The history may be thinned (a stride over long runs): the steps are its last time's.
  return { wall, observer: r.methods[0].observerSeconds, steps: Math.round(r.history.time.at(-1) / scenario.dt) };
}

function live(scenario, readings) {
  const t0 = performance.now();
  const obs = new api.LiveObserver(scenario, { method: 'errorEKF' });
  for (const r of readings) obs.push(r.t, r.values);
  const summary = obs.close();
  const wall = (performance.now() - t0) / 1000;
  obs.free();
  return { wall, steps: summary.steps };
}

/** The readings in batches of `size` ({times, values} row-major), for pushMany. */
function batches(readings, size) {
  const out = [];
  for (let i = 0; i < readings.length; i += size) {
    const part = readings.slice(i, i + size);
    const width = part[0].values.length;
    const values = new Float64Array(part.length * width);
    part.forEach((r, k) => values.set(r.values, k * width));
    out.push({ times: Float64Array.from(part, (r) => r.t), values });
  }
  return out;
}

/** pushMany a batch at a time, as the page's worker gets lines a message at a time. */
function liveMany(scenario, parts) {
  const t0 = performance.now();
  const obs = new api.LiveObserver(scenario, { method: 'errorEKF' });
  for (const p of parts) obs.pushMany(p.times, p.values);
  const summary = obs.close();
  const wall = (performance.now() - t0) / 1000;
  obs.free();
  return { wall, steps: summary.steps };
}

const out = [];
for (const c of cases) {
  const csv = api.readingsCsv(c.scenario);
  const readings = parsed(csv);
  const parts = batches(readings, 40);
  const runs = { batchWall: [], batchObserver: [], live: [], liveMany: [] };
  let steps = 0;
  for (let k = 0; k < repeat; k++) {
    const b = batch(c.scenario, csv);
    const l = live(c.scenario, readings);
    const lm = liveMany(c.scenario, parts);
    if (b.steps !== l.steps || b.steps !== lm.steps) {
      throw new Error(`${c.name}: the live observer took ${l.steps} (pushMany ${lm.steps}) steps, the batch ${b.steps}`);
    }
    steps = b.steps;
    runs.batchWall.push(b.wall);
    runs.batchObserver.push(b.observer);
    runs.live.push(l.wall);
    runs.liveMany.push(lm.wall);
  }
  const us = (s, n) => Number(((median(s) / n) * 1e6).toFixed(2));
  const perReading = us(runs.live, readings.length);
  const perStep = us(runs.batchObserver, steps);
  out.push({
    case: c.name,
    readings: readings.length,
    steps,
    liveMicrosecondsPerReading: perReading,
    batchObserverMicrosecondsPerStep: perStep,
    batchWallMicrosecondsPerStep: us(runs.batchWall, steps),
    liveOverBatchObserver: Number((perReading / perStep).toFixed(3)),
    liveOverBatchWall: Number((perReading / us(runs.batchWall, steps)).toFixed(3)),
    liveManyMicrosecondsPerReading: us(runs.liveMany, readings.length),
    liveManyOverBatchObserver: Number((us(runs.liveMany, readings.length) / perStep).toFixed(3)),
  });
}
console.log(JSON.stringify({ node: process.version, repeat, seconds, cases: out, load: loadavg().map((x) => x.toFixed(2)) }, null, 1));
