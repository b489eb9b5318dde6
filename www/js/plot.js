// Plotting with uPlot (fast canvas charts: 36,000-point series draw in
// milliseconds, ~50 KB, no dependencies, MIT): colours, cards with a PNG
// button, level-of-detail decimation, synchronized cursors and zoom.
import uPlot from '../vendor/uplot/uPlot.esm.js';
import { h, download } from './dom.js';
import { downloadSvg } from './svg-export.js';
import { isMethodName as isMethod, methodDash, methodStyle } from './palette.js';

export { barChart, wrapLabel } from './bar-chart.js';

export { uPlot };

export const TRUTH_COLOR = '#000000';
export const MODEL_COLOR = '#8c8c8c';
export const BAND_FILL = 'rgba(86, 180, 233, 0.22)';

export const methodColor = (name) => methodStyle(name).color;

/**
 * Gives every method of the API (`names`, presets().methodDetails order)
 * its colour once at start-up, so that a method has the same colour in
 * every chart whatever ran first, and adds the CSS rules of its swatches
 * and summary card (through the CSSOM: the CSP forbids inline styles).
 */
export function paintMethodColors(names) {
  const sheet = new CSSStyleSheet();
  for (const name of names) {
    const c = methodColor(name);
    const sel = CSS.escape(`method-${name}`);
    sheet.insertRule(`.swatch.${sel} { background: ${c}; }`, sheet.cssRules.length);
    sheet.insertRule(`.method-card.${sel} { border-left-color: ${c}; }`, sheet.cssRules.length);
    sheet.insertRule(`.line-swatch.${CSS.escape(`layer-${name}`)} { border-color: ${c}; }`, sheet.cssRules.length);
    if (methodStyle(name).dotted) {
      // The dotted group: hatched swatches, dotted card edges and line swatches (palette.js).
      sheet.insertRule(`.swatch.${sel} { background: repeating-linear-gradient(135deg, ${c} 0 3px, #fff 3px 5px); }`, sheet.cssRules.length);
      sheet.insertRule(`.method-card.${sel} { border-left-style: dotted; }`, sheet.cssRules.length);
      sheet.insertRule(`.line-swatch.${CSS.escape(`layer-${name}`)} { border-top-style: dotted; }`, sheet.cssRules.length);
    }
  }
  document.adoptedStyleSheets = [...document.adoptedStyleSheets, sheet];
}

// Work queued with later() runs one item per task (a MessageChannel
// message each), so that a view with many charts never blocks input for
// long: each chart is created and drawn in its own task.
const queue = [];
let pumping = false;
const channel = new MessageChannel();
channel.port1.onmessage = () => {
  const fn = queue.shift();
  try {
    fn?.();
  } catch (e) {
    console.warn(e);
  } finally {
    if (queue.length) channel.port2.postMessage(0);
    else pumping = false;
  }
};
export function later(fn) {
  queue.push(fn);
  if (!pumping) {
    pumping = true;
    channel.port2.postMessage(0);
  }
}
/** Resolves when everything queued so far has run. */
export const settled = () => new Promise((r) => later(r));

/**
 * The charts of a view, one lifecycle for all of them: `add(body, make)`
 * creates a chart in its own task (later) unless the set was cleared or
 * `body` left the page meanwhile; `clear()` destroys every chart and
 * drops the queued ones (a rebuild); `destroy()` is the view's. Each
 * chart is also reachable from its body element (`body.chart`), so that
 * a test can read what a chart draws.
 */
export class ChartSet {
  constructor() {
    this.charts = [];
    this.generation = 0;
  }
  /** Queues `make()` (returning a chart with `destroy()`) for a later task. */
  add(body, make) {
    const gen = this.generation;
    later(() => {
      if (gen !== this.generation || !body.isConnected) return;
      const chart = make();
      body.chart = chart;
      this.charts.push(chart);
    });
  }
  /** The first chart created, if any. */
  get first() {
    return this.charts[0];
  }
  clear() {
    this.generation++;
    for (const c of this.charts) c.destroy();
    this.charts.length = 0;
  }
  destroy() {
    this.clear();
  }
}

