// Window study (paper Section 3.1, Figures 3-5, Tables 4-5): AerrorEKF_SH
// over the grid of shaping (SH) and maximum-likelihood (ML) windows, run on
// demand and spread over several workers, one cell per run. Heatmaps of
// RMSE and of the innovations' lag-1 autocorrelation; the errorEKF alongside.
import { h, replace, download } from '../dom.js';
import { runPool, poolSize, CancelledError } from '../api.js';
import { settled } from '../plot.js';
import { heatmap, heatmapCanvas } from '../heatmap.js';
import { clone } from '../scenario.js';
import { seconds } from '../format.js';

/** The paper's window grid (the API's sweepGrid()). */
export function sweepWindows(meta) {
  return { sh: meta.sweepGrid.shWindows, ml: meta.sweepGrid.mlWindows };
}

const BASES = [
  ['current', 'the current scenario'],
  ['fig3', 'Figure 3 / Table 4: four-bar, encoder'],
  ['fig4', 'Figure 4 / Table 5: five-bar, gyroscopes on the cranks'],
  ['fig5', 'Figure 5: five-bar, accelerometers'],
];

/**
 * The pool jobs of a window study over `base`: the SH windows split into
 * `parts` groups, each a `runSweep` over its rows (one set of simulations
 * per worker, the errorEKF reference in each).
 */
export function sweepJobs(base, windows, parts = poolSize()) {
  const n = Math.max(1, Math.min(parts, windows.sh.length));
  const groups = Array.from({ length: n }, () => []);
  windows.sh.forEach((w, i) => groups[i % n].push(w));
  return groups.map((sh) => ({
    op: 'sweep',
    args: { scenario: clone(base), grid: { shWindows: sh, mlWindows: windows.ml } },
    weight: 1.7 + sh.length * windows.ml.length,
  }));
}

/** The parts of a sweep (possibly still running: undefined) as one. */
export function mergeSweeps(parts) {
  const done = parts.filter(Boolean);
  if (!done.length) return null;
  return {
    dofs: done[0].dofs,
    sensorLabels: done[0].sensorLabels,
    errorEkf: done[0].errorEkf,
    cells: done.flatMap((p) => p.cells),
    cell(sh, ml) {
      return this.cells.find((c) => c.shWindow === sh && c.mlWindow === ml);
    },
  };
}

