// The views as tabs: showing one (it follows state.view), drawing it for
// the shown result, and the context a view gets (the contract in
// views/common.js; the list in views/index.js).
import { h, $, replace } from './dom.js';
import { later } from './plot.js';
import { EMBED, perf, query, runWorkers, state, subscribe, update } from './state.js';
import { validate } from './form.js';
import { notice } from './notices.js';
import { VIEWS } from './views/index.js';

export function buildTabs() {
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
  // The shown view follows state.view, whoever sets it (a tab, the URL).
  subscribe(['view'], (now, before) => {
    before.views.get(before.view)?.instance?.hide?.();
    present(now.view);
  });
  present(state.view);
}

/** Shows view `id` (its tab selected, drawn for the current result). */
export function showView(id) {
  if (id === state.view) present(id);
  else update({ view: id });
}

function present(id) {
  for (const [vid, v] of state.views) {
    const on = vid === id;
    v.tab.setAttribute('aria-selected', String(on));
    v.tab.tabIndex = on ? 0 : -1;
    v.panel.hidden = !on;
  }
  renderView(id);
  state.views.get(id).instance?.show?.();
}

/** Renders view `id` for the current result if it is not drawn for it yet. */
export function renderView(id) {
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

/** The shown view's hooks (views/common.js ViewInstance), if it is drawn. */
export const shownView = () => state.views.get(state.view)?.instance;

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
    currentScenario: () => state.scenario,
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
    },
    notice,
    /** A run of every method in sequence on one worker (clean timings); summaries only. */
    runOnOneWorker: (scenario) => {
      if (state.running) return Promise.reject(new Error('a run is going on'));
      return runWorkers[0].call('summary', { scenario });
    },
  };
}
