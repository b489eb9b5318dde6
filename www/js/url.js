// The page's URL: the hash keeps the view, the scenario (`s`, a diff from
// the defaults) and the views' own parameters, so that a link reproduces
// the page; share links and the embed's "open full" link are built here.
//
// `#s=` has two forms (scenario.js): the compact one (base64url of the
// JSON) and the readable one (the JSON itself, which a person can write by
// hand). The page writes the form the URL already had, so a hand-written
// link stays readable while its scenario is edited.
import { $ } from './dom.js';
import { canonical, clone, decodeScenario, encodeScenario, encodeScenarioJson, isJsonForm, rawParam, readParams, readableLink } from './scenario.js';
import { EMBED, formValid, state, subscribe } from './state.js';
import { DEFAULT_VIEW, isView } from './views/index.js';
import { validate } from './form.js';
import { notice } from './notices.js';

/** Longest part of a link's JSON quoted in a notice (characters). */
const QUOTE_MAX = 300;

// A link that could not be used, as the user wrote it: kept in the URL
// while the form still shows the scenario it fell back to, so that the
// text can be corrected in the address bar rather than typed again.
let kept = null; // {raw, scenario: canonical JSON of the form's scenario}

/** The `#s=` value of scenario `sc` in the compact or the readable (JSON) form. */
const linkValue = (sc, json) => (json ? encodeScenarioJson : encodeScenario)(sc, state.meta.defaults);

/** A hash from [key, value] pairs; the `s` value goes in as it is (it is already URL-safe). */
function joinHash(pairs) {
  return pairs
    .filter(([, v]) => v)
    .map(([k, v]) => (k === 's' ? `s=${v}` : new URLSearchParams([[k, v]]).toString()))
    .join('&');
}

/**
 * Keeps the URL and the "open full" link in step with the state: the view
 * and its parameters whenever they change, the scenario after a check that
 * found the form valid (form.js checkForm). Writes them once now.
 */
export function wireUrl() {
  subscribe(['view', 'viewParams'], updateLinks);
  subscribe(['problems'], () => formValid() && updateUrl());
  updateLinks();
}

/** Writes the view, the form's scenario (when valid) and the views' parameters into the URL's hash. */
function updateUrl() {
  if (EMBED || !state.meta) return;
  const raw = rawParam(location.hash, 's');
  let s;
  if (kept && canonical(state.scenario) === kept.scenario) s = kept.raw;
  else {
    kept = null;
    s = formValid() ? linkValue(state.scenario, isJsonForm(raw ?? '')) : raw;
  }
  const hash = joinHash([['view', state.view !== DEFAULT_VIEW ? state.view : ''], ['s', s], ...Object.entries(state.viewParams)]);
  const url = new URL(`${location.pathname}${location.search}${hash ? `#${hash}` : ''}`, location.href);
  if (url.href !== location.href) history.replaceState(null, '', url.href);
}

/** The URL and the "open full" link, after the view or its parameters changed. */
function updateLinks() {
  updateUrl();
  $('#open-full').href = fullUrl();
}

/**
 * The URL of the page for the current scenario (optionally embed mode with
 * a view; `json`: the readable form of `#s=`, `{}` for the default).
 */
export function shareUrl({ embed = false, view = state.view, json = false } = {}) {
  const base = new URL('.', location.href);
  const sc = state.submitted ?? state.scenario;
  const s = json ? linkValue(sc, true) || '{}' : linkValue(sc, false);
  if (embed) base.search = `?embed=1&view=${encodeURIComponent(view)}`;
  base.hash = '';
  const hash = joinHash([['view', !embed && view !== DEFAULT_VIEW ? view : ''], ['s', s], ...Object.entries(state.viewParams)]);
  return `${base.href}${hash ? `#${hash}` : ''}`;
}

function fullUrl() {
  return state.meta ? shareUrl({ embed: false }) : location.href.replace(/[?&]embed=1/, '');
}

/**
 * The notice for a link that could not be used: why (`e`), what the page
 * does instead (`instead`), and, for a hand-written (JSON) link, its text,
 * which the URL also keeps (keepLink) so that nothing typed is lost.
 */
export function linkNotice(raw, e, instead) {
  let text = `This link could not be used: ${e.message}. ${instead}`;
  const json = readableLink(raw);
  if (json != null) {
    const quoted = json.length > QUOTE_MAX ? `${json.slice(0, QUOTE_MAX)}…` : json;
    text += EMBED ? ` The link’s scenario: ${quoted}` : ` The address bar keeps the link to correct it; its scenario: ${quoted}`;
  }
  notice(text, 'warn');
}

/** Keeps the raw `#s=` value `raw` in the URL while the form shows `scenario` (a link that could not be used). */
export function keepLink(raw, scenario) {
  kept = raw ? { raw, scenario: canonical(scenario) } : null;
}

/** Drops the kept link: the user chose a scenario (an example, Reset, a file). */
export function forgetLink() {
  kept = null;
}

/**
 * Follows the hash when the user edits it or goes back: its view
 * (`showView(id)`) and its scenario (`load(scenario)`), app.js's commands.
 */
export function followHash({ showView, load }) {
  window.addEventListener('hashchange', async () => {
    if (EMBED || !state.scenario) return; // before the form exists, the start-up reads the hash
    // What the user entered now replaces any link kept before.
    kept = null;
    const hash = readParams(location.hash);
    const v = hash.get('view');
    if (v && v !== state.view && isView(v)) showView(v);
    const raw = rawParam(location.hash, 's');
    try {
      const sc = raw ? decodeScenario(raw, state.meta.defaults) : clone(state.meta.defaults);
      if (canonical(sc) === canonical(state.scenario)) return;
      const problems = await validate(sc);
      if (problems.length) throw new Error(`its scenario is invalid (${problems[0].path || 'scenario'}: ${problems[0].message})`);
      load(sc);
    } catch (e) {
      keepLink(raw, state.scenario);
      linkNotice(raw, e, 'The scenario was left as it was.');
    }
  });
}
