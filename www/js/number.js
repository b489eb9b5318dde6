// Numbers as the form reads and shows them.

/** Parses a number as typed: "0.005", "1e-3", "pi/16", "-2π", "2*pi/3". */
export function parseNumber(text) {
  const t = String(text)
    .trim()
    .replace(/\u2212/g, '-');
  if (t === '') return { empty: true };
  if (/^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i.test(t)) return { value: Number(t) };
  const m = /^([+-]?(?:\d+\.?\d*|\.\d+)?(?:e[+-]?\d+)?)\s*\*?\s*(?:pi|π)\s*(?:\/\s*(\d+\.?\d*|\.\d+))?$/i.exec(t);
  if (m) {
    const k = m[1] === '' || m[1] === '+' ? 1 : m[1] === '-' ? -1 : Number(m[1]);
    const d = m[2] ? Number(m[2]) : 1;
    if (Number.isFinite(k) && d !== 0) return { value: (k * Math.PI) / d };
  }
  return { error: 'enter a number (such as 0.005, 1e-3 or pi/16)' };
}

/** A value as shown in a field: short, but read back exactly when unchanged. */
export const show = (v) => (v == null ? '' : typeof v === 'number' ? String(Number(v.toPrecision(6))) : String(v));
