// The playground page: boot, URL, controls, runs in a worker, views,
// sharing and export. See docs/PLAYGROUND.md.
import { h, $, $$, replace, download, nextFrame } from './dom.js';
import { WasmWorker, CancelledError, runSplit, runWorkerCount } from './api.js';
import { normalizeMeta } from './meta.js';
import { Controls } from './controls.js';
import { clone, encodeScenario, decodeScenario, readParams, merge, isObject, canonical } from './scenario.js';
import { num, seconds } from './format.js';
import { later, settled } from './plot.js';
import { mechanismView } from './views/mechanism.js';
import { historiesView } from './views/histories.js';
import { accuracyView } from './views/accuracy.js';
import { innovationView } from './views/innovation.js';
import { adaptationView } from './views/adaptation.js';
import { sweepView } from './views/sweep.js';
import { costView } from './views/cost.js';
import { paperView } from './views/paper.js';

const VIEWS = [mechanismView, historiesView, accuracyView, innovationView, adaptationView, sweepView, costView, paperView];
const DEFAULT_VIEW = 'mechanism';
const VALIDATE_DELAY_MS = 120;
const AUTORUN_DELAY_MS = 500;

// Measurements for docs/PLAYGROUND.md and the browser tests.
const perf = (window.__mbkf = { runs: [], longTasks: [], errors: [], ready: false, state: 'booting' });
try {
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) perf.longTasks.push({ start: e.startTime, duration: e.duration });
  }).observe({ type: 'longtask', buffered: true });
} catch {
  /* not supported */
}

/**
 * The page's state, for the user's eye (CSS) and for tests to wait on:
 * body[data-state] is booting, ready, running, done, failed, cancelled or
 * fatal; body[data-form] is checking, valid or invalid (the API's
 * validation of the form); body[data-autorun] is scheduled while an
 * automatic run waits for its delay, else idle.
 */
function setPageState(s) {
  perf.state = s;
  document.body.dataset.state = s;
}
const setFormState = (s) => (document.body.dataset.form = s);
const setAutorun = (on) => (document.body.dataset.autorun = on ? 'scheduled' : 'idle');
setPageState('booting');
setAutorun(false);

const query = readParams(location.search);
const EMBED = query.get('embed') === '1';
// The page's state: replaced as a whole by update(), never written field
// by field (it is frozen), so that every change is one visible call.
let state = Object.freeze({
  meta: null,
  result: null, // the displayed result
  submitted: null, // the scenario of the displayed result, as sent
  problems: [], // API problems of the form's scenario
  local: [], // unparsable fields
  running: false,
  runToken: 0,
  view: DEFAULT_VIEW,
  views: new Map(), // id -> {panel, tab, instance, renderedFor, saved}
  // The views' own URL parameters (a view's `params`), as in the URL:
  // kept in every URL the page writes so that a link reproduces them.
  viewParams: Object.freeze({}),
});

/** Replaces the fields of `patch` in the page's state. */
function update(patch) {
  state = Object.freeze({ ...state, ...patch });
}

const metaWorker = new WasmWorker('mbkf-meta');
// ?workers=N (1 to 3) overrides how many workers share a run's methods.
const forcedWorkers = Number(query.get('workers'));
const runWorkers = Array.from(
  { length: forcedWorkers >= 1 && forcedWorkers <= 3 ? Math.floor(forcedWorkers) : runWorkerCount() },
  (_, i) => new WasmWorker(`mbkf-run-${i}`),
);
let controls;

boot().catch((e) => {
  fatal(`The playground could not start: ${e.message}`);
  console.warn(e, e?.stack);
});

