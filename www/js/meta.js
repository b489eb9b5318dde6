// What the page knows about the API's presets, in one normalized shape:
// mechanisms (with their drawing), sensor sets and kinds, methods, and the
// scalar parameters the controls are generated from.
import { isObject } from './scenario.js';

export const METHOD_INFO = {
  errorEKF: 'Error-state EKF with force estimation and hand-tuned plant noise (paper Section 2.2).',
  AerrorEKF: 'errorEKF with the plant noise estimated by maximum likelihood over a sliding window (Section 2.3).',
  AerrorEKF_SH: 'AerrorEKF plus the shaping filter: ψ weights the force carry-over from the innovations’ lag-1 autocorrelation (the paper’s method).',
};

export const SENSOR_SET_INFO = {
  encoder: 'An encoder on each crank (the DOF angle).',
  'gyro-crank': 'A gyroscope on each crank.',
  'gyro-coupler': 'A gyroscope on the bar hinged at each crank’s tip.',
  accelerometers: 'Two accelerometers at each crank tip: normal and along the crank.',
};

/** The scalar fields when the API lists none (same ranges as src/scenario.rs). */
const FALLBACK_PARAMETERS = [
  { path: 'duration', label: 'Duration', unit: 's', default: 180, min: 0, max: 7200, help: 'Simulated time.' },
  { path: 'dt', label: 'Time step', unit: 's', default: 0.005, min: 0, max: 0.05, help: 'Integration step; readings come every step (200 Hz at 5 ms).' },
  { path: 'warmup', label: 'Warm-up', unit: 's', default: 20, min: 0, help: 'Statistics use t ≥ warm-up, so that the adaptive methods can settle.' },
  { path: 'seed', label: 'Noise seed', unit: '', default: 1, min: 0, max: 4294967295, integer: true, help: 'Seed of the sensor noise; the same readings go to every method.' },
  { path: 'sampleEvery', label: 'Reading every', unit: 'steps', default: 1, min: 1, integer: true, help: 'Steps between sensor readings.' },
  { path: 'filter.plantNoise', label: 'errorEKF plant noise', unit: 'rad²/s⁴', default: null, min: 0, help: 'Hand-tuned variance of the acceleration noise; also where the adaptive methods start. Empty: the preset’s value.' },
  { path: 'filter.mlWindow', label: 'ML window', unit: 'readings', default: 500, min: 2, integer: true, help: 'Maximum-likelihood plant-noise window N (AerrorEKF, AerrorEKF_SH).' },
  { path: 'filter.shWindow', label: 'SH window', unit: 'readings', default: 500, min: 2, integer: true, help: 'Shaping-filter window n of innovations (AerrorEKF_SH).' },
  { path: 'filter.initialPsi', label: 'Initial ψ', unit: '', default: 0, min: 0, max: 1, help: 'Starting weight of the force carry-over (AerrorEKF_SH).' },
  { path: 'filter.shThreshold', label: 'SH threshold', unit: 'σ', default: 1.96, min: 0, help: 'Autocorrelations below threshold/√n count as white and do not move ψ.' },
  { path: 'filter.initialCovariance', label: 'Initial covariance', unit: '', default: 7.6154e-3, min: 0, help: 'P₀ = p₀·I (default (5°)² in every state).' },
  { path: 'modelErrors.gravity', label: 'Gravity error', unit: 'm/s²', default: 1, help: 'Model gravity minus true gravity: +1 gives the model −8.81 for a true −9.81.' },
  { path: 'modelErrors.initialAngle', label: 'Initial angle error', unit: 'rad', default: Math.PI / 16, help: 'Added to every DOF’s initial angle in the model (π/16 in the paper).' },
  { path: 'modelErrors.initialVelocity', label: 'Initial velocity error', unit: 'rad/s', default: 0, help: 'Added to every DOF’s initial velocity in the model.' },
  { path: 'modelErrors.damping', label: 'Unmodelled damping', unit: 'N m s/rad', default: 0, min: 0, help: 'Viscous damping of the real mechanism that the model lacks.' },
  { path: 'modelErrors.torque', label: 'Unmodelled torque', unit: 'N m', default: 0, help: 'Constant torque on the real mechanism that the model lacks.' },
  { path: 'modelErrors.onset.time', label: 'Fault at', unit: 's', default: 90, min: 0, help: 'When the fault appears in the real mechanism.' },
  { path: 'modelErrors.onset.damping', label: 'Fault damping', unit: 'N m s/rad', default: 0, min: 0, help: 'Extra damping from then on.' },
  { path: 'modelErrors.onset.torque', label: 'Fault torque', unit: 'N m', default: 5, help: 'Extra constant torque from then on.' },
];

const DEFAULT_STD = { encoder: 1.745e-2, gyroscope: 9.839e-4, accelerometer: 5.638e-2 };
const SENSOR_UNIT = { encoder: 'rad', gyroscope: 'rad/s', accelerometer: 'm/s²' };

