// The sliders of the Mechanism view (docs/ALGORITHMS.md, "Sliders"): a
// fixed guide as a hatched line, like the ground symbol, over the range its
// block travels in the run; a block as a small rectangle aligned with its
// guide at the sliding point, on a moving guide along that bar and turning
// with it. Canvas drawing in CSS pixels, as mechanism.js draws the bars.

const BLOCK = [28, 14]; // px: along the guide, across it
const HATCH = 7; // px between the guide's hatch strokes

/**
 * The sliders of linkage `l` as drawn: `{ name, point, through, u }` for a
 * fixed guide (`u` its unit direction), `{ name, point, bar }` for a guide
 * bar; a guide of zero direction is left out (the core flags it).
 */
export function slidersOf(l) {
  return (l?.sliders ?? []).flatMap((s) => {
    if (s.bar != null) return [{ name: s.name, point: s.point, bar: s.bar }];
    const [dx, dy] = s.direction ?? [0, 0];
    const len = Math.hypot(dx, dy);
    if (!(len > 0) || !s.through) return [];
    return [{ name: s.name, point: s.point, through: s.through, u: [dx / len, dy / len] }];
  });
}

/**
 * The ends (world, m) of a fixed guide's drawn line: the sliding point's
 * least and greatest displacement along it over every step of every
 * series in `runs` (each `[xs, ys]`), or null without one.
 */
export function guideTravel(slider, runs) {
  let lo = Infinity;
  let hi = -Infinity;
  const [ax, ay] = slider.through;
  const [ux, uy] = slider.u;
  for (const [xs, ys] of runs) {
    for (let k = 0; k < xs.length; k++) {
      const s = (xs[k] - ax) * ux + (ys[k] - ay) * uy;
      if (s < lo) lo = s;
      if (s > hi) hi = s;
    }
  }
  if (!(lo <= hi)) return null;
  return [
    [ax + lo * ux, ay + lo * uy],
    [ax + hi * ux, ay + hi * uy],
  ];
}

/**
 * A fixed guide from pixel `a` to pixel `b`, longer by the block at each
 * end: a line with the ground's hatching on its lower side (on the right
 * of a vertical guide).
 */
export function drawGuide(c, a, b) {
  let [ex, ey] = [b[0] - a[0], b[1] - a[1]];
  const len = Math.hypot(ex, ey);
  [ex, ey] = len > 0 ? [ex / len, ey / len] : [1, 0];
  // The side the hatching is on: down the screen, or right for a vertical guide.
  let [nx, ny] = [-ey, ex];
  if (ny < 0 || (Math.abs(ny) < 1e-9 && nx < 0)) [nx, ny] = [-nx, -ny];
  const reach = BLOCK[0] / 2 + 8;
  const from = [a[0] - ex * reach, a[1] - ey * reach];
  const to = [b[0] + ex * reach, b[1] + ey * reach];
  const total = len + 2 * reach;
  // The hatches start half the block's height off the line: the block rides on it.
  const off = BLOCK[1] / 2;
  c.save();
  c.strokeStyle = '#444';
  c.lineWidth = 1.5;
  c.setLineDash([]);
  c.beginPath();
  c.moveTo(from[0] + nx * off, from[1] + ny * off);
  c.lineTo(to[0] + nx * off, to[1] + ny * off);
  c.stroke();
  c.lineWidth = 1;
  c.beginPath();
  for (let d = 2; d <= total; d += HATCH) {
    const q = [from[0] + ex * d + nx * off, from[1] + ey * d + ny * off];
    c.moveTo(q[0], q[1]);
    c.lineTo(q[0] + nx * 5 - ex * 4, q[1] + ny * 5 - ey * 4);
  }
  c.stroke();
  // The guide's centre line, where the sliding point runs.
  c.strokeStyle = '#999';
  c.setLineDash([3, 4]);
  c.beginPath();
  c.moveTo(from[0], from[1]);
  c.lineTo(to[0], to[1]);
  c.stroke();
  c.restore();
}

/**
 * A block centred at pixel `at`, its long side along the screen angle
 * `angle` (rad), in the current stroke style; filled with `fill` when given.
 */
export function drawBlock(c, at, angle, fill) {
  c.save();
  c.translate(at[0], at[1]);
  c.rotate(angle);
  c.beginPath();
  c.rect(-BLOCK[0] / 2, -BLOCK[1] / 2, BLOCK[0], BLOCK[1]);
  if (fill) {
    c.save();
    c.globalAlpha = 0.12;
    c.fillStyle = fill;
    c.fill();
    c.restore();
  }
  c.stroke();
  c.restore();
}

/** The screen angle (rad) of the world direction from `a` to `b` (y up in the world, down on the screen). */
export const screenAngle = (a, b) => Math.atan2(-(b[1] - a[1]), b[0] - a[0]);
