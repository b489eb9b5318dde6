// "Smooth (offline)" (the scenario's `smooth`: the fixed-interval smoother of
// the error-state filters) in headless Chromium: the toggle by keyboard, the
// smoothed RMSE in the Accuracy view and the summary strip against the same
// wasm API under Node, the dashed smoothed curves in the Time histories, the
// exports, the annotation of the methods without a smoother, and the link.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { playground, b64, showView, openPage, waitForRuns, screenshot, coloredPixels } from './helpers.mjs';

const fromB64 = (s) => JSON.parse(Buffer.from(s, 'base64url').toString('utf8'));
const hashScenario = (url) => fromB64(new URLSearchParams(new URL(url).hash.slice(1)).get('s') ?? b64({}));

const env = playground({ api: true });

/** The Accuracy table's rows: {method, kind, values: {level: number | "not estimated"}} (first DOF). */
function accuracyRows(page) {
  return page.$$eval('#view-accuracy [data-testid="rmse-table"] tbody tr', (rows) =>
    rows.map((r) => ({
      method: r.dataset.method,
      kind: r.dataset.kind,
      label: r.querySelector('th').textContent,
      values: [...r.querySelectorAll('td')].map((td) => (td.dataset.value === 'not estimated' ? td.dataset.value : Number(td.dataset.value))),
      shown: [...r.querySelectorAll('td')].map((td) => td.textContent),
    })),
  );
}

test('Smooth (offline): the toggle reruns with smoothing, the Accuracy view and the summary give the smoothed RMSE of the wasm result (below the filtered force RMSE), the histories draw the smoothed series, the exports carry them and the link round-trips it', {
  timeout: 600_000,
}, async () => {
  const page = await env.open('#view=accuracy');
  await waitForRuns(page, 1);
  await page.waitForSelector('#view-accuracy[data-drawn="1"]');
  // Off by default: no smoothed rows, no smoothed field in the link.
  assert.equal(await page.locator('#view-accuracy tr[data-kind="smoothed"]').count(), 0);
  assert.equal(hashScenario(page.url()).smooth, undefined);

  // A labelled checkbox, reached and ticked from the keyboard.
  const toggle = page.locator('#f-smooth');
  assert.equal(await page.textContent('label[for="f-smooth"]'), 'Smooth (offline)');
  assert.equal(await toggle.isChecked(), false);
  await toggle.focus();
  await page.keyboard.press('Space');
  assert.equal(await toggle.isChecked(), true);
  await waitForRuns(page, 2, 240_000);
  const scenario = await page.evaluate(() => window.__mbkf.lastScenario);
  assert.equal(scenario.smooth, true);
  assert.deepEqual(hashScenario(page.url()), { smooth: true }, 'the link holds smooth, the only change from the default');

  // The same run under Node (the default scenario, smoothed by the option).
  const node = env.api.runScenario(env.api.defaultScenario(), undefined, { smooth: true });
  const levels = env.api.presets().levels.map((l) => l.key);
  await page.waitForSelector('#view-accuracy[data-drawn="1"]');
  const rows = await accuracyRows(page);
  assert.deepEqual(
    rows.map((r) => `${r.method}/${r.kind}`),
    node.methods.flatMap((m) => [`${m.method}/filtered`, `${m.method}/smoothed`]),
    'each method: its filtered row, then its smoothed row',
  );
  for (const m of node.methods) {
    assert.ok(m.smoothed, `${m.method} smoothed under Node`);
    const filtered = rows.find((r) => r.method === m.method && r.kind === 'filtered');
    const smoothed = rows.find((r) => r.method === m.method && r.kind === 'smoothed');
    assert.equal(smoothed.label, `${m.method} smoothed`);
    assert.deepEqual(
      smoothed.values,
      levels.map((l) => m.smoothed.rmse[l][0]),
      `${m.method}: the page's smoothed RMSE are the wasm result's`,
    );
    assert.deepEqual(
      filtered.values,
      levels.map((l) => m.rmse[l][0]),
    );
    const f = levels.indexOf('force');
    assert.ok(smoothed.values[f] < filtered.values[f], `${m.method}: smoothed force ${smoothed.values[f]} < filtered ${filtered.values[f]}`);
    assert.ok(
      smoothed.shown.every((t) => /\d/.test(t)),
      `${m.method}: numbers shown (${smoothed.shown})`,
    );
  }
  // The bars: a smoothed bar beside each filtered one (the legend names them).
  const legend = await page.$$eval('#view-accuracy .u-legend .u-series th', (ths) => ths.map((t) => t.textContent.trim()));
  for (const m of node.methods) assert.ok(legend.includes(`${m.method} smoothed`), `bar legend: ${legend}`);
  await screenshot(page, 'smooth-accuracy');

  // The summary strip: the smoothed force RMSE per method.
  const cards = await page.$$eval('#summary .method-card', (cs) =>
    cs.map((c) => ({ method: c.dataset.method, force: Number(c.querySelector('[data-testid="smoothed-force"]')?.dataset.value) })),
  );
  for (const m of node.methods) assert.equal(cards.find((c) => c.method === m.method).force, m.smoothed.rmse.force[0], `${m.method} card`);

  // Time histories: every method's smoothed curve, dashed in its colour, at every level.
  await showView(page, 'histories');
  const charts = await page.$$eval('#view-histories .u-legend', (ls) =>
    ls.map((l) =>
      [...l.querySelectorAll('.u-series')].map((s) => ({
        label: s.querySelector('.u-label')?.textContent ?? '',
        dashed: (s.querySelector('.u-marker')?.style.borderStyle ?? '').includes('dashed'),
      })),
    ),
  );
  assert.equal(charts.length, levels.length);
  for (const series of charts)
    for (const m of node.methods) {
      const s = series.find((x) => x.label === `${m.method} smoothed`);
      assert.ok(s, `a "${m.method} smoothed" series in ${series.map((x) => x.label)}`);
      assert.ok(s.dashed, `${m.method} smoothed is dashed`);
    }
  const drawn = await coloredPixels(page, '#view-histories');
  assert.ok(drawn.filter((n) => n > 40).length >= levels.length, `histories drew (${drawn})`);
  await screenshot(page, 'smooth-histories');

  // The exports: the results JSON holds the smoothed series (forward in time,
  // as long as the filtered ones, equal to Node's), the Histories CSV their
  // columns, the Summary CSV the smoothed RMSE.
  const get = async (sel) => {
    const [d] = await Promise.all([page.waitForEvent('download'), page.click(sel)]);
    return readFileSync(await d.path()).toString();
  };
  const results = JSON.parse(await get('#export-json'));
  const n = results.history.time.length;
  results.history.methods.forEach((m, k) => {
    const want = node.history.methods[k].smoothed.motion.force[0];
    const got = m.smoothed.motion.force[0];
    assert.equal(got.length, n);
    assert.equal(got.length, m.motion.force[0].length);
    for (const i of [0, 1, Math.floor(n / 2), n - 1]) assert.equal(got[i], want[i], `${m.method} smoothed force at ${i}`);
  });
  const hist = (await get('#export-history')).split('\n');
  const header = hist[0].split(',');
  const col = header.indexOf('errorEKF.smoothed.crank.force');
  assert.ok(col > 0, `a smoothed force column in ${header.filter((c) => c.includes('smoothed'))}`);
  assert.ok(header.includes('AerrorEKF_SH.smoothed.P.crank.acceleration'));
  assert.equal(hist.filter(Boolean).length, n + 1);
  const mid = Math.floor(n / 2);
  assert.equal(Number(hist[mid + 1].split(',')[col]), node.history.methods[0].smoothed.motion.force[0][mid]);
  const sum = await get('#export-summary');
  const line = sum.split('\n').find((l) => l.startsWith('smoothed rmse,AerrorEKF_SH,crank,force,'));
  assert.ok(line, 'a smoothed force row in the Summary CSV');
  assert.equal(Number(line.split(',')[4]), node.methods[2].smoothed.rmse.force[0]);

  // The link: a new page opened with it has the toggle on and the same smoothed numbers.
  const again = await openPage(env.browser.context, page.url());
  await waitForRuns(again, 1, 240_000);
  assert.equal(await again.locator('#f-smooth').isChecked(), true);
  await showView(again, 'accuracy');
  assert.deepEqual(
    (await accuracyRows(again)).map((r) => r.values),
    rows.map((r) => r.values),
  );
  // Off again: it leaves the link and the smoothed rows go.
  await again.locator('#f-smooth').press('Space');
  await waitForRuns(again, 2, 240_000);
  assert.equal(hashScenario(again.url()).smooth, undefined);
  await again.waitForSelector('#view-accuracy[data-drawn="1"]');
  assert.equal(await again.locator('#view-accuracy tr[data-kind="smoothed"]').count(), 0);
  assert.deepEqual(page.errors, []);
  assert.deepEqual(again.errors, []);
  await page.close();
  await again.close();
});

