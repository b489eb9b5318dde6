// The Paper view over seeds: 2 seeds and both shaping
// rules on the quick (30 s) length. The scenarios and the tables come from
// the core (seededScenarios, paperTables in a worker); here the tables
// must hold a row per set, method and rule, with a spread over the seeds,
// a shown figure must equal its mean ± std recomputed here from runs under
// Node, and the claims are checked for both rules. Seeds and Rules are
// kept in the page's URL (a link reproduces the study).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { playground, b64, shown3, waitForRuns, waitReady, screenshot } from './helpers.mjs';

const env = playground({ api: true });
const hashOf = (page) => new URLSearchParams(new URL(page.url()).hash.slice(1));

test('Seeds and Rules are kept in the URL: a link restores them; bad values are named and the rest of the link is used', { timeout: 180_000 }, async () => {
  // A warm-up off the default rule (2 s for 10 s): the page keeps it in its links.
  const s = b64({ duration: 10, warmup: 3 });
  const page = await env.open(`#s=${s}&view=paper&seeds=3&rules=paper,robust`);
  await waitForRuns(page, 1);
  assert.equal(await page.inputValue('#paper-seeds'), '3');
  assert.equal(await page.inputValue('#paper-rules'), 'paper,robust');
  assert.equal(await page.locator('.notice.warn').count(), 0);
  await page.fill('#paper-seeds', '4');
  await page.locator('#paper-seeds').blur();
  await page.selectOption('#paper-rules', 'robust');
  let hash = hashOf(page);
  assert.deepEqual([hash.get('seeds'), hash.get('rules'), hash.get('s'), hash.get('view')], ['4', 'robust', s, 'paper']);
  // The page's links carry them too.
  const full = new URLSearchParams(new URL(await page.getAttribute('#open-full', 'href')).hash.slice(1));
  assert.deepEqual([full.get('seeds'), full.get('rules')], ['4', 'robust']);
  // A shared link reproduces them.
  const again = await env.open(new URL(page.url()).hash);
  await waitReady(again);
  assert.equal(await again.inputValue('#paper-seeds'), '4');
  assert.equal(await again.inputValue('#paper-rules'), 'robust');
  await again.close();
  // The single study (1 seed, the paper's rule) needs no parameters.
  await page.fill('#paper-seeds', '1');
  await page.locator('#paper-seeds').blur();
  await page.selectOption('#paper-rules', 'paper');
  hash = hashOf(page);
  assert.deepEqual([hash.has('seeds'), hash.has('rules'), hash.get('s')], [false, false, s]);
  assert.deepEqual(page.errors, []);
  await page.close();

  for (const [params, seeds, rules, bad] of [
    ['seeds=0&rules=robust', '1', 'robust', /seeds=0 is not a number of seeds/],
    ['seeds=2&rules=bogus', '2', 'paper', /rules=bogus is not one of paper, robust, paper,robust/],
    ['seeds=2x&rules=', '1', 'paper', /seeds=2x .*; rules= is not one of/],
  ]) {
    const p = await env.open(`#s=${s}&view=paper&${params}`);
    await waitForRuns(p, 1);
    assert.match(await p.textContent('#notices'), bad, params);
    assert.match(await p.textContent('#notices'), /The rest of the link was used/);
    assert.equal(await p.inputValue('#paper-seeds'), seeds, params);
    assert.equal(await p.inputValue('#paper-rules'), rules, params);
    // The rest of the link: the view and the scenario.
    assert.equal(await p.isVisible('#view-paper'), true);
    assert.equal(await p.evaluate(() => window.__mbkf.lastScenario.duration), 10);
    // The bad value is dropped from the URL, the good ones stay.
    const h = hashOf(p);
    assert.equal(h.get('s'), s);
    assert.equal(h.get('seeds'), seeds === '1' ? null : seeds, params);
    assert.equal(h.get('rules'), rules === 'paper' ? null : rules, params);
    await p.close();
  }
});

