// The linkage editor's drawing: an SVG of the description being edited
// (points, bars, bodies, sliders with their guides, DOFs, sensors, the assembled position as a dashed
// overlay, the core's problems at their elements), and the pointer and
// keyboard input on it. Every point, bar, body and slider is a focusable button with a
// label for screen readers; what an input means is left to the panel.
import { svg, replace } from '../dom.js';
import { bounds, isDof } from './model.js';
import { sensorLook } from '../sensor-kinds.js';
import { bodyShape } from '../meta.js';
import { guideLine, isSliderDof, onFixedGuide } from './slider-model.js';

const W = 640;
const H = 400;
/** Clicks and drags land on a grid of this step (m); arrow keys move by it (Shift: 1 m). */
export const GRID = 0.1;
export const onGrid = (v) => Math.round(v / GRID) / Math.round(1 / GRID);

const fmt = (v) => String(Number(v.toFixed(3)));

export class Drawing {
  /**
   * root: an <svg>; handlers: pick(kind, name, event), background(x, y,
   * event), move(name, x, y, done), key(kind, name, event) (return true
   * when handled).
   */
  constructor(root, handlers) {
    this.root = root;
    this.on = handlers;
    this.view = [-1, 11, -3, 7];
    root.setAttribute('viewBox', `0 0 ${W} ${H}`);
    root.setAttribute('width', String(W));
    root.setAttribute('height', String(H));
    this.layer = svg('g', {});
    root.append(this.layer);
    this.drag = null;
    root.addEventListener('pointerdown', (e) => this.down(e));
    root.addEventListener('pointermove', (e) => this.moveTo(e));
    root.addEventListener('pointerup', (e) => this.up(e));
    root.addEventListener('keydown', (e) => {
      const el = e.target.closest?.('[data-kind]');
      if (el && this.on.key(el.dataset.kind, el.dataset.name, e)) e.preventDefault();
    });
  }

  /** Fits the view to `points` (on opening and on request, not while editing). */
  fit(points) {
    const [x0, x1, y0, y1] = bounds(points);
    const scale = Math.min(W / (x1 - x0), H / (y1 - y0));
    const cx = (x0 + x1) / 2;
    const cy = (y0 + y1) / 2;
    this.scale = scale;
    this.ox = W / 2 - cx * scale;
    this.oy = H / 2 + cy * scale;
    // For tests and tools that place points by world coordinates.
    Object.assign(this.root.dataset, { scale: String(scale), ox: String(this.ox), oy: String(this.oy) });
  }

  px = (x, y) => [this.ox + x * this.scale, this.oy - y * this.scale];

  /** The world point (m, on the grid) under a pointer event. */
  world(e) {
    const r = this.root.getBoundingClientRect();
    const sx = ((e.clientX - r.left) * W) / r.width;
    const sy = ((e.clientY - r.top) * H) / r.height;
    return [onGrid((sx - this.ox) / this.scale), onGrid((this.oy - sy) / this.scale)];
  }

  down(e) {
    const el = e.target.closest('[data-kind]');
    if (el?.dataset.kind === 'point' && this.tool === 'select') {
      this.drag = { name: el.dataset.name, moved: false, x: e.clientX, y: e.clientY };
      this.root.setPointerCapture?.(e.pointerId);
    }
  }

  moveTo(e) {
    const d = this.drag;
    if (!d) return;
    if (!d.moved && Math.hypot(e.clientX - d.x, e.clientY - d.y) < 4) return;
    d.moved = true;
    const [x, y] = this.world(e);
    this.on.move(d.name, x, y, false);
  }

  up(e) {
    const d = this.drag;
    this.drag = null;
    if (d?.moved) {
      const [x, y] = this.world(e);
      this.on.move(d.name, x, y, true);
      return;
    }
    // A press on a point that did not move is a click on it (the capture made the root the event's target).
    if (d) return this.on.pick('point', d.name, e);
    const el = e.target.closest('[data-kind]');
    if (el) this.on.pick(el.dataset.kind, el.dataset.name, e);
    else if (e.target.closest('svg') === this.root) {
      const [x, y] = this.world(e);
      this.on.background(x, y, e);
    }
  }