test('Smooth (offline) with methods without a smoother: they are marked "filtered only" and have no smoothed row or curve', { timeout: 180_000 }, async () => {
  const base = { duration: 12, warmup: 2, methods: ['errorEKF', 'DEKF'], smooth: true };
  const page = await env.open(`#view=accuracy&s=${b64(base)}`);
  await waitForRuns(page, 1);
  const smooths = Object.fromEntries(env.api.presets().methodDetails.map((m) => [m.name, m.smooths]));
  // Every method without a smoother says so at its checkbox while smoothing is on.
  const marked = await page.$$eval('[data-testid="no-smoother"]', (ts) => ts.map((t) => t.closest('label').getAttribute('for').replace('f-method-', '')));
  assert.deepEqual(
    marked,
    Object.keys(smooths).filter((m) => !smooths[m]),
  );
  assert.ok(marked.includes('DEKF') && !marked.includes('errorEKF'));
  await page.waitForSelector('#view-accuracy[data-drawn="1"]');
  const rows = await accuracyRows(page);
  assert.deepEqual(
    rows.map((r) => `${r.method}/${r.kind}`),
    ['errorEKF/filtered', 'errorEKF/smoothed', 'DEKF/filtered'],
  );
  await screenshot(page, 'smooth-form', '[data-section="methods"]');
  // Only DEKF left: the field says nothing will be smoothed.
  await page.locator('#f-method-errorEKF').press('Space');
  await page.waitForSelector('[data-testid="smooth-none"]');
  // Smoothing off: no marks.
  await page.locator('#f-smooth').press('Space');
  await page.waitForFunction(() => !document.querySelector('[data-testid="no-smoother"]'));
  assert.deepEqual(page.errors, []);
  await page.close();
});
