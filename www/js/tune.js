// "Tune for this scenario": the core's tuneScenario (docs/API.md; the
// search of docs/ALGORITHMS.md, "Tuning on any scenario") on the form's
// scenario, its methods spread over workers, with progress and Cancel (the
// call's AbortSignal, worker.js `abort`), the result as a table, and the
// tuned values written into the form and so into the link. One panel in
// the Observers view, one under the run bar after the editor's Use.
import { h, replace } from './dom.js';
import { CancelledError, WasmWorker, poolSize } from './api.js';
import { clone, isObject } from './scenario.js';
import { num, unit as fmtUnit, seconds, asDofsUnit } from './format.js';
import { controls, formIssues, state, subscribe } from './state.js';
import { loadScenario } from './form.js';
import { dofKindsOf } from './meta.js';

/**
 * `methods` in at most `n` groups, one tuning on a worker each. Each
 * method's search is its own (the runs carry only the methods tuned), so
 * any grouping gives the same values; dealt round-robin so that the
 * slow filters of the table's end (UKF, CEKF) do not share a worker.
 */
export function tuneGroups(methods, n) {
  const k = Math.max(1, Math.min(n, methods.length));
  const groups = Array.from({ length: k }, () => []);
  methods.forEach((m, i) => groups[i % k].push(m));
  return groups.filter((g) => g.length);
}

/** The tunings of the groups as one: the methods in the scenario's order, the patches merged, the runs added. */
export function mergeTunings(scenario, parts) {
  const methods = parts.flatMap((p) => p.methods);
  const order = scenario.methods ?? [];
  methods.sort((a, b) => order.indexOf(a.method) - order.indexOf(b.method));
  const filter = {};
  for (const p of parts) for (const [key, values] of Object.entries(p.patch?.filter ?? {})) filter[key] = { ...filter[key], ...values };
  return { score: parts[0]?.score, methods, patch: { filter }, runs: parts.reduce((a, p) => a + (p.runs ?? 0), 0) };
}

/**
 * `scenario` with the tuned values of `patch` (tuneScenario's): a
 * per-method object merged key by key, a number (every method) replaced by
 * the tuned methods' values (every method of the scenario is tuned, and
 * only CEKF and CEKF_TR read a reading time).
 */
export function withTuning(scenario, patch) {
  const s = clone(scenario);
  s.filter ??= {};
  for (const [key, tuned] of Object.entries(patch.filter ?? {})) {
    const was = s.filter[key];
    s.filter[key] = isObject(was) ? { ...was, ...tuned } : { ...tuned };
  }
  return s;
}

/**
 * Tunes `scenario` on `size` workers; `onProgress(fraction, stage)`.
 * Returns {done, cancel}: `done` resolves with the merged tuning (or
 * rejects with the core's error, or CancelledError); `cancel()` aborts
 * each worker's signal, which the core reads between runs.
 */
export function startTuning(scenario, { size = poolSize(), onProgress } = {}) {
  const groups = tuneGroups(scenario.methods ?? [], size);
  const workers = groups.map((_, i) => new WasmWorker(`mbkf-tune-${i}`));
  const fractions = groups.map(() => 0);
  const total = groups.reduce((a, g) => a + g.length, 0);
  let cancelled = false;
  const calls = groups.map((methods, i) =>
    workers[i].call(
      'tune',
      { scenario, methods },
      {
        onProgress: (f, stage) => {
          fractions[i] = f;
          onProgress?.(fractions.reduce((a, x, j) => a + x * groups[j].length, 0) / total, stage);
        },
      },
    ),
  );
  const done = Promise.all(calls)
    .then((parts) => mergeTunings(scenario, parts))
    .catch((e) => {
      throw cancelled || e?.kind === 'cancelled' || e instanceof CancelledError ? new CancelledError() : e;
    })
    .finally(() => workers.forEach((w) => w.terminate()));
  return {
    done,
    cancel() {
      cancelled = true;
      for (const w of workers) w.call('abort').catch(() => {});
    },
  };
}

