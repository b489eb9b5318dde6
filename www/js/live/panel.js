// The Live panel (docs/PLAYGROUND.md, "The Live source"): choose a source
// (a WebSocket, a serial port, this device's motion sensors, a file replayed
// in real time) and a method, Start, Pause and Stop; the plots scroll over
// the ring's seconds; the recording is offered on Stop, on a disconnect
// and on a silence, and a closed tab's recording on the next visit.
import { h, $, download, replace } from '../dom.js';
import { num } from '../format.js';
import { lineChart } from '../plot.js';
import { methodColor } from '../plot.js';
import { metaWorker, perf, state } from '../state.js';
import { LiveSession } from './session.js';
import { keptFiles } from './recorder.js';
import { deleteRecording, keptRecordings } from './store.js';
import { socketSource } from './socket.js';
import { replaySource } from './replay.js';
import { serialSource, serialUnavailable } from './serial.js';
import { motionBars, motionSource, motionUnavailable } from './motion.js';

// The plots show this many seconds (the ring keeps 10 s, LiveObserver's default).
const WINDOW_SECONDS = 10;

const SOURCES = [
  ['socket', 'WebSocket'],
  ['serial', 'Serial port'],
  ['motion', 'This device’s motion sensors'],
  ['replay', 'Replay a file in real time'],
];

let session = null;
let paused = false;
let charts = [];
let pendingPlot = null;
let specs = [];
// What the tests and docs/PERFORMANCE.md read: the stream's counts and its end.
const live = (perf.live = { state: 'idle', stepsDone: 0, skipped: 0, message: '', latest: null, summary: null, columns: [] });

const field = (label, control, hint) =>
  h('label', { class: 'live-field' }, h('span', { text: label }), control, hint ? h('span', { class: 'hint', text: hint }) : null);

/** Builds the panel into #live-panel and wires the button that opens it. */
export function wireLive() {
  const panel = $('#live-panel');
  const source = h('select', { id: 'live-source' }, ...SOURCES.map(([v, t]) => h('option', { value: v, text: t })));
  const url = h('input', { id: 'live-url', type: 'url', value: 'ws://localhost:8765', spellcheck: 'false' });
  const baud = h('input', { id: 'live-baud', type: 'number', value: '115200', min: '300', step: '1' });
  const bar = h('select', { id: 'live-bar' });
  const file = h('input', { id: 'live-file', type: 'file', accept: '.csv,.txt,.ndjson,text/csv,text/plain' });
  const speed = h('select', { id: 'live-speed' }, ...[1, 2, 5, 10].map((s) => h('option', { value: String(s), text: `${s}×` })));
  const method = h('select', { id: 'live-method' });
  const fields = {
    socket: field('URL', url, 'CSV lines (the header first) or JSON objects, one or more lines a message; a line end ends the stream'),
    serial: field('Baud', baud, 'CSV lines, the header first (docs/READINGS.md, “An example rig”)'),
    motion: field('On the bar', bar, 'The device lies on this bar, screen up, its width along the bar: its gyroscope and accelerometer are the bar’s'),
    replay: h('div', { class: 'live-row' }, field('File', file), field('Speed', speed)),
  };
  const note = h('p', { id: 'live-note', class: 'hint' });
  const start = h('button', { type: 'button', id: 'live-start', class: 'primary', text: 'Start' });
  const pause = h('button', { type: 'button', id: 'live-pause', text: 'Pause', disabled: true });
  const stop = h('button', { type: 'button', id: 'live-stop', text: 'Stop', disabled: true });
  const status = h('p', { id: 'live-status', class: 'live-status', role: 'status', 'aria-live': 'polite' });
  const message = h('p', { id: 'live-message', class: 'error-box', role: 'alert', hidden: true });
  const record = h('div', { id: 'live-record', class: 'live-record', hidden: true });
  const copy = h('p', { id: 'live-copy', class: 'error-box', role: 'status', hidden: true });
  const kept = h('div', { id: 'live-kept', hidden: true });
  const plots = h('div', { id: 'live-plots', class: 'live-plots' });
  replace(
    panel,
    h(
      'div',
      { class: 'live-head' },
      h('h2', { text: 'Live: observe readings as they arrive' }),
      h('button', { type: 'button', id: 'live-close', class: 'small', text: 'Close' }),
    ),
    h('div', { class: 'live-row' }, field('Source', source), field('Method', method), ...Object.values(fields)),
    note,
    h('div', { class: 'live-row' }, start, pause, stop),
    kept,
    status,
    message,
    copy,
    record,
    plots,
  );
  const showFields = () => {
    for (const [k, el] of Object.entries(fields)) el.hidden = k !== source.value;
    const why = source.value === 'serial' ? serialUnavailable() : source.value === 'motion' ? motionUnavailable() : null;
    note.textContent = why ?? '';
    start.disabled = Boolean(why) || Boolean(session);
  };
  source.addEventListener('change', showFields);
  const openPanel = async () => {
    panel.hidden = false;
    await fillScenario(method, bar);
    showFields();
  };
  $('#live-button').addEventListener('click', async () => {
    await openPanel();
    panel.scrollIntoView({ block: 'nearest' });
  });
  $('#live-close').addEventListener('click', () => {
    session?.stop();
    panel.hidden = true;
  });
  start.addEventListener('click', async () => {
    let src;
    try {
      src = await chosenSource(source.value, { url, baud, bar, file, speed });
    } catch (e) {
      showMessage(e.message);
      return;
    }
    begin(src, method.value, { start, pause, stop, status, record, copy, plots });
  });
  pause.addEventListener('click', () => {
    paused = !paused;
    pause.textContent = paused ? 'Resume' : 'Pause';
    pause.setAttribute('aria-pressed', String(paused));
    if (!paused) drawSoon();
  });
  stop.addEventListener('click', () => session?.stop());
  // A closing tab cannot download: the recording's tail goes to the closed-tab copy, offered on the next visit.
  addEventListener('pagehide', () => session?.recorder.keepTail());
  addEventListener('visibilitychange', () => {
    if (document.visibilityState === 'hidden') session?.recorder.keepTail();
  });
  addEventListener('beforeunload', (e) => {
    if (session && session.state !== 'closed' && session.recorder.rows > 0) {
      session.recorder.keepTail();
      e.preventDefault();
    }
  });
  offerKept(kept, openPanel).catch(() => {
    kept.hidden = true;
  });
}