export const sweepView = {
  id: 'sweep',
  title: 'Window study',
  needsResult: false,
  render(el, ctx) {
    // The view's own state (drawn once, kept for the page's life).
    const store = { baseKey: 'current', duration: '', parts: null, cancel: null };
    const windows = sweepWindows(ctx.meta);
    const baseSel = h(
      'select',
      { id: 'sweep-base' },
      BASES.map(([v, t]) => h('option', { value: v, text: t, props: { selected: v === (store.baseKey ?? 'current') } })),
    );
    const durInput = h('input', {
      id: 'sweep-duration',
      type: 'text',
      inputmode: 'decimal',
      props: { value: String(store.duration ?? '') },
      placeholder: 'as scenario',
    });
    const runBtn = h('button', { type: 'button', class: 'primary', text: 'Run window study' });
    const cancelBtn = h('button', { type: 'button', text: 'Cancel', props: { hidden: true } });
    const status = h('span', { class: 'status-text', role: 'status' });
    const bar = h('progress', { max: '1', props: { value: 0, hidden: true } });
    const out = h('div', { class: 'heatmaps' });
    const cells = windows.sh.length * windows.ml.length;
    const parts = Math.min(poolSize(), windows.sh.length);
    replace(
      el,
      h(
        'div',
        { class: 'view-intro' },
        h('p', {
          text: `AerrorEKF_SH on every pair of windows: SH ∈ {${windows.sh.join(', ')}} × ML ∈ {${windows.ml.join(', ')}}, ${cells} observers on the same readings, next to the errorEKF; the grid is split over ${parts} workers. Dark cells are better (lower error, whiter innovation); the errorEKF column is the same observer without adaptation.`,
        }),
        h(
          'div',
          { class: 'toolbar' },
          h('label', { for: 'sweep-base', text: 'Study ' }),
          baseSel,
          h('label', { for: 'sweep-duration', text: 'Duration (s) ' }),
          durInput,
          runBtn,
          cancelBtn,
          bar,
          status,
        ),
      ),
      out,
    );

    const baseScenario = () => {
      const key = baseSel.value;
      let s = clone(ctx.currentScenario());
      const d = clone(ctx.meta.defaults);
      if (key === 'fig3') s = { ...d, mechanism: 'four-bar', sensors: 'encoder' };
      if (key === 'fig4') s = { ...d, mechanism: 'five-bar', sensors: 'gyro-crank' };
      if (key === 'fig5') s = { ...d, mechanism: 'five-bar', sensors: 'accelerometers' };
      const dur = Number(durInput.value);
      if (durInput.value.trim() && Number.isFinite(dur) && dur > 0) {
        s.duration = dur;
        if (s.warmup >= dur) s.warmup = Math.min(20, dur / 5);
      }
      return s;
    };

    const draw = () => {
      if (!store.parts) return;
      const sw = mergeSweeps(store.parts);
      const val = (get) => (sh, ml) => {
        const c = sw?.cell(sh, ml);
        return c ? get(c) : undefined;
      };
      const ref = sw?.errorEkf;
      const maps = [];
      const dofs = sw?.dofs ?? ['DOF'];
      const sensorLabels = sw?.sensorLabels ?? [];
      for (const level of ctx.meta.levels)
        dofs.forEach((d, i) =>
          maps.push(
            heatmap({
              title: `${level.label} RMSE · ${d}`,
              unit: `(${level.unit})`,
              rowLabel: 'SH window',
              colLabel: 'ML window',
              rows: windows.sh,
              cols: windows.ml,
              value: val((m) => m.rmse[level.key]?.[i]),
              reference: { label: 'errorEKF', value: ref?.rmse[level.key]?.[i] },
            }),
          ),
        );
      sensorLabels.forEach((s, j) =>
        maps.push(
          heatmap({
            title: `Lag-1 autocorrelation · ${s}`,
            unit: '(–; colour by |ρ|)',
            rowLabel: 'SH window',
            colLabel: 'ML window',
            rows: windows.sh,
            cols: windows.ml,
            value: val((m) => m.innovation.lag1Autocorrelation[j]),
            colorOf: Math.abs,
            reference: { label: 'errorEKF', value: ref?.innovation.lag1Autocorrelation[j] },
          }),
        ),
      );
      replace(
        out,
        maps.map((t) => {
          const png = h('button', { type: 'button', class: 'small ghost heatmap-png', text: 'PNG', title: 'Download this table as PNG' });
          png.addEventListener('click', () =>
            heatmapCanvas(t).toBlob(
              (b) =>
                b &&
                download(
                  b,
                  `mbkf-window-study-${t
                    .querySelector('.plot-title')
                    .textContent.replace(/[^a-z0-9]+/gi, '-')
                    .toLowerCase()}.png`,
                ),
            ),
          );
          return h('div', { class: 'heatmap-card' }, t, png);
        }),
      );
    };

    const setRunning = (on) => {
      runBtn.disabled = on;
      cancelBtn.hidden = !on;
      bar.hidden = !on;
    };

    runBtn.addEventListener('click', async () => {
      const base = baseScenario();
      const problems = await ctx.validate(base);
      if (problems.length) {
        status.textContent = `Cannot run: ${problems.map((p) => `${p.path}: ${p.message}`).join('; ')}`;
        return;
      }
      store.baseKey = baseSel.value;
      store.duration = durInput.value;
      const jobs = sweepJobs(base, windows);
      store.parts = jobs.map(() => undefined);
      replace(out, h('p', { class: 'empty-view', text: 'Computing… the tables fill in as the workers finish.' }));
      setRunning(true);
      el.dataset.study = 'running';
      const t0 = performance.now();
      status.textContent = `Running ${cells} observers and the errorEKF…`;
      const pool = runPool(jobs, {
        onProgress: (f) => {
          bar.value = f;
          status.textContent = `Running… ${Math.round(f * 100)}%`;
        },
        onCell: (i, value) => {
          store.parts[i] = value;
          draw();
        },
      });
      store.cancel = () => pool.cancel();
      let end = 'done';
      try {
        await pool.done;
        status.textContent = `Done: ${cells} cells in ${seconds((performance.now() - t0) / 1000)}.`;
      } catch (e) {
        end = e instanceof CancelledError ? 'cancelled' : 'failed';
        status.textContent = e instanceof CancelledError ? 'Cancelled.' : `Failed: ${e.message}`;
      } finally {
        setRunning(false);
        store.cancel = null;
        // For tests and the eye: the study's end, once everything is drawn.
        settled().then(() => (el.dataset.study = end));
      }
    });
    cancelBtn.addEventListener('click', () => store.cancel?.());
    draw();
    return {};
  },
};
