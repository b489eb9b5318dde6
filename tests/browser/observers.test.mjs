// The Observers view and the "not estimated" marker on the page: a short
// comparison of three methods (one without force states, errorEKF_CF) on
// the four-bar with the encoder must draw one scatter mark per method,
// a table row per method with the dash (and its tooltip) where the force
// is not estimated, a CSV that says "not estimated", and keep its
// choices in the URL; a normal run with errorEKF_CF shows the dash in the
// summary strip and the Accuracy table, draws its views and exports.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { playground, b64, waitForRuns, waitReady, screenshot, showView } from './helpers.mjs';

const env = playground({ api: true });
const SHORT = b64({ duration: 10, warmup: 2 });
const METHODS = ['errorEKF', 'AerrorEKF_SH', 'errorEKF_CF'];
const hashOf = (page) => new URLSearchParams(new URL(page.url()).hash.slice(1));
const download = async (page, sel) => {
  const [d] = await Promise.all([page.waitForEvent('download'), page.click(sel)]);
  return readFileSync(await d.path()).toString();
};

/** The marks of every scatter of the view: [{sensors, marks: [{label, x, y}]}]. */
const scatters = (page) =>
  page.$$eval('#view-observers [data-testid="obs-scatters"] .plot-card', (cards) =>
    cards.map((c) => ({
      sensors: c.dataset.sensors,
      note: c.querySelector('.obs-card-note')?.textContent ?? '',
      marks: c.querySelector('.plot-body').chart?.marks ?? null,
    })),
  );