/** The form's scenario's methods and the bars the motion sensors can be. */
async function fillScenario(method, bar) {
  const scenario = state.scenario;
  const methods = scenario?.methods?.length ? scenario.methods : ['errorEKF'];
  replace(method, ...methods.map((m) => h('option', { value: m, text: m })));
  try {
    specs = await metaWorker.call('sensorSpecs', { scenario });
  } catch {
    specs = [];
  }
  const bars = motionBars(specs);
  replace(
    bar,
    ...(bars.length
      ? bars.map((b) => h('option', { value: b, text: b }))
      : [h('option', { value: '', text: 'no gyroscope or accelerometer in the scenario' })]),
  );
}

async function chosenSource(kind, { url, baud, bar, file, speed }) {
  if (kind === 'socket') return socketSource(url.value.trim());
  if (kind === 'serial') return serialSource(Number(baud.value) || 115200);
  if (kind === 'motion') {
    if (!bar.value) throw new Error('The scenario has no gyroscope or accelerometer for the motion sensors: add one on a bar.');
    return motionSource(specs, bar.value, state.scenario.dt ?? 0.005);
  }
  const f = file.files?.[0];
  if (!f) throw new Error('Choose a readings file to replay.');
  return replaySource(await f.text(), f.name, Number(speed.value));
}

function begin(src, method, ui) {
  showMessage('');
  ui.record.hidden = true;
  ui.copy.hidden = true;
  paused = false;
  for (const c of charts) c.destroy();
  charts = [];
  replace(ui.plots);
  Object.assign(live, { state: 'starting', stepsDone: 0, skipped: 0, recorded: 0, copyStopped: '', message: '', latest: null, summary: null });
  const setRunning = (on) => {
    ui.start.disabled = on;
    ui.pause.disabled = !on;
    ui.stop.disabled = !on;
    ui.pause.textContent = 'Pause';
  };
  setRunning(true);
  const s = new LiveSession({
    scenario: state.scenario,
    method,
    source: src,
    onStarted: (info) => {
      live.columns = info.columns;
      live.state = 'running';
      makeCharts(ui.plots, info, method);
    },
    onTick: (tick) => {
      Object.assign(live, { stepsDone: tick.stepsDone, skipped: tick.skipped, recorded: s.recorder.rows });
      ui.status.textContent = `${src.label[0].toUpperCase()}${src.label.slice(1)}: ${tick.stepsDone.toLocaleString('en')} steps, ${s.recorder.rows.toLocaleString('en')} readings recorded${tick.skipped ? `; ${tick.skipped} lines skipped, the last: ${tick.lastProblem}` : ''}.`;
      pendingPlot = tick.plot;
      drawSoon();
    },
    onMessage: (text, kind) => {
      showMessage(text);
      live.message = text;
      if (kind === 'silence' && text) offer(ui.record, s.recorder, 'The recording so far');
    },
    onClosed: (closed) => {
      setRunning(false);
      session = null;
      live.state = 'closed';
      if (closed) Object.assign(live, { latest: closed.latest, summary: closed.summary });
      if (closed?.summary)
        ui.status.textContent += ` Stopped: ${closed.summary.steps.toLocaleString('en')} steps over ${num(closed.summary.duration, 4)} s, ${closed.summary.skipped} lines skipped.`;
      offer(ui.record, s.recorder, 'The recording', () => s.recorder.forget());
    },
  });
  live.recordingId = s.recorder.id;
  s.recorder.onCopyStopped = (text) => {
    live.copyStopped = text;
    ui.copy.textContent = text;
    ui.copy.hidden = false;
  };
  session = s;
  s.open();
}

