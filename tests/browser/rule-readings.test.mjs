// The shaping-rule select (filter.shapingRule) and "Your readings..."
// (observeReadings in the worker, docs/READINGS.md) in headless Chromium. The
// page's numbers are checked against the same wasm API under Node.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { playground, b64, showView, openPage, waitForRuns, waitForState, summary, coloredPixels, screenshot } from './helpers.mjs';

const fromB64 = (s) => JSON.parse(Buffer.from(s, 'base64url').toString('utf8'));
const hashScenario = (url) => fromB64(new URLSearchParams(new URL(url).hash.slice(1)).get('s') ?? b64({}));

const env = playground({ api: true });

test('the shaping rule is a select from presets().shapingRules, reaches the run, round-trips through the URL and titles the psi plot', {
  timeout: 180_000,
}, async () => {
  const base = { duration: 20, warmup: 5, methods: ['errorEKF', 'AerrorEKF_SH'] };
  const rules = env.api.presets().shapingRules;
  assert.ok(rules.length >= 2, 'at least paper and robust');
  const page = await env.open(`#view=adaptation&s=${b64(base)}`);
  await waitForRuns(page, 1);
  const sel = '#f-filter-shapingRule';
  assert.deepEqual(
    await page.$$eval(`${sel} option`, (os) => os.map((o) => o.value)),
    rules.map((r) => r.name),
  );
  assert.equal(await page.inputValue(sel), rules[0].name);
  const hint = () => page.locator(sel).locator('xpath=..').locator('.hint').textContent();
  assert.equal(await hint(), rules[0].description);
  await page.waitForSelector('#view-adaptation[data-drawn="1"]');
  assert.match(await page.textContent('#view-adaptation .plot-sub'), new RegExp(`rule: ${rules[0].name}`));
  const paper = await summary(page);

  await page.selectOption(sel, 'robust');
  await waitForRuns(page, 2);
  assert.equal((await page.evaluate(() => window.__mbkf.lastScenario)).filter.shapingRule, 'robust');
  assert.equal(await hint(), rules.find((r) => r.name === 'robust').description);
  await page.waitForSelector('#view-adaptation[data-drawn="1"]');
  assert.match(await page.textContent('#view-adaptation .plot-sub'), /rule: robust/);
  const drawn = await coloredPixels(page, '#view-adaptation');
  assert.ok(drawn[0] > 40, `the psi plot drew (${drawn.join(', ')})`);
  await screenshot(page, 'shaping-rule-robust');
  // The worker ran the robust rule: the page's numbers are Node's for it, not the paper rule's.
  const robust = await summary(page);
  const node = env.api.runScenario({ ...base, filter: { shapingRule: 'robust' } }, undefined, { maxPoints: 2 });
  const sh = node.methods.find((m) => m.method === 'AerrorEKF_SH');
  assert.equal(robust.AerrorEKF_SH.position, sh.rmse.position[0]);
  assert.equal(robust.AerrorEKF_SH.force, sh.rmse.force[0]);
  assert.notEqual(robust.AerrorEKF_SH.force, paper.AerrorEKF_SH.force);
  assert.equal(robust.errorEKF.position, paper.errorEKF.position, 'the rule acts on AerrorEKF_SH only');

  // The link holds the rule; a new page opened with it restores the select and the run.
  const url = page.url();
  assert.equal(hashScenario(url).filter?.shapingRule, 'robust');
  const again = await openPage(env.browser.context, url);
  await waitForRuns(again, 1);
  assert.equal(await again.inputValue(sel), 'robust');
  assert.deepEqual(await summary(again), robust);
  // Back to the default: it leaves the link (only differences are encoded).
  await again.selectOption(sel, rules[0].name);
  await waitForRuns(again, 2);
  assert.equal(hashScenario(again.url()).filter?.shapingRule, undefined);
  assert.deepEqual(page.errors, []);
  assert.deepEqual(again.errors, []);
  await page.close();
  await again.close();
});

