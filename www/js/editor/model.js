// The linkage editor's data: a linkage description (the scenario's
// `mechanism` object, LinkageDescription of src/model/linkage) edited in
// place (its sliders' own operations are in slider-model.js), so that every field the editor does not know (gravity, a DOF's
// velocity, damping and torque, rigid `bodies`, ...) is kept as it was.
// Pure functions of plain objects: no DOM, unit-tested under Node
// (tests/browser/editor-model.test.mjs).

/** A deep copy of a description (plain JSON data). */
export const copy = (d) => JSON.parse(JSON.stringify(d));

/** An empty drawing: no points, no bars, no DOF, the default gravity. */
export const empty = () => ({ name: 'drawn', gravity: [0, -9.81], points: [], bars: [], dofs: [] });

/** The description with its lists present (a link may leave one out). */
export function normalize(d) {
  const out = copy(d ?? empty());
  out.points ??= [];
  out.bars ??= [];
  out.dofs ??= [];
  return out;
}

/** A name `prefix`N not used by any point, bar, body or slider of `d`. */
export function freshName(d, prefix) {
  const used = new Set([...d.points, ...d.bars, ...(d.bodies ?? []), ...(d.sliders ?? [])].map((x) => x.name));
  for (let n = 1; ; n++) if (!used.has(`${prefix}${n}`)) return `${prefix}${n}`;
}

export const findPoint = (d, name) => d.points.find((p) => p.name === name) ?? null;
export const findBar = (d, name) => d.bars.find((b) => b.name === name) ?? null;
export const findBody = (d, name) => (d.bodies ?? []).find((b) => b.name === name) ?? null;
export const findSlider = (d, name) => (d.sliders ?? []).find((s) => s.name === name) ?? null;

/** A bar, or a body as the bar of its first two points (what a DOF on it turns). */
function hinge(d, name) {
  const bar = findBar(d, name);
  if (bar) return bar;
  const body = findBody(d, name);
  return body && body.points?.length >= 2 ? { name, from: body.points[0], to: body.points[1] } : null;
}

/** Rounds a coordinate to the millimetre (what a click or a drag can mean). */
export const snap = (v) => Math.round(v * 1000) / 1000;

/** Adds a moving point at (x, y); returns its name. */
export function addPoint(d, x, y, fixed = false) {
  const name = freshName(d, 'P');
  d.points.push({ name, x: snap(x), y: snap(y), fixed });
  return name;
}

export function movePoint(d, name, x, y) {
  const p = findPoint(d, name);
  if (!p) return;
  p.x = snap(x);
  p.y = snap(y);
}

/** Pins a point to the ground or frees it. */
export function toggleFixed(d, name) {
  const p = findPoint(d, name);
  if (p) p.fixed = !p.fixed;
}

/**
 * Joins points into one element: two points make a bar (`bars`), more
 * make a rigid body (`bodies`, points in the order given). Returns
 * {kind, name} or {error}.
 */
export function join(d, names, { mass = 1 } = {}) {
  const pts = [...new Set(names)].filter((n) => findPoint(d, n));
  if (pts.length < 2) return { error: 'select two points (or more, for a rigid body) to join' };
  if (pts.length === 2) {
    const [from, to] = pts;
    if (d.bars.some((b) => (b.from === from && b.to === to) || (b.from === to && b.to === from)))
      return { error: `${from} and ${to} are already joined by a bar` };
    const name = freshName(d, 'bar');
    d.bars.push({ name, from, to, mass });
    return { kind: 'bar', name };
  }
  d.bodies ??= [];
  const name = freshName(d, 'body');
  d.bodies.push({ name, points: pts, mass });
  return { kind: 'body', name };
}

/** The angle (rad, from +x) of a bar from its fixed end to its other end, or null. */
export function barAngle(d, bar) {
  const a = findPoint(d, bar.from);
  const b = findPoint(d, bar.to);
  if (!a || !b) return null;
  const [p, q] = a.fixed ? [a, b] : [b, a];
  return Math.atan2(q.y - p.y, q.x - p.x);
}

/** Whether a bar or body is an angle DOF. */
export const isDof = (d, name) => d.dofs.some((x) => x.bar === name && x.slider == null);

