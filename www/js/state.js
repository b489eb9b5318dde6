// What every part of the page shares: the page's state and its
// subscribers, the states tests and CSS wait on, the URL's query, the
// workers and the form.
import { WasmWorker, runWorkerCount } from './api.js';
import { readParams } from './scenario.js';

// Measurements for docs/PLAYGROUND.md and the browser tests.
export const perf = (window.__mbkf = { runs: [], longTasks: [], errors: [], ready: false, state: 'booting' });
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
export function setPageState(s) {
  perf.state = s;
  document.body.dataset.state = s;
}
export const setFormState = (s) => (document.body.dataset.form = s);
export const setAutorun = (on) => (document.body.dataset.autorun = on ? 'scheduled' : 'idle');

export const query = readParams(location.search);
export const EMBED = query.get('embed') === '1';

// The page's state: replaced as a whole by update(), never written field
// by field (it is frozen), so that every change is one visible call; the
// parts that show a key subscribe to it (subscribe below).
export let state = Object.freeze({
  meta: null,
  scenario: null, // the form's scenario (a copy; controls.js edits its own)
  result: null, // the displayed result
  submitted: null, // the scenario of the displayed result, as sent
  problems: [], // API problems of the form's scenario
  local: [], // unparsable fields
  running: false,
  runToken: 0,
  view: null, // the shown view's id (tabs.js)
  views: new Map(), // id -> {panel, tab, instance, renderedFor, saved}
  // The views' own URL parameters (a view's `params`), as in the URL:
  // kept in every URL the page writes so that a link reproduces them.
  viewParams: Object.freeze({}),
});

const subscribers = [];

/**
 * Calls `fn(state, previous)` after every update() that changes one of
 * `keys` (a key changes when its value is not the same object or value).
 * Returns the function that ends the subscription.
 */
export function subscribe(keys, fn) {
  const entry = { keys: new Set(keys), fn };
  subscribers.push(entry);
  return () => subscribers.splice(subscribers.indexOf(entry), 1);
}

/** Replaces the fields of `patch` in the page's state and notifies the subscribers of the keys that changed. */
export function update(patch) {
  const previous = state;
  const changed = Object.keys(patch).filter((k) => previous[k] !== patch[k]);
  state = Object.freeze({ ...state, ...patch });
  if (!changed.length) return;
  for (const s of [...subscribers]) if (changed.some((k) => s.keys.has(k))) s.fn(state, previous);
}

/** The form's problems: the fields that do not parse, then the API's. */
export const formIssues = () => [...state.local, ...state.problems];

/** The form's first problem, or undefined when it can run. */
export const firstIssue = () => formIssues()[0];

/** Whether the form's scenario can run (as last checked). */
export const formValid = () => formIssues().length === 0;

/** The worker for metadata, validation and export formatting. */
export const metaWorker = new WasmWorker('mbkf-meta');
// ?workers=N (1 to 3) overrides how many workers share a run's methods.
const forcedWorkers = Number(query.get('workers'));
/** The workers that share a run's methods. */
export const runWorkers = Array.from(
  { length: forcedWorkers >= 1 && forcedWorkers <= 3 ? Math.floor(forcedWorkers) : runWorkerCount() },
  (_, i) => new WasmWorker(`mbkf-run-${i}`),
);

/** The form (controls.js), from the start-up on. */
export let controls = null;
export function setControls(c) {
  controls = c;
}
