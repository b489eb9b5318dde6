// A method that lost track on the page (docs/ALGORITHMS.md, "Lost track"):
// the four-bar with its accelerometers alone loses DEKF and not errorEKF.
// Its result card keeps its figures, marked, with the reason; the
// Observers view names it in the failures column, leaves it out of the
// scatter and the figures (never ranked as if it worked) and lists why.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { playground, b64, waitForRuns, waitReady, screenshot } from './helpers.mjs';

const env = playground({ api: true });
const ACCELEROMETERS = { duration: 20, warmup: 5, sensors: 'accelerometers', methods: ['errorEKF', 'DEKF'] };

test('a run where DEKF loses track: its card is marked with the reason, errorEKF is not', { timeout: 180_000 }, async () => {
  const page = await env.open(`#s=${b64(ACCELEROMETERS)}&view=accuracy`);
  await waitForRuns(page, 1);
  const dekf = page.locator('#summary .method-card[data-method="DEKF"]');
  assert.match(await dekf.getAttribute('class'), /lost-track/);
  assert.match(await dekf.locator('[data-testid="lost-track"]').textContent(), /^lost track: crank: /);
  // Its figures stay visible.
  const rmse = Number(await dekf.locator('[data-testid="rmse-position"]').getAttribute('data-value'));
  assert.ok(rmse > 1, `DEKF position RMSE ${rmse}`);
  const ekf = page.locator('#summary .method-card[data-method="errorEKF"]');
  assert.doesNotMatch(await ekf.getAttribute('class'), /lost-track/);
  assert.equal(await ekf.locator('[data-testid="lost-track"]').count(), 0);
  assert.match(await ekf.locator('[data-testid="consistency"]').textContent(), /^NEES .* · NIS /);
  // The RMSE table keeps DEKF's row, marked, and never bolds it.
  const dekfRow = page.locator('[data-testid="rmse-table"] tr[data-method="DEKF"][data-kind="filtered"]');
  assert.equal(await dekfRow.locator('[data-testid="rmse-lost-track"]').count(), 1);
  assert.equal(await dekfRow.locator('td.best').count(), 0);
  await screenshot(page, 'summary-lost-track');
});

test('Observers: DEKF lost on the accelerometers is marked in the failures column and not ranked', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${b64({ duration: 20, warmup: 5 })}&view=observers&obs-sets=accelerometers&obs-methods=errorEKF,DEKF&obs-duration=20`);
  await waitReady(page);
  await page.waitForSelector('#view-observers:not([hidden]) #obs-run');
  await page.click('#obs-run');
  await page.waitForSelector('#view-observers[data-study="done"]', { state: 'attached', timeout: 240_000 });
  const row = page.locator('#view-observers [data-testid="obs-table"] tr[data-method="DEKF"]');
  assert.match(await row.getAttribute('class'), /lost-row/);
  assert.match(await row.locator('[data-testid="lost-track-mark"]').textContent(), /lost track/);
  assert.match(await row.locator('td[data-col="failures"]').textContent(), /lost track: seed 1/);
  assert.match(await row.locator('td[data-col="failures"]').getAttribute('title'), /seed 1: lost track: crank: /);
  // Not a figure of a working observer: no RMSE, no mark in the scatter.
  assert.equal(await row.locator('td[data-level="position"]').textContent(), '–');
  const marks = await page.$eval('#view-observers [data-testid="obs-scatters"] .plot-card .plot-body', (b) => b.chart?.marks.map((m) => m.label));
  assert.deepEqual(marks, ['errorEKF']);
  const note = await page.textContent('#view-observers [data-testid="obs-scatters"] .obs-card-note');
  assert.match(note, /Lost track: DEKF/);
  assert.match(await page.textContent('#view-observers [data-testid="obs-lost"]'), /DEKF, .*seed 1: crank: /);
  const ekf = page.locator('#view-observers [data-testid="obs-table"] tr[data-method="errorEKF"] td[data-col="failures"]');
  assert.equal(await ekf.textContent(), 'none');
  await screenshot(page, 'observers-lost-track');
});
