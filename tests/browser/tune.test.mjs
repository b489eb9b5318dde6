// Per-method values and "Tune for this scenario" in headless Chromium: a
// per-method plant noise round-trips through the link, a value for a
// method not in the scenario shows the core's message at its row (and stays
// as typed), Tune on a short scenario reports progress and writes the
// core's values into the form and the link, and Cancel leaves the form as
// it was.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { playground, b64, openPage, waitForRuns, waitReady, screenshot, typeInto } from './helpers.mjs';

const fromB64 = (s) => JSON.parse(Buffer.from(s, 'base64url').toString('utf8'));
const hashScenario = (url) => fromB64(new URLSearchParams(new URL(url).hash.slice(1)).get('s') ?? b64({}));

const env = playground({ api: true });

/** A short scenario with two methods: a tuning of about a minute. */
const SHORT = { duration: 8, warmup: 2, methods: ['errorEKF', 'AerrorEKF'] };

/** Waits until the page's link holds a scenario satisfying `pred`. */
async function waitForLink(page, pred, what) {
  for (let i = 0; i < 100; i++) {
    if (pred(hashScenario(page.url()))) return hashScenario(page.url());
    await page.waitForTimeout(100);
  }
  assert.fail(`the link never held ${what}: ${JSON.stringify(hashScenario(page.url()))}`);
}