/** How a field's search ended: its value with its unit, in the units of DOFs of `kinds` (m²/s⁴ for a slider's). */
const valueText = (f, kinds) => (f ? `${num(f.chosen, 3)} ${fmtUnit(asDofsUnit(f.unit, kinds))}` : '–');

/** The judged score on the judging seeds: mean ± std (1: as good as the scenario's own values). */
const judgedText = (m) => (m.judgedScore ? `${num(m.judgedScore.mean, 3)} ± ${num(m.judgedScore.std, 2)}` : '–');

/** The result's table: method, the values chosen, the judged score; `kinds`: the tuned mechanism's DOF kinds. */
export function tuningTable(t, kinds = []) {
  const anyReading = t.methods.some((m) => m.readingTime);
  return h(
    'table',
    { class: 'data tune-table' },
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        h('th', { text: 'Method' }),
        h('th', { text: 'Plant noise chosen' }),
        anyReading ? h('th', { text: 'Reading time chosen' }) : null,
        h('th', {
          text: `Judged score (${t.score === 'nll' ? 'NLL' : 'RMSE ratio'})`,
          title: 'Over seeds 2–10, against the scenario’s own values: below 1 is better',
        }),
      ),
    ),
    h(
      'tbody',
      {},
      t.methods.map((m) =>
        h(
          'tr',
          { 'data-method': m.method },
          h('td', { text: m.method }),
          h('td', { text: valueText(m.plantNoise, kinds) }),
          anyReading ? h('td', { text: valueText(m.readingTime, kinds) }) : null,
          h('td', { text: judgedText(m) }),
        ),
      ),
    ),
  );
}

/** Shows the tuning's field problems at the form's fields (kept until the form is next checked). */
function showAtFields(problems) {
  for (const p of problems) {
    const path = controls?.fieldFor(p.path);
    const f = path && controls.fields.get(path);
    if (!f) continue;
    f.error.textContent = [f.error.textContent, `Tuning: ${p.message}`].filter(Boolean).join('; ');
    f.wrap.classList.add('invalid');
  }
}

/**
 * The panel: Tune, Cancel, progress, the status and the result's table.
 * `onRerun(patch)`, when given, adds a button that reruns its view's
 * figures with the tuned values. `el` is the panel; `el.dataset.tune` is
 * idle, running, done, cancelled or failed (for tests and CSS).
 */
export class TunePanel {
  constructor({ id, onRerun = null, rerunLabel = 'Rerun the figures with these values' }) {
    this.tuneBtn = h('button', { type: 'button', id: `${id}-run`, text: 'Tune for this scenario' });
    this.cancelBtn = h('button', { type: 'button', id: `${id}-cancel`, text: 'Cancel', props: { hidden: true } });
    this.bar = h('progress', { max: '1', props: { value: 0, hidden: true } });
    this.status = h('span', { class: 'status-text', role: 'status', 'aria-live': 'polite' });
    this.result = h('div', { class: 'tune-result' });
    this.applyBtn = h('button', { type: 'button', id: `${id}-apply`, class: 'small', text: 'Apply', props: { hidden: true } });
    this.rerunBtn = onRerun ? h('button', { type: 'button', id: `${id}-rerun`, class: 'small', text: rerunLabel, props: { hidden: true } }) : null;
    this.el = h(
      'div',
      { class: 'tune-panel', id, 'data-tune': 'idle' },
      h('div', { class: 'tune-bar' }, this.tuneBtn, this.cancelBtn, this.bar, this.status),
      h('p', {
        class: 'note',
        text: 'Searches each method’s plant noise (and CEKF’s reading time) on this scenario’s own linkage, sensors and model errors, judged on nine more noise seeds; the values chosen go into the form and the link.',
      }),
      this.result,
      this.applyBtn,
      this.rerunBtn,
    );
    this.tuneBtn.addEventListener('click', () => this.tune());
    this.cancelBtn.addEventListener('click', () => this.job?.cancel());
    this.applyBtn.addEventListener('click', () => {
      if (state.local.length) this.status.textContent = `Fix ${state.local[0].path} first: ${state.local[0].message}.`;
      else this.apply();
    });
    this.rerunBtn?.addEventListener('click', () => this.last && onRerun(this.last.patch));
    this.unsubscribe = subscribe(['problems', 'local', 'scenario'], () => this.refresh());
    this.refresh();
  }

