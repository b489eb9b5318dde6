// The shaping-rule select (filter.shapingRule) and "Your readings..."
// (issue 12: observeReadings in the worker) in headless Chromium. The
// page's numbers are checked against the same wasm API under Node.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { buildSite, startServer, launch, openPage, waitForRuns, summary, coloredPixels, screenshot, nodeApi } from './helpers.mjs';

const b64 = (obj) => Buffer.from(JSON.stringify(obj)).toString('base64url');
const fromB64 = (s) => JSON.parse(Buffer.from(s, 'base64url').toString('utf8'));
const hashScenario = (url) => fromB64(new URLSearchParams(new URL(url).hash.slice(1)).get('s') ?? b64({}));

let server;
let browser;
let api;

before(
  async () => {
    buildSite();
    server = await startServer();
    browser = await launch();
    api = await nodeApi();
  },
  { timeout: 900_000 },
);

after(async () => {
  await browser?.close();
  await server?.stop();
});

test('the shaping rule is a select from presets().shapingRules, reaches the run, round-trips through the URL and titles the psi plot', {
  timeout: 180_000,
}, async () => {
  const base = { duration: 20, warmup: 5, methods: ['errorEKF', 'AerrorEKF_SH'] };
  const rules = api.presets().shapingRules;
  assert.ok(rules.length >= 2, 'at least paper and robust');
  const page = await openPage(browser.context, `${server.url}#view=adaptation&s=${b64(base)}`);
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
  const node = api.runScenario({ ...base, filter: { shapingRule: 'robust' } }, undefined, { maxPoints: 2 });
  const sh = node.methods.find((m) => m.method === 'AerrorEKF_SH');
  assert.equal(robust.AerrorEKF_SH.position, sh.rmse.position[0]);
  assert.equal(robust.AerrorEKF_SH.force, sh.rmse.force[0]);
  assert.notEqual(robust.AerrorEKF_SH.force, paper.AerrorEKF_SH.force);
  assert.equal(robust.errorEKF.position, paper.errorEKF.position, 'the rule acts on AerrorEKF_SH only');

  // The link holds the rule; a new page opened with it restores the select and the run.
  const url = page.url();
  assert.equal(hashScenario(url).filter?.shapingRule, 'robust');
  const again = await openPage(browser.context, url);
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
