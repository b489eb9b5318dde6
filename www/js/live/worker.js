// The Live source's worker: one LiveObserver (docs/API.md, "`class
// LiveObserver`") fed with the stream's lines, so that the page's thread
// only moves text. Protocol (session.js is the other end):
//   in:  {op: 'start', scenario, method}, {op: 'lines', lines}, {op: 'close'}
//   out: {op: 'started', sensors, columns, dt}, {op: 'tick', ...}, {op: 'closed', ...}, {op: 'failed', message}
// A tick carries the recording's new text (readings and estimates, CSV),
// the ring's plotted columns, and the lines skipped with the last reason.
// The estimates' rows are the steps each push completed, read from the
// ring before it can wrap (docs/API.md, "`class LiveObserver`": push
// returns the steps it completed; the ring keeps historySeconds of them).
import init, { LiveObserver } from '../../pkg/mbkf.js';
import { lineReader } from './lines.js';

const ready = init();
// The ring's seconds: the plots' window (panel.js) and the rows a batch may complete before they are recorded.
const HISTORY_SECONDS = 10;
let live = null;
let reader = null;
let columns = [];
let plotted = [];
let dt = 0;
// The ring's rows (LiveObserver's ceil(historySeconds / dt)).
let ringRows = 1;
// Completed steps not yet recorded, and the rows recorded since the last tick.
let unrecorded = 0;
let fresh = [];
// Readings of no sensor pushed to cut a long gap (fillGap), left out of the summary's rows.
let fillers = 0;
let noReading = [];
let skipped = 0;
let lastProblem = null;
let ended = false;

const csvNumber = (v) => (v == null || Number.isNaN(v) ? '' : String(v));

self.onmessage = async ({ data }) => {
  try {
    await ready;
    if (data.op === 'start') start(data);
    else if (data.op === 'lines') lines(data.lines);
    else if (data.op === 'close') close();
  } catch (e) {
    // A numerical failure ends the observer; anything else is a bug shown as a message, never a trap left unsaid.
    self.postMessage({ op: 'failed', message: e instanceof Error ? e.message : String(e), kind: e?.kind });
  }
};

function start({ scenario, method }) {
  live?.free();
  live = new LiveObserver(scenario, { method, historySeconds: HISTORY_SECONDS });
  const sensors = live.sensors();
  reader = lineReader(sensors);
  columns = live.columns();
  // The plots: each DOF's estimated position and velocity (`<method>.<dof>.position`).
  plotted = columns.map((c, i) => (/^[^.]+\.[^.]+\.(position|velocity)$/.test(c) && !c.startsWith('reading.') ? i : -1)).filter((i) => i >= 0);
  dt = live.dt;
  ringRows = Math.max(1, Math.ceil(HISTORY_SECONDS / dt));
  unrecorded = 0;
  fresh = [];
  fillers = 0;
  noReading = sensors.map(() => null);
  skipped = 0;
  lastProblem = null;
  ended = false;
  self.postMessage({
    op: 'started',
    sensors,
    columns,
    plotted: plotted.map((i) => columns[i]),
    dt,
    readingsHeader: ['t', ...sensors.map((_, j) => `reading.${j}`)].join(','),
    estimatesHeader: columns.join(','),
  });
}

function lines(batch) {
  if (!live || ended) return;
  const readings = [];
  for (const line of batch) {
    let r;
    try {
      r = reader.read(line);
    } catch (e) {
      skip(line, e.message);
      continue;
    }
    if (r.kind === 'end') {
      ended = true;
      break;
    }
    if (r.kind !== 'row') continue;
    try {
      fillGap(r.t);
      completed(live.push(r.t, r.values));
    } catch (e) {
      if (e?.kind !== 'invalid') throw e;
      skip(line, e.message);
      continue;
    }
    readings.push([r.t, ...r.values].map(csvNumber).join(','));
  }
  self.postMessage({ op: 'tick', ...progress(), readings });
  if (ended) close();
}

function skip(line, reason) {
  skipped++;
  lastProblem = `${reason} (line "${line.trim().slice(0, 60)}")`;
}

/** Counts the steps a push completed; records them while the ring still holds them all. */
function completed(steps) {
  unrecorded += steps;
  if (unrecorded >= ringRows / 2) record(live.estimates());
}

/**
 * A reading far after the last completed step would complete more steps
 * than the ring holds: readings of no sensor at steps in between (a step
 * without a reading only predicts, as it would without them) complete
 * the gap in parts, each recorded before the ring wraps.
 */
function fillGap(t) {
  // A quarter of the ring a part: with the half completed() may leave unrecorded, less than the ring.
  const part = Math.floor(ringRows / 4);
  if (part < 1) return;
  // After the pending step (stepsDone + 1, the last reading's), two steps short of this reading's: times never go back.
  for (let k = live.stepsDone + 1 + part; k < Math.round(t / dt) - 2; k += part) {
    fillers++;
    completed(live.push(k * dt, noReading));
  }
}

/** The ring's last `unrecorded` rows as the recording's CSV rows. */
function record(ring) {
  const len = ring.series[0]?.length ?? 0;
  for (let k = len - unrecorded; k < len; k++) fresh.push(ring.series.map((s) => csvNumber(s[k])).join(','));
  unrecorded = 0;
}

/** The rows recorded since the last tick, and the ring's plotted columns. */
function progress() {
  const ring = live.estimates();
  record(ring);
  const estimates = fresh;
  fresh = [];
  return {
    estimates,
    stepsDone: live.stepsDone,
    skipped,
    lastProblem,
    plot: thinned([ring.series[0], ...plotted.map((i) => ring.series[i])]),
  };
}

// The plots' points a series: a chart is at most a few thousand pixels wide.
const PLOT_POINTS = 2000;

/** Every k-th row of the ring's columns, the latest kept: at most PLOT_POINTS a series, so that the page's thread clones and draws little. */
function thinned(columns) {
  const len = columns[0]?.length ?? 0;
  const step = Math.ceil(len / PLOT_POINTS);
  if (step <= 1) return columns;
  const n = Math.ceil(len / step);
  return columns.map((c) => {
    const out = new Float64Array(n);
    for (let i = 0; i < n; i++) out[i] = c[len - 1 - (n - 1 - i) * step];
    return out;
  });
}

function close() {
  if (!live) return;
  const before = live.stepsDone;
  const summary = live.close();
  unrecorded += live.stepsDone - before;
  const tick = progress();
  const latest = live.latest();
  live.free();
  live = null;
  summary.rows -= fillers;
  self.postMessage({ op: 'closed', ...tick, readings: [], summary, latest });
}
