// The scenario in one line above the results, and on narrow screens the
// form as a sheet opened from it (docs/PLAYGROUND.md, "Phones and
// tablets"): the results come first, the form on demand. The colour theme's
// toggle (auto, light, dark) lives here too: both are the page's frame.
import { $ } from './dom.js';
import { state, subscribe } from './state.js';

/** The scenario as one line: mechanism, duration, sensors, methods. */
export function scenarioLine(s, meta) {
  if (!s) return '';
  const mech = meta?.mechanisms?.find((m) => m.name === s.mechanism)?.label ?? (typeof s.mechanism === 'string' ? s.mechanism : 'your linkage');
  const sensors = typeof s.sensors === 'string' ? s.sensors : `${s.sensors?.length ?? 0} sensors`;
  const methods = s.methods?.length ?? 0;
  return `${mech} · ${s.duration} s · sensors ${sensors} · ${methods} method${methods === 1 ? '' : 's'}`;
}

export function wireDrawer() {
  const open = $('#open-scenario');
  const panel = $('#scenario-panel');
  subscribe(['scenario', 'meta'], () => {
    $('#scenario-text').textContent = scenarioLine(state.scenario, state.meta);
  });
  $('#scenario-text').textContent = scenarioLine(state.scenario, state.meta);
  const setOpen = (on) => {
    document.body.classList.toggle('drawer-open', on);
    open.setAttribute('aria-expanded', String(on));
    if (on) panel.querySelector('select, input, button')?.focus();
    else open.focus();
  };
  open.addEventListener('click', () => setOpen(!document.body.classList.contains('drawer-open')));
  $('#close-scenario').addEventListener('click', () => setOpen(false));
  panel.addEventListener('keydown', (e) => {
    if (e.key === 'Escape' && document.body.classList.contains('drawer-open')) setOpen(false);
  });
}

const THEMES = ['auto', 'light', 'dark'];

/** The theme toggle: auto follows prefers-color-scheme; the choice is kept in localStorage. */
export function wireTheme() {
  const btn = $('#theme');
  let theme = 'auto';
  try {
    theme = localStorage.getItem('mbkf-theme') ?? 'auto';
  } catch {
    /* storage refused: auto */
  }
  const apply = () => {
    if (theme === 'auto') delete document.documentElement.dataset.theme;
    else document.documentElement.dataset.theme = theme;
    btn.textContent = `Theme: ${theme}`;
    btn.title = `Colour theme: ${theme === 'auto' ? 'as the system (prefers-color-scheme)' : theme}; click for the next`;
  };
  apply();
  btn.addEventListener('click', () => {
    theme = THEMES[(THEMES.indexOf(theme) + 1) % THEMES.length];
    try {
      localStorage.setItem('mbkf-theme', theme);
    } catch {
      /* not kept */
    }
    apply();
  });
}
