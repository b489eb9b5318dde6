// The summary strip above the views: each method's RMSE per level and DOF
// (the levels and their units from the core, presets().levels) and the
// observer's time.
import { h, $, replace } from './dom.js';
import { num, seconds, asDofUnit, asDofsUnit } from './format.js';
import { state, subscribe } from './state.js';
import { levelValues, valueCell } from './levels.js';
import { resultDofKinds } from './meta.js';

/** The unit of a method's plant noise, from the core's methods table. */
function unitOf(method) {
  return state.meta.methods.find((d) => d.name === method)?.plantNoiseUnit ?? '';
}

/** Draws the strip for every new result. */
export function wireSummary() {
  subscribe(['result'], renderSummary);
}

function renderSummary() {
  const r = state.result;
  const strip = $('#summary');
  const dofs = r.labels.dofs;
  // Each DOF's units by its kind (format.js asDofUnit): rad or m, N m or N.
  const kinds = resultDofKinds(r.labels);
  const many = dofs.length > 1;
  strip.classList.toggle('many', many);
  const parallel = (r.workers ?? 1) > 1;
  replace(
    strip,
    r.methods.map((m) =>
      h(
        'div',
        { class: `method-card method-${m.method}${m.flags?.lostTrack ? ' lost-track' : ''}`, 'data-method': m.method },
        h(
          'div',
          { class: 'method-name' },
          h('span', { class: `swatch method-${m.method}`, 'aria-hidden': 'true' }),
          m.method,
          m.flags?.lostTrack ? h('span', { class: 'flag bad', 'data-testid': 'lost-track-mark', text: ' lost track' }) : null,
        ),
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
                  // The first and last columns' headers are for screen readers (the rows say what they are).
                  h('th', { scope: 'col' }, h('span', { class: 'visually-hidden', text: 'level' })),
                  dofs.map((d) => h('th', { scope: 'col', text: d.replace(/-crank$/, '') })),
                  h('th', { scope: 'col' }, h('span', { class: 'visually-hidden', text: 'unit' })),
                ),
              )
            : null,
          h(
            'tbody',
            {},
            state.meta.levels.map(({ key, unit }) =>
              h(
                'tr',
                {},
                h('th', { scope: 'row', text: key }),
                dofs.map((_, i) =>
                  valueCell(levelValues(m.rmse, key)?.[i], m.method, {
                    estimated: levelValues(m.rmse, key) != null,
                    attrs: { 'data-testid': i === 0 ? `rmse-${key}` : null },
                  }),
                ),
                h('td', { class: 'unit', text: asDofsUnit(unit, kinds) }),
              ),
            ),
          ),
        ),
        h('div', {
          class: 'method-cost',
          text: `observer ${seconds(m.observerSeconds)}${!parallel && m.costRatio != null && m.method !== 'errorEKF' ? ` (${num(m.costRatio, 3)}× errorEKF)` : ''}`,
        }),
        // The plant noise in use: the field's, or the preset's for this method.
        m.plantNoise?.length
          ? h('div', {
              class: 'method-cost',
              'data-testid': 'plant-noise',
              text: `plant noise ${num(m.plantNoise[0], 3)} ${asDofUnit(unitOf(m.method), kinds[0])}`,
            })
          : null,
        // The smoother's force RMSE (its position RMSE for a method without
        // force states), next to the filtered ones above; every level is in
        // the Accuracy view.
        m.smoothed ? smoothedLine(m, dofs, kinds) : null,
        // What a method that enforces the constraints as measurements
        // leaves of them (docs/API.md, constraintResidual).
        m.constraintResidual
          ? h('div', {
              class: 'method-cost',
              'data-testid': 'constraint-residual',
              'data-position-max': m.constraintResidual.positionMax,
              'data-velocity-max': m.constraintResidual.velocityMax,
              title: 'largest |Phi(q)| and |Phi_q qd| of any constraint at any step after the warm-up',
              text: `constraints: max |Φ| ${num(m.constraintResidual.positionMax, 2)}, max |Φ_q q̇| ${num(m.constraintResidual.velocityMax, 2)}`,
            })
          : null,
        flagLines(m),
      ),
    ),
  );
  strip.prepend(h('div', { class: 'summary-head' }, h('span', { text: `RMSE after warm-up (t ≥ ${r.scenario.warmup} s)` })));
}

/** `average [lower, upper]` of a consistency average, or null. */
function averaged(name, a) {
  return a ? `${name} ${num(a.average, 3)} [${num(a.lower, 3)}, ${num(a.upper, 3)}]` : null;
}

/**
 * The method's consistency (NEES and NIS with their 95 % bands) and its
 * flags, each with its reason (docs/ALGORITHMS.md, "Lost track"): a lost
 * method's figures above stay, marked.
 */
function flagLines(m) {
  const c = m.consistency ?? {};
  const text = [averaged('NEES', c.nees), averaged('NIS', c.nis)].filter(Boolean).join(' · ');
  const lost = m.flags?.lostTrack;
  const inconsistent = m.flags?.inconsistent;
  return [
    text
      ? h('div', {
          class: inconsistent ? 'method-cost consistency bad' : 'method-cost consistency',
          'data-testid': 'consistency',
          title: inconsistent ?? 'time-averaged NEES and NIS after the warm-up, inside their 95 % bands',
          text: `${text}${inconsistent ? ' (inconsistent)' : ''}`,
        })
      : null,
    lost
      ? h('div', {
          class: 'method-cost lost-track-reason bad',
          role: 'note',
          'data-testid': 'lost-track',
          'data-dof': lost.dof,
          'data-time': String(lost.time),
          text: `lost track: ${lost.reason}`,
        })
      : null,
  ];
}

/** One line: the smoothed RMSE at the force level (or position, for a method that does not estimate the force). */
function smoothedLine(m, dofs, kinds) {
  const force = levelValues(m.smoothed.rmse, 'force');
  const key = force ? 'force' : 'position';
  const values = force ?? levelValues(m.smoothed.rmse, 'position') ?? [];
  const unit = asDofsUnit(state.meta.levels.find((l) => l.key === key)?.unit ?? '', kinds);
  const text = values.map((v, i) => `${dofs.length > 1 ? `${dofs[i].replace(/-crank$/, '')} ` : ''}${num(v, 3)}`).join(', ');
  return h('div', {
    class: 'method-cost smoothed-line',
    'data-testid': `smoothed-${key}`,
    'data-value': String(values[0]),
    title: `the fixed-interval smoother's ${key} RMSE over the same steps (backward pass ${seconds(m.smoothed.seconds)})`,
    text: `smoothed ${key} ${text} ${unit}`,
  });
}
