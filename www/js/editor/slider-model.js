// The linkage editor's sliders (docs/ALGORITHMS.md, "Sliders"): a moving
// point on a fixed guide (the line through `through` along `direction`)
// or on a moving one (the line of a bar's or body's first two points), and
// a slider's displacement as a DOF. Pure functions of the description, as
// model.js; what is wrong with a slider (a zero direction, a point on two
// guides, a DOF on a moving guide) is the core's to say, at its field.
import { findBar, findBody, findPoint, findSlider, freshName, snap } from './model.js';

/** A direction [x, y] at `degrees` from +x, exact at the quarter turns. */
export function directionOf(degrees) {
  const r = (degrees * Math.PI) / 180;
  const c = Number(Math.cos(r).toFixed(9));
  const s = Number(Math.sin(r).toFixed(9));
  // toFixed leaves -0 at the quarter turns; the core and the JSON want 0.
  return [c === 0 ? 0 : c, s === 0 ? 0 : s];
}

/** The angle (degrees from +x) of a direction, or null for a zero one. */
export function degreesOf(direction) {
  const [x, y] = direction ?? [0, 0];
  if (!(Math.hypot(x, y) > 0)) return null;
  return Number(((Math.atan2(y, x) * 180) / Math.PI).toFixed(6));
}

/** Whether a slider's guide is fixed (given by `through` and `direction`). */
export const onFixedGuide = (s) => s.bar == null;

/** The two points (names) whose line is a moving guide: a bar's ends or a body's first two points. */
export function guidePoints(d, name) {
  const bar = findBar(d, name);
  if (bar) return [bar.from, bar.to];
  const body = findBody(d, name);
  return body && body.points?.length >= 2 ? body.points.slice(0, 2) : null;
}

/**
 * A slider's guide as drawn: {at: [x, y], unit: [ux, uy]} (unit null for
 * a zero direction), from its description; null when what it names is not
 * in the drawing.
 */
export function guideLine(d, s) {
  if (onFixedGuide(s)) {
    const at = s.through ?? [0, 0];
    const [x, y] = s.direction ?? [0, 0];
    const n = Math.hypot(x, y);
    return { at, unit: n > 0 ? [x / n, y / n] : null };
  }
  const ends = guidePoints(d, s.bar);
  const [a, b] = (ends ?? []).map((p) => findPoint(d, p));
  if (!a || !b) return null;
  const n = Math.hypot(b.x - a.x, b.y - a.y);
  return { at: [a.x, a.y], unit: n > 0 ? [(b.x - a.x) / n, (b.y - a.y) / n] : null };
}

/**
 * Puts `point` on a guide: `{through, direction}` (fixed) or `{bar}` (a
 * bar's or body's line). Returns {name} or {error}.
 */
export function addSlider(d, point, guide, mass = 1) {
  if (!findPoint(d, point)) return { error: `no point named “${point}”` };
  const name = freshName(d, 'slider');
  const s = { name, point };
  if (guide.bar != null) {
    if (!guidePoints(d, guide.bar)) return { error: `no bar or body named “${guide.bar}”` };
    s.bar = guide.bar;
  } else {
    s.through = guide.through.map(snap);
    s.direction = guide.direction.map((v) => Number(v.toFixed(9)));
  }
  if (mass) s.mass = mass;
  d.sliders ??= [];
  d.sliders.push(s);
  return { name };
}

/** Renames a slider and its DOF; false when the name is taken or empty. */
export function renameSlider(d, from, to) {
  if (!to || from === to) return from === to;
  if (findSlider(d, to) || findBar(d, to) || findBody(d, to) || findPoint(d, to)) return false;
  const s = findSlider(d, from);
  if (!s) return false;
  s.name = to;
  for (const x of d.dofs) if (x.slider === from) x.slider = to;
  return true;
}

/** Whether a slider's displacement is a DOF. */
export const isSliderDof = (d, name) => d.dofs.some((x) => x.slider === name);

/**
 * Makes a slider's displacement a DOF (at the drawn point's displacement
 * along its fixed guide) or takes it away; returns whether it is one now.
 * A slider on a moving guide becomes one too: the core says why it cannot.
 */
export function toggleSliderDof(d, name) {
  const i = d.dofs.findIndex((x) => x.slider === name);
  if (i >= 0) {
    d.dofs.splice(i, 1);
    return false;
  }
  const s = findSlider(d, name);
  if (!s) return false;
  const dof = { slider: name };
  const p = findPoint(d, s.point);
  const line = onFixedGuide(s) ? guideLine(d, s) : null;
  if (p && line?.unit) dof.position = Number(((p.x - line.at[0]) * line.unit[0] + (p.y - line.at[1]) * line.unit[1]).toFixed(6));
  d.dofs.push(dof);
  return true;
}
