// The form's life: examples and reset, the API's validation of every edit
// (the problems at their fields, the run button's reason), the automatic
// run after an edit, and whether the shown result is stale. The form's
// scenario goes into the state (state.scenario) at every edit.
import { h, $, replace } from './dom.js';
import { clone, scenarioOver, canonical } from './scenario.js';
import { EMBED, controls, firstIssue, formIssues, formValid, metaWorker, setAutorun, setFormState, state, subscribe, update } from './state.js';

const VALIDATE_DELAY_MS = 120;
const AUTORUN_DELAY_MS = 500;

let validateTimer = 0;
let autorunTimer = 0;
let validateSeq = 0;

// The run command (app.js, through wireForm), for the automatic run.
let runScenario = null;

/**
 * Wires the examples, Reset, the run button's reason, the automatic-run
 * switch and the stale marker; `load(scenario)` puts a scenario chosen by
 * the user in the form, `run(reason)` runs the form's scenario.
 */
export function wireForm({ load, run }) {
  runScenario = run;
  const meta = state.meta;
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
    if (e) load(scenarioOver(meta.defaults, e.patch));
  });
  $('#reset').addEventListener('click', () => load(meta.defaults));
  $('#controls-form').addEventListener('submit', (e) => e.preventDefault());
  $('#run-reason').addEventListener('click', () => {
    const p = firstIssue();
    if (p) controls.focusField(p.path);
  });
  $('#auto-run').checked = !EMBED && localStorage.getItem('mbkf.autorun') !== '0';
  $('#auto-run').addEventListener('change', (e) => localStorage.setItem('mbkf.autorun', e.target.checked ? '1' : '0'));
  // Checked after each check of the form and around each run.
  subscribe(['problems', 'running', 'result', 'submitted'], markStale);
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

/** Puts `scenario` (an example, the defaults, a file, a link) in the form and checks it now. */
export function loadScenario(scenario) {
  setFormScenario(scenario);
  formChanged([], { immediate: true });
}

/** Rebuilds the form on `scenario` (not checked: the caller checks it). */
export function setFormScenario(scenario) {
  controls.setScenario(scenario);
  update({ scenario: clone(controls.scenario), local: [] });
}

/**
 * After an edit (`local`: the fields that do not parse): the check after a
 * short delay, then the automatic run if it is on and the form is valid.
 */
export function formChanged(local, { immediate = false } = {}) {
  update({ scenario: clone(controls.scenario), local });
  updateRunButton();
  setFormState('checking');
  clearTimeout(validateTimer);
  validateTimer = setTimeout(
    async () => {
      const ok = await checkForm();
      if (ok && $('#auto-run').checked) {
        clearTimeout(autorunTimer);
        setAutorun(true);
        autorunTimer = setTimeout(() => runScenario('auto'), immediate ? 0 : AUTORUN_DELAY_MS);
      }
    },
    immediate ? 0 : VALIDATE_DELAY_MS,
  );
}

/** Drops a scheduled automatic run (a run starts now). */
export function cancelAutorun() {
  clearTimeout(autorunTimer);
  setAutorun(false);
}

/** Validates the form's scenario; shows the problems; true when it can run (the URL follows, url.js). */
export async function checkForm() {
  const seq = ++validateSeq;
  const scenario = clone(state.scenario);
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
  const ok = formValid();
  // A later edit is checked again: only the last check sets the state.
  if (seq === validateSeq) setFormState(ok ? 'valid' : 'invalid');
  return ok;
}

/**
 * The API's problems of a scenario (validateScenario never throws for a
 * bad one: a failure here is the worker's, reported as one problem).
 */
export async function validate(scenario) {
  try {
    return await metaWorker.call('validate', { scenario });
  } catch (e) {
    return [{ path: '', message: e.message }];
  }
}

function updateRunButton() {
  const issues = formIssues();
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

/** Shows "stale" when the valid form differs from the shown result's scenario (not during a run). */
function markStale() {
  const stale = formValid() && state.result && state.submitted && canonical(state.submitted) !== canonical(state.scenario);
  $('#stale').hidden = !stale || state.running;
}
