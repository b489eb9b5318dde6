// Runs: the form's scenario on the run workers (its methods split over
// them, api.js runSplit) or on recorded readings, the progress bar,
// cancelling, and what a run leaves: the result drawn, its measurements in
// window.__mbkf, or its error.
import { h, $, $$, replace, nextFrame } from './dom.js';
import { CancelledError, runSplit } from './api.js';
import { clone, isObject } from './scenario.js';
import { seconds } from './format.js';
import { settled } from './plot.js';
import { controls, firstIssue, perf, runWorkers, setPageState, state, update } from './state.js';
import { cancelAutorun, checkForm } from './form.js';
import { renderView, shownView } from './tabs.js';
import { notice, setStatus } from './notices.js';

/** Wires Run, Cancel and Ctrl+Enter. */
export function wireRuns() {
  $('#run').addEventListener('click', () => run('click'));
  $('#cancel').addEventListener('click', cancelRun);
  document.addEventListener('keydown', (e) => {
    if ((e.ctrlKey || e.metaKey) && e.key === 'Enter') {
      e.preventDefault();
      run('click');
    }
  });
}

function setRunning(on) {
  // The current view's animation would compete with the workers for the
  // cores (and its results are about to be replaced): pause it meanwhile.
  const v = shownView();
  if (on && !state.running) v?.hide?.();
  update({ running: on });
  if (on) setPageState('running');
  document.body.classList.toggle('running', on);
  $('#cancel').hidden = !on;
  $('#progress').hidden = !on;
}

function cancelRun() {
  if (!state.running) return;
  update({ runToken: state.runToken + 1 });
  for (const w of runWorkers) if (w.busy) w.restart();
  setRunning(false);
  setPageState('cancelled');
  shownView()?.show?.();
  setStatus(state.result ? 'Cancelled; the results shown are from the previous run.' : 'Cancelled.');
}

/**
 * Runs the form's scenario: its three simulations, or with `readings`
 * ({name, csv}) the observers on those recorded readings (observeReadings,
 * docs/READINGS.md), on one worker.
 */
export async function run(reason, readings = null) {
  cancelAutorun();
  if (!(await checkForm())) {
    if (reason === 'click' || readings) controls.focusField(firstIssue()?.path ?? '');
    if (readings) notice(`${readings.name} was not read: the scenario in the form has a problem (see the run button).`, 'warn');
    return;
  }
  if (state.running) for (const w of runWorkers) if (w.busy) w.restart(); // a new run replaces the one going on
  update({ runToken: state.runToken + 1 });
  const token = state.runToken;
  const scenario = clone(state.scenario);
  const t0 = performance.now();
  const longBefore = perf.longTasks.length;
  setRunning(true);
  setProgress(0, 'starting');
  setStatus(readings ? `Observing ${readings.name} with ${describeScenario(scenario)}…` : `Running ${describeScenario(scenario)}…`);
  for (const id of state.views.keys()) if (!state.result) renderView(id);
  try {
    const progress = (f, stage) => token === state.runToken && setProgress(f, stage);
    const result = readings
      ? await runWorkers[0].call('observe', { scenario, csv: readings.csv }, { onProgress: progress })
      : await runSplit(runWorkers, scenario, progress);
    if (readings) result.readingsFile = readings.name;
    if (token !== state.runToken) return;
    const t1 = performance.now();
    performance.mark('mbkf:received');
    // The summary and the readings' box follow the result (summary.js, readings.js).
    update({ result, submitted: scenario });
    performance.measure('mbkf:summary', 'mbkf:received');
    performance.mark('mbkf:view');
    renderView(state.view);
    await settled(); // the view's charts, one per task
    performance.measure(`mbkf:view:${state.view}`, 'mbkf:view');
    await nextFrame();
    const t2 = performance.now();
    setRunning(false);
    clearError();
    const record = {
      reason,
      workers: result.workers ?? 1,
      historyBytes: typedBytes(result.history),
      recorded: result.history.time.length,
      stride: result.history.stride,
      scenario: describeScenario(scenario),
      computeMs: t1 - t0,
      drawMs: t2 - t1,
      totalMs: t2 - t0,
      view: state.view,
      longTasksDuringRun: perf.longTasks.slice(longBefore).map((l) => l.duration),
    };
    record.doneAt = Math.round(performance.now());
    perf.runs.push(record);
    perf.lastScenario = scenario;
    perf.lastSummary = result.methods.map((m) => ({ method: m.method, rmse: m.rmse, innovation: m.innovation }));
    // A method that failed is named; the others' results are shown.
    for (const f of result.failures ?? []) {
      const at = Number.isFinite(f.time) ? ` at t = ${f.time.toFixed(3)} s` : '';
      notice(`${f.method} failed${at}: ${f.reason}. The other methods' results are shown.`, 'warn');
    }
    perf.lastLabels = result.labels;
    perf.lastReadings = result.readings ?? null;
    setPageState('done');
    // Observed readings last as long as the file (the result's scenario), not the form's duration.
    setStatus(
      `Done in ${seconds(record.totalMs / 1000)}: ${readings ? `${readings.name} observed with ${describeScenario(result.scenario)}` : describeScenario(scenario)}.`,
    );
    $('#exports').classList.remove('disabled');
    for (const b of $$('#exports button')) b.disabled = false;
  } catch (e) {
    if (token !== state.runToken) return;
    setRunning(false);
    if (e instanceof CancelledError) return;
    setPageState('failed');
    shownView()?.show?.();
    showRunError(e, readings);
  }
}

