// The grouped bar chart (uPlot with bar paths): categories along x, one
// bar per series in each group; long category names wrap; the palette's
// dotted group hatched (palette.js).
import uPlot from '../vendor/uplot/uPlot.esm.js';
import { embedded, fmtTick, saver, downloadPng, valueAxis } from './plot.js';
import { isMethodName as isMethod, methodStyle } from './palette.js';

/**
 * Grouped bar chart: categories along x, one bar per series in each group.
 * values[s][c] = height of series s in category c.
 */
export function barChart(container, { categories, series, values, yLabel, height: h0 = 220, title, log }) {
  const height = embedded() ? Math.round(h0 * 0.75) : h0;
  const width = Math.max(260, container.clientWidth || 400);
  const n = series.length;
  const slot = 0.8 / Math.max(1, n);
  const xs = categories.map((_, i) => i);
  const barPaths = (si) =>
    uPlot.paths.bars({
      disp: {
        x0: { unit: 1, values: () => xs.map((x) => x - 0.4 + si * slot + slot * 0.06) },
        size: { unit: 1, values: () => [slot * 0.88] },
      },
    });
  let maxV = 0;
  let minPos = Infinity;
  for (const row of values)
    for (const v of row)
      if (Number.isFinite(v)) {
        maxV = Math.max(maxV, v);
        if (v > 0) minPos = Math.min(minPos, v);
      }
  const opts = {
    width,
    height,
    legend: {
      show: true,
      live: false,
      markers: {
        dash: (u, i) => (u.series[i].dash ? 'dashed' : 'solid'),
        fill: (_u, i) => (typeof series[i - 1]?.fill === 'string' ? series[i - 1].fill : series[i - 1]?.color),
      },
    },
    cursor: { show: true, drag: { x: false, y: false }, points: { show: false } },
    select: { show: false },
    scales: {
      x: { time: false, range: () => [-0.5, categories.length - 0.5] },
      y: log
        ? {
            distr: 3,
            range: () => [minPos === Infinity ? 1e-6 : 10 ** Math.floor(Math.log10(minPos)), maxV > 0 ? 10 ** Math.ceil(Math.log10(maxV * 1.05)) : 1],
          }
        : { range: () => [0, maxV > 0 ? maxV * 1.12 : 1] },
    },
    axes: [
      {
        stroke: '#333',
        grid: { show: false },
        ticks: { show: false },
        splits: () => xs,
        // Long category names (DOF names) wrap at their hyphens when a group is too narrow for them.
        values: (u) => categories.map((c) => wrapLabel(c, u.bbox.width / devicePixelRatio / Math.max(1, categories.length))),
        size: 22 + 14 * Math.max(...categories.map((c) => wrapLabel(c, (width - 70) / Math.max(1, categories.length)).split('\n').length)),
        gap: 6,
      },
      valueAxis(yLabel, (_u, s) => s.map((v) => (v == null ? '' : fmtTick(v))), log),
    ],
    series: [
      { label: 'group', value: (_u, v) => (v == null ? '–' : (categories[Math.round(v)] ?? '')) },
      ...series.map((s, si) => ({
        label: s.label,
        // A bar with `fill` given (a smoothed estimate: a pale fill, a dashed
        // outline in the method's colour); the dotted group's bars hatched (palette.js).
        fill: s.fill ?? (isMethod(s.label) && methodStyle(s.label).dotted ? hatch(s.color) : s.color),
        stroke: s.color,
        width: s.dash ? 1.5 : 0,
        dash: s.dash,
        paths: barPaths(si),
        points: { show: false },
        value: (_u, v) => (v == null ? '–' : fmtTick(v)),
      })),
    ],
  };
  const data = [Float64Array.from(xs), ...values.map((row) => row.map((v) => (Number.isFinite(v) ? v : null)))];
  const u = new uPlot(opts, data, container);
  const ro = new ResizeObserver(() => {
    const w = container.clientWidth;
    if (w > 0 && Math.abs(w - u.width) > 2) u.setSize({ width: w, height });
  });
  ro.observe(container);
  return {
    u,
    png: (name, heading) => downloadPng(u, name, heading ?? title),
    save: saver(u, title, { bars: { offset: (si) => -0.4 + si * slot + slot * 0.06, size: slot * 0.88 } }),
    destroy() {
      ro.disconnect();
      u.destroy();
    },
  };
}

/** A label split at its hyphens (and spaces) into lines that fit `px` CSS pixels (7 px a character). */
export function wrapLabel(label, px) {
  const fit = Math.max(4, Math.floor(px / 7));
  if (label.length <= fit) return label;
  const words = label.split(/(?<=[-\s])/);
  const lines = [''];
  for (const w of words) {
    if (lines[lines.length - 1] && (lines[lines.length - 1] + w).length > fit) lines.push('');
    lines[lines.length - 1] += w;
  }
  return lines.map((l) => l.trimEnd()).join('\n');
}

/** A diagonal hatching in `color` (the dotted group's bars). */
function hatch(color) {
  let pattern = null;
  return (u) => {
    if (pattern) return pattern;
    const t = document.createElement('canvas');
    t.width = t.height = 8;
    const c = t.getContext('2d');
    c.fillStyle = `${color}66`;
    c.fillRect(0, 0, 8, 8);
    c.strokeStyle = color;
    c.lineWidth = 2.5;
    c.beginPath();
    c.moveTo(-2, 10);
    c.lineTo(10, -2);
    c.moveTo(6, 10);
    c.lineTo(10, 6);
    c.moveTo(-2, 2);
    c.lineTo(2, -2);
    c.stroke();
    pattern = u.ctx.createPattern(t, 'repeat');
    return pattern;
  };
}
