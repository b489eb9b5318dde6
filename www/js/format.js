// Number formatting for tables, legends and axes.

/** A number with `digits` significant digits; exponent form when very small or large. */
export function num(v, digits = 3) {
  if (v == null || Number.isNaN(v)) return '–';
  if (!Number.isFinite(v)) return v > 0 ? '∞' : '−∞';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a < 1e-3 || a >= 1e5) {
    const [m, e] = v.toExponential(digits - 1).split('e');
    return `${minus(m)}×10${superscript(e)}`;
  }
  return minus(Number(v.toPrecision(digits)).toString());
}

/** Fixed decimals, with a real minus sign. */
export const fixed = (v, d = 2) => (v == null || !Number.isFinite(v) ? '–' : minus(v.toFixed(d)));

/** Plain-text number for CSV and inputs (full precision, no typography). */
export const plain = (v) => (v == null || Number.isNaN(v) ? '' : String(v));

const SUP = { '-': '⁻', '+': '', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
const superscript = (e) => [...e].map((c) => SUP[c] ?? c).join('');
const minus = (s) => s.replace(/^-/, '−');

/** Seconds as "1.23 s" or "456 ms". */
export function seconds(s) {
  if (s == null || !Number.isFinite(s)) return '–';
  if (s < 1) return `${Math.round(s * 1000)} ms`;
  return `${s.toFixed(s < 10 ? 2 : 1)} s`;
}

/** Unit strings as the API writes them ("m/s^2") in typographic form. */
export const unit = (u) => (u ?? '').replace(/\^2/g, '²').replace(/\^3/g, '³').replace(/\^4/g, '⁴').replace(/\^-1/g, '⁻¹');

// A DOF's units follow its kind (docs/ALGORITHMS.md, "Sliders"): a bar's
// angle or a slider's displacement along its fixed guide. The core writes
// the units of the per-DOF fields and levels for an angle DOF (presets():
// its levels, parameters and methods); asDofUnit turns them into a DOF's.
const DOF_UNITS = {
  angle: { quantity: 'angle', position: 'rad', velocity: 'rad/s', acceleration: 'rad/s²', force: 'N m' },
  slider: { quantity: 'displacement', position: 'm', velocity: 'm/s', acceleration: 'm/s²', force: 'N' },
};

/** What a DOF of `kind` ("angle", the default, or "slider") is called and its units at the four levels. */
export const dofUnits = (kind) => DOF_UNITS[kind] ?? DOF_UNITS.angle;

/**
 * A unit the core writes for an angle DOF ("rad", "rad^2/s^4", "N m s/rad",
 * "N m") in the units of a DOF of `kind` ("m", "m^2/s^4", "N s/m", "N"
 * for a slider); unchanged for an angle.
 */
export function asDofUnit(angleUnit, kind) {
  const u = dofUnits(kind);
  return (angleUnit ?? '').replace(/N m/g, u.force).replace(/rad/g, u.position);
}

/**
 * The same for several DOFs under one heading: the one unit when they
 * share it, else each DOF's in their order ("rad, m").
 */
export function asDofsUnit(angleUnit, kinds) {
  const units = (kinds?.length ? kinds : ['angle']).map((k) => asDofUnit(angleUnit, k));
  return units.every((u) => u === units[0]) ? units[0] : units.join(', ');
}