/** Points per series drawn at once; zooming in re-reads the full data. */
export const MAX_POINTS = 4000;

/** Indices i0..i1 of sorted `x` covering [lo, hi] (with one point of margin). */
function range(x, lo, hi) {
  let a = 0;
  let b = x.length - 1;
  if (lo != null) {
    let l = 0,
      r = b;
    while (l < r) {
      const m = (l + r) >> 1;
      if (x[m] < lo) l = m + 1;
      else r = m;
    }
    a = Math.max(0, l - 1);
  }
  if (hi != null) {
    let l = 0,
      r = b;
    while (l < r) {
      const m = (l + r + 1) >> 1;
      if (x[m] > hi) r = m - 1;
      else l = m;
    }
    b = Math.min(x.length - 1, l + 1);
  }
  return [a, b];
}

/** Every `step`-th sample of columns between lo and hi, at most `max` points. */
export function decimate(columns, lo, hi, max = MAX_POINTS) {
  const x = columns[0];
  const [a, b] = range(x, lo, hi);
  const step = Math.max(1, Math.ceil((b - a + 1) / max));
  const n = Math.floor((b - a) / step) + 1;
  return columns.map((c) => {
    if (!c) return c;
    if (Array.isArray(c)) {
      const out = new Array(n);
      for (let i = 0, k = a; i < n; i++, k += step) out[i] = c[k];
      return out;
    }
    const out = new Float64Array(n);
    let gaps = false;
    for (let i = 0, k = a; i < n; i++, k += step) {
      out[i] = c[k];
      if (Number.isNaN(out[i])) gaps = true;
    }
    // uPlot draws gaps at null, not at NaN.
    return gaps ? Array.from(out, (v) => (Number.isNaN(v) ? null : v)) : out;
  });
}

/**
 * A titled card around a chart with PNG and SVG buttons; returns {card,
 * body, setPng}: `setPng(fn)` gives the buttons `fn(kind)`, kind "png" or
 * "svg" (a chart's `save`).
 */
export function card(title, { subtitle, png } = {}) {
  const body = h('div', { class: 'plot-body' });
  const btn = h('button', { type: 'button', class: 'small ghost', title: `Download “${title}” as PNG`, text: 'PNG' });
  const svgBtn = h('button', { type: 'button', class: 'small ghost svg-button', title: `Download “${title}” as SVG (vector)`, text: 'SVG' });
  const card = h(
    'figure',
    { class: 'plot-card' },
    h('figcaption', {}, h('span', { class: 'plot-title', text: title }), subtitle ? h('span', { class: 'plot-sub', text: subtitle }) : null, btn, svgBtn),
    body,
  );
  btn.addEventListener('click', () => png?.('png'));
  svgBtn.addEventListener('click', () => png?.('svg'));
  return { card, body, setPng: (fn) => (png = fn) };
}

/** A chart's download in `kind` ("png" or "svg"). */
export function saver(u, title, options) {
  return (kind, name, heading) => (kind === 'svg' ? downloadSvg(u, name, heading ?? title, options) : downloadPng(u, name, heading ?? title));
}

/** Charts whose x zoom (and cursor, via uPlot's sync) move together. */
export class SyncGroup {
  constructor(key) {
    this.key = key;
    this.charts = new Set();
    this.busy = false;
  }
  add(u) {
    this.charts.add(u);
  }
  remove(u) {
    this.charts.delete(u);
  }
  setX(from, min, max) {
    if (this.busy) return;
    this.busy = true;
    try {
      for (const u of this.charts) if (u !== from) u.setScale('x', { min, max });
    } finally {
      this.busy = false;
    }
  }
}

/**
 * A line chart. `columns`: [x, y1, y2, ...] full-resolution arrays.
 * `series`: [{label, color, width, dash, show, fill, band}] for y1.. .
 * Options: xLabel, yLabel, height, group (SyncGroup), log (y), decorate
 * (draw hook (u, ctx)), bands (uPlot bands), yRange.
 */
