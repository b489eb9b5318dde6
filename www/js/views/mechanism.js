// Mechanism: the linkage drawn from the recorded coordinates: ground truth,
// the model with errors and each method's estimate overlaid; play, pause,
// scrub and speed. Drawn on a canvas (a drawing, not a chart).
import { h, replace, download } from '../dom.js';
import { TRUTH_COLOR, MODEL_COLOR, methodColor } from '../plot.js';
import { linkageOf, barLength, elementsOf } from '../meta.js';
import { fixed } from '../format.js';
import { methodDash } from '../palette.js';
import { sensorLook } from '../sensor-kinds.js';
import { slidersOf, guideTravel, drawGuide, drawBlock, screenAngle } from './mechanism-sliders.js';
import { readoutTable } from './mechanism-readout.js';

const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10];

export const mechanismView = {
  id: 'mechanism',
  title: 'Mechanism',
  render(el, ctx) {
    const { result, meta } = ctx;
    const linkage = linkageOf(meta, result.scenario.mechanism);
    const elements = elementsOf(linkage);
    const hist = result.history;
    const labels = result.labels;
    const t = hist.time;
    // Recorded readings (observeReadings) have no true coordinates: the
    // first estimate carries the labels, sensors and paths instead.
    const hasTruth = hist.truth.coordinates.length > 0;
    const truthPos = hist.truth.position.length ? hist.truth.position : null;
    const ref = hasTruth ? hist.truth.coordinates : (hist.methods[0]?.motion.coordinates ?? hist.model.coordinates);
    const layers = [
      ...(hasTruth ? [{ name: 'ground truth', color: TRUTH_COLOR, width: 7, alpha: 0.28, coords: hist.truth.coordinates, key: 'truth' }] : []),
      { name: hasTruth ? 'model with errors' : 'model', color: MODEL_COLOR, width: 2.5, dash: [7, 5], alpha: 1, coords: hist.model.coordinates, key: 'model' },
      ...hist.methods.map((m) => ({
        name: m.method,
        color: methodColor(m.method),
        dash: methodDash(m.method),
        width: 2,
        alpha: 1,
        coords: m.motion.coordinates,
        key: m.method,
      })),
    ];
    const visible = new Set(layers.map((l) => l.key));
    const pointIndex = new Map();
    labels.coordinates.forEach((c, i) => {
      const [name, axis] = splitLabel(c);
      if (axis === 'x' || axis === 'y') pointIndex.set(name, { ...(pointIndex.get(name) ?? {}), [axis]: i });
    });
    const fixedPts = new Map(linkage.points.filter((p) => p.fixed).map((p) => [p.name, [p.x, p.y]]));
    const sensors = result.sensors; // as the core expanded the scenario's set
    const sliders = slidersOf(linkage);

    const pointAt = (coords, name, k) => {
      const f = fixedPts.get(name);
      if (f) return f;
      const ix = pointIndex.get(name);
      if (!ix || ix.x == null) return null;
      return [coords[ix.x][k], coords[ix.y][k]];
    };

    // World bounds over everything drawn.
    let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
    for (const [x, y] of fixedPts.values()) {
      x0 = Math.min(x0, x);
      x1 = Math.max(x1, x);
      y0 = Math.min(y0, y);
      y1 = Math.max(y1, y);
    }
    for (const layer of layers) {
      for (const { x, y } of pointIndex.values()) {
        const [ax, bx] = extent(layer.coords[x]);
        const [ay, by] = extent(layer.coords[y]);
        x0 = Math.min(x0, ax);
        x1 = Math.max(x1, bx);
        y0 = Math.min(y0, ay);
        y1 = Math.max(y1, by);
      }
    }
    // A fixed guide is drawn over the travel of its block in every layer.
    const guides = new Map();
    for (const sl of sliders) {
      const ix = pointIndex.get(sl.point);
      if (!sl.u || !ix) continue;
      const ends = guideTravel(
        sl,
        layers.map((l) => [l.coords[ix.x], l.coords[ix.y]]),
      );
      if (ends) guides.set(sl.name, ends);
    }
    const span = Math.max(x1 - x0, y1 - y0, 1e-6);
    [x0, x1, y0, y1] = [x0 - 0.08 * span, x1 + 0.08 * span, y0 - 0.08 * span, y1 + 0.08 * span];

    const canvas = h('canvas', {
      class: 'mech-canvas',
      tabindex: '0',
      'aria-label': 'Animation of the linkage: ground truth, model with errors and the estimates',
    });
    const play = h('button', { type: 'button', class: 'small play', text: 'Play' });
    const restart = h('button', { type: 'button', class: 'small', title: 'Back to t = 0', text: 'Start' });
    const scrub = h('input', { type: 'range', min: '0', max: String(t.length - 1), step: '1', 'aria-label': 'Time', props: { value: '0' } });
    const timeText = h('output', { class: 'time-readout', text: 't = 0.00 s' });
    const speed = h(
      'select',
      { 'aria-label': 'Playback speed' },
      SPEEDS.map((v) => h('option', { value: String(v), text: `${v}×`, props: { selected: v === 1 } })),
    );
    const png = h('button', { type: 'button', class: 'small ghost', text: 'PNG', title: 'Download this frame as PNG' });
    const legend = h(
      'div',
      { class: 'mech-legend' },
      layers.map((l) => {
        const id = `mech-show-${l.key}`;
        const cb = h('input', { type: 'checkbox', id, props: { checked: true } });
        cb.addEventListener('change', () => {
          if (cb.checked) visible.add(l.key);
          else visible.delete(l.key);
          background = null;
          draw();
        });
        return h(
          'span',
          { class: 'legend-item' },
          cb,
          h('label', { for: id }, h('span', { class: `line-swatch layer-${l.key.replace(/[^a-zA-Z0-9_]/g, '')}`, 'aria-hidden': 'true' }), l.name),
        );
      }),
    );
    const readout = h('table', { class: 'data compact readout' });
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: hasTruth
            ? 'The three simulations of the paper: the ground truth (wide grey), the model with errors running on its own (dashed) and each observer, which corrects that same model with the sensor readings. The estimates sit on top of the truth; the model with errors drifts away. Faint lines: paths of the moving joints over the first 30 s.'
            : `Your readings: no true coordinates, so no ground truth is drawn. The model running on its own (dashed) and each observer, which corrects that model with the readings. Faint lines: paths of the joints as ${hist.methods[0]?.method ?? 'the model'} estimates them over the first 30 s.`,
        }),
      ),
      h(
        'div',
        { class: 'mech-wrap' },
        canvas,
        h('div', { class: 'mech-controls' }, restart, play, scrub, timeText, h('label', { class: 'inline' }, 'Speed ', speed), png),
        legend,
        readout,
      ),
    );

    let k = 0;
    let playing = false;
    let raf = 0;
    let last = 0;
    let simTime = 0;
    let lastReadout = 0;
    const dtRec = t.length > 1 ? t[1] - t[0] : 1;

    // Faint paths of the moving points of the truth.
    let pathEnd = 0;
    while (pathEnd < t.length && t[pathEnd] <= t[0] + 30 && pathEnd < 12000) pathEnd++;
    const paths = [...pointIndex.keys()].map((name) => {
      const ix = pointIndex.get(name);
      const xs = ref[ix.x],
        ys = ref[ix.y];
      return { xs, ys };
    });

    const ctx2 = canvas.getContext('2d');
    let W = 0,
      H = 0,
      dpr = 1,
      sc = 1,
      ox = 0,
      oy = 0;
    const toPx = ([x, y]) => [ox + (x - x0) * sc, oy + (y1 - y) * sc];
    const resize = () => {
      dpr = window.devicePixelRatio || 1;
      const cw = canvas.clientWidth || 600;
      const ch = Math.min(Math.max(260, (cw * (y1 - y0)) / (x1 - x0)), 520);
      canvas.style.height = `${ch}px`;
      W = cw;
      H = ch;
      canvas.width = Math.round(cw * dpr);
      canvas.height = Math.round(ch * dpr);
      sc = Math.min(W / (x1 - x0), H / (y1 - y0));
      ox = (W - (x1 - x0) * sc) / 2;
      oy = (H - (y1 - y0) * sc) / 2;
      // The projection, for tests: px = ox + (x - x0) sc, py = oy + (y1 - y) sc (CSS pixels).
      canvas.dataset.projection = JSON.stringify({ x0, y1, sc, ox, oy });
      background = null;
      draw();
    };

    // The static part (scale bar, joint paths, ground) is drawn once per
    // size into an offscreen canvas; each frame copies it and draws the bars.
    let background = null;
    function drawBackground() {
      background = document.createElement('canvas');
      background.width = canvas.width;
      background.height = canvas.height;
      const c = background.getContext('2d');
      c.setTransform(dpr, 0, 0, dpr, 0, 0);
      c.fillStyle = '#fff';
      c.fillRect(0, 0, W, H);
      const meter = niceLength((x1 - x0) / 5);
      c.strokeStyle = '#555';
      c.fillStyle = '#555';
      c.lineWidth = 1.5;
      c.setLineDash([]);
      c.beginPath();
      c.moveTo(12, H - 14);
      c.lineTo(12 + meter * sc, H - 14);
      c.stroke();
      c.font = '12px system-ui, sans-serif';
      c.textBaseline = 'bottom';
      c.fillText(`${meter} m`, 12, H - 18);
      if (visible.has(hasTruth ? 'truth' : (hist.methods[0]?.method ?? 'model'))) {
        c.strokeStyle = 'rgba(0,0,0,0.16)';
        c.lineWidth = 1.5; // not a hairline: hairlines add up where the path repeats
        // The paths over the first 30 s (a few swings), every recorded step:
        // a decimated path over a long run would cut chords across the arcs.
        for (const { xs, ys } of paths) {
          c.beginPath();
          tracePath(c, xs, ys, pathEnd, x0, y1, sc, ox, oy);
          c.stroke();
        }
      }
      const fixedList = [...fixedPts.values()];
      c.strokeStyle = '#999';
      c.lineWidth = 1;
      c.setLineDash([3, 4]);
      if (fixedList.length > 1) {
        c.beginPath();
        fixedList.forEach((p, i) => {
          const [px, py] = toPx(p);
          if (i) c.lineTo(px, py);
          else c.moveTo(px, py);
        });
        c.stroke();
      }
      c.setLineDash([]);
      for (const p of fixedList) groundSymbol(c, toPx(p));
      for (const [, [a, b]] of guides) drawGuide(c, toPx(a), toPx(b));
    }

    /** Each slider's block in `layer` at step k: on its fixed guide, or along its guide bar. */
    function drawBlocks(c, layer, fill, blocks) {
      for (const sl of sliders) {
        const at = pointAt(layer.coords, sl.point, k);
        if (!at) continue;
        let angle = sl.u ? screenAngle([0, 0], sl.u) : null;
        if (sl.bar != null) {
          const bar = elements.find((b) => b.name === sl.bar);
          const a = bar && pointAt(layer.coords, bar.from, k);
          const b = bar && pointAt(layer.coords, bar.to, k);
          if (!a || !b) continue;
          angle = screenAngle(a, b);
        }
        const px = toPx(at);
        drawBlock(c, px, angle, fill);
        blocks.push({ slider: sl.name, layer: layer.key, x: px[0], y: px[1], angle });
      }
    }

    function draw() {
      const c = ctx2;
      if (!background || background.width !== canvas.width || background.height !== canvas.height) drawBackground();
      c.setTransform(1, 0, 0, 1, 0, 0);
      c.drawImage(background, 0, 0);
      c.setTransform(dpr, 0, 0, dpr, 0, 0);
      // Layers: truth first (wide, light), model, then the estimates.
      // The joints drawn (CSS pixels) are kept on the canvas for tests.
      const joints = [];
      const blocks = [];
      const firstShown = layers.find((l) => visible.has(l.key));
      for (const layer of layers) {
        if (!visible.has(layer.key)) continue;
        c.globalAlpha = layer.alpha;
        c.strokeStyle = layer.color;
        c.lineWidth = layer.width;
        c.lineCap = 'round';
        c.setLineDash(layer.dash ?? []);
        // A bar is a line; a body its filled outline, a disc a disc (meta.js bodyShape).
        for (const el of elements) {
          const corners = el.points.map((name) => pointAt(layer.coords, name, k));
          if (corners.some((p) => !p)) continue;
          c.beginPath();
          if (el.shape === 'disc') {
            const [[ax, ay], [bx, by]] = corners.map(toPx);
            c.arc(ax, ay, Math.hypot(bx - ax, by - ay), 0, 2 * Math.PI);
          } else corners.forEach((p, i) => (i ? c.lineTo(...toPx(p)) : c.moveTo(...toPx(p))));
          if (el.body && el.shape !== 'disc') c.closePath();
          // Filled once, by the first layer drawn (the truth's when shown): stacked fills would hide the others.
          if (el.body && layer === firstShown) {
            c.save();
            c.globalAlpha = 0.12;
            c.fillStyle = layer.color;
            c.fill();
            c.restore();
          }
          c.stroke();
        }
        // A block is a rectangle, not a bar: the truth's in a narrower line.
        c.lineWidth = Math.min(layer.width, 3);
        drawBlocks(c, layer, layer === firstShown ? layer.color : null, blocks);
        c.setLineDash([]);
        c.fillStyle = layer.color;
        for (const name of pointIndex.keys()) {
          const p = pointAt(layer.coords, name, k);
          if (!p) continue;
          const [px, py] = toPx(p);
          joints.push({ layer: layer.key, point: name, step: k, x: px, y: py });
          c.beginPath();
          c.arc(px, py, layer.key === 'truth' ? 5 : 2.5, 0, 2 * Math.PI);
          c.fill();
        }
        c.globalAlpha = 1;
      }
      // Labels and sensors on the truth.
      c.fillStyle = '#222';
      c.font = '12px system-ui, sans-serif';
      c.textBaseline = 'middle';
      for (const p of linkage.points) {
        const q = pointAt(ref, p.name, k);
        if (!q) continue;
        const [px, py] = toPx(q);
        c.fillText(p.name, px + 8, py - 10);
      }
      // Each body's name at the middle of its points (a disc's at its centre, below the hinge's).
      c.fillStyle = '#1f5f8b';
      for (const el of elements) {
        if (!el.body) continue;
        const corners = el.points.map((name) => pointAt(ref, name, k));
        if (corners.some((p) => !p)) continue;
        const at = el.shape === 'disc' ? corners[0] : corners.reduce((s, p) => [s[0] + p[0] / corners.length, s[1] + p[1] / corners.length], [0, 0]);
        const [px, py] = toPx(at);
        c.fillText(el.name, px + 8, py + 12);
      }
      // Each slider's name under its block and its guide's hatching.
      for (const sl of sliders) {
        const q = pointAt(ref, sl.point, k);
        if (!q) continue;
        const [px, py] = toPx(q);
        c.fillText(sl.name, px - 14, py + 26);
      }
      drawSensors(c, sensors, k);
      // What was drawn (CSS pixels), for tests: the joints, each slider's block per layer and each fixed guide's ends.
      canvas.joints = joints;
      canvas.sliders = { blocks, guides: [...guides].map(([name, ends]) => ({ slider: name, ends: ends.map(toPx) })) };
    }

    function drawSensors(c, list, kk) {
      c.save();
      c.strokeStyle = '#CC79A7';
      c.fillStyle = '#CC79A7';
      c.lineWidth = 2;
      // Each kind's mark and label from its row (sensor-kinds.js).
      for (const s of list) {
        const look = sensorLook(s.kind);
        if (!look) continue;
        if (look.glyph === 'hub') {
          const bar = elements.find((b) => b.name === linkage.dofs[s.dof]?.bar);
          const hub = bar && (fixedPts.get(bar.from) ?? fixedPts.get(bar.to));
          if (!hub) continue;
          const [px, py] = toPx(hub);
          c.beginPath();
          c.arc(px, py, 11, 0, 2 * Math.PI);
          c.stroke();
          label(c, look.short, px - 52, py + 4);
        } else if (look.glyph === 'ring' && s.point != null) {
          const at = pointAt(ref, s.point, kk);
          if (!at) continue;
          ring(c, toPx(at), `${look.short} ${s.axis}`);
        } else {
          const bar = elements.find((b) => b.name === s.bar);
          if (!bar) continue;
          const a = pointAt(ref, bar.from, kk),
            b = pointAt(ref, bar.to, kk);
          if (!a || !b) continue;
          const len = Math.hypot(b[0] - a[0], b[1] - a[1]) || 1;
          const u = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
          if (look.glyph === 'arc') {
            const mid = toPx([(a[0] + b[0]) / 2, (a[1] + b[1]) / 2]);
            c.beginPath();
            c.arc(mid[0], mid[1], 8, 0.3, 1.75 * Math.PI);
            c.stroke();
            label(c, look.short, mid[0] + 10, mid[1] + 12);
            continue;
          }
          // Along the bar and across it (+90 degrees), in the drawn bar's scale.
          const scale = len / (barLength(linkage, bar) || len);
          const d = (s.distance ?? 0) * scale;
          const across = (s.offsetAcross ?? 0) * scale;
          const [px, py] = toPx([a[0] + u[0] * d - u[1] * across, a[1] + u[1] * d + u[0] * across]);
          if (look.glyph === 'ring') {
            ring(c, [px, py], `${look.short} ${s.axis}`);
            continue;
          }
          const ang = Math.atan2(u[1], u[0]) + (s.axisAngle ?? 0);
          const ex = Math.cos(ang),
            ey = -Math.sin(ang);
          c.fillRect(px - 4, py - 4, 8, 8);
          c.beginPath();
          c.moveTo(px, py);
          c.lineTo(px + ex * 26, py + ey * 26);
          c.stroke();
          c.beginPath();
          c.moveTo(px + ex * 26, py + ey * 26);
          c.lineTo(px + ex * 20 - ey * 4, py + ey * 20 + ex * 4);
          c.lineTo(px + ex * 20 + ey * 4, py + ey * 20 - ex * 4);
          c.closePath();
          c.fill();
        }
      }
      c.restore();
    }

    const updateReadout = readoutTable(readout, { labels, hist, truthPos, hasTruth, time: t, step: () => k });

    const setFrame = (i) => {
      k = Math.max(0, Math.min(t.length - 1, i));
      scrub.value = String(k);
      timeText.textContent = `t = ${fixed(t[k], 2)} s`;
      draw();
      // The table below follows at 10 Hz while playing (text layout is the
      // costly part of a frame), at once when scrubbing.
      const now = performance.now();
      if (!playing || now - lastReadout > 100) {
        lastReadout = now;
        updateReadout();
      }
    };
    const tick = (now) => {
      if (!playing) return;
      const dt = last ? Math.min(0.1, (now - last) / 1000) : 0;
      last = now;
      simTime += dt * Number(speed.value);
      let i = Math.round(simTime / dtRec);
      if (i >= t.length) {
        simTime = 0;
        i = 0;
      }
      setFrame(i);
      raf = requestAnimationFrame(tick);
    };
    const setPlaying = (p) => {
      playing = p;
      play.textContent = p ? 'Pause' : 'Play';
      play.classList.toggle('playing', p);
      if (!p) updateReadout();
      cancelAnimationFrame(raf);
      if (p) {
        last = 0;
        simTime = k * dtRec;
        raf = requestAnimationFrame(tick);
      }
    };
    play.addEventListener('click', () => setPlaying(!playing));
    restart.addEventListener('click', () => {
      simTime = 0;
      setFrame(0);
    });
    scrub.addEventListener('input', () => {
      simTime = Number(scrub.value) * dtRec;
      setFrame(Number(scrub.value));
    });
    canvas.addEventListener('keydown', (e) => {
      if (e.key === ' ') {
        e.preventDefault();
        setPlaying(!playing);
      }
      if (e.key === 'ArrowRight') setFrame(k + Math.max(1, Math.round(0.1 / dtRec)));
      if (e.key === 'ArrowLeft') setFrame(k - Math.max(1, Math.round(0.1 / dtRec)));
    });
    png.addEventListener('click', () => canvas.toBlob((b) => b && download(b, 'mbkf-mechanism.png'), 'image/png'));
    const ro = new ResizeObserver(() => {
      if (Math.abs((canvas.clientWidth || 0) - W) > 1) resize();
    });
    ro.observe(canvas);
    resize();
    setFrame(0);
    const reduced = window.matchMedia?.('(prefers-reduced-motion: reduce)').matches;
    if (!reduced && !ctx.still) setPlaying(true);
    return {
      hide() {
        setPlaying(false);
      },
      show() {
        if (!reduced && !ctx.still) setPlaying(true);
      },
      destroy() {
        setPlaying(false);
        ro.disconnect();
      },
    };
  },
};