test('"Your readings...": a readings CSV without truth is observed in the worker, the views draw without the truth, the estimates download; a bad file names row and column and keeps the scenario', {
  timeout: 240_000,
}, async () => {
  const scenario = { duration: 12, warmup: 2, methods: ['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'] };
  // The run's own readings (npm package readingsCsv) with the truth columns dropped.
  const full = env.api.readingsCsv(scenario).trimEnd().split('\n');
  const keep = full[0]
    .split(',')
    .map((c, i) => (c === 't' || c.startsWith('reading.') ? i : -1))
    .filter((i) => i >= 0);
  const csv = `${full.map((l) => keep.map((i) => l.split(',')[i]).join(',')).join('\n')}\n`;
  assert.match(csv.split('\n')[0], /^t,reading\.0$/);
  const node = env.api.observeReadings(scenario, csv);

  const page = await env.open(`#s=${b64(scenario)}`);
  await waitForRuns(page, 1);
  const linkBefore = hashScenario(page.url());
  await page.setInputFiles('#import-readings', { name: 'lab.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await waitForRuns(page, 2);
  await page.waitForSelector('body[data-source="readings"][data-state="done"]', { state: 'attached' });
  const info = await page.textContent('#readings-info');
  assert.match(info, /lab\.csv/);
  assert.match(info, new RegExp(`${node.readings.rows.toLocaleString('en')} rows`));
  assert.match(info, /no truth columns/);
  // No truth: every RMSE is NaN (shown as –); the innovations are those of observeReadings under Node.
  const s = await summary(page);
  for (const m of scenario.methods) for (const v of Object.values(s[m])) assert.ok(Number.isNaN(v), `${m}: ${v}`);
  const lag1 = await page.evaluate(() => window.__mbkf.lastSummary.map((m) => m.innovation.lag1Autocorrelation[0]));
  assert.deepEqual(
    lag1,
    node.methods.map((m) => m.innovation.lag1Autocorrelation[0]),
  );
  assert.equal((await page.evaluate(() => window.__mbkf.lastReadings)).rows, node.readings.rows);

  // The views draw from the estimates alone.
  for (const [id, need] of [
    ['mechanism', 1],
    ['histories', 4],
    ['innovation', 3],
    ['adaptation', 2],
  ]) {
    await showView(page, id);
    const px = await coloredPixels(page, `#view-${id}`);
    assert.ok(px.filter((n) => n > 40).length >= need, `${id}: ${px.join(', ')}`);
    if (id === 'mechanism' || id === 'histories') await screenshot(page, `readings-${id}`);
  }
  assert.equal(
    await page
      .locator('#view-mechanism .mech-legend')
      .textContent()
      .then((t) => /ground truth/.test(t)),
    false,
  );
  assert.equal(
    await page
      .locator('#view-histories .u-legend')
      .first()
      .textContent()
      .then((t) => /ground truth/.test(t)),
    false,
  );
  await showView(page, 'accuracy');

  // The estimates as the Histories CSV: the methods' columns, one row per recorded time, no empty truth columns.
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#readings-download')]);
  assert.equal(dl.suggestedFilename(), 'mbkf-estimates.csv');
  const rows = readFileSync(await dl.path(), 'utf8')
    .trimEnd()
    .split('\n');
  const header = rows[0].split(',');
  assert.equal(rows.length - 1, node.history.time.length);
  assert.ok(
    scenario.methods.every((m) => header.some((c) => c.startsWith(`${m}.`))),
    header.join(),
  );
  assert.ok(!header.some((c) => c.startsWith('gt.')), header.join());

  // A bad file: the core's message with row and column; the scenario and the shown results stay.
  const lines = csv.split('\n');
  lines[3] = `${lines[3].split(',')[0]},abc`;
  await page.setInputFiles('#import-readings', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from(lines.join('\n')) });
  await waitForState(page, 'failed');
  const err = await page.textContent('#run-error');
  assert.match(err, /bad\.csv/);
  assert.match(err, /row \d+/);
  assert.match(err, /reading\.0/);
  assert.deepEqual(hashScenario(page.url()), linkBefore);
  assert.equal(await page.inputValue('#f-duration'), '12');
  assert.ok(Number.isNaN((await summary(page)).errorEKF.position), 'the readings results stay');
  await screenshot(page, 'readings-bad-file');

  // A file dropped on the page is observed too.
  await page.evaluate((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'dropped.csv', { type: 'text/csv' }));
    document.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, csv);
  // The page is still in the bad file's "failed" state until it has read
  // the dropped file (File.text() is asynchronous): waitForRuns would take
  // that state for this run's failure.
  await page.waitForFunction(() => document.body.dataset.state !== 'failed', null, { polling: 50 });
  await waitForRuns(page, 3);
  assert.match(await page.textContent('#readings-info'), /dropped\.csv/);
  assert.equal(await page.isHidden('#run-error'), true);
  assert.deepEqual(page.errors, []);
  await page.close();
});
