// End-to-end tests of the playground in headless Chromium (playwright-core,
// Debian's /usr/bin/chromium). Run: node --test tests/browser/
// Screenshots of every view go to artifacts/screenshots/, measurements to
// artifacts/playground-perf.json (see docs/PLAYGROUND.md).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync, mkdirSync, mkdtempSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadavg, cpus, tmpdir } from 'node:os';
import { execFileSync } from 'node:child_process';
import {
  ROOT,
  cli,
  shown3,
  playground,
  b64,
  showView,
  startServer,
  openPage,
  waitForRuns,
  waitForState,
  waitReady,
  summary,
  coloredPixels,
  screenshot,
  typeInto,
} from './helpers.mjs';

const METHODS = ['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'];
const LEVELS = ['position', 'velocity', 'acceleration', 'force'];
const SHORT = b64({ duration: 20, warmup: 5 });

const perf = {};
const env = playground({
  api: true,
  onClose: () => {
    mkdirSync(join(ROOT, 'artifacts'), { recursive: true });
    writeFileSync(join(ROOT, 'artifacts', 'playground-perf.json'), `${JSON.stringify(perf, null, 2)}\n`);
  },
});

const page_summary = (page) => page.evaluate(() => window.__mbkf.lastSummary);

test('loads without console errors, runs the paper default and shows finite RMSE for the three methods', { timeout: 120_000 }, async () => {
  const page = await env.open();
  await waitReady(page);
  await waitForRuns(page, 1, 90_000);
  const s = await summary(page);
  assert.deepEqual(Object.keys(s), METHODS);
  for (const m of METHODS) for (const l of LEVELS) assert.ok(Number.isFinite(s[m][l]) && s[m][l] > 0, `${m} ${l} RMSE ${s[m][l]}`);
  // Paper: with the encoder, the position estimate beats the encoder's own noise (1 degree).
  for (const m of METHODS) assert.ok(s[m].position < 1.745e-2, `${m} position RMSE ${s[m].position}`);
  const scenario = await page.evaluate(() => window.__mbkf.lastScenario);
  assert.equal(scenario.mechanism, 'four-bar');
  assert.equal(scenario.sensors, 'encoder');
  assert.equal(scenario.duration, 180);

  // Measure a run started by a click, on the default scenario.
  await page.evaluate(() => {
    window.__mbkf.longTasks.length = 0;
    window.__mbkf.clickAt = performance.now();
  });
  await page.click('#run');
  await waitForRuns(page, 2, 90_000);
  const m = await page.evaluate(() => ({ run: window.__mbkf.runs[1], longTasks: window.__mbkf.longTasks, cores: navigator.hardwareConcurrency }));
  perf.machine = { cpus: cpus().length, loadAverage1min: Number(loadavg()[0].toFixed(2)), when: new Date().toISOString() };
  perf.defaultRun = {
    historyMB: Number((m.run.historyBytes / 2 ** 20).toFixed(1)),
    clickToDrawnMs: Math.round(m.run.totalMs),
    computeMs: Math.round(m.run.computeMs),
    drawMs: Math.round(m.run.drawMs),
    workers: m.run.workers,
    cores: m.cores,
    longestTaskMs: Math.max(0, ...m.longTasks.map((t) => t.duration)),
    longTasks: m.longTasks.length,
  };

  // Every view draws: canvases with coloured (data) pixels, tables with numbers.
  perf.viewDrawMs = {};
  await page.evaluate(() => {
    window.__mbkf.longTasks.length = 0;
  });
  for (const id of ['mechanism', 'histories', 'accuracy', 'innovation', 'adaptation', 'cost']) {
    const t0 = Date.now();
    await showView(page, id);
    perf.viewDrawMs[id] = Date.now() - t0;
    const px = await coloredPixels(page, `#view-${id}`);
    assert.ok(px.length > 0, `${id}: no canvas`);
    const drawn = px.filter((n) => n > 40).length;
    const need = { mechanism: 1, histories: 4, accuracy: 4, innovation: 3, adaptation: 2, cost: 2 }[id];
    assert.ok(drawn >= need, `${id}: ${drawn} of ${px.length} canvases drew data (${px.join(', ')})`);
    await screenshot(page, `view-${id}`);
  }
  perf.longestTaskSwitchingViewsMs = Math.max(0, ...(await page.evaluate(() => window.__mbkf.longTasks.map((t) => t.duration))));
  const own = await page.evaluate(() => ({ render: window.__mbkf.viewRenderMs, drawn: window.__mbkf.viewDrawnMs }));
  perf.viewFirstTaskMs = own.render;
  perf.viewAllChartsMs = own.drawn;

  // Cancel: the run stops, the previous results stay, a new run works.
  const shown = await summary(page);
  const nRuns = await page.evaluate(() => window.__mbkf.runs.length);
  await page.click('#run');
  await waitForState(page, 'running');
  await page.click('#cancel');
  await waitForState(page, 'cancelled');
  assert.match(await page.textContent('#status'), /Cancelled/);
  assert.equal(await page.isVisible('#cancel'), false);
  assert.equal(await page.evaluate(() => window.__mbkf.runs.length), nRuns);
  assert.deepEqual(await summary(page), shown);
  // The next run is the only one that completes (the cancelled one's
  // workers were ended, so it cannot finish later and count too).
  await page.click('#run');
  await waitForRuns(page, nRuns + 1);
  await waitForState(page, 'done');
  assert.equal(await page.evaluate(() => window.__mbkf.runs.length), nRuns + 1);

  const rmseCells = await page.$$eval('#view-accuracy [data-testid="rmse-table"] td[data-value]', (tds) => tds.map((t) => Number(t.dataset.value)));
  assert.equal(rmseCells.length, 12);
  assert.ok(rmseCells.every(Number.isFinite));
  const whiteness = await page.$$eval('#view-innovation [data-testid="whiteness-table"] tbody tr', (r) => r.length);
  assert.equal(whiteness, 3);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('changing the sensor set and the methods reruns; an invalid field shows its error and keeps the results', { timeout: 120_000 }, async () => {
  const page = await env.open(`#s=${SHORT}`);
  await waitForRuns(page, 1);
  const before = await summary(page);
  assert.deepEqual(Object.keys(before), METHODS);

  await page.selectOption('#f-sensors', 'gyro-crank');
  await waitForRuns(page, 2);
  let last = await page.evaluate(() => window.__mbkf.lastScenario);
  assert.equal(last.sensors, 'gyro-crank');
  const labels = await page.evaluate(() => window.__mbkf.lastLabels.sensors);
  assert.ok(labels[0].includes('gyro'), labels.join());
  const gyro = await summary(page);
  assert.notEqual(gyro.errorEKF.position, before.errorEKF.position);

  await page.uncheck('#f-method-AerrorEKF');
  await waitForRuns(page, 3);
  const two = await summary(page);
  assert.deepEqual(Object.keys(two), ['errorEKF', 'AerrorEKF_SH']);
  last = await page.evaluate(() => window.__mbkf.lastScenario);
  assert.deepEqual(last.methods, ['errorEKF', 'AerrorEKF_SH']);

  // Invalid: the API's message at the field, the run button says why, the results stay.
  await typeInto(page, '#f-filter-mlWindow', '1');
  const err = page.locator('#f-filter-mlWindow-err');
  await assert.doesNotReject(err.filter({ hasText: /must be >= 2/ }).waitFor({ timeout: 5000 }));
  assert.equal(await page.isDisabled('#run'), true);
  const reason = await page.textContent('#run-reason');
  assert.match(reason, /ML window/);
  assert.match(reason, /must be >= 2/);
  // The page has checked the form and scheduled nothing: no run can start.
  await page.waitForSelector('body[data-form="invalid"][data-autorun="idle"][data-state="done"]', { state: 'attached' });
  assert.equal(await page.evaluate(() => window.__mbkf.runs.length), 3, 'no run with an invalid field');
  assert.deepEqual(await summary(page), two);
  await screenshot(page, 'invalid-field');

  await typeInto(page, '#f-filter-mlWindow', 'abc');
  await err.filter({ hasText: /enter a number/ }).waitFor({ timeout: 5000 });
  // Back to valid: the error clears and it reruns.
  await typeInto(page, '#f-filter-mlWindow', '250');
  await err.filter({ hasText: /^$/ }).waitFor({ state: 'attached', timeout: 5000 });
  await waitForRuns(page, 4);
  assert.equal((await page.evaluate(() => window.__mbkf.lastScenario)).filter.mlWindow, 250);

  // A run that fails numerically: the error is shown, the previous results stay.
  const kept = await summary(page);
  await typeInto(page, '#f-modelErrors-torque', '1e5');
  await waitForState(page, 'failed', 30_000);
  const message = await page.textContent('#run-error');
  assert.match(message, /ground truth at t = .* s/);
  assert.match(message, /previous run/);
  assert.deepEqual(await summary(page), kept);
  await screenshot(page, 'failed-run');
  assert.deepEqual(page.errors, []);

  // The URL holds the scenario: a new page with it reproduces the run.
  await typeInto(page, '#f-modelErrors-torque', '0');
  await waitForRuns(page, 5);
  const url = page.url();
  assert.match(url, /#s=/);
  const shared = await page.evaluate(() => ({ scenario: window.__mbkf.lastScenario, summary: window.__mbkf.lastSummary }));
  const page2 = await openPage(env.browser.context, url);
  await waitForRuns(page2, 1);
  const again = await page2.evaluate(() => ({ scenario: window.__mbkf.lastScenario, summary: window.__mbkf.lastSummary }));
  assert.deepEqual(again.scenario, shared.scenario);
  for (let i = 0; i < shared.summary.length; i++) assert.deepEqual(again.summary[i].rmse, shared.summary[i].rmse);
  assert.deepEqual(page2.errors, []);
  await page2.close();
  await page.close();
});

test('every method of the core’s table is selectable: an augmented one runs and shows its weights', { timeout: 120_000 }, async () => {
  const page = await env.open(`#s=${SHORT}&view=adaptation`);
  await waitForRuns(page, 1);
  const listed = await page.$$eval('#controls-form .methods input[type=checkbox]', (cbs) => cbs.map((c) => c.value));
  const api = env.api;
  assert.deepEqual(
    listed,
    api.presets().methodDetails.map((m) => m.name),
  );
  await page.check('#f-method-errorEKF_SHaug');
  await waitForRuns(page, 2);
  assert.deepEqual(Object.keys(await summary(page)), [...METHODS, 'errorEKF_SHaug']);
  await page.waitForSelector('#view-adaptation[data-drawn="1"]');
  const titles = await page.$$eval('#view-adaptation .plot-title', (t) => t.map((x) => x.textContent));
  assert.ok(titles.includes('ψ of errorEKF_SHaug'), titles.join(' | '));
  await screenshot(page, 'view-adaptation-augmented');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a malformed link falls back to the defaults with a notice, and URL text is never HTML', { timeout: 60_000 }, async () => {
  const page = await env.open(`#s=%%%not-base64`);
  await waitReady(page);
  await page.waitForSelector('.notice.warn');
  assert.match(await page.textContent('#notices'), /could not be used.*default/);
  assert.equal(await page.inputValue('#f-duration'), '180');
  await page.close();

  const evil = b64({ mechanism: '<img src=x onerror="window.__xss=1">', duration: 10 });
  const p2 = await env.open(`#s=${evil}`);
  await waitReady(p2);
  await p2.waitForSelector('.notice.warn');
  const text = await p2.textContent('#notices');
  assert.match(text, /<img src=x/);
  assert.equal(await p2.evaluate(() => document.querySelectorAll('#notices img, img[src="x"]').length), 0);
  assert.equal(await p2.evaluate(() => window.__xss), undefined);
  const csp = await p2.getAttribute('meta[http-equiv="Content-Security-Policy"]', 'content');
  assert.match(csp, /script-src 'self' 'wasm-unsafe-eval'/);
  assert.doesNotMatch(csp, /unsafe-inline/);
  assert.equal(await p2.evaluate(() => document.querySelectorAll('script:not([src])').length), 0);
  await screenshot(p2, 'malformed-link');
  await p2.close();
});

test('an example, a link edited by hand, a scenario file and Reset each put their scenario in the form and rerun', { timeout: 120_000 }, async () => {
  const page = await env.open(`#s=${SHORT}`);
  await waitForRuns(page, 1);
  const ran = async (n) => {
    await waitForRuns(page, n);
    return page.evaluate(() => window.__mbkf.lastScenario);
  };
  await page.selectOption('#examples', { label: 'Quick look: 30 s' });
  assert.equal((await ran(2)).duration, 30);
  await page.evaluate((s) => (location.hash = `s=${s}`), b64({ duration: 10, warmup: 2 }));
  assert.equal((await ran(3)).duration, 10);
  const file = join(mkdtempSync(join(tmpdir(), 'mbkf-scenario-')), 'short.json');
  writeFileSync(file, JSON.stringify({ duration: 15, warmup: 2 }));
  await page.setInputFiles('#import-scenario', file);
  assert.equal((await ran(4)).duration, 15);
  assert.match(await page.textContent('#notices'), /Loaded short\.json\./);
  await page.click('#reset');
  await page.waitForFunction(() => document.querySelector('#f-duration').value === '180' && location.hash === '');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('embed mode shows one view and a run button', { timeout: 60_000 }, async () => {
  const page = await env.open(`?embed=1&view=accuracy#s=${SHORT}`);
  await page.setViewportSize({ width: 820, height: 640 });
  await waitForRuns(page, 1);
  assert.equal(await page.isVisible('.sidebar'), false);
  assert.equal(await page.isVisible('#tabs'), false);
  assert.equal(await page.isVisible('#run'), true);
  assert.equal(await page.isVisible('#view-accuracy'), true);
  const px = await coloredPixels(page, '#view-accuracy');
  assert.ok(px.filter((n) => n > 40).length >= 4, px.join());
  assert.match(await page.getAttribute('#open-full', 'href'), /#.*s=/);
  await screenshot(page, 'embed-accuracy');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a host that serves the wasm with a wrong MIME type still works (instantiate fallback)', { timeout: 60_000 }, async () => {
  const wrong = await startServer(undefined, { SERVE_WASM_TYPE: 'application/octet-stream' });
  try {
    const page = await openPage(env.browser.context, `${wrong.url}?embed=1&view=cost#s=${b64({ duration: 5, warmup: 1 })}`);
    const warnings = [];
    page.on('console', (m) => m.type() === 'warning' && warnings.push(m.text()));
    await waitForRuns(page, 1);
    const s = await summary(page);
    assert.deepEqual(Object.keys(s), METHODS);
    assert.deepEqual(page.errors, []);
    await page.close();
  } finally {
    await wrong.stop();
  }
});

test('exports: the scenario JSON is the run’s scenario (and mbkf run reproduces it); results JSON, CSVs and PNGs download', { timeout: 900_000 }, async () => {
  const page = await env.open(`#s=${SHORT}&view=accuracy`);
  await waitForRuns(page, 1);
  const scenario = await page.evaluate(() => window.__mbkf.lastScenario);
  const get = async (sel) => {
    const [d] = await Promise.all([page.waitForEvent('download'), page.click(sel)]);
    return readFileSync(await d.path());
  };
  const exported = JSON.parse(await get('#export-scenario'));
  assert.deepEqual(exported, scenario);
  mkdirSync(join(ROOT, 'artifacts'), { recursive: true });
  const file = join(ROOT, 'artifacts', 'exported-scenario.json');
  const histFile = join(ROOT, 'artifacts', 'exported-scenario-history.csv');
  writeFileSync(file, JSON.stringify(exported, null, 2));
  // The CLI on the exported scenario (built now when no binary is fresh).
  const native = JSON.parse(execFileSync(cli(), ['run', file, '--json', '--history', histFile], { encoding: 'utf8', maxBuffer: 64 << 20 }));
  const shown = await page_summary(page);
  for (const m of native.methods) {
    const ours = shown.find((x) => x.method === m.method);
    for (const l of LEVELS)
      m.rmse[l].forEach((v, i) =>
        assert.ok(Math.abs(v - ours.rmse[l][i]) <= 1e-9 * Math.max(1, Math.abs(v)), `${m.method} ${l}: CLI ${v}, page ${ours.rmse[l][i]}`),
      );
  }
  const results = JSON.parse(await get('#export-json'));
  assert.equal(results.methods.length, 3);
  assert.equal(results.history.time.length, results.history.truth.position[0].length);
  const summaryCsv = (await get('#export-summary')).toString();
  assert.match(summaryCsv.split('\n')[0], /^section,method,item,quantity,value,unit$/);
  assert.match(summaryCsv, /rmse,AerrorEKF_SH,crank,position,[0-9.e-]+,rad$/m);
  // The units are the core's (presets().levels), as the summary strip shows them.
  assert.match(summaryCsv, /rmse,AerrorEKF_SH,crank,acceleration,[0-9.e-]+,rad\/s²$/m);
  // The Histories CSV has the CLI's --history columns (without its
  // readings, which the page does not hold), one row per recorded step.
  const hist = (await get('#export-history')).toString();
  const header = hist.split('\n')[0].split(',');
  const cliHeader = readFileSync(histFile, 'utf8').split('\n')[0].split(',');
  assert.deepEqual(
    header,
    cliHeader.filter((c) => !c.startsWith('reading.')),
  );
  assert.equal(header[1], 'gt.crank.position');
  assert.equal(hist.trim().split('\n').length, results.history.time.length + 1);
  // A row of the page's CSV is the CLI's row at the same time.
  const stride = results.history.stride;
  const pageRow = hist.split('\n')[2].split(',');
  const cliRow = readFileSync(histFile, 'utf8').split('\n')[1 + stride].split(',');
  cliHeader.forEach((c, j) => {
    if (c.startsWith('reading.')) return;
    const v = Number(cliRow[j]);
    const ours = pageRow[header.indexOf(c)];
    if (Number.isNaN(v)) assert.equal(ours, '', c);
    else assert.ok(Math.abs(Number(ours) - v) <= 1e-9 * Math.max(1, Math.abs(v)), `${c}: page ${ours}, CLI ${v}`);
  });
  const png = await get('#view-accuracy .plot-card button');
  assert.deepEqual([...png.subarray(1, 4)], [...Buffer.from('PNG')]);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('what the page shows is the result: summary and tables as formatted text, a chart’s data, the mechanism’s joints (the run again under Node)', {
  timeout: 180_000,
}, async () => {
  const page = await env.open(`#s=${SHORT}`);
  await waitForRuns(page, 1);
  const api = env.api;
  const r = api.runScenario({ duration: 20, warmup: 5 });
  const dofs = r.labels.dofs;

  // The summary strip: each method's RMSE per level, three digits.
  const strip = await page.$$eval('#summary .method-card', (cards) =>
    cards.map((c) => ({
      method: c.dataset.method,
      cells: [...c.querySelectorAll('tbody tr')].map((tr) => [...tr.querySelectorAll('td.num')].map((td) => td.textContent)),
    })),
  );
  assert.deepEqual(
    strip.map((c) => c.method),
    r.methods.map((m) => m.method),
  );
  strip.forEach((c, k) => {
    const m = r.methods[k];
    assert.deepEqual(
      c.cells,
      LEVELS.map((l) => m.rmse[l].map(shown3)),
      m.method,
    );
  });

  // The accuracy table and the whiteness table.
  await page.click('#tab-accuracy');
  await page.waitForSelector('#view-accuracy:not([hidden])[data-drawn="1"]');
  const rmse = await page.$$eval('#view-accuracy [data-testid="rmse-table"] tbody tr', (rows) =>
    rows.map((tr) => [tr.querySelector('th').textContent, ...[...tr.querySelectorAll('td')].map((td) => td.textContent)]),
  );
  assert.deepEqual(
    rmse,
    r.methods.map((m) => [m.method, ...LEVELS.flatMap((l) => dofs.map((_, i) => shown3(m.rmse[l][i])))]),
  );
  await page.click('#tab-innovation');
  await page.waitForSelector('#view-innovation:not([hidden])[data-drawn="1"]');
  const white = await page.$$eval('#view-innovation [data-testid="whiteness-table"] tbody tr', (rows) =>
    rows.map((tr) => [tr.querySelector('th').textContent, ...[...tr.querySelectorAll('td')].map((td) => td.textContent)]),
  );
  assert.deepEqual(
    white,
    r.methods.map((m) => [m.method, ...r.labels.sensors.flatMap((_, j) => [shown3(m.innovation.lag1Autocorrelation[j]), shown3(m.innovation.ksDistance[j])])]),
  );

  // The first chart of the histories: the position of the crank, every
  // point drawn is the result's sample at that time.
  await page.click('#tab-histories');
  await page.waitForSelector('#view-histories:not([hidden])[data-drawn="1"]');
  const data = await page.$eval('#view-histories .plot-card .plot-body', (b) => b.chart.u.data.map((s) => Array.from(s, (v) => (v == null ? null : v))));
  const h = r.history;
  const expected = [h.truth.position[0], h.model.position[0], ...h.methods.map((m) => m.motion.position[0])];
  assert.equal(data.length, 1 + expected.length);
  assert.ok(data[0].length > 100, `${data[0].length} points`);
  const index = new Map(Array.from(h.time, (t, k) => [t, k]));
  data[0].forEach((t, i) => {
    const k = index.get(t);
    assert.notEqual(k, undefined, `t = ${t} is a recorded time`);
    expected.forEach((s, j) => assert.equal(data[j + 1][i], s[k], `series ${j} at t = ${t}`));
  });

  // The mechanism: every joint drawn sits at its coordinates, projected.
  await page.click('#tab-mechanism');
  await page.waitForSelector('#view-mechanism:not([hidden])[data-drawn="1"]');
  const drawn = await page.$eval('#view-mechanism canvas.mech-canvas', (c) => {
    const joints = c.joints;
    const ctx = c.getContext('2d');
    const dpr = c.width / c.clientWidth;
    // The pixels under the truth's joints, read in the same task as the joints.
    const under = joints.filter((j) => j.layer === 'truth').map((j) => [...ctx.getImageData(Math.round(j.x * dpr), Math.round(j.y * dpr), 1, 1).data]);
    return { joints, projection: JSON.parse(c.dataset.projection), under };
  });
  const { x0, y1, sc, ox, oy } = drawn.projection;
  const coordinates = { truth: h.truth.coordinates, model: h.model.coordinates, ...Object.fromEntries(h.methods.map((m) => [m.method, m.motion.coordinates])) };
  const moving = [...new Set(r.labels.coordinates.filter((c) => c.endsWith('.x')).map((c) => c.slice(0, -2)))];
  assert.equal(drawn.joints.length, moving.length * (2 + h.methods.length));
  for (const j of drawn.joints) {
    const ix = r.labels.coordinates.indexOf(`${j.point}.x`);
    const iy = r.labels.coordinates.indexOf(`${j.point}.y`);
    const [x, y] = [coordinates[j.layer][ix][j.step], coordinates[j.layer][iy][j.step]];
    assert.ok(Math.abs(j.x - (ox + (x - x0) * sc)) < 1e-9 && Math.abs(j.y - (oy + (y1 - y) * sc)) < 1e-9, `${j.layer} ${j.point}`);
  }
  // Something is drawn there (not the white background).
  for (const [red, green, blue] of drawn.under) assert.ok(red < 250 || green < 250 || blue < 250, `${red},${green},${blue}`);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('window study runs its cells over several workers and draws heatmaps', { timeout: 120_000 }, async () => {
  const page = await env.open(`#s=${SHORT}&view=sweep`);
  await waitForRuns(page, 1);
  await typeInto(page, '#sweep-duration', '12');
  await page.click('#view-sweep button.primary');
  await page.waitForSelector('#view-sweep[data-study="done"]', { state: 'attached', timeout: 100_000 });
  assert.match(await page.textContent('#view-sweep .status-text'), /Done/);
  const cells = await page.$$eval('#view-sweep table.heatmap tbody td[data-value]', (tds) => tds.map((t) => Number(t.dataset.value)));
  assert.ok(cells.length >= 12 * 5, `${cells.length} cells`);
  assert.ok(cells.every(Number.isFinite), 'every cell has a value');
  const colored = await page.$$eval('#view-sweep table.heatmap tbody td[data-value]', (tds) => tds.filter((t) => t.style.backgroundColor).length);
  assert.equal(colored, cells.length);
  await screenshot(page, 'view-sweep');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('paper view runs the whole study (quick length) and puts the paper’s values alongside', { timeout: 180_000 }, async () => {
  const page = await env.open(`#s=${b64({ duration: 10, warmup: 2 })}&view=paper`);
  await waitForRuns(page, 1);
  await page.selectOption('#paper-length', 'quick');
  const t0 = Date.now();
  await page.click('#view-paper button.primary');
  await page.waitForSelector('#view-paper[data-study="done"]', { state: 'attached', timeout: 170_000 });
  assert.match(await page.textContent('#view-paper .status-text'), /Done/);
  perf.paperQuickMs = Date.now() - t0;
  const t4 = await page.$$eval('[data-testid="paper-table4"] .ours', (els) => els.map((e) => e.textContent));
  assert.equal(t4.length, 13, t4.join('|'));
  assert.ok(
    t4.every((t) => Number.isFinite(Number(t))),
    t4.join('|'),
  );
  assert.match(await page.textContent('[data-testid="paper-table4"]'), /paper 0\.0566/);
  assert.match(await page.textContent('[data-testid="paper-table4"]'), /paper 0\.0034/);
  assert.equal(await page.locator('[data-testid="paper-table5"]').count(), 2);
  assert.match(await page.locator('[data-testid="paper-table5"]').first().textContent(), /paper 0\.824/);
  assert.match(await page.textContent('[data-testid="paper-cost"]'), /1\.82×/);
  // The four-bar's claims recounted here from its four runs under Node
  // (the page's quick length): how often AerrorEKF_SH beats AerrorEKF, and
  // the median ratio to errorEKF.
  const claims = await page.$$eval('#view-paper table.claims tr', (trs) =>
    trs.map((tr) => [tr.querySelector('th').textContent, tr.querySelector('td:last-child').textContent]),
  );
  let wins = 0;
  const ratios = [];
  for (const sc of env.api.paperScenarios().filter((x) => x.mechanism === 'four-bar')) {
    const r = env.api.runScenario({ ...sc, duration: 30, warmup: 5 }, undefined, { maxPoints: 2 });
    const m = (name) => r.methods.find((x) => x.method === name).rmse;
    for (const level of LEVELS) {
      if (m('AerrorEKF_SH')[level][0] < m('AerrorEKF')[level][0]) wins++;
      ratios.push(m('AerrorEKF_SH')[level][0] / m('errorEKF')[level][0]);
    }
  }
  ratios.sort((x, y) => x - y);
  const detail = (start) => claims.find(([c]) => c.startsWith(start))?.[1];
  assert.equal(detail('AerrorEKF_SH beats AerrorEKF'), `${wins} of 16 (sensor set × level × DOF)`);
  assert.equal(detail('AerrorEKF_SH reaches'), `median RMSE ratio AerrorEKF_SH / errorEKF: ${ratios[8].toFixed(2)}`);
  const px = await coloredPixels(page, '#view-paper');
  assert.ok(px.filter((n) => n > 40).length >= 8, px.join());
  await screenshot(page, 'view-paper');
  assert.deepEqual(page.errors, []);
  await page.close();
});