export const embedded = () => document.body.classList.contains('embed');

export function lineChart(
  container,
  { columns, series, xLabel, yLabel, height: h0 = 220, group, log, decorate, bands, yRange, xRange, xWindow, legend = true, title },
) {
  const height = embedded() ? Math.round(h0 * 0.8) : h0;
  let full = columns;
  let lodBusy = false;
  const width = Math.max(280, container.clientWidth || 600);
  // The data of the initial window only: uPlot's first auto-range is that window.
  const initial = decimate(full, xWindow?.[0] ?? xRange?.[0], xWindow?.[1] ?? xRange?.[1]);
  const opts = {
    width,
    height,
    title: undefined,
    pxAlign: 0,
    // A dashed series (a smoothed estimate) has a dashed legend marker.
    legend: { show: legend, live: true, markers: { dash: (u, i) => (u.series[i].dash ? 'dashed' : 'solid') } },
    cursor: {
      sync: group ? { key: group.key, setSeries: false } : undefined,
      drag: { x: true, y: false, setScale: true },
      points: { size: 5 },
      // Double-click: back to the whole run (uPlot's own reset would use
      // the extent of the decimated, zoomed data).
      bind: {
        dblclick: (u) => () => {
          const x = full[0];
          if (x.length) u.setScale('x', { min: x[0], max: x[x.length - 1] });
          return null;
        },
      },
    },
    scales: {
      x: { time: false, ...(xRange ? { range: () => [...xRange] } : {}) },
      y: { distr: log ? 3 : 1, ...(yRange ? { range: yRange } : {}) },
    },
    axes: [
      { label: xLabel, labelSize: 18, size: 36, stroke: '#333', grid: { stroke: '#e6e6e6' }, ticks: { stroke: '#ccc' } },
      valueAxis(yLabel, log ? logTicks : undefined, log),
    ],
    series: [
      { label: xLabel?.replace(/ \(.*\)$/, '') ?? 'x', value: (_u, v) => (v == null ? '–' : fmtTick(v)) },
      ...series.map((s) => ({
        label: s.label,
        stroke: s.color,
        width: s.width ?? 1.5,
        dash: lineDash(s),
        show: s.show ?? true,
        fill: s.fill,
        points: { show: false },
        spanGaps: false,
        value: (_u, v) => (v == null ? '–' : fmtTick(v)),
      })),
    ],
    bands,
    hooks: {
      draw: decorate ? [(u) => decorate(u, u.ctx)] : [],
      setScale: [
        (u, key) => {
          if (key !== 'x' || lodBusy) return;
          const { min, max } = u.scales.x;
          // Re-decimate for the visible range (full resolution when zoomed
          // in), after uPlot has finished this update. setData keeps the old
          // index window, so the scale is set again to recompute it.
          queueMicrotask(() => {
            lodBusy = true;
            try {
              u.setData(decimate(full, min, max), false);
              u.setScale('x', { min, max });
            } finally {
              lodBusy = false;
            }
          });
          group?.setX(u, min, max);
        },
      ],
    },
  };
  const u = new uPlot(opts, initial, container);
  group?.add(u);
  const ro = new ResizeObserver(() => {
    const w = container.clientWidth;
    if (w > 0 && Math.abs(w - u.width) > 2) u.setSize({ width: w, height });
  });
  ro.observe(container);
  return {
    u,
    setColumns(cols) {
      full = cols;
      const { min, max } = u.scales.x;
      lodBusy = true;
      try {
        u.setData(decimate(full, min, max), false);
        u.setScale('x', { min, max });
      } finally {
        lodBusy = false;
      }
    },
    png: (name, heading) => downloadPng(u, name, heading ?? title),
    save: saver(u, title),
    destroy() {
      ro.disconnect();
      group?.remove(u);
      u.destroy();
    },
  };
}

/**
 * A series' dash: a series labelled with a method's name (or "NAME
 * smoothed") takes that method's line style (palette.js methodDash), any
 * other its own.
 */
