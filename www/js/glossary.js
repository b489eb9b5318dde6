// The glossary: the terms the views and the form use, each in a few
// sentences, in one dialog reachable from the header, from above each view
// (at the terms of that view) and from each field's help (a button with
// data-glossary="TERM"). The definitions follow docs/ALGORITHMS.md.
import { $, h } from './dom.js';
import { state, subscribe } from './state.js';

export const TERMS = [
  {
    id: 'three-simulations',
    term: 'Three simulations',
    text: 'The test of the paper: a ground truth (the real linkage, simulated), a model with errors (wrong masses, lengths or forces) running on its own, and each observer, which corrects that same wrong model with the sensor readings of the truth. An observer is good when it follows the truth although its model is wrong.',
  },
  {
    id: 'rmse',
    term: 'RMSE',
    text: 'Root-mean-square error: the square root of the mean of (estimate − truth)² over the recorded steps after the warm-up. One number per method, level (position, velocity, acceleration, force) and degree of freedom, in the level’s unit; lower is better.',
  },
  {
    id: 'warmup',
    term: 'Warm-up',
    text: 'The first seconds of a run, left out of the RMSE and the whiteness tests: the observers start from a wrong state and need a while to converge. By default min(20 s, duration / 5), so that a short run keeps most of its record; an explicit warm-up must be shorter than the duration.',
  },
  {
    id: 'innovation',
    term: 'Innovation',
    text: 'A sensor’s reading minus the reading the observer predicted from its state before the correction. When the observer’s model and noise levels are right, innovations are white noise: unpredictable, with no pattern left in them.',
  },
  {
    id: 'whiteness',
    term: 'Whiteness and the KS band',
    text: 'How close the innovations are to white noise. The lag-1 autocorrelation (rho) should be near 0, inside ±1.96/√n. The Kolmogorov–Smirnov (KS) test compares the cumulated periodogram with the straight line of white noise: the innovation passes when that curve stays inside the 95% band around the line.',
  },
  {
    id: 'periodogram',
    term: 'Periodogram',
    text: 'The innovation’s power at each frequency. White noise spreads its power evenly, so its cumulated periodogram is a straight line; a bump or a step shows a frequency the observer misses, often the linkage’s own motion.',
  },
  {
    id: 'psi',
    term: 'psi (ψ)',
    text: 'The weight of AerrorEKF_SH’s shaping filter, between 0 and 1, one per DOF: before each step the carried force estimate is multiplied by psi. With psi near 1 the method is AerrorEKF; with psi near 0 it forgets its force estimate at every step, so its filtered force stays near zero (docs/RESULTS.md, “Why the paper’s rule is less accurate than AerrorEKF”). The paper’s rule starts psi at 0 and moves it only when the innovation is not white.',
  },
  {
    id: 'plant-noise',
    term: 'Plant noise',
    text: 'How much the observer distrusts its own model: the variance of the random force (or acceleration) it assumes drives the errors of the model. Too small and the observer follows its wrong model; too large and it follows the noisy sensors. The adaptive methods (AerrorEKF, AerrorEKF_SH) tune it during the run from the innovations.',
  },
  {
    id: 'smoother',
    term: 'Smoother',
    text: 'A second pass backwards over the whole record (Rauch–Tung–Striebel) that uses every reading, past and future: better estimates than the filter’s, but only after the run, not while it goes on.',
  },
  {
    id: 'observability',
    term: 'Observability',
    text: 'Whether the sensors’ readings can tell each state of the model apart (a DOF’s position, velocity and, for the methods with force states, its force), checked before any run on the model’s own motion over the first seconds, with each family’s own plant noise: observed when the readings keep its uncertainty under a tenth of what it would grow to without them (an angle also under a tenth of its starting uncertainty), weakly observed between, not observed when they keep less than a tenth of it away. An observer cannot follow what its sensors do not observe, however it is tuned. The methods with force states and the force-free ones are checked apart, as their states differ (docs/ALGORITHMS.md, “Observability”).',
  },
];

let dialog = null;

function build() {
  dialog = h(
    'dialog',
    { class: 'dialog glossary', id: 'glossary-dialog', 'aria-labelledby': 'glossary-title' },
    h(
      'form',
      { method: 'dialog' },
      h('h2', { id: 'glossary-title', text: 'Glossary' }),
      h(
        'dl',
        { class: 'glossary-list' },
        TERMS.map((t) => [h('dt', { id: `term-${t.id}`, tabindex: '-1', text: t.term }), h('dd', { text: t.text })]),
      ),
      h('div', { class: 'dialog-actions' }, h('button', { value: 'close', class: 'primary', text: 'Close' })),
    ),
  );
  document.body.append(dialog);
}

/** Opens the glossary, at `term` (an id of TERMS) when given. */
export function openGlossary(term) {
  if (!dialog) build();
  for (const dt of dialog.querySelectorAll('dt')) dt.classList.toggle('current', dt.id === `term-${term}`);
  dialog.showModal();
  const at = term && dialog.querySelector(`#term-${term}`);
  if (at) {
    at.scrollIntoView({ block: 'start' });
    at.focus();
  }
}

/** A small button that opens the glossary at `term` (for a field's help or a view). */
export function glossaryButton(term, label = 'Glossary') {
  return h('button', { type: 'button', class: 'small ghost glossary-link', 'data-glossary': term, text: label });
}

// The terms of each view, the first one where the view's button opens the glossary.
const VIEW_TERMS = {
  accuracy: ['rmse', 'warmup'],
  histories: ['three-simulations', 'psi'],
  innovation: ['innovation', 'whiteness', 'periodogram'],
  adaptation: ['psi', 'plant-noise'],
  mechanism: ['three-simulations'],
  observers: ['rmse', 'plant-noise', 'observability'],
  sweep: ['rmse', 'whiteness'],
  paper: ['rmse', 'whiteness'],
  cost: ['three-simulations'],
};

/** The term a form field's help opens the glossary at (by its scenario path). */
export function termOfField(path) {
  if (/plantNoise/i.test(path)) return 'plant-noise';
  if (/warmup/i.test(path)) return 'warmup';
  if (/psi|shaping/i.test(path)) return 'psi';
  if (/window|whiteness|threshold/i.test(path)) return 'whiteness';
  if (/smooth/i.test(path)) return 'smoother';
  if (/duration|errors|model/i.test(path)) return 'three-simulations';
  return 'innovation';
}

/** The glossary's buttons: the header's, each view's (above it) and every data-glossary button. */
export function wireGlossary() {
  $('#glossary-open').addEventListener('click', () => openGlossary());
  document.addEventListener('click', (e) => {
    const b = e.target.closest?.('[data-glossary]');
    if (b) openGlossary(b.dataset.glossary);
  });
  const viewButton = $('#view-glossary');
  const show = () => {
    const ids = VIEW_TERMS[state.view] ?? ['three-simulations'];
    const names = ids.map((id) => TERMS.find((t) => t.id === id).term);
    viewButton.dataset.glossary = ids[0];
    viewButton.textContent = `Terms of this view: ${names.join(', ')}`;
  };
  subscribe(['view'], show);
  show();
}