test('a per-method plant noise round-trips through the link; a value for a method not in the scenario is flagged at its row and kept', {
  timeout: 300_000,
}, async () => {
  const patch = { ...SHORT, filter: { plantNoise: { errorEKF: 0.5, AerrorEKF: 2 } } };
  const page = await env.open(`#s=${b64(patch)}`);
  await waitForRuns(page, 1);
  assert.equal(await page.isChecked('[data-each="filter.plantNoise"]'), true, 'an object opens the rows');
  assert.equal(await page.inputValue('#f-filter-plantNoise-errorEKF'), '0.5');
  assert.equal(await page.inputValue('#f-filter-plantNoise-AerrorEKF'), '2');
  // The row's unit is the method's (methodDetails' plantNoiseUnit).
  const unit = env.api
    .presets()
    .methodDetails.find((m) => m.name === 'AerrorEKF')
    .plantNoiseUnit.replace('^2', '²')
    .replace('^4', '⁴');
  assert.equal(await page.textContent('label[for="f-filter-plantNoise-AerrorEKF"] .unit'), unit);

  await typeInto(page, '#f-filter-plantNoise-AerrorEKF', '3e-1');
  const linked = await waitForLink(page, (s) => s.filter?.plantNoise?.AerrorEKF === 0.3, 'AerrorEKF 0.3');
  assert.deepEqual(linked.filter.plantNoise, { errorEKF: 0.5, AerrorEKF: 0.3 });

  // The link opens the same form in a fresh page.
  const again = await openPage(env.browser.context, page.url());
  await waitReady(again);
  assert.equal(await again.inputValue('#f-filter-plantNoise-AerrorEKF'), '0.3');
  assert.equal(await again.inputValue('#f-filter-plantNoise-errorEKF'), '0.5');
  await again.close();

  // AerrorEKF leaves the methods: its value is now for a method not in the scenario.
  await page.uncheck('#f-method-AerrorEKF');
  const err = page.locator('#f-filter-plantNoise-AerrorEKF-err');
  await page.waitForFunction(() => document.querySelector('#f-filter-plantNoise-AerrorEKF-err')?.textContent.length > 0, null, { timeout: 20_000 });
  assert.match(await err.textContent(), /not a method of the scenario|not in the scenario|methods/i);
  assert.equal(await page.inputValue('#f-filter-plantNoise-AerrorEKF'), '0.3', 'the value typed stays');
  assert.equal(await page.isDisabled('#run'), true);
  await screenshot(page, 'tune-per-method-error', '[data-per-method="filter.plantNoise"]');

  // Back to one number: the shared value is kept aside and comes back with the toggle.
  await page.check('#f-method-AerrorEKF');
  await page.waitForSelector('body[data-form="valid"]');
  await page.uncheck('[data-each="filter.plantNoise"]');
  await page.check('[data-each="filter.plantNoise"]');
  assert.equal(await page.inputValue('#f-filter-plantNoise-AerrorEKF'), '0.3');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('Tune for this scenario (Observers view): progress, the table of the core’s values, written into the form and the link', {
  timeout: 600_000,
}, async () => {
  const page = await env.open(`#view=observers&s=${b64(SHORT)}`);
  await waitForRuns(page, 1);
  await page.click('.obs-tune > summary');
  const before = hashScenario(page.url());
  await page.click('#obs-tune-run');
  await page.waitForSelector('#obs-tune[data-tune="running"]');
  await page.waitForFunction(() => document.querySelector('#obs-tune progress')?.value > 0, null, { timeout: 120_000, polling: 50 });
  await page.waitForSelector('#obs-tune[data-tune="done"], #obs-tune[data-tune="failed"]', { timeout: 600_000 });
  assert.equal(await page.getAttribute('#obs-tune', 'data-tune'), 'done', await page.textContent('#obs-tune .status-text'));

  // The same tuning under Node: the page's values are the core's.
  const node = await env.api.tuneScenario({ ...env.api.defaultScenario(), ...before });
  const rows = await page.$$eval('#obs-tune .tune-table tbody tr', (trs) => trs.map((r) => r.dataset.method));
  assert.deepEqual(rows, SHORT.methods);
  const linked = await waitForLink(page, (s) => typeof s.filter?.plantNoise === 'object', 'per-method plant noise');
  assert.deepEqual(linked.filter.plantNoise, node.patch.filter.plantNoise);
  assert.equal(await page.isChecked('[data-each="filter.plantNoise"]'), true);
  for (const m of SHORT.methods)
    assert.equal(Number(await page.inputValue(`#f-filter-plantNoise-${m}`)), Number(node.patch.filter.plantNoise[m].toPrecision(6)));
  await screenshot(page, 'tune-observers', '#obs-tune');
  await page.setViewportSize({ width: 390, height: 900 });
  await screenshot(page, 'tune-observers-390', '#obs-tune');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('Cancel stops the tuning and leaves the form and the link as they were', { timeout: 300_000 }, async () => {
  const page = await env.open(`#view=observers&s=${b64({ ...SHORT, duration: 60, warmup: 5 })}`);
  await waitForRuns(page, 1);
  await page.click('.obs-tune > summary');
  const before = hashScenario(page.url());
  await page.click('#obs-tune-run');
  await page.waitForFunction(() => document.querySelector('#obs-tune progress')?.value > 0, null, { timeout: 120_000, polling: 50 });
  await page.click('#obs-tune-cancel');
  await page.waitForSelector('#obs-tune[data-tune="cancelled"]', { timeout: 60_000 });
  assert.match(await page.textContent('#obs-tune .status-text'), /Cancelled/);
  await page.waitForTimeout(500);
  assert.deepEqual(hashScenario(page.url()), before);
  assert.equal(await page.isChecked('[data-each="filter.plantNoise"]'), false);
  assert.equal(await page.locator('#obs-tune .tune-table').count(), 0);
  assert.equal(await page.isEnabled('#obs-tune-run'), true, 'Tune is offered again');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('after the editor’s Use, the tuning is offered under the run bar for the drawn linkage', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${b64(SHORT)}`);
  await waitForRuns(page, 1);
  assert.equal(await page.isHidden('#tune-offer-box'), true, 'not before Use');
  await page.click('#edit-mechanism');
  await page.waitForSelector('#ed-use:not([disabled])', { timeout: 30_000 });
  await page.click('#ed-use');
  await page.waitForSelector('#tune-offer-box:not([hidden]) #tune-offer-run');
  await page.waitForSelector('body[data-form="valid"]');
  assert.equal(await page.isEnabled('#tune-offer-run'), true);
  assert.equal(typeof hashScenario(page.url()).mechanism, 'object', 'the drawn linkage is the scenario’s');
  await page.click('#tune-offer-box [aria-label="Close the tuning"]');
  assert.equal(await page.isHidden('#tune-offer-box'), true);
  assert.deepEqual(page.errors, []);
  await page.close();
});