test('Observers: a short run of three methods gives a mark each, a table row each, the dash for the force of errorEKF_CF, a CSV', {
  timeout: 300_000,
}, async () => {
  const details = env.api.presets().methodDetails;
  assert.equal(details.find((m) => m.name === 'errorEKF_CF').estimatesForce, false);
  const page = await env.open(`#s=${SHORT}&view=observers&obs-sets=encoder&obs-methods=${METHODS.join(',')}&obs-duration=5`);
  await waitReady(page);
  await page.waitForSelector('#view-observers:not([hidden]) #obs-run');
  // The choices come from presets(): every method a checkbox, the link's three checked.
  const boxes = await page.$$eval('#view-observers input[name="obs-method"]', (b) => b.map((x) => [x.value, x.checked]));
  assert.deepEqual(
    boxes.map((b) => b[0]),
    details.map((m) => m.name),
  );
  assert.deepEqual(
    boxes.filter((b) => b[1]).map((b) => b[0]),
    METHODS,
  );
  const sets = await page.$$eval('#view-observers input[name="obs-set"]:checked', (b) => b.map((x) => x.value));
  assert.deepEqual(sets, ['encoder']);
  assert.equal(await page.inputValue('#obs-duration'), '5');
  assert.equal(await page.inputValue('#obs-seeds'), '1');

  // On one worker (the others below use the pool of several).
  await page.check('#obs-one-worker');
  assert.match(await page.textContent('#view-observers .obs-choices'), /3 runs \(1 sensor set × 3 methods × 1 seed\) of 5 s on 1 worker/);
  await page.click('#obs-run');
  await page.waitForSelector('#view-observers[data-study="done"]', { state: 'attached', timeout: 240_000 });
  assert.match(await page.textContent('#view-observers .status-text'), /Done: 3 runs/);

  // One scatter (the encoder), one mark per method, at positive time and RMSE.
  let charts = await scatters(page);
  assert.equal(charts.length, 1);
  assert.equal(charts[0].sensors, 'encoder');
  assert.deepEqual(charts[0].marks.map((m) => m.label).sort(), [...METHODS].sort());
  for (const m of charts[0].marks) assert.ok(m.x > 0 && m.y > 0, JSON.stringify(m));

  // The table: a row per method; the force of errorEKF_CF is the dash with its tooltip.
  const rows = await page.$$eval('#view-observers [data-testid="obs-table"] tbody tr[data-method]', (r) => r.map((x) => x.dataset.method));
  assert.deepEqual(rows, METHODS);
  const force = page.locator('#view-observers tr[data-method="errorEKF_CF"] td[data-level="force"]');
  assert.equal(await force.textContent(), '—');
  assert.equal(await force.getAttribute('title'), 'not estimated by errorEKF_CF');
  for (const m of ['errorEKF', 'AerrorEKF_SH']) {
    const v = Number(await page.getAttribute(`#view-observers tr[data-method="${m}"] td[data-level="force"]`, 'data-value'));
    assert.ok(Number.isFinite(v) && v > 0, `${m} force ${v}`);
  }
  const position = Number(await page.getAttribute('#view-observers tr[data-method="errorEKF_CF"] td[data-level="position"]', 'data-value'));
  assert.ok(Number.isFinite(position) && position > 0);
  // The ratio to errorEKF (errorEKF ran): 1 for itself.
  assert.equal(await page.textContent('#view-observers tr[data-method="errorEKF"] td[data-col="ratio"]'), '1');
  await screenshot(page, 'view-observers');

  // Hovering a mark names it (the chart scrolled into the viewport first,
  // as a user would: the mouse moves in viewport coordinates).
  await page.locator('#view-observers [data-testid="obs-scatters"] .plot-body').first().scrollIntoViewIfNeeded();
  const spot = await page.evaluate(() => {
    const body = document.querySelector('#view-observers [data-testid="obs-scatters"] .plot-body');
    const { u, marks } = body.chart;
    const r = u.over.getBoundingClientRect();
    const m = marks[0];
    return { label: m.label, x: r.left + u.valToPos(m.x, 'x'), y: r.top + u.valToPos(m.y, 'y') };
  });
  await page.mouse.move(spot.x, spot.y);
  await page.waitForSelector('#view-observers .scatter-tip:not([hidden])');
  const tip = await page.textContent('#view-observers .scatter-tip');
  assert.match(tip, new RegExp(`^${spot.label}`));
  assert.match(tip, /µs per step/);

  // The force level: only the methods that estimate it, and it says which do not.
  await page.click('#view-observers .segmented[aria-label="Level"] button:has-text("Force")');
  await page.waitForFunction(() => document.querySelector('#view-observers [data-testid="obs-scatters"] .plot-body')?.chart?.marks?.length === 2);
  charts = await scatters(page);
  assert.deepEqual(charts[0].marks.map((m) => m.label).sort(), ['AerrorEKF_SH', 'errorEKF']);
  assert.match(charts[0].note, /Force: not estimated by errorEKF_CF/);
  assert.equal(hashOf(page).get('obs-level'), 'force');
  await screenshot(page, 'view-observers-force');

  // The CSV: a row per method, "not estimated" in errorEKF_CF's force columns.
  const csv = (await download(page, '#obs-csv')).trim().split('\n');
  assert.equal(csv.length, 1 + METHODS.length);
  const header = csv[0].split(',');
  const cf = csv.find((l) => l.startsWith('four-bar,encoder,errorEKF_CF,')).split(',');
  const forceCol = header.findIndex((c) => c.startsWith('force RMSE') && c.includes('mean'));
  assert.ok(forceCol > 0, csv[0]);
  assert.equal(cf[forceCol], 'not estimated');
  const posCol = header.findIndex((c) => c.startsWith('position RMSE') && c.includes('mean'));
  assert.ok(Number(cf[posCol]) > 0);

  // The choices are in the URL.
  const hash = hashOf(page);
  assert.deepEqual(
    [hash.get('view'), hash.get('obs-sets'), hash.get('obs-methods'), hash.get('obs-duration')],
    ['observers', 'encoder', METHODS.join(','), '5'],
  );
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('Observers: a link with unknown names says so and uses the rest; cancel keeps the runs that finished', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${SHORT}&view=observers&obs-sets=encoder,bogus&obs-methods=errorEKF,nope&obs-seeds=2&obs-duration=4`);
  await waitReady(page);
  await page.waitForSelector('#view-observers:not([hidden]) #obs-run');
  const notices = await page.textContent('#notices');
  assert.match(notices, /obs-sets: bogus is not a sensor set/);
  assert.match(notices, /obs-methods: nope is not a method/);
  assert.deepEqual(await page.$$eval('#view-observers input[name="obs-method"]:checked', (b) => b.map((x) => x.value)), ['errorEKF']);
  assert.equal(await page.inputValue('#obs-seeds'), '2');
  // All sets and all methods, 2 seeds: cancel once the first runs are in.
  for (const box of await page.$$('#view-observers input[name="obs-set"]')) await box.check();
  await page.click('#view-observers button:has-text("all")');
  // Too short for the filter's 500-reading windows at 200 Hz: the field shows the shortest run allowed.
  await page.fill('#obs-duration', '1');
  await page.locator('#obs-duration').blur();
  assert.equal(await page.inputValue('#obs-duration'), '3');
  await page.fill('#obs-duration', '20');
  await page.locator('#obs-duration').blur();
  await page.click('#obs-run');
  await page.waitForFunction(() => document.querySelector('#view-observers progress')?.value > 0.05, null, { timeout: 120_000 });
  await page.click('#obs-cancel');
  await page.waitForSelector('#view-observers[data-study="cancelled"]', { state: 'attached', timeout: 60_000 });
  assert.match(await page.textContent('#view-observers .status-text'), /Cancelled/);
  assert.equal(await page.isEnabled('#obs-run'), true);
  // Every chosen row is listed; the ones that did not run say so.
  const rows = await page.$$eval('#view-observers [data-testid="obs-table"] tbody tr[data-method]', (r) => r.length);
  assert.equal(rows, (await page.$$('#view-observers input[name="obs-set"]')).length * (await page.$$('#view-observers input[name="obs-method"]')).length);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('Observers: a method that fails in a scenario is shown failed with its message; the other runs are kept', { timeout: 300_000 }, async () => {
  // The workers' script with a failure injected into the summary op: errorEKF_EJ fails on seed 2 with
  // the encoder and on every seed with the gyroscope on the crank (a fatal-free ApiError, as the core's).
  const page = await env.browser.context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  await page.route('**/js/worker.js', async (route) => {
    const res = await route.fetch();
    const body = (await res.text()).replace(
      'summary({ scenario }, progress) {',
      "summary({ scenario }, progress) { if (scenario.methods.length === 1 && scenario.methods[0] === 'errorEKF_EJ' && (scenario.sensors === 'gyro-crank' || scenario.seed === 2)) throw new Error('injected failure of errorEKF_EJ');",
    );
    assert.match(body, /injected failure/);
    await route.fulfill({ response: res, body });
  });
  await page.goto(`${env.url}#s=${SHORT}&view=observers&obs-sets=encoder,gyro-crank&obs-methods=errorEKF,errorEKF_EJ&obs-seeds=2&obs-duration=3`);
  await waitReady(page);
  await page.click('#obs-run');
  await page.waitForSelector('#view-observers[data-study="done"]', { state: 'attached', timeout: 240_000 });
  assert.match(await page.textContent('#view-observers .status-text'), /Done: 8 runs .*; 3 failed/);
  const row = (set, m) => `#view-observers tbody[data-sensors="${set}"] tr[data-method="${m}"]`;
  // Encoder: errorEKF_EJ kept its seed-1 run and names the failed seed.
  const cell = page.locator(`${row('encoder', 'errorEKF_EJ')} td[data-col="failures"]`);
  assert.equal(await cell.textContent(), 'seed 2');
  assert.equal(await cell.getAttribute('title'), 'seed 2: injected failure of errorEKF_EJ');
  // Under the table, every failed run with its message.
  const listed = await page.$$eval('#view-observers .obs-failures li', (li) => li.map((x) => x.textContent));
  assert.deepEqual(listed, [
    'errorEKF_EJ, encoder on each crank, seed 2: injected failure of errorEKF_EJ',
    'errorEKF_EJ, gyroscope on each crank, seed 1: injected failure of errorEKF_EJ',
    'errorEKF_EJ, gyroscope on each crank, seed 2: injected failure of errorEKF_EJ',
  ]);
  const kept = Number(await page.getAttribute(`${row('encoder', 'errorEKF_EJ')} td[data-level="position"]`, 'data-value'));
  assert.ok(kept > 0);
  // Gyroscope: every seed failed; the row says so, the errorEKF's runs are there.
  assert.match(await page.getAttribute(row('gyro-crank', 'errorEKF_EJ'), 'class'), /failed-row/);
  assert.equal(await page.textContent(`${row('gyro-crank', 'errorEKF_EJ')} td[data-level="position"]`), '–');
  assert.equal(await page.textContent(`${row('gyro-crank', 'errorEKF')} td[data-col="failures"]`), 'none');
  assert.match(await page.textContent(`${row('gyro-crank', 'errorEKF')} td[data-level="position"] .std`), /^± /);
  assert.equal(await page.textContent(`${row('gyro-crank', 'errorEKF_EJ')} td[data-col="failures"]`), 'all: seeds 1, 2');
  const charts = await scatters(page);
  const gyro = charts.find((c) => c.sensors === 'gyro-crank');
  assert.deepEqual(
    gyro.marks.map((m) => m.label),
    ['errorEKF'],
  );
  assert.match(gyro.note, /Failed: errorEKF_EJ/);
  assert.equal(charts.find((c) => c.sensors === 'encoder').marks.length, 2);
  await screenshot(page, 'view-observers-failures');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a normal run with errorEKF_CF: the summary strip and the Accuracy table show the dash; the views draw; the CSVs say "not estimated"', {
  timeout: 180_000,
}, async () => {
  const page = await env.open(`#s=${b64({ duration: 10, warmup: 2, methods: ['errorEKF', 'errorEKF_CF'] })}&view=accuracy`);
  await waitForRuns(page, 1);
  const cell = page.locator('#summary .method-card[data-method="errorEKF_CF"] [data-testid="rmse-force"]');
  assert.equal(await cell.textContent(), '—');
  assert.equal(await cell.getAttribute('title'), 'not estimated by errorEKF_CF');
  const ekf = Number(await page.getAttribute('#summary .method-card[data-method="errorEKF"] [data-testid="rmse-force"]', 'data-value'));
  assert.ok(Number.isFinite(ekf) && ekf > 0);
  // The swatch of a method beyond the paper's has its own colour (not the grey default).
  const bg = await page.$eval('#summary .method-card[data-method="errorEKF_CF"] .swatch', (s) => getComputedStyle(s).backgroundColor);
  assert.notEqual(bg, 'rgb(136, 136, 136)');
  await page.waitForSelector('#view-accuracy[data-drawn="1"]');
  const acc = page.locator('#view-accuracy [data-testid="rmse-table"] tbody tr:has-text("errorEKF_CF") td.not-estimated');
  assert.equal(await acc.count(), 1);
  assert.equal(await acc.getAttribute('title'), 'not estimated by errorEKF_CF');
  const subs = await page.$$eval('#view-accuracy .plot-sub', (s) => s.map((x) => x.textContent));
  assert.ok(
    subs.some((s) => /not estimated by errorEKF_CF/.test(s)),
    subs.join(' | '),
  );
  await screenshot(page, 'summary-not-estimated');
  // The time histories: a force plot without a curve for errorEKF_CF.
  await showView(page, 'histories');
  const forceSeries = await page.evaluate(() => {
    const card = [...document.querySelectorAll('#view-histories .plot-card')].find((c) => /^Force/.test(c.querySelector('.plot-title').textContent));
    return { labels: card.querySelector('.plot-body').chart.u.series.map((s) => s.label), sub: card.querySelector('.plot-sub')?.textContent };
  });
  assert.ok(forceSeries.labels.includes('errorEKF') && !forceSeries.labels.includes('errorEKF_CF'), forceSeries.labels.join(', '));
  assert.equal(forceSeries.sub, 'not estimated by errorEKF_CF');
  // The plant noise of errorEKF_CF (an intensity) is not drawn on the errorEKF's axis (a variance).
  await showView(page, 'adaptation');
  const noise = await page.$$eval('#view-adaptation .plot-title', (t) => t.map((x) => x.textContent).filter((x) => x.startsWith('Plant noise')));
  assert.equal(noise.length, 2, noise.join(' | '));
  const summaryCsv = await download(page, '#export-summary');
  assert.match(summaryCsv, /^rmse,errorEKF_CF,crank,force,not estimated,/m);
  assert.match(summaryCsv, /^rmse,errorEKF,crank,force,[0-9.e-]+,/m);
  const hist = (await download(page, '#export-history')).split('\n');
  const cols = hist[0].split(',');
  // The history has no force column for a method without force states
  // (the core's historyColumns, as `mbkf run --history` writes it).
  assert.equal(cols.indexOf('errorEKF_CF.crank.force'), -1, hist[0]);
  assert.ok(cols.indexOf('errorEKF_CF.crank.position') > 0, hist[0]);
  assert.ok(Number.isFinite(Number(hist[1].split(',')[cols.indexOf('errorEKF.crank.force')])));
  await showView(page, 'mechanism');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a run with the SCKF: its card shows the constraint residual it left, the errorEKF card none', { timeout: 120_000 }, async () => {
  const page = await env.open(`#s=${b64({ duration: 5, warmup: 1, methods: ['errorEKF', 'SCKF'] })}`);
  await waitForRuns(page, 1);
  const residual = page.locator('#summary .method-card[data-method="SCKF"] [data-testid="constraint-residual"]');
  const text = await residual.textContent();
  assert.match(text, /^constraints: max \|Φ\| .+, max \|Φ_q q̇\| .+$/);
  const values = [await residual.getAttribute('data-position-max'), await residual.getAttribute('data-velocity-max')].map(Number);
  // max |Φ| and max |Φ_q q̇|: at most the passes' tolerance (1e-3) after a correction.
  assert.ok(
    values.every((v) => v > 0 && v <= 1.01e-3),
    `${text} ${values}`,
  );
  assert.equal(await page.locator('#summary .method-card[data-method="errorEKF"] [data-testid="constraint-residual"]').count(), 0);
  await screenshot(page, 'summary-sckf', '#summary');
  assert.deepEqual(page.errors, []);
  await page.close();
});