async function boot() {
  document.body.classList.toggle('embed', EMBED);
  setStatus('Loading the WebAssembly module…');
  const raw = await metaWorker.call('meta');
  const meta = normalizeMeta(raw);
  update({ meta });
  const hash = readParams(location.hash);
  const view = query.get('view') ?? hash.get('view');
  if (view && VIEWS.some((v) => v.id === view)) update({ view });
  // Each view checks its own parameters when it is drawn (ctx.params).
  const owned = VIEWS.flatMap((v) => v.params ?? []);
  update({ viewParams: Object.freeze(Object.fromEntries(owned.filter((k) => hash.has(k)).map((k) => [k, hash.get(k)]))) });

  let scenario = clone(meta.defaults);
  const s = hash.get('s');
  if (s) {
    try {
      const candidate = decodeScenario(s, meta.defaults);
      const problems = await validate(candidate);
      if (problems.length)
        throw new Error(
          `its scenario is invalid (${problems
            .slice(0, 3)
            .map((p) => `${p.path || 'scenario'}: ${p.message}`)
            .join('; ')}${problems.length > 3 ? '; …' : ''})`,
        );
      scenario = candidate;
    } catch (e) {
      notice(`This link could not be used: ${e.message}. Showing the paper’s default scenario instead.`, 'warn');
    }
  }

  controls = new Controls($('#controls-form'), meta, {
    onChange: (sc, local) => formChanged(sc, local),
    onRandomSeed: () => metaWorker.call('randomSeed').catch(() => Math.floor(Math.random() * 2 ** 32)),
    expandSensors: (scenario) => metaWorker.call('sensorSpecs', { scenario }),
  });
  controls.setScenario(scenario);
  buildChrome();
  buildTabs();
  await checkForm();
  perf.ready = true;
  perf.readyAt = Math.round(performance.now());
  setPageState('ready');
  if (EMBED && query.get('autorun') === '0') {
    setStatus('Press Run to compute.');
    return;
  }
  if (EMBED) runWhenVisible();
  else run('initial');
}

// ---------------------------------------------------------------- chrome

function buildChrome() {
  const meta = state.meta;
  // Examples
  const ex = $('#examples');
  const examples = exampleScenarios(meta);
  replace(
    ex,
    h('option', { value: '', text: 'Examples…' }),
    examples.map((e, i) => h('option', { value: String(i), text: e.label })),
  );
  ex.addEventListener('change', () => {
    const e = examples[Number(ex.value)];
    ex.value = '';
    if (!e) return;
    controls.setScenario(merge(meta.defaults, e.patch));
    formChanged(controls.scenario, [], { immediate: true });
  });
  $('#reset').addEventListener('click', () => {
    controls.setScenario(meta.defaults);
    formChanged(controls.scenario, [], { immediate: true });
  });
  $('#run').addEventListener('click', () => run('click'));
  $('#controls-form').addEventListener('submit', (e) => e.preventDefault());
  $('#cancel').addEventListener('click', cancelRun);
  $('#run-reason').addEventListener('click', () => {
    const p = [...state.local, ...state.problems][0];
    if (p) controls.focusField(p.path);
  });
  document.addEventListener('keydown', (e) => {
    if ((e.ctrlKey || e.metaKey) && e.key === 'Enter') {
      e.preventDefault();
      run('click');
    }
  });
  // Share and export
  $('#share').addEventListener('click', () => openShare());
  $('#export-scenario').addEventListener('click', () => {
    const s = state.submitted ?? controls.scenario;
    download(new Blob([`${JSON.stringify(s, null, 2)}\n`], { type: 'application/json' }), 'mbkf-scenario.json');
  });
  $('#import-scenario').addEventListener('change', importScenario);
  $('#import-readings').addEventListener('change', (e) => {
    const file = e.target.files?.[0];
    e.target.value = '';
    if (file) observeFile(file);
  });
  // A CSV dropped anywhere on the page: the readings; a JSON: a scenario.
  document.addEventListener('dragover', (e) => {
    if (!e.dataTransfer?.types.includes('Files')) return;
    e.preventDefault();
    document.body.classList.add('dropping');
  });
  document.addEventListener('dragleave', (e) => {
    if (e.relatedTarget == null) document.body.classList.remove('dropping');
  });
  document.addEventListener('drop', (e) => {
    const file = e.dataTransfer?.files?.[0];
    document.body.classList.remove('dropping');
    if (!file) return;
    e.preventDefault();
    if (/\.json$/i.test(file.name)) importScenario({ target: { files: [file], value: '' } });
    else observeFile(file);
  });
  $('#readings-download').addEventListener('click', () => exportHistories('mbkf-estimates.csv'));
  for (const [id, kind, name, type] of [
    ['export-json', 'json', 'mbkf-results.json', 'application/json'],
    ['export-summary', 'summary-csv', 'mbkf-summary.csv', 'text/csv'],
    ['export-history', 'history-csv', 'mbkf-histories.csv', 'text/csv'],
  ]) {
    $(`#${id}`).addEventListener('click', (ev) => exportFile(ev.currentTarget, kind, name, type));
  }
  $('#open-full').href = fullUrl();
  $('#auto-run').checked = !EMBED && localStorage.getItem('mbkf.autorun') !== '0';
  $('#auto-run').addEventListener('change', (e) => localStorage.setItem('mbkf.autorun', e.target.checked ? '1' : '0'));
}