/** Normalizes what `presets()` returned (tolerant of shape variations). */
export function normalizeMeta(raw) {
  const p = raw.presets ?? {};
  const mechanisms = list(p.mechanisms).map((m) => {
    const desc = m.linkage ?? (isObject(m.description) ? m.description : null) ?? { points: m.points ?? [], bars: m.bars ?? [], dofs: m.dofs ?? [], gravity: m.gravity };
    // For drawing: the assembled points and the bars with their lengths.
    const linkage = { ...desc, name: desc.name || m.name, points: Array.isArray(m.points) && m.points.length ? m.points : desc.points, bars: Array.isArray(m.bars) && m.bars.length ? m.bars : desc.bars };
    return {
      name: String(m.name ?? linkage.name),
      label: String(m.label ?? m.title ?? m.name ?? ''),
      text: String(typeof m.description === 'string' ? m.description : m.summary ?? m.help ?? ''),
      linkage,
      plantNoise: Number.isFinite(m.plantNoise) ? m.plantNoise : null,
      sensorSets: Object.fromEntries(list(m.sensorSets).filter((x) => Array.isArray(x.sensors)).map((x) => [x.name, x.sensors])),
    };
  });
  const sensorSets = list(p.sensorSets).map((s) => ({
    name: String(s.name ?? s),
    label: String(s.label ?? s.name ?? s),
    text: String(s.help ?? (typeof s.description === 'string' ? s.description : '') ?? SENSOR_SET_INFO[s.name ?? s] ?? ''),
  }));
  const sensorKinds = list(p.sensorKinds).map((k) => {
    const kind = String(k.kind ?? k.name ?? k);
    return {
      kind,
      label: String(k.label ?? kind),
      unit: String(k.unit ?? SENSOR_UNIT[kind] ?? ''),
      std: Number(k.defaultStd ?? k.std ?? DEFAULT_STD[kind]),
      fields: Array.isArray(k.fields) ? k.fields : [],
    };
  });
  if (!sensorKinds.length) for (const kind of Object.keys(DEFAULT_STD)) sensorKinds.push({ kind, label: kind, unit: SENSOR_UNIT[kind], std: DEFAULT_STD[kind], fields: [] });
  const details = new Map(list(p.methodDetails).map((d) => [d.name, d]));
  const methods = list(p.methods).map((m) => {
    const name = String(m.name ?? m);
    return { name, label: String(details.get(name)?.label ?? name), text: String(METHOD_INFO[name] ?? details.get(name)?.label ?? '') };
  });
  const parameters = list(p.parameters).length ? list(p.parameters) : FALLBACK_PARAMETERS;
  return {
    defaults: raw.defaultScenario,
    mechanisms,
    sensorSets,
    sensorKinds,
    methods,
    parameters: parameters.map((q) => ({ ...FALLBACK_PARAMETERS.find((f) => f.path === q.path), ...q })),
    barErrorParameters: list(p.barErrorParameters),
    limits: p.limits ?? {},
    sweepGrid: raw.sweepGrid,
    paperScenarios: raw.paperScenarios,
    paperReference: raw.paperReference,
  };
}

const list = (v) => (Array.isArray(v) ? v : isObject(v) ? Object.entries(v).map(([name, x]) => (isObject(x) ? { name, ...x } : { name, description: x })) : []);

/** The linkage description of a scenario's mechanism. */
export function linkageOf(meta, mechanism) {
  if (isObject(mechanism)) return mechanism;
  return meta.mechanisms.find((m) => m.name === mechanism)?.linkage ?? null;
}

/** Names of the DOF bars ("cranks") of a linkage. */
export const dofBars = (l) => (l?.dofs ?? []).map((d) => d.bar);

/**
 * The sensors of a named set on a linkage, as a custom list (the same rule
 * as src/sensors.rs `named_set`), for drawing and for "customize".
 */
export function expandSensorSet(meta, name, linkage) {
  const given = meta.mechanisms.find((m) => m.name === linkage?.name)?.sensorSets?.[name];
  if (Array.isArray(given)) return given;
  if (!linkage) return [];
  const fixed = new Set(linkage.points.filter((p) => p.fixed).map((p) => p.name));
  const out = [];
  linkage.dofs.forEach((dof, k) => {
    const crank = linkage.bars.find((b) => b.name === dof.bar);
    if (!crank) return;
    const tip = fixed.has(crank.from) ? crank.to : crank.from;
    if (name === 'encoder') out.push({ kind: 'encoder', dof: k, std: DEFAULT_STD.encoder });
    else if (name === 'gyro-crank') out.push({ kind: 'gyroscope', bar: crank.name, std: DEFAULT_STD.gyroscope });
    else if (name === 'gyro-coupler') {
      const c = linkage.bars.find((b) => b.name !== crank.name && (b.from === tip || b.to === tip));
      if (c) out.push({ kind: 'gyroscope', bar: c.name, std: DEFAULT_STD.gyroscope });
    } else if (name === 'accelerometers') {
      const forward = crank.to === tip;
      const len = crank.length ?? barLength(linkage, crank);
      const [distance, flip] = forward ? [len, 0] : [0, Math.PI];
      for (const axis of [Math.PI / 2, 0]) out.push({ kind: 'accelerometer', bar: crank.name, distance, axisAngle: axis + flip, std: DEFAULT_STD.accelerometer });
    }
  });
  return out;
}

export function barLength(linkage, bar) {
  if (bar.length != null) return bar.length;
  const a = linkage.points.find((p) => p.name === bar.from);
  const b = linkage.points.find((p) => p.name === bar.to);
  return a && b ? Math.hypot(b.x - a.x, b.y - a.y) : NaN;
}

export const defaultStd = (kind) => DEFAULT_STD[kind];
export const sensorUnit = (kind) => SENSOR_UNIT[kind] ?? '';