/** Makes a bar a DOF (at the angle of its drawn points) or takes its DOF away. */
export function toggleDof(d, name) {
  const i = d.dofs.findIndex((x) => x.bar === name && x.slider == null);
  if (i >= 0) {
    d.dofs.splice(i, 1);
    return false;
  }
  const bar = hinge(d, name);
  if (!bar) return false;
  const angle = barAngle(d, bar);
  d.dofs.push(angle == null ? { bar: name } : { bar: name, angle: Number(angle.toFixed(6)) });
  return true;
}

/** Renames a point everywhere it is named (bars, bodies, sliders); false when the name is taken or empty. */
export function renamePoint(d, from, to) {
  if (!to || from === to) return from === to;
  if (findPoint(d, to)) return false;
  const p = findPoint(d, from);
  if (!p) return false;
  p.name = to;
  for (const b of d.bars) {
    if (b.from === from) b.from = to;
    if (b.to === from) b.to = to;
  }
  for (const body of d.bodies ?? []) body.points = body.points.map((n) => (n === from ? to : n));
  for (const s of d.sliders ?? []) if (s.point === from) s.point = to;
  return true;
}

/** Renames a bar, its DOF and the sliders it guides; false when the name is taken or empty. */
export function renameBar(d, from, to) {
  if (!to || from === to) return from === to;
  if (findBar(d, to)) return false;
  const b = findBar(d, from);
  if (!b) return false;
  b.name = to;
  renameGuideRefs(d, from, to);
  return true;
}

/** Renames a rigid body, its DOF and the sliders it guides; false when the name is taken or empty. */
export function renameBody(d, from, to) {
  if (!to || from === to) return from === to;
  if (findBar(d, to) || findBody(d, to)) return false;
  const b = findBody(d, from);
  if (!b) return false;
  b.name = to;
  renameGuideRefs(d, from, to);
  return true;
}

function renameGuideRefs(d, from, to) {
  for (const x of d.dofs) if (x.bar === from) x.bar = to;
  for (const s of d.sliders ?? []) if (s.bar === from) s.bar = to;
}

/** Deletes a slider and its DOF. */
export function deleteSlider(d, name) {
  d.sliders = (d.sliders ?? []).filter((s) => s.name !== name);
  if (!d.sliders.length) delete d.sliders;
  d.dofs = d.dofs.filter((x) => x.slider !== name);
}

/** Deletes a bar or body's DOF and the sliders it guides (a guide without its bar means nothing). */
function deleteGuided(d, name) {
  d.dofs = d.dofs.filter((x) => x.bar !== name);
  for (const s of (d.sliders ?? []).filter((s) => s.bar === name)) deleteSlider(d, s.name);
}

/** Deletes a rigid body, its DOF and its sliders. */
export function deleteBody(d, name) {
  d.bodies = (d.bodies ?? []).filter((b) => b.name !== name);
  if (!d.bodies.length) delete d.bodies;
  deleteGuided(d, name);
}

/** Deletes a bar, its DOF and its sliders. */
export function deleteBar(d, name) {
  d.bars = d.bars.filter((b) => b.name !== name);
  deleteGuided(d, name);
}

/** Deletes a point with the bars and sliders that use it (and their DOFs); bodies lose the point. */
export function deletePoint(d, name) {
  for (const b of d.bars.filter((b) => b.from === name || b.to === name)) deleteBar(d, b.name);
  for (const s of (d.sliders ?? []).filter((s) => s.point === name)) deleteSlider(d, s.name);
  d.points = d.points.filter((p) => p.name !== name);
  if (d.bodies) {
    for (const body of d.bodies) body.points = body.points.filter((n) => n !== name);
    for (const body of d.bodies.filter((body) => body.points.length < 2)) deleteGuided(d, body.name);
    d.bodies = d.bodies.filter((body) => body.points.length >= 2);
    if (!d.bodies.length) delete d.bodies;
  }
}

/**
 * Gruebler's count in natural coordinates: each moving point has two
 * coordinates, each bar removes one, each rigid body of P points removes
 * 2P - 3 (its 1 + 2(P - 2) distances), each slider one
 * (docs/ALGORITHMS.md, "Sliders", Count). Returns the counts and a sentence.
 */
