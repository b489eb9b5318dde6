// Pieces shared by the views.
import { h } from '../dom.js';

export const LEVELS = [
  { key: 'position', label: 'Position', unit: 'rad' },
  { key: 'velocity', label: 'Velocity', unit: 'rad/s' },
  { key: 'acceleration', label: 'Acceleration', unit: 'rad/s²' },
  { key: 'force', label: 'Force', unit: 'N m' },
];

/** A draw hook that shades the warm-up and marks the onset of a fault. */
export function timeDecor(scenario) {
  const warm = scenario.warmup ?? 0;
  const onset = scenario.modelErrors?.onset?.time;
  return (u, c) => {
    const top = u.bbox.top, hgt = u.bbox.height;
    const px = (v) => u.valToPos(v, 'x', true);
    c.save();
    if (warm > 0) {
      const a = Math.max(u.bbox.left, px(0)), b = Math.min(u.bbox.left + u.bbox.width, px(warm));
      if (b > a) {
        c.fillStyle = 'rgba(0,0,0,0.05)';
        c.fillRect(a, top, b - a, hgt);
        if (b - a > 60) {
          c.fillStyle = '#777';
          c.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
          c.textBaseline = 'top';
          c.fillText('warm-up', a + 4 * devicePixelRatio, top + 4 * devicePixelRatio);
        }
      }
    }
    if (onset != null) {
      const x = px(onset);
      if (x >= u.bbox.left && x <= u.bbox.left + u.bbox.width) {
        c.strokeStyle = '#D55E00';
        c.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
        c.lineWidth = 1.5 * devicePixelRatio;
        c.beginPath(); c.moveTo(x, top); c.lineTo(x, top + hgt); c.stroke();
        c.fillStyle = '#D55E00';
        c.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
        c.textBaseline = 'top';
        c.fillText('fault', x + 4 * devicePixelRatio, top + 4 * devicePixelRatio);
      }
    }
    c.restore();
  };
}

/** A note for an empty view. */
export const emptyNote = (text) => h('p', { class: 'empty-view', text });

/** A segmented toggle; returns {el, value()}. */
export function segmented(name, options, value, onPick) {
  let current = value;
  const buttons = options.map(([v, text]) => {
    const b = h('button', { type: 'button', class: 'seg', 'aria-pressed': String(v === value), text });
    b.addEventListener('click', () => {
      current = v;
      for (const x of buttons) x.setAttribute('aria-pressed', String(x === b));
      onPick(v);
    });
    return b;
  });
  return { el: h('div', { class: 'segmented', role: 'group', 'aria-label': name }, buttons), value: () => current };
}