/** [min, max] of the finite values of a series. */
function extent(a) {
  let lo = Infinity,
    hi = -Infinity;
  for (let i = 0; i < a.length; i++) {
    const v = a[i];
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return [lo, hi];
}

/** A polyline of n points in world coordinates onto the canvas path. */
function tracePath(c, xs, ys, n, x0, y1, sc, ox, oy) {
  for (let i = 0; i < n; i++) {
    const px = ox + (xs[i] - x0) * sc,
      py = oy + (y1 - ys[i]) * sc;
    if (i === 0) c.moveTo(px, py);
    else c.lineTo(px, py);
  }
}

function splitLabel(c) {
  const i = c.lastIndexOf('.');
  return i < 0 ? [c, ''] : [c.slice(0, i), c.slice(i + 1)];
}

function niceLength(v) {
  const p = 10 ** Math.floor(Math.log10(v));
  for (const m of [1, 2, 5, 10]) if (m * p >= v) return m * p;
  return 10 * p;
}

function groundSymbol(c, [x, y]) {
  c.save();
  c.strokeStyle = '#444';
  c.fillStyle = '#fff';
  c.lineWidth = 1.5;
  c.beginPath();
  c.moveTo(x, y);
  c.lineTo(x - 9, y + 14);
  c.lineTo(x + 9, y + 14);
  c.closePath();
  c.fill();
  c.stroke();
  c.beginPath();
  for (let i = -9; i <= 9; i += 4.5) {
    c.moveTo(x + i, y + 14);
    c.lineTo(x + i - 4, y + 19);
  }
  c.stroke();
  c.beginPath();
  c.arc(x, y, 3, 0, 2 * Math.PI);
  c.fillStyle = '#444';
  c.fill();
  c.restore();
}

/** A ring at pixel `[px, py]` with its label (a marker). */
function ring(c, [px, py], text) {
  c.beginPath();
  c.arc(px, py, 7, 0, 2 * Math.PI);
  c.stroke();
  label(c, text, px + 9, py - 9);
}

function label(c, text, x, y) {
  c.save();
  c.font = '11px system-ui, sans-serif';
  c.fillStyle = '#8a3f6f';
  c.fillText(text, x, y);
  c.restore();
}