function exampleScenarios(meta) {
  const has = (set) => meta.sensorSets.some((s) => s.name === set);
  const list = [
    { label: 'Paper default: four-bar, encoder on the crank', patch: {} },
    { label: 'Four-bar, accelerometers at the crank tip (Figure 13)', patch: { sensors: 'accelerometers' }, need: 'accelerometers' },
    { label: 'Four-bar, gyroscope on the coupler', patch: { sensors: 'gyro-coupler' }, need: 'gyro-coupler' },
    { label: 'Five-bar, gyroscopes on the cranks (Table 5)', patch: { mechanism: 'five-bar', sensors: 'gyro-crank' }, need: 'gyro-crank' },
    {
      label: 'A fault at 60 s: 5 N m torque appears (adaptation)',
      patch: { duration: 120, sensors: 'gyro-crank', modelErrors: { onset: { time: 60, damping: 0, torque: 5 } } },
      need: 'gyro-crank',
    },
    { label: 'Heavier coupler in the model (mass +20 %)', patch: { modelErrors: { bars: [{ bar: 'coupler', massScale: 1.2, lengthScale: 1 }] } } },
    { label: 'Quick look: 30 s', patch: { duration: 30, warmup: 5 } },
  ];
  return list.filter((e) => !e.need || has(e.need));
}

function buildTabs() {
  const nav = $('#tabs');
  const panels = $('#views');
  for (const v of VIEWS) {
    const tab = h('button', {
      type: 'button',
      role: 'tab',
      id: `tab-${v.id}`,
      'aria-controls': `view-${v.id}`,
      'aria-selected': 'false',
      tabindex: '-1',
      text: v.title,
    });
    const panel = h('section', {
      role: 'tabpanel',
      id: `view-${v.id}`,
      'aria-labelledby': `tab-${v.id}`,
      class: 'view',
      'data-view': v.id,
      props: { hidden: true },
    });
    tab.addEventListener('click', () => showView(v.id));
    tab.addEventListener('keydown', (e) => {
      const i = VIEWS.indexOf(v);
      const j = e.key === 'ArrowRight' ? i + 1 : e.key === 'ArrowLeft' ? i - 1 : null;
      if (j == null) return;
      const next = VIEWS[(j + VIEWS.length) % VIEWS.length];
      showView(next.id);
      $(`#tab-${next.id}`).focus();
    });
    nav.append(tab);
    panels.append(panel);
    state.views.set(v.id, { panel, tab, instance: null, renderedFor: null, saved: Object.freeze({}) });
  }
  showView(state.view);
}

/** Formats an export of the shown result in a worker and downloads it. */
async function exportFile(btn, kind, name, type) {
  if (!state.result) return;
  btn.disabled = true;
  try {
    const text = await metaWorker.call('exportFile', { kind, result: state.result });
    download(new Blob([text], { type }), name);
  } catch (e) {
    notice(`Export failed: ${e.message}`, 'error');
  } finally {
    btn.disabled = false;
  }
}

const exportHistories = (name) => exportFile($('#readings-download'), 'history-csv', name, 'text/csv');

