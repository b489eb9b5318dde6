// What the page knows about the API, in one shape: the wasm API's
// presets() (mechanisms with their drawing and named sensor sets, sensor
// kinds, methods with their add-ons, the parameter table, the
// evaluation's levels with their labels and units), the default
// scenario and the paper's reference values. Everything comes from the
// core (src/wasm/presets.rs); the page re-implements none of it.

/**
 * @typedef {object} MethodMeta
 * @property {string} name
 * @property {string} label
 * @property {string} text one line: what the method adds
 * @property {boolean} adapts ML plant noise
 * @property {boolean} shapes a shaping filter (weights or augmented)
 * @property {boolean} augmented the augmented shaping filter
 * @property {boolean} inPaper one of the paper's three methods
 * @property {boolean} estimatesForce whether it estimates the DOF force
 *   (if not, its rmse.force is "not estimated")
 * @property {string} plantNoiseUnit the unit of its filter.plantNoise
 * @property {boolean} smooths whether it has the fixed-interval smoother
 *   (scenario `smooth`: its `smoothed` results)
 */

/** The page's view of `presets()` and the other metadata calls (worker.js `meta`). */
export function normalizeMeta(raw) {
  const p = raw.presets;
  const mechanisms = p.mechanisms.map((m) => ({
    name: m.name,
    label: m.label ?? m.name,
    // For drawing: the description with the assembled points and the bars with their lengths.
    linkage: { ...m.description, name: m.description.name || m.name, points: m.points, bars: m.bars },
    // As written (the editor starts from it): the drawn points, the given lengths.
    description: m.description,
    plantNoise: m.plantNoise,
    dofs: m.dofs,
    // Each DOF's kind, "angle" or "slider" (its units: format.js dofUnits).
    dofKinds: m.dofKinds ?? m.dofs.map(() => 'angle'),
    sensorSets: Object.fromEntries(m.sensorSets.map((x) => [x.name, x.sensors])),
  }));
  const sensorSets = p.sensorSets.map((s) => ({ name: s.name, label: s.label, text: s.help }));
  const sensorKinds = p.sensorKinds.map((k) => ({ kind: k.kind, label: k.label, unit: k.unit, std: k.defaultStd, fields: k.fields }));
  /** @type {MethodMeta[]} */
  const methods = p.methodDetails.map((d) => ({
    name: d.name,
    label: d.label,
    text: d.description,
    adapts: d.adapts,
    shapes: d.shapes,
    augmented: d.augmented,
    inPaper: d.inPaper,
    estimatesForce: d.estimatesForce !== false,
    plantNoiseUnit: d.plantNoiseUnit ?? '',
    smooths: d.smooths === true,
  }));
  return {
    defaults: raw.defaultScenario,
    mechanisms,
    sensorSets,
    sensorKinds,
    methods,
    // AerrorEKF_SH's rules for psi (filter.shapingRule), the default first.
    shapingRules: (p.shapingRules ?? []).map((r) => ({ name: r.name, text: r.description })),
    parameters: p.parameters,
    // The evaluation's levels in the tables' order: {key, label, unit}, `key` as in a result's rmse.
    levels: p.levels,
    barErrorParameters: p.barErrorParameters,
    limits: p.limits,
    sweepGrid: raw.sweepGrid,
    paperScenarios: raw.paperScenarios,
    paperReference: raw.paperReference,
  };
}

/** The method's metadata (add-on flags), or null for an unknown name. */
export const methodMeta = (meta, name) => meta.methods.find((m) => m.name === name) ?? null;

/** The linkage description of a scenario's mechanism. */
export function linkageOf(meta, mechanism) {
  if (mechanism != null && typeof mechanism === 'object') return mechanism;
  return meta.mechanisms.find((m) => m.name === mechanism)?.linkage ?? null;
}

/**
 * The bars and bodies of a linkage as lines from their first to their second
 * point (where sensors and DOFs sit): `{ name, from, to, mass, length, points }`,
 * `points` all of an element's points (two for a bar). Read-only: the
 * description keeps `bars` and `bodies` apart.
 */
export function elementsOf(l) {
  const bars = (l?.bars ?? []).map((b) => ({ ...b, points: [b.from, b.to] }));
  const bodies = (l?.bodies ?? []).map((b) => ({
    name: b.name,
    from: b.points?.[0],
    to: b.points?.[1],
    mass: b.mass,
    length: b.length,
    points: b.points ?? [],
    shape: bodyShape(b),
    body: true,
  }));
  return [...bars, ...bodies];
}

/**
 * How a rigid body is drawn: a disc when it has two points and its centre
 * of mass at the first (the frame's origin: docs/ALGORITHMS.md, "Rigid
 * bodies"), since a bar's centre would lie between them; its radius is the
 * distance to the second point. Any other body is its filled outline.
 */
export function bodyShape(b) {
  const c = b?.centre;
  if ((b?.points?.length ?? 0) === 2 && c && c[0] === 0 && c[1] === 0) return 'disc';
  return 'outline';
}

/**
 * Each DOF's kind ("angle" or "slider") of a scenario's mechanism, before
 * any run: a preset's from the core, a description's from its DOFs (a
 * slider DOF names its `slider`).
 */
export function dofKindsOf(meta, mechanism) {
  if (mechanism != null && typeof mechanism === 'object') return (mechanism.dofs ?? []).map((d) => (d.slider ? 'slider' : 'angle'));
  return meta.mechanisms.find((m) => m.name === mechanism)?.dofKinds ?? [];
}

/** Each DOF's kind in a run's labels (`dofKinds`, absent when every DOF is an angle). */
export const resultDofKinds = (labels) => (labels?.dofs ?? []).map((_, i) => labels.dofKinds?.[i] ?? 'angle');

/** Names of the DOFs' elements of a linkage: a DOF's bar ("crank"), or a slider DOF's slider. */
export const dofBars = (l) => (l?.dofs ?? []).map((d) => d.bar || d.slider);

/** A preset's named sensor set as the core expands it (presets()), or null. */
export const presetSensorSet = (meta, mechanism, set) => meta.mechanisms.find((m) => m.name === mechanism)?.sensorSets[set] ?? null;

export function barLength(linkage, bar) {
  if (bar.length != null) return bar.length;
  const a = linkage.points.find((p) => p.name === bar.from);
  const b = linkage.points.find((p) => p.name === bar.to);
  return a && b ? Math.hypot(b.x - a.x, b.y - a.y) : Number.NaN;
}

/** The unit of a sensor kind (presets().sensorKinds). */
export const sensorUnit = (meta, kind) => meta.sensorKinds.find((k) => k.kind === kind)?.unit ?? '';

/** The paper's cost ratio of a method on a mechanism (paperReference(); 1 for errorEKF), or null. */
export function paperCost(meta, mechanism, method) {
  const ratios = meta.paperReference.costRatios;
  if (method === 'errorEKF') return ratios.some((c) => c.mechanism === mechanism) ? 1 : null;
  return ratios.find((c) => c.mechanism === mechanism && c.method === method)?.ratio ?? null;
}