function lineDash(s) {
  const m = /^(\S+)( smoothed)?$/.exec(s.label ?? '');
  if (m && isMethod(m[1])) return methodDash(m[1], Boolean(m[2]));
  return s.dash;
}

/** The y axis of the line and bar charts: `values` formats its ticks. */
export function valueAxis(label, values, log) {
  return {
    label,
    labelSize: 18,
    size: 64,
    stroke: '#333',
    grid: { stroke: '#e6e6e6' },
    ticks: { stroke: '#ccc' },
    values,
    splits: log ? logSplits : undefined,
  };
}

function logSplits(_u, _axisIdx, min, max) {
  if (!(min > 0 && max > min)) return [];
  const lo = Math.floor(Math.log10(min)),
    hi = Math.ceil(Math.log10(max));
  const mult = hi - lo <= 2 ? [1, 2, 5] : hi - lo <= 4 ? [1, 3] : [1];
  const out = [];
  for (let e = lo; e <= hi; e++)
    for (const m of mult) {
      const v = m * 10 ** e;
      if (v >= min * 0.999 && v <= max * 1.001) out.push(Number(v.toPrecision(3)));
    }
  return out;
}

/** Tick labels of a log axis: 10^k as 1e-3 etc. */
function logTicks(_u, splits) {
  return splits.map((v) => (v == null ? '' : fmtTick(v)));
}

export function fmtTick(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a < 1e-3 || a >= 1e5) return v.toExponential(1).replace('e', 'e');
  return String(Number(v.toPrecision(4)));
}

/** The chart's canvas with a title and its legend, as a PNG file. */
export function downloadPng(u, name, title) {
  canvasWithLegend(u, title).toBlob((b) => b && download(b, `${name}.png`), 'image/png');
}

export function canvasWithLegend(u, title) {
  const src = u.ctx.canvas;
  const r = src.width / u.width || 1;
  const items = u.series.slice(1).filter((s) => s.show !== false && s.label);
  const pad = 10 * r;
  const titleH = title ? 24 * r : 0;
  const legendH = items.length ? 22 * r : 0;
  const out = document.createElement('canvas');
  out.width = src.width + 2 * pad;
  out.height = src.height + titleH + legendH + 2 * pad;
  const c = out.getContext('2d');
  c.fillStyle = '#fff';
  c.fillRect(0, 0, out.width, out.height);
  c.fillStyle = '#111';
  c.textBaseline = 'middle';
  if (title) {
    c.font = `600 ${14 * r}px system-ui, sans-serif`;
    c.fillText(title, pad, pad + titleH / 2);
  }
  c.drawImage(src, pad, pad + titleH);
  let x = pad;
  const y = pad + titleH + src.height + legendH / 2;
  c.font = `${12 * r}px system-ui, sans-serif`;
  for (const s of items) {
    const color = typeof s._stroke === 'string' ? s._stroke : typeof s._fill === 'string' ? s._fill : typeof s.stroke === 'function' ? s.stroke(u, 1) : '#000';
    if (s.dash && !s.paths) {
      // A dashed line (a smoothed estimate) as a dashed stroke.
      c.strokeStyle = color;
      c.lineWidth = 2.5 * r;
      c.setLineDash(s.dash.map((d) => d * r * 0.6));
      c.beginPath();
      c.moveTo(x, y);
      c.lineTo(x + 16 * r, y);
      c.stroke();
      c.setLineDash([]);
    } else {
      c.fillStyle = color;
      c.fillRect(x, y - 4 * r, 16 * r, 8 * r);
    }
    c.fillStyle = '#111';
    c.fillText(String(s.label), x + 20 * r, y);
    x += 28 * r + c.measureText(String(s.label)).width;
  }
  return out;
}

/**
 * A log-log scatter: one mark per point, one legend entry each.
 * `points`: [{label, color, x, y, detail}] (x, y > 0; others are left
 * out); `detail` is the hover text's lines. Options: xLabel, yLabel,
 * height, title. The chart's `marks` are the points it draws.
 */