/** Bytes held in the typed arrays of `v` (the histories on the page). */
function typedBytes(v, depth = 0) {
  if (ArrayBuffer.isView(v)) return v.byteLength;
  if (v == null || typeof v !== 'object' || depth > 8) return 0;
  let n = 0;
  for (const x of Array.isArray(v) ? v : Object.values(v)) n += typedBytes(x, depth + 1);
  return n;
}

/** The first run of an embedded page, once it scrolls into sight. */
export function runWhenVisible() {
  const target = $('#views');
  if (!('IntersectionObserver' in window)) return run('initial');
  const io = new IntersectionObserver((entries) => {
    if (entries.some((e) => e.isIntersecting)) {
      io.disconnect();
      run('initial');
    }
  });
  io.observe(target);
}

function setProgress(f, stage) {
  const bar = $('#progress');
  bar.value = Math.max(0, Math.min(1, f));
  bar.textContent = `${Math.round(f * 100)}%`;
  $('#progress-label').textContent = `${stage ? `${stage} · ` : ''}${Math.round(f * 100)}%`;
}

function describeScenario(s) {
  const mech = isObject(s.mechanism) ? s.mechanism.name || 'custom linkage' : s.mechanism;
  const sensors = Array.isArray(s.sensors) ? `${s.sensors.length} custom sensor${s.sensors.length === 1 ? '' : 's'}` : s.sensors;
  return `${mech}, ${sensors}, ${s.methods.join(' / ')}, ${s.duration} s`;
}

function showRunError(e, readings = null) {
  const box = $('#run-error');
  const keep = state.result ? ' The results shown are from the previous run.' : '';
  if (readings) {
    // The core's message names the row and column (observe.rs); the form is left as it was.
    const where = e.problems?.[0]?.path;
    const msg = `${e.message}`.replace(/\.?$/, '.');
    replace(
      box,
      h('strong', { text: `${readings.name} could not be observed: ` }),
      h('span', { 'data-testid': 'readings-error', text: where && !msg.includes(where) ? `${where}: ${msg}` : msg }),
      h('span', { text: ` The format is in docs/READINGS.md; the scenario in the form is unchanged.${keep}` }),
    );
    box.hidden = false;
    setStatus('The readings could not be observed.');
    return;
  }
  const msg = e.message.replace(/\.?$/, '.');
  const hint = /converge|non-finite|singular|positive definite/i.test(e.message)
    ? ' The simulation became numerically unstable: very large errors, torques or velocities for this time step; smaller values or a smaller dt may help.'
    : '';
  replace(box, h('strong', { text: 'The run failed: ' }), h('span', { text: msg }), h('span', { text: hint }), h('span', { text: keep }));
  box.hidden = false;
  setStatus('The run failed.');
  if (e.problems?.length) controls.showProblems(e.problems);
}

function clearError() {
  $('#run-error').hidden = true;
}
