// The Live source's worker: one LiveObserver (docs/API.md, "`class
// LiveObserver`") fed with the stream's lines, so that the page's thread
// only moves text. Protocol (session.js is the other end):
//   in:  {op: 'start', scenario, method, historySeconds}, {op: 'lines', lines}, {op: 'close'}
//   out: {op: 'started', sensors, columns, dt}, {op: 'tick', ...}, {op: 'closed', ...}, {op: 'failed', message}
// A tick carries the recording's new text (readings and estimates, CSV),
// the ring's plotted columns, and the lines skipped with the last reason.
import init, { LiveObserver } from '../../pkg/mbkf.js';
import { lineReader } from './lines.js';

const ready = init();
let live = null;
let reader = null;
let columns = [];
let plotted = [];
let recordedSteps = 0;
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

function start({ scenario, method, historySeconds }) {
  live?.free();
  live = new LiveObserver(scenario, { method, historySeconds });
  const sensors = live.sensors();
  reader = lineReader(sensors);
  columns = live.columns();
  // The plots: each DOF's estimated position and velocity (`<method>.<dof>.position`).
  plotted = columns.map((c, i) => (/^[^.]+\.[^.]+\.(position|velocity)$/.test(c) && !c.startsWith('reading.') ? i : -1)).filter((i) => i >= 0);
  recordedSteps = 0;
  skipped = 0;
  lastProblem = null;
  ended = false;
  self.postMessage({
    op: 'started',
    sensors,
    columns,
    plotted: plotted.map((i) => columns[i]),
    dt: live.dt,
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
      live.push(r.t, r.values);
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

/** The estimates' new rows since the last tick, and the ring's plotted columns. */
function progress() {
  const ring = live.estimates();
  const len = ring.series[0]?.length ?? 0;
  const fresh = Math.min(len, live.stepsDone - recordedSteps);
  const estimates = [];
  for (let k = len - fresh; k < len; k++) estimates.push(ring.series.map((s) => csvNumber(s[k])).join(','));
  recordedSteps = live.stepsDone;
  return {
    estimates,
    stepsDone: live.stepsDone,
    skipped,
    lastProblem,
    plot: [ring.series[0], ...plotted.map((i) => ring.series[i])],
  };
}

function close() {
  if (!live) return;
  const summary = live.close();
  const tick = progress();
  const latest = live.latest();
  live.free();
  live = null;
  self.postMessage({ op: 'closed', ...tick, readings: [], summary, latest });
}