function showView(id) {
  const prev = state.views.get(state.view);
  if (prev && state.view !== id) prev.instance?.hide?.();
  update({ view: id });
  for (const [vid, v] of state.views) {
    const on = vid === id;
    v.tab.setAttribute('aria-selected', String(on));
    v.tab.tabIndex = on ? 0 : -1;
    v.panel.hidden = !on;
  }
  renderView(id);
  state.views.get(id).instance?.show?.();
  updateUrl();
  $('#open-full').href = fullUrl();
}

/** Renders view `id` for the current result if it is not drawn for it yet. */
function renderView(id) {
  const def = VIEWS.find((v) => v.id === id);
  const v = state.views.get(id);
  const needs = def.needsResult !== false;
  if (!needs) {
    if (!v.instance) v.instance = def.render(v.panel, context(v)) ?? {};
    return;
  }
  if (!state.result) {
    if (!v.renderedFor) replace(v.panel, h('p', { class: 'empty-view', text: state.running ? 'Computing…' : 'Run a scenario to see this view.' }));
    return;
  }
  if (v.renderedFor === state.result) return;
  v.instance?.destroy?.();
  v.instance = null;
  try {
    const t0 = performance.now();
    v.panel.dataset.drawn = '0';
    const rendered = state.result;
    v.instance = def.render(v.panel, context(v)) ?? {};
    (perf.viewRenderMs ??= {})[id] = Math.round(performance.now() - t0);
    // Charts are drawn one per task after render (plot.js later()); this
    // runs after the last of them.
    later(() => {
      if (v.renderedFor !== rendered) return;
      v.panel.dataset.drawn = '1';
      (perf.viewDrawnMs ??= {})[id] = Math.round(performance.now() - t0);
    });
  } catch (e) {
    console.warn(e);
    replace(v.panel, h('p', { class: 'error-box', text: `This view could not be drawn: ${e.message}` }));
  }
  v.renderedFor = state.result;
}

/** The view definition of view entry `v`. */
const def = (v) => VIEWS.find((d) => state.views.get(d.id) === v);

/** The ViewContext (views/common.js) of view entry `v`. */
function context(v) {
  return {
    result: state.result,
    meta: state.meta,
    saved: v.saved,
    save: (patch) => {
      v.saved = Object.freeze({ ...v.saved, ...patch });
    },
    still: EMBED && query.get('play') === '0',
    embed: EMBED,
    currentScenario: () => controls.scenario,
    submitted: state.submitted,
    isCurrent: (r) => r === state.result,
    validate,
    params: () => Object.fromEntries((def(v).params ?? []).filter((k) => k in state.viewParams).map((k) => [k, state.viewParams[k]])),
    setParams: (patch) => {
      const next = { ...state.viewParams };
      for (const [k, val] of Object.entries(patch)) {
        if (!(def(v).params ?? []).includes(k)) throw new Error(`view ${def(v).id} does not own the URL parameter ${k}`);
        if (val == null) delete next[k];
        else next[k] = String(val);
      }
      update({ viewParams: Object.freeze(next) });
      updateUrl();
      $('#open-full').href = fullUrl();
    },
    notice,
    /** A run of every method in sequence on one worker (clean timings); summaries only. */
    runOnOneWorker: (scenario) => {
      if (state.running) return Promise.reject(new Error('a run is going on'));
      return runWorkers[0].call('summary', { scenario });
    },
  };
}

// ---------------------------------------------------------------- form and validation

let validateTimer = 0;
let autorunTimer = 0;
let validateSeq = 0;

function formChanged(_scenario, local, { immediate = false } = {}) {
  update({ local });
  updateRunButton();
  setFormState('checking');
  clearTimeout(validateTimer);
  validateTimer = setTimeout(
    async () => {
      const ok = await checkForm();
      if (ok && $('#auto-run').checked) {
        clearTimeout(autorunTimer);
        setAutorun(true);
        autorunTimer = setTimeout(() => run('auto'), immediate ? 0 : AUTORUN_DELAY_MS);
      }
    },
    immediate ? 0 : VALIDATE_DELAY_MS,
  );
}