  /**
   * Draws `s`: {d, tool, selected (Set of "kind:name"), problems (Map
   * "kind:name" -> message), assembled (points or null), sensors, pending
   * (a guide's first click [x, y] while the slider tool waits for its
   * direction, or null)}.
   */
  render(s) {
    this.tool = s.tool;
    this.root.dataset.tool = s.tool;
    const focused = document.activeElement?.closest?.('[data-kind]');
    const focusKey = focused && this.root.contains(focused) ? `${focused.dataset.kind}:${focused.dataset.name}` : null;
    const { d } = s;
    const at = new Map(d.points.map((p) => [p.name, p]));
    const P = (name) => {
      const p = at.get(name);
      return p ? this.px(p.x, p.y) : null;
    };
    const parts = [this.grid()];
    // The assembled position at the initial angles, where it differs from the drawn one.
    if (s.assembled) {
      const ap = new Map(s.assembled.map((p) => [p.name, this.px(p.x, p.y)]));
      const moved = s.assembled.some((p) => {
        const q = at.get(p.name);
        return q && Math.hypot(q.x - p.x, q.y - p.y) > 1e-6;
      });
      if (moved)
        parts.push(
          svg(
            'g',
            { class: 'ed-assembled', 'aria-hidden': 'true' },
            d.bars.map((b) => {
              const [a, c] = [ap.get(b.from), ap.get(b.to)];
              return a && c ? svg('line', { x1: a[0], y1: a[1], x2: c[0], y2: c[1] }) : null;
            }),
          ),
        );
    }
    for (const body of d.bodies ?? []) {
      const pts = (body.points ?? []).map(P).filter(Boolean);
      const key = `body:${body.name}`;
      // A disc as a disc, any other body as its filled outline (meta.js bodyShape).
      const disc = bodyShape(body) === 'disc' && pts.length === 2;
      const shape = disc
        ? { cx: pts[0][0], cy: pts[0][1], r: Math.hypot(pts[1][0] - pts[0][0], pts[1][1] - pts[0][1]) }
        : { points: pts.map((p) => p.join(',')).join(' ') };
      const labelAt = disc ? pts[0] : pts.reduce((a, p) => [a[0] + p[0] / pts.length, a[1] + p[1] / pts.length], [0, 0]);
      parts.push(
        svg(disc ? 'circle' : 'polygon', {
          class: cls(`ed-body${isDof(d, body.name) ? ' dof' : ''}`, s, key),
          ...shape,
          'data-kind': 'body',
          'data-name': body.name,
          tabindex: '0',
          role: 'button',
          'aria-pressed': String(s.selected.has(key)),
          'aria-label': `rigid body ${body.name} of points ${(body.points ?? []).join(', ')}, ${fmt(body.mass ?? 0)} kg${isDof(d, body.name) ? ', a DOF' : ''}${s.problems.has(key) ? `; problem: ${s.problems.get(key)}` : ''}`,
        }),
      );
      if (pts.length)
        parts.push(svg('text', { class: 'ed-label ed-body-label', x: labelAt[0] + 8, y: labelAt[1] + 16, text: body.name, 'aria-hidden': 'true' }));
    }
    for (const x of d.sliders ?? []) parts.push(this.slider(s, x, P));
    if (s.pending) {
      const [x, y] = this.px(...s.pending);
      parts.push(svg('path', { class: 'ed-pending', d: `M${x - 7} ${y} h14 M${x} ${y - 7} v14`, 'aria-hidden': 'true' }));
    }
    for (const b of d.bars) {
      const a = P(b.from);
      const c = P(b.to);
      if (!a || !c) continue;
      const key = `bar:${b.name}`;
      const dof = isDof(d, b.name);
      const label = `bar ${b.name}, ${b.from} to ${b.to}, ${fmt(b.mass)} kg${b.length != null ? `, length ${fmt(b.length)} m` : ''}${dof ? ', a DOF' : ''}${s.problems.has(key) ? `; problem: ${s.problems.get(key)}` : ''}`;
      parts.push(
        svg(
          'g',
          {
            class: cls(`ed-bar${dof ? ' dof' : ''}`, s, key),
            'data-kind': 'bar',
            'data-name': b.name,
            tabindex: '0',
            role: 'button',
            'aria-pressed': String(s.selected.has(key)),
            'aria-label': label,
          },
          svg('line', { class: 'hit', x1: a[0], y1: a[1], x2: c[0], y2: c[1] }),
          svg('line', { class: 'stroke', x1: a[0], y1: a[1], x2: c[0], y2: c[1] }),
          svg('text', { class: 'ed-label', x: (a[0] + c[0]) / 2 + 6, y: (a[1] + c[1]) / 2 - 6, text: `${b.name}${dof ? ' (DOF)' : ''}` }),
          this.problemText(s, key, (a[0] + c[0]) / 2 + 6, (a[1] + c[1]) / 2 + 14),
        ),
      );
    }
    for (const p of d.points) {
      const [x, y] = this.px(p.x, p.y);
      const key = `point:${p.name}`;
      parts.push(
        svg(
          'g',
          {
            class: cls(`ed-point${p.fixed ? ' fixed' : ''}`, s, key),
            'data-kind': 'point',
            'data-name': p.name,
            tabindex: '0',
            role: 'button',
            'aria-pressed': String(s.selected.has(key)),
            'aria-label': `point ${p.name} at (${fmt(p.x)}, ${fmt(p.y)}) m${p.fixed ? ', fixed to the ground' : ', moving'}${s.problems.has(key) ? `; problem: ${s.problems.get(key)}` : ''}`,
          },
          p.fixed ? svg('path', { class: 'ground', d: `M${x} ${y} l-9 14 h18 z` }) : null,
          svg('circle', { cx: x, cy: y, r: 6 }),
          svg('text', { class: 'ed-label', x: x + 9, y: y - 9, text: p.name }),
          this.problemText(s, key, x + 9, y + 22),
        ),
      );
    }
    parts.push(this.sensorMarks(s, P));
    replace(this.layer, parts);
    if (focusKey) {
      const [kind, ...rest] = focusKey.split(':');
      const name = rest.join(':');
      [...this.layer.querySelectorAll(`[data-kind="${kind}"]`)].find((el) => el.dataset.name === name)?.focus();
    }
  }