  /** Tune is offered while the form is valid and nothing is tuning. */
  refresh() {
    const issue = formIssues()[0];
    this.tuneBtn.disabled = !!this.job || !!issue || !state.scenario?.methods?.length;
    this.tuneBtn.title = issue ? `Fix the form first: ${issue.path || 'scenario'}: ${issue.message}` : '';
  }

  async tune() {
    const scenario = clone(state.scenario);
    const t0 = performance.now();
    this.job = startTuning(scenario, {
      onProgress: (f, stage) => {
        this.bar.value = f;
        this.status.textContent = `Tuning… ${Math.round(f * 100)} %${stage ? ` (${stage})` : ''}`;
      },
    });
    this.setRunning(true);
    this.status.textContent = `Tuning ${scenario.methods.length} method${scenario.methods.length > 1 ? 's' : ''}…`;
    let end = 'done';
    try {
      const t = await this.job.done;
      this.last = t;
      replace(this.result, tuningTable(t, dofKindsOf(state.meta, scenario.mechanism)));
      const took = `Tuned in ${t.runs} runs (${seconds((performance.now() - t0) / 1000)})`;
      // Text typed meanwhile that does not parse would be lost by a reload of the form: it waits for Apply.
      if (state.local.length) {
        this.applyBtn.hidden = false;
        this.status.textContent = `${took}; the form has text that does not parse (${state.local[0].path}): fix it, then Apply.`;
      } else this.apply(took);
    } catch (e) {
      end = e instanceof CancelledError ? 'cancelled' : 'failed';
      this.status.textContent = e instanceof CancelledError ? 'Cancelled; the form is as it was.' : `Tuning failed: ${describe(e)}`;
      if (end === 'failed') showAtFields(e.problems ?? []);
    } finally {
      this.job = null;
      this.setRunning(false);
      this.el.dataset.tune = end;
    }
  }

  /** Writes the last tuning's values over what the form holds now (it may have changed meanwhile). */
  apply(took = 'Tuned') {
    loadScenario(withTuning(state.scenario, this.last.patch));
    this.applyBtn.hidden = true;
    if (this.rerunBtn) this.rerunBtn.hidden = false;
    this.status.textContent = `${took}; the values are in the form.`;
  }

  setRunning(on) {
    this.el.dataset.tune = on ? 'running' : this.el.dataset.tune;
    if (on) this.applyBtn.hidden = true;
    this.cancelBtn.hidden = !on;
    this.bar.hidden = !on;
    this.bar.value = 0;
    this.refresh();
  }

  destroy() {
    this.job?.cancel();
    this.unsubscribe();
  }
}

/** An error with its field problems, each at its path. */
function describe(e) {
  const ps = e?.problems ?? [];
  return ps.length ? ps.map((p) => `${p.path || 'scenario'}: ${p.message}`).join('; ') : (e?.message ?? String(e));
}

/**
 * The panel under the run bar that the editor's Use opens (a drawn
 * linkage has no tuned values of its own): in `box`, with a close button.
 */
export function wireTuneOffer(box) {
  let panel = null;
  return () => {
    if (!panel) {
      panel = new TunePanel({ id: 'tune-offer' });
      const close = h('button', { type: 'button', class: 'small ghost', 'aria-label': 'Close the tuning', text: '×' });
      close.addEventListener('click', () => (box.hidden = true));
      replace(box, h('div', { class: 'tune-offer-head' }, h('strong', { text: 'Tune the methods for this mechanism?' }), close), panel.el);
    }
    box.hidden = false;
  };
}