/** Validates the form's scenario; shows the problems; true when it can run. */
async function checkForm() {
  const seq = ++validateSeq;
  const scenario = clone(controls.scenario);
  setFormState('checking');
  const problems = state.local.length ? [] : await validate(scenario);
  if (seq !== validateSeq) return false;
  update({ problems });
  const unplaced = controls.showProblems(problems);
  const general = $('#form-problems');
  replace(
    general,
    unplaced.map((p) => h('li', { text: p.path ? `${p.path}: ${p.message}` : p.message })),
  );
  general.hidden = !unplaced.length;
  updateRunButton();
  if (!problems.length && !state.local.length) updateUrl();
  markStale();
  const ok = !problems.length && !state.local.length;
  // A later edit is checked again: only the last check sets the state.
  if (seq === validateSeq) setFormState(ok ? 'valid' : 'invalid');
  return ok;
}

/**
 * The API's problems of a scenario (validateScenario never throws for a
 * bad one: a failure here is the worker's, reported as one problem).
 */
async function validate(scenario) {
  try {
    return await metaWorker.call('validate', { scenario });
  } catch (e) {
    return [{ path: '', message: e.message }];
  }
}

function updateRunButton() {
  const issues = [...state.local, ...state.problems];
  const btn = $('#run');
  const reason = $('#run-reason');
  btn.disabled = issues.length > 0;
  if (issues.length) {
    const first = issues[0];
    reason.textContent = `Can’t run: ${issues.length === 1 ? '' : `${issues.length} problems, first: `}${controls.labelFor(first.path)} — ${first.message}`;
    reason.hidden = false;
    btn.title = reason.textContent;
  } else {
    reason.textContent = '';
    reason.hidden = true;
    btn.title = 'Run this scenario (Ctrl+Enter)';
  }
}

function markStale() {
  const valid = !state.problems.length && !state.local.length;
  const stale = valid && state.result && state.submitted && canonical(state.submitted) !== canonical(controls.scenario);
  $('#stale').hidden = !stale || state.running;
}

// ---------------------------------------------------------------- URL

function updateUrl() {
  if (EMBED || !state.meta) return;
  const params = new URLSearchParams();
  if (state.view !== DEFAULT_VIEW) params.set('view', state.view);
  const ok = !state.problems.length && !state.local.length;
  const s = ok ? encodeScenario(controls.scenario, state.meta.defaults) : readParams(location.hash).get('s');
  if (s) params.set('s', s);
  for (const [k, v] of Object.entries(state.viewParams)) params.set(k, v);
  const hash = params.toString();
  const url = `${location.pathname}${location.search}${hash ? `#${hash}` : ''}`;
  if (url !== `${location.pathname}${location.search}${location.hash}`) history.replaceState(null, '', url);
}

/** The URL of the page for the current scenario (optionally embed mode with a view). */
function shareUrl({ embed = false, view = state.view } = {}) {
  const base = new URL('.', location.href);
  const s = encodeScenario(state.submitted ?? controls.scenario, state.meta.defaults);
  const hash = new URLSearchParams();
  if (!embed && view !== DEFAULT_VIEW) hash.set('view', view);
  if (s) hash.set('s', s);
  for (const [k, v] of Object.entries(state.viewParams)) hash.set(k, v);
  if (embed) {
    base.search = `?embed=1&view=${encodeURIComponent(view)}`;
  }
  base.hash = hash.toString();
  return base.href;
}

function fullUrl() {
  return state.meta ? shareUrl({ embed: false }) : location.href.replace(/[?&]embed=1/, '');
}

window.addEventListener('hashchange', async () => {
  if (EMBED) return;
  const hash = readParams(location.hash);
  const v = hash.get('view');
  if (v && v !== state.view && VIEWS.some((x) => x.id === v)) showView(v);
  const s = hash.get('s');
  const current = encodeScenario(controls.scenario, state.meta.defaults);
  if ((s ?? '') === current) return;
  try {
    const sc = s ? decodeScenario(s, state.meta.defaults) : clone(state.meta.defaults);
    const problems = await validate(sc);
    if (problems.length) throw new Error(`its scenario is invalid (${problems[0].path}: ${problems[0].message})`);
    controls.setScenario(sc);
    formChanged(controls.scenario, [], { immediate: true });
  } catch (e) {
    notice(`This link could not be used: ${e.message}. The scenario was left as it was.`, 'warn');
  }
});

