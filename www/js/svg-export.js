// A uPlot chart as an SVG file (beside its PNG): the axes with their ticks
// and labels, each shown series as a polyline (a bar chart's bars as
// rectangles, a scatter's marks as circles), the title and the legend,
// in the chart's CSS pixels and what it shows now (its zoom, its hidden
// series). Vector output for handouts and slides (docs/PLAYGROUND.md,
// "Printing").
import { download } from './dom.js';

const esc = (t) => String(t).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
const n = (v) => Number(v.toFixed(2));

/** The colour a series draws with (uPlot keeps a function once built). */
function colorOf(u, s, i) {
  const c = typeof s.stroke === 'function' ? s.stroke(u, i) : s.stroke;
  return typeof c === 'string' ? c : '#000';
}

/** Text of one or more lines (uPlot's tick labels split at \n). */
function text(x, y, label, attrs = '') {
  const lines = String(label).split('\n');
  if (lines.length === 1) return `<text x="${n(x)}" y="${n(y)}"${attrs}>${esc(label)}</text>`;
  return `<text x="${n(x)}" y="${n(y)}"${attrs}>${lines.map((l, k) => `<tspan x="${n(x)}" dy="${k ? '1.15em' : 0}">${esc(l)}</tspan>`).join('')}</text>`;
}

function axes(u, L, T, PW, PH) {
  const out = [];
  u.axes.forEach((a, i) => {
    if (a.show === false || !a._splits) return;
    const horizontal = a.side === 0 || a.side === 2;
    a._splits.forEach((v, k) => {
      const label = a._values?.[k];
      if (v == null) return;
      const p = u.valToPos(v, a.scale);
      if (horizontal) {
        const x = L + p;
        if (a.grid?.show !== false) out.push(`<line x1="${n(x)}" y1="${n(T)}" x2="${n(x)}" y2="${n(T + PH)}" stroke="#e6e6e6"/>`);
        if (label != null && label !== '') out.push(text(x, T + PH + 14, label, ' text-anchor="middle"'));
      } else {
        const y = T + p;
        out.push(`<line x1="${n(L)}" y1="${n(y)}" x2="${n(L + PW)}" y2="${n(y)}" stroke="#e6e6e6"/>`);
        if (label != null && label !== '') out.push(text(L - 6, y + 4, label, ' text-anchor="end"'));
      }
    });
    if (a.label) {
      if (horizontal) out.push(text(L + PW / 2, u.height - 4, a.label, ' text-anchor="middle"'));
      else out.push(`<text transform="translate(14 ${n(T + PH / 2)}) rotate(-90)" text-anchor="middle">${esc(a.label)}</text>`);
    }
    if (i === 0) out.push(`<line x1="${n(L)}" y1="${n(T + PH)}" x2="${n(L + PW)}" y2="${n(T + PH)}" stroke="#333"/>`);
  });
  return out;
}

/** One shown series: a polyline per unbroken run of values, or its bars or marks. */
function seriesMarks(u, i, L, T, PH, bars) {
  const s = u.series[i];
  const color = colorOf(u, s, i);
  const xs = u.data[0];
  const ys = u.data[i];
  const attrs = `data-series="${esc(s.label)}"`;
  if (bars) {
    const rects = [];
    ys.forEach((v, c) => {
      if (v == null) return;
      const x0 = L + u.valToPos(xs[c] + bars.offset(i - 1), 'x');
      const x1 = L + u.valToPos(xs[c] + bars.offset(i - 1) + bars.size, 'x');
      const y = T + u.valToPos(v, 'y');
      rects.push(`<rect x="${n(x0)}" y="${n(y)}" width="${n(x1 - x0)}" height="${n(T + PH - y)}"/>`);
    });
    const dashed = s.dash ? ` fill-opacity="0.35" stroke="${color}" stroke-dasharray="${s.dash.join(' ')}"` : '';
    return `<g ${attrs} fill="${color}"${dashed}>${rects.join('')}</g>`;
  }
  if (s.points?.show === true && s.width === 0) {
    const dots = [];
    ys.forEach((v, c) => {
      if (v != null) dots.push(`<circle cx="${n(L + u.valToPos(xs[c], 'x'))}" cy="${n(T + u.valToPos(v, 'y'))}" r="6"/>`);
    });
    return `<g ${attrs} fill="${color}" stroke="#fff" stroke-width="1.5">${dots.join('')}</g>`;
  }
  const runs = [];
  let run = [];
  for (let k = 0; k < xs.length; k++) {
    const v = ys[k];
    if (v == null || !Number.isFinite(v)) {
      if (run.length) runs.push(run);
      run = [];
      continue;
    }
    run.push(`${n(L + u.valToPos(xs[k], 'x'))},${n(T + u.valToPos(v, 'y'))}`);
  }
  if (run.length) runs.push(run);
  const dash = s.dash ? ` stroke-dasharray="${s.dash.join(' ')}"` : '';
  return `<g ${attrs} fill="none" stroke="${color}" stroke-width="${s.width ?? 1.5}"${dash} stroke-linejoin="round">${runs.map((r) => `<polyline points="${r.join(' ')}"/>`).join('')}</g>`;
}

/**
 * The SVG text of chart `u` with `title` above it and its legend below;
 * `bars`: {offset(seriesIndex), size} in x units when the series are bars.
 */
export function chartSvg(u, title, { bars } = {}) {
  const r = u.ctx.canvas.width / u.width || 1;
  const titleH = title ? 24 : 0;
  const L = u.bbox.left / r;
  const T = u.bbox.top / r;
  const PW = u.bbox.width / r;
  const PH = u.bbox.height / r;
  const shown = u.series.map((_s, i) => i).filter((i) => i > 0 && u.series[i].show !== false);
  const legend = shown.filter((i) => u.series[i].label);
  const legendH = legend.length ? 22 * Math.ceil(legend.length / 4) : 0;
  const W = u.width;
  const H = u.height + titleH + legendH;
  const body = [
    ...axes(u, L, T, PW, PH),
    `<clipPath id="plot-area"><rect x="${n(L)}" y="${n(T)}" width="${n(PW)}" height="${n(PH)}"/></clipPath>`,
    `<g clip-path="url(#plot-area)">${shown.map((i) => seriesMarks(u, i, L, T, PH, bars)).join('')}</g>`,
  ];
  const items = legend.map((i, k) => {
    const s = u.series[i];
    const x = 10 + (k % 4) * (W / 4);
    const y = u.height + 14 + 22 * Math.floor(k / 4);
    const dash = s.dash ? ` stroke-dasharray="${s.dash.join(' ')}"` : '';
    return `<line x1="${n(x)}" y1="${n(y - 4)}" x2="${n(x + 16)}" y2="${n(y - 4)}" stroke="${colorOf(u, s, i)}" stroke-width="3"${dash}/>${text(x + 20, y, s.label)}`;
  });
  return [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${n(H)}" viewBox="0 0 ${W} ${n(H)}" font-family="system-ui, sans-serif" font-size="11">`,
    `<rect width="100%" height="100%" fill="#fff"/>`,
    title ? `<text x="8" y="17" font-size="14" font-weight="600">${esc(title)}</text>` : '',
    `<g transform="translate(0 ${titleH})" fill="#111">${body.join('')}${items.join('')}</g>`,
    '</svg>',
  ].join('\n');
}

/** Downloads chart `u` as `name`.svg. */
export function downloadSvg(u, name, title, options) {
  download(new Blob([chartSvg(u, title, options)], { type: 'image/svg+xml' }), `${name}.svg`);
}