export function scatterChart(container, { points, xLabel, yLabel, height: h0 = 260, title }) {
  const height = embedded() ? Math.round(h0 * 0.8) : h0;
  const width = Math.max(260, container.clientWidth || 400);
  // In the order given (the legend's), each mark a series with one value at its own x.
  const marks = points.filter((p) => p.x > 0 && p.y > 0 && Number.isFinite(p.x) && Number.isFinite(p.y));
  // uPlot's x is one sorted column: mark k sits at row at[k].
  const rows = marks.map((_, k) => k).sort((a, b) => marks[a].x - marks[b].x);
  const at = new Array(marks.length);
  rows.forEach((k, r) => {
    at[k] = r;
  });
  const xs = Float64Array.from(rows, (k) => marks[k].x);
  const data = [xs, ...marks.map((p, k) => rows.map((_, r) => (r === at[k] ? p.y : null)))];
  const span = (vals) => {
    if (!vals.length) return [0.1, 10];
    const lo = Math.min(...vals),
      hi = Math.max(...vals);
    return [lo / 1.8, hi * 1.8];
  };
  const [x0, x1] = span(marks.map((p) => p.x));
  const [y0, y1] = span(marks.map((p) => p.y));
  const tip = h('div', { class: 'scatter-tip', role: 'tooltip', props: { hidden: true } });
  const hover = (u) => {
    const { left, top } = u.cursor;
    let best = null;
    let bestD = 28;
    marks.forEach((p) => {
      const d = Math.hypot(u.valToPos(p.x, 'x') - left, u.valToPos(p.y, 'y') - top);
      if (d < bestD) {
        bestD = d;
        best = p;
      }
    });
    if (!best || left < 0) {
      tip.hidden = true;
      return;
    }
    tip.replaceChildren(h('strong', { text: best.label }), ...best.detail.map((t) => h('div', { text: t })));
    tip.hidden = false;
    const px = u.valToPos(best.x, 'x');
    const py = u.valToPos(best.y, 'y');
    // Left or right of the mark, whichever has room (CSSOM: no inline style attribute).
    tip.style.left = `${px + 12}px`;
    tip.style.top = `${Math.max(0, py - 10)}px`;
    if (px + 12 + tip.offsetWidth > u.over.clientWidth) tip.style.left = `${Math.max(0, px - 12 - tip.offsetWidth)}px`;
  };
  const opts = {
    width,
    height,
    legend: { show: true, live: false },
    cursor: { show: true, drag: { x: false, y: false }, points: { show: false }, x: false, y: false },
    select: { show: false },
    scales: {
      x: { time: false, distr: 3, range: () => [x0, x1] },
      y: { distr: 3, range: () => [y0, y1] },
    },
    axes: [
      // Every split labelled (uPlot's log axes label only some by default).
      { ...valueAxis(xLabel, (_u, s) => s.map((v) => (v == null ? '' : fmtTick(v))), true), size: 44, filter: (_u, s) => s },
      { ...valueAxis(yLabel, (_u, s) => s.map((v) => (v == null ? '' : fmtTick(v))), true), filter: (_u, s) => s },
    ],
    series: [
      { label: 'x' },
      ...marks.map((p) => ({
        label: p.label,
        stroke: p.color,
        fill: p.color,
        width: 0,
        paths: () => null,
        points: { show: true, size: 12, width: 1.5, stroke: '#ffffff', fill: p.color },
      })),
    ],
    hooks: { setCursor: [hover] },
  };
  const u = new uPlot(opts, data, container);
  u.over.append(tip);
  const ro = new ResizeObserver(() => {
    const w = container.clientWidth;
    if (w > 0 && Math.abs(w - u.width) > 2) u.setSize({ width: w, height });
  });
  ro.observe(container);
  return {
    u,
    marks: marks.map((p) => ({ label: p.label, x: p.x, y: p.y, color: p.color })),
    png: (name, heading) => downloadPng(u, name, heading ?? title),
    save: saver(u, title),
    destroy() {
      ro.disconnect();
      u.destroy();
    },
  };
}