// ---------------------------------------------------------------- runs

function setRunning(on) {
  // The current view's animation would compete with the workers for the
  // cores (and its results are about to be replaced): pause it meanwhile.
  const v = state.views.get(state.view)?.instance;
  if (on && !state.running) v?.hide?.();
  update({ running: on });
  if (on) setPageState('running');
  document.body.classList.toggle('running', on);
  $('#cancel').hidden = !on;
  $('#progress').hidden = !on;
  markStale();
}

function cancelRun() {
  if (!state.running) return;
  update({ runToken: state.runToken + 1 });
  for (const w of runWorkers) if (w.busy) w.restart();
  setRunning(false);
  setPageState('cancelled');
  state.views.get(state.view)?.instance?.show?.();
  setStatus(state.result ? 'Cancelled; the results shown are from the previous run.' : 'Cancelled.');
}

/**
 * Runs the form's scenario: its three simulations, or with `readings`
 * ({name, csv}) the observers on those recorded readings (observeReadings,
 * docs/READINGS.md), on one worker.
 */
async function run(reason, readings = null) {
  clearTimeout(autorunTimer);
  setAutorun(false);
  if (!(await checkForm())) {
    if (reason === 'click' || readings) controls.focusField([...state.local, ...state.problems][0]?.path ?? '');
    if (readings) notice(`${readings.name} was not read: the scenario in the form has a problem (see the run button).`, 'warn');
    return;
  }
  if (state.running) for (const w of runWorkers) if (w.busy) w.restart(); // a new run replaces the one going on
  update({ runToken: state.runToken + 1 });
  const token = state.runToken;
  const scenario = clone(controls.scenario);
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
    update({ result, submitted: scenario });
    performance.mark('mbkf:received');
    renderSummary();
    renderReadingsInfo();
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
    state.views.get(state.view)?.instance?.show?.();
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

function runWhenVisible() {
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

// ---------------------------------------------------------------- readings

/** Reads a readings CSV file and observes it with the form's scenario. */
async function observeFile(file) {
  let csv;
  try {
    csv = await file.text();
  } catch (e) {
    notice(`Could not read ${file.name}: ${e.message}.`, 'error');
    return;
  }
  await run('readings', { name: file.name, csv });
}

/** What the shown result observed: the readings file, or nothing for a simulation. */
function renderReadingsInfo() {
  const box = $('#readings-info');
  const r = state.result;
  const info = r?.readings;
  document.body.dataset.source = info ? 'readings' : 'simulation';
  box.hidden = !info;
  if (!info) return;
  const sensors = r.labels.sensors ?? [];
  const counts = info.readings.map((n, i) => `${sensors[i] ?? `sensor ${i}`}: ${n.toLocaleString('en')}`).join(', ');
  const truth = info.truthColumns.length
    ? `truth columns ${info.truthColumns.join(', ')} (RMSE only where the file gives the truth)`
    : 'no truth columns, so no RMSE and no ground truth in the views';
  replace(
    $('#readings-text'),
    h('strong', { text: `Your readings: ${r.readingsFile ?? 'file'}` }),
    h('span', { text: ` — ${info.rows.toLocaleString('en')} rows over ${num(info.duration, 4)} s (readings per sensor: ${counts}); ${truth}.` }),
  );
}

// ---------------------------------------------------------------- summary strip

function renderSummary() {
  const r = state.result;
  const strip = $('#summary');
  const dofs = r.labels.dofs;
  const lv = [
    ['position', 'rad'],
    ['velocity', 'rad/s'],
    ['acceleration', 'rad/s²'],
    ['force', 'N m'],
  ];
  const many = dofs.length > 1;
  strip.classList.toggle('many', many);
  const parallel = (r.workers ?? 1) > 1;
  replace(
    strip,
    r.methods.map((m) =>
      h(
        'div',
        { class: `method-card method-${m.method}`, 'data-method': m.method },
        h('div', { class: 'method-name' }, h('span', { class: `swatch method-${m.method}`, 'aria-hidden': 'true' }), m.method),
        h(
          'table',
          { class: 'card-table' },
          many
            ? h(
                'thead',
                {},
                h(
                  'tr',
                  {},
                  h('th', { text: '' }),
                  dofs.map((d) => h('th', { text: d.replace(/-crank$/, '') })),
                  h('th', { text: '' }),
                ),
              )
            : null,
          h(
            'tbody',
            {},
            lv.map(([k, u]) =>
              h(
                'tr',
                {},
                h('th', { scope: 'row', text: k }),
                dofs.map((_, i) =>
                  h('td', { class: 'num', 'data-testid': i === 0 ? `rmse-${k}` : null, 'data-value': String(m.rmse[k][i]), text: num(m.rmse[k][i], 3) }),
                ),
                h('td', { class: 'unit', text: u }),
              ),
            ),
          ),
        ),
        h('div', {
          class: 'method-cost',
          text: `observer ${seconds(m.observerSeconds)}${!parallel && m.costRatio != null && m.method !== 'errorEKF' ? ` (${num(m.costRatio, 3)}× errorEKF)` : ''}`,
        }),
      ),
    ),
  );
  strip.prepend(h('div', { class: 'summary-head' }, h('span', { text: `RMSE after warm-up (t ≥ ${r.scenario.warmup} s)` })));
}

// ---------------------------------------------------------------- sharing

function openShare() {
  const dlg = $('#share-dialog');
  const link = shareUrl();
  const viewSel = $('#embed-view');
  if (!viewSel.options.length) for (const v of VIEWS) viewSel.append(h('option', { value: v.id, text: v.title }));
  viewSel.value = state.view;
  const update = () => {
    const src = shareUrl({ embed: true, view: viewSel.value });
    const title = `mbkf playground: ${VIEWS.find((v) => v.id === viewSel.value)?.title ?? ''}`;
    $('#embed-code').value = `<iframe src="${attr(src)}" title="${attr(title)}" width="100%" height="560" style="border:0" loading="lazy"></iframe>`;
  };
  $('#share-link').value = link;
  for (const f of [$('#share-link'), $('#embed-code')]) f.onfocus = () => f.select();
  update();
  viewSel.onchange = update;
  dlg.showModal();
}

const attr = (s) => s.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');

for (const [btn, field] of [
  ['#copy-link', '#share-link'],
  ['#copy-embed', '#embed-code'],
]) {
  document.querySelector(btn)?.addEventListener('click', async (e) => {
    const text = $(field).value;
    const b = e.currentTarget;
    try {
      await navigator.clipboard.writeText(text);
      b.textContent = 'Copied ✓';
    } catch {
      $(field).select();
      b.textContent = 'Selected: press Ctrl+C';
    }
    setTimeout(() => (b.textContent = 'Copy'), 2000);
  });
}

async function importScenario(e) {
  const file = e.target.files?.[0];
  e.target.value = '';
  if (!file) return;
  try {
    if (file.size > 1 << 20) throw new Error('the file is larger than 1 MB');
    const parsed = JSON.parse(await file.text());
    if (!isObject(parsed)) throw new Error('it is not a JSON object');
    const sc = merge(state.meta.defaults, parsed);
    controls.setScenario(sc);
    formChanged(controls.scenario, [], { immediate: true });
    notice(`Loaded ${file.name}.`, 'info');
  } catch (err) {
    notice(`Could not open ${file.name}: ${err.message}.`, 'error');
  }
}

// ---------------------------------------------------------------- notices

function setStatus(text) {
  $('#status').textContent = text;
}

function notice(text, kind = 'info') {
  const close = h('button', { type: 'button', class: 'small ghost', 'aria-label': 'Dismiss', text: '×' });
  const n = h('div', { class: `notice ${kind}`, role: kind === 'error' ? 'alert' : 'status' }, h('span', { text }), close);
  close.addEventListener('click', () => n.remove());
  $('#notices').append(n);
}

function fatal(text) {
  setPageState('fatal');
  perf.errors.push(text);
  setStatus('');
  notice(text, 'error');
}