  /**
   * A slider: its fixed guide as a line through the view (a square at its
   * `through` point), and the block as a rectangle along the guide at the
   * sliding point; on a moving guide the bar is the guide, only the block.
   */
  slider(s, x, P) {
    const key = `slider:${x.name}`;
    const line = guideLine(s.d, x);
    const fixed = onFixedGuide(x);
    const dof = isSliderDof(s.d, x.name);
    const at = P(x.point);
    const unit = line?.unit ?? [1, 0];
    // Screen y points down: the screen direction of `unit` is (ux, -uy).
    const turn = (-Math.atan2(unit[1], unit[0]) * 180) / Math.PI;
    const kids = [];
    if (fixed && line) {
      const [cx, cy] = this.px(...line.at);
      if (line.unit) {
        const [ex, ey] = [line.unit[0] * 2 * (W + H), -line.unit[1] * 2 * (W + H)];
        const ends = { x1: cx - ex, y1: cy - ey, x2: cx + ex, y2: cy + ey };
        kids.push(svg('line', { class: 'hit', ...ends }), svg('line', { class: 'guide', ...ends }));
      }
      kids.push(svg('rect', { class: 'through', x: cx - 4, y: cy - 4, width: 8, height: 8 }));
    }
    if (at) {
      // The name right of the block in the drawing's left half, left of it in the right half; the
      // problem (up to 70 characters) centred across the view under it: both stay in view.
      const [tx, anchor] = at[0] > W / 2 ? [at[0] - 9, 'end'] : [at[0] + 9, 'start'];
      kids.push(
        svg('rect', { class: 'block', x: at[0] - 13, y: at[1] - 8, width: 26, height: 16, rx: 2, transform: `rotate(${fmt(turn)} ${at[0]} ${at[1]})` }),
        svg('text', { class: 'ed-label', x: tx, y: at[1] + 24, 'text-anchor': anchor, text: `${x.name}${dof ? ' (DOF)' : ''}` }),
        this.problemText(s, key, W / 2, at[1] + 38, 'middle'),
      );
    }
    const guide = fixed
      ? `on the fixed guide through (${(x.through ?? []).map(fmt).join(', ')}) m ${line?.unit ? `along (${(x.direction ?? []).map(fmt).join(', ')})` : 'of zero direction'}`
      : `on bar ${x.bar}`;
    return svg(
      'g',
      {
        class: cls(`ed-slider${dof ? ' dof' : ''}`, s, key),
        'data-kind': 'slider',
        'data-name': x.name,
        tabindex: '0',
        role: 'button',
        'aria-pressed': String(s.selected.has(key)),
        'aria-label': `slider ${x.name}: point ${x.point} ${guide}, ${fmt(x.mass ?? 0)} kg${dof ? ', a DOF' : ''}${s.problems.has(key) ? `; problem: ${s.problems.get(key)}` : ''}`,
      },
      kids,
    );
  }