test('paper view over 2 seeds and both rules: mean ± std from the core, claims per rule', { timeout: 900_000 }, async () => {
  const page = await env.open(`#s=${b64({ duration: 10, warmup: 2 })}&view=paper`);
  await waitForRuns(page, 1);
  await page.selectOption('#paper-length', 'quick');
  await page.fill('#paper-seeds', '2');
  await page.selectOption('#paper-rules', 'paper,robust');
  await page.click('#view-paper button.primary');
  await page.waitForSelector('#view-paper[data-study="running"]', { state: 'attached' });
  await page.waitForSelector('#view-paper[data-study="done"]', { state: 'attached', timeout: 880_000 });
  assert.match(await page.textContent('#view-paper .status-text'), /Done/);

  const base = env.api.paperScenarios();
  const seeded = env.api.seededScenarios(base, [1, 2], ['paper', 'robust']);
  // Per seed: every scenario, and AerrorEKF_SH alone with the robust rule.
  assert.equal(seeded.length, 2 * 2 * base.length);
  for (const mech of [...new Set(base.map((s) => s.mechanism))]) {
    const sets = base.filter((s) => s.mechanism === mech).length;
    const rows = await page.$$eval(`[data-testid="paper-seeds-${mech}"] tbody tr`, (trs) =>
      trs.map((tr) => ({
        sensors: tr.querySelector('td').textContent,
        method: tr.querySelector('th').textContent,
        cells: [...tr.querySelectorAll('td[data-mean]')].map((td) => ({ mean: Number(td.dataset.mean), text: td.textContent })),
      })),
    );
    // errorEKF, AerrorEKF and AerrorEKF_SH with each rule, per sensor set.
    assert.equal(rows.length, 4 * sets, mech);
    assert.equal(rows.filter((r) => r.method === 'AerrorEKF_SH (robust)').length, sets);
    assert.equal(rows.filter((r) => r.method === 'AerrorEKF_SH (paper)').length, sets);
    for (const r of rows) {
      assert.ok(r.cells.length >= 4);
      for (const c of r.cells) {
        assert.ok(Number.isFinite(c.mean) && c.mean > 0, `${mech} ${r.method}: ${c.text}`);
        assert.match(c.text, /^\S+ ± \S+$/);
      }
    }
    // One figure recomputed here: the errorEKF's position RMSE with the
    // encoder over the two seeds' runs (the page's quick length), as mean
    // and sample standard deviation.
    const short = seeded.filter((x) => x.mechanism === mech && x.sensors === 'encoder' && x.methods.includes('errorEKF'));
    assert.equal(short.length, 2);
    const rmse = short.map((x) => {
      const r = env.api.runScenario({ ...x, duration: 30, warmup: 5 }, undefined, { maxPoints: 2 });
      return r.methods.find((m) => m.method === 'errorEKF').rmse.position[0];
    });
    const mean = (rmse[0] + rmse[1]) / 2;
    const std = Math.abs(rmse[0] - rmse[1]) / Math.SQRT2;
    const shown = rows.find((r) => r.sensors === 'encoder' && r.method === 'errorEKF').cells[0];
    assert.equal(shown.text, `${shown3(mean)} ± ${shown3(std)}`, mech);
    assert.ok(Math.abs(shown.mean - mean) <= 1e-12 * mean, `${mech}: ${shown.mean} vs ${mean}`);
    // Two noise seeds give different RMSEs: some spread is shown.
    assert.ok(
      rows.some((r) => r.cells.some((c) => !/± 0(\.0+)?$/.test(c.text))),
      `${mech}: every std is 0`,
    );
  }
  const claims = await page.$$eval('#view-paper table.claims th', (ths) => ths.map((t) => t.textContent));
  for (const rule of ['paper', 'robust']) {
    assert.ok(
      claims.some((c) => c.startsWith(`AerrorEKF_SH (${rule}) beats AerrorEKF`)),
      rule,
    );
    assert.ok(
      claims.some((c) => c.startsWith(`AerrorEKF_SH (${rule}) reaches`)),
      rule,
    );
  }
  await screenshot(page, 'view-paper-seeds');
  assert.deepEqual(page.errors, []);
  await page.close();
});
