// The page's URL: the hash keeps the view, the scenario (`s`, a diff from
// the defaults) and the views' own parameters, so that a link reproduces
// the page; share links and the embed's "open full" link are built here.
import { $ } from './dom.js';
import { clone, encodeScenario, decodeScenario, readParams } from './scenario.js';
import { EMBED, controls, state } from './state.js';
import { DEFAULT_VIEW, isView, showView } from './tabs.js';
import { formValid, loadScenario, validate } from './form.js';
import { notice } from './notices.js';

/** Writes the view, the form's scenario (when valid) and the views' parameters into the URL's hash. */
export function updateUrl() {
  if (EMBED || !state.meta) return;
  const params = new URLSearchParams();
  if (state.view !== DEFAULT_VIEW) params.set('view', state.view);
  const s = formValid() ? encodeScenario(controls.scenario, state.meta.defaults) : readParams(location.hash).get('s');
  if (s) params.set('s', s);
  for (const [k, v] of Object.entries(state.viewParams)) params.set(k, v);
  const hash = params.toString();
  const url = `${location.pathname}${location.search}${hash ? `#${hash}` : ''}`;
  if (url !== `${location.pathname}${location.search}${location.hash}`) history.replaceState(null, '', url);
}

/** The URL and the "open full" link, after the view or its parameters changed. */
export function updateLinks() {
  updateUrl();
  $('#open-full').href = fullUrl();
}

/** The URL of the page for the current scenario (optionally embed mode with a view). */
export function shareUrl({ embed = false, view = state.view } = {}) {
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

/** Follows the hash when the user edits it or goes back: its view and its scenario. */
export function followHash() {
  window.addEventListener('hashchange', async () => {
    if (EMBED) return;
    const hash = readParams(location.hash);
    const v = hash.get('view');
    if (v && v !== state.view && isView(v)) showView(v);
    const s = hash.get('s');
    const current = encodeScenario(controls.scenario, state.meta.defaults);
    if ((s ?? '') === current) return;
    try {
      const sc = s ? decodeScenario(s, state.meta.defaults) : clone(state.meta.defaults);
      const problems = await validate(sc);
      if (problems.length) throw new Error(`its scenario is invalid (${problems[0].path}: ${problems[0].message})`);
      loadScenario(sc);
    } catch (e) {
      notice(`This link could not be used: ${e.message}. The scenario was left as it was.`, 'warn');
    }
  });
}
