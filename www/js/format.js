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