  problemText(s, key, x, y, anchor = 'start') {
    const msg = s.problems.get(key);
    return msg ? svg('text', { class: 'ed-problem', x, y, 'text-anchor': anchor, text: msg.length > 70 ? `${msg.slice(0, 68)}…` : msg }) : null;
  }

  /** The scenario's sensors where they are: a badge at a bar's middle or above a slider's block, a ring at a point. */
  sensorMarks(s, P) {
    const marks = [];
    const perBar = new Map();
    const badge = (i, mx, my, short) =>
      svg(
        'g',
        { class: 'ed-sensor', 'data-sensor': i },
        svg('rect', { x: mx - 7, y: my - 7, width: 14, height: 14, rx: 3 }),
        svg('text', { x: mx, y: my + 4, text: short }),
      );
    (s.sensors ?? []).forEach((x, i) => {
      const short = sensorLook(x.kind)?.badge ?? '?';
      if (x.slider != null) {
        const at = P((s.d.sliders ?? []).find((y) => y.name === x.slider)?.point);
        const k = perBar.get(`slider:${x.slider}`) ?? 0;
        perBar.set(`slider:${x.slider}`, k + 1);
        if (at) marks.push(badge(i, at[0] + 16 * k, at[1] - 22, short));
        return;
      }
      if (x.point != null) {
        const p = P(x.point);
        if (p) marks.push(svg('circle', { class: 'ed-sensor', cx: p[0], cy: p[1], r: 11, 'data-sensor': i }));
        return;
      }
      const b = s.d.bars.find((y) => y.name === x.bar);
      if (!b) return;
      const a = P(b.from);
      const c = P(b.to);
      if (!a || !c) return;
      const k = perBar.get(b.name) ?? 0;
      perBar.set(b.name, k + 1);
      marks.push(badge(i, (a[0] + c[0]) / 2 - 14 * k, (a[1] + c[1]) / 2 + 16, short));
    });
    return svg('g', { 'aria-hidden': 'true' }, marks);
  }

  grid() {
    const [x0, y1] = [(0 - this.ox) / this.scale, (this.oy - 0) / this.scale];
    const [x1, y0] = [(W - this.ox) / this.scale, (this.oy - H) / this.scale];
    const lines = [];
    for (let x = Math.ceil(x0); x <= x1; x++) {
      const [sx] = this.px(x, 0);
      lines.push(svg('line', { class: x === 0 ? 'axis' : '', x1: sx, y1: 0, x2: sx, y2: H }));
    }
    for (let y = Math.ceil(y0); y <= y1; y++) {
      const [, sy] = this.px(0, y);
      lines.push(svg('line', { class: y === 0 ? 'axis' : '', x1: 0, y1: sy, x2: W, y2: sy }));
    }
    return svg('g', { class: 'ed-grid', 'aria-hidden': 'true' }, svg('rect', { class: 'ed-bg', x: 0, y: 0, width: W, height: H }), lines);
  }
}

function cls(base, s, key) {
  return `${base}${s.selected.has(key) ? ' selected' : ''}${s.problems.has(key) ? ' invalid' : ''}`;
}