export function mobility(d) {
  const moving = d.points.filter((p) => !p.fixed).length;
  const bars = d.bars.length;
  const bodies = (d.bodies ?? []).map((b) => (b.points?.length ?? 0) * 2 - 3);
  const sliders = d.sliders?.length ?? 0;
  const removed = bars + bodies.reduce((a, b) => a + b, 0) + sliders;
  const value = 2 * moving - removed;
  const dofs = d.dofs.length;
  const parts = [`${bars} bar${bars === 1 ? '' : 's'}`, ...bodies.map((c) => `${c} (body)`)];
  if (sliders) parts.push(`${sliders} slider${sliders === 1 ? '' : 's'}`);
  const text = `mobility ${value} (2 × ${moving} moving point${moving === 1 ? '' : 's'} − ${parts.join(' − ')})`;
  return { moving, bars, sliders, removed, value, dofs, matches: value === dofs && dofs > 0, text };
}

/** What the mobility says to do, or '' when the DOFs match it. */
export function mobilityAdvice(m) {
  const onGuide = m.sliders ? ' or a slider on a fixed guide' : '';
  if (m.dofs === 0)
    return m.value > 0 ? `choose ${m.value} DOF${m.value === 1 ? '' : 's'}: a bar hinged at a fixed point${onGuide}` : 'a linkage needs at least one DOF';
  if (m.value === m.dofs) return '';
  if (m.value < m.dofs)
    return `${m.dofs} DOF${m.dofs === 1 ? '' : 's'} chosen but the mobility is ${m.value}: the linkage is over-constrained, remove ${m.dofs - m.value} bar${m.dofs - m.value === 1 ? '' : 's'} (or a DOF)`;
  return `${m.dofs} DOF${m.dofs === 1 ? '' : 's'} chosen but the mobility is ${m.value}: choose ${m.value - m.dofs} more DOF${m.value - m.dofs === 1 ? '' : 's'} or add a bar or a slider`;
}

/**
 * The drawn element a problem path names: a path inside the description
 * (`bars[2].from`, `points[0].x`, `dofs[0].bar`, `bodies[1].points[2]`,
 * `sliders[0].direction`, optionally under `mechanism.`) as {kind, name,
 * field}; a DOF's problem is at its bar or slider. Null for the whole
 * drawing (`bars`, `dofs`, ``).
 */
export function targetOf(d, path) {
  const p = String(path ?? '').replace(/^mechanism\.?/, '');
  const m = /^(points|bars|dofs|bodies|sliders)\[(\d+)\](?:\.(\w+))?/.exec(p);
  if (!m) return null;
  const [, list, index, field] = m;
  const item = d[list]?.[Number(index)];
  if (!item) return null;
  if (list === 'points') return { kind: 'point', name: item.name, field: field ?? null };
  if (list === 'bars') return { kind: 'bar', name: item.name, field: field ?? null };
  if (list === 'bodies') return { kind: 'body', name: item.name, field: field ?? null };
  if (list === 'sliders') return { kind: 'slider', name: item.name, field: field ?? null };
  if (item.slider != null && findSlider(d, item.slider)) return { kind: 'slider', name: item.slider, field: 'dof' };
  if (findBar(d, item.bar)) return { kind: 'bar', name: item.bar, field: 'dof' };
  if (findBody(d, item.bar)) return { kind: 'body', name: item.bar, field: 'dof' };
  return { kind: 'dof', name: String(item.slider ?? item.bar), field: field ?? null };
}

/** The bounds of the drawing's points (m): [x0, x1, y0, y1], at least 1 m wide. */
export function bounds(points) {
  if (!points.length) return [-1, 11, -3, 7];
  let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const p of points) {
    x0 = Math.min(x0, p.x);
    x1 = Math.max(x1, p.x);
    y0 = Math.min(y0, p.y);
    y1 = Math.max(y1, p.y);
  }
  const span = Math.max(x1 - x0, y1 - y0, 1);
  const pad = 0.15 * span;
  return [x0 - pad, x1 + pad, y0 - pad, y1 + pad];
}