function showMessage(text) {
  const el = $('#live-message');
  el.textContent = text;
  el.hidden = !text;
}

/**
 * The recording's two files as download buttons (`recording`: {rows,
 * files()}); once both are saved, `whenSaved()` (a finished recording's
 * closed-tab copy goes; one still going keeps it).
 */
function offer(box, recording, what, whenSaved = null) {
  const files = recording.files();
  const saved = new Set();
  replace(
    box,
    h('span', { text: `${what}: ${recording.rows.toLocaleString('en')} readings. ` }),
    ...files.map((f) => {
      const b = h('button', { type: 'button', class: 'small', 'data-file': f.what, text: `Download the ${f.what} (CSV)` });
      b.addEventListener('click', () => {
        download(f.blob, f.name);
        saved.add(f.what);
        if (saved.size === files.length) whenSaved?.();
      });
      return b;
    }),
  );
  box.hidden = false;
}

/** The recordings closed tabs left in IndexedDB: each offered until both its files are saved, or discarded. */
async function offerKept(box, openPanel) {
  const all = await keptRecordings();
  // A stream that recorded nothing before its tab closed leaves nothing to offer.
  for (const r of all) if (!r.rows) deleteRecording(r.id);
  const recordings = all.filter((r) => r.rows > 0);
  if (!recordings.length) return;
  const gone = (item, id) => {
    item.remove();
    box.hidden = !box.children.length;
    return deleteRecording(id);
  };
  for (const meta of recordings) {
    const item = h('div', { class: 'live-record', 'data-kept': meta.id });
    let files = null;
    const saved = new Set();
    const save = (what) => {
      const b = h('button', { type: 'button', class: 'small', 'data-file': what, text: `Save the ${what} (CSV)` });
      b.addEventListener('click', async () => {
        try {
          files ??= await keptFiles(meta);
        } catch (e) {
          showMessage(`The kept recording could not be read: ${e?.message ?? e}.`);
          return;
        }
        const f = files.find((x) => x.what === what);
        download(f.blob, f.name);
        saved.add(what);
        if (saved.size === files.length) gone(item, meta.id);
      });
      return b;
    };
    const discard = h('button', { type: 'button', class: 'small ghost', 'data-discard': '', text: 'Discard' });
    discard.addEventListener('click', () => gone(item, meta.id));
    item.append(
      h('span', {
        text: `A live recording from ${meta.startedAt.slice(0, 19).replace('T', ' ')} UTC, ${meta.rows.toLocaleString('en')} readings, was kept when its tab closed. `,
      }),
      save('readings'),
      save('estimates'),
      discard,
    );
    box.append(item);
  }
  box.hidden = false;
  await openPanel();
}

function makeCharts(container, info, method) {
  const groups = [
    ['position', 'Estimated positions', 'rad'],
    ['velocity', 'Estimated velocities', 'rad/s'],
  ];
  charts = groups.map(([suffix, title, unit]) => {
    const names = info.plotted.filter((c) => c.endsWith(`.${suffix}`));
    const body = h('div', { class: 'plot-body' });
    container.append(h('figure', { class: 'plot-card' }, h('figcaption', {}, h('span', { class: 'plot-title', text: `${title} (${method})` })), body));
    const chart = lineChart(body, {
      columns: [[], ...names.map(() => [])],
      series: names.map((n, i) => ({ label: n, color: i === 0 ? methodColor(method) : ['#000000', '#8c8c8c', '#D55E00'][(i - 1) % 3] })),
      xLabel: 't (s)',
      yLabel: unit,
      height: 200,
    });
    chart.indices = names.map((n) => info.plotted.indexOf(n) + 1);
    return chart;
  });
}

let drawQueued = false;
/** Draws the latest ring at the next frame (one draw a frame, however fast the ticks come). */
function drawSoon() {
  if (drawQueued || paused) return;
  drawQueued = true;
  requestAnimationFrame(() => {
    drawQueued = false;
    const plot = pendingPlot;
    if (!plot || paused || !plot[0]?.length) return;
    const t = plot[0];
    const end = t[t.length - 1];
    for (const c of charts) {
      c.setColumns([t, ...c.indices.map((i) => plot[i])]);
      c.u.setScale('x', { min: Math.max(t[0], end - WINDOW_SECONDS), max: end });
    }
  });
}
