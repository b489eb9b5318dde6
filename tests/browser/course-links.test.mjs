// Links for course authors in headless Chromium: `#s=` also takes the
// scenario as JSON (URL-encoded or as typed), a bad one says why and keeps
// what was typed, the Share dialog gives both forms (each copyable from the
// keyboard), and axe-core finds no accessibility violation on the embed and
// on the full page (docs/PLAYGROUND.md, "Share, embed, export").
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { axe, playground, b64, openPage, showView, waitForRuns, waitReady, screenshot, typeInto } from './helpers.mjs';

const env = playground({ api: true });

const VIEWS = ['mechanism', 'histories', 'accuracy', 'innovation', 'adaptation', 'sweep', 'cost', 'paper', 'observers'];
const PATCH = { mechanism: 'five-bar', sensors: 'gyro-crank', duration: 12, warmup: 3 };

/** The raw `s` value of a URL's hash, as it is in the text of the URL (null when absent). */
const rawS = (url) =>
  url
    .slice(url.indexOf('#') + 1)
    .split('&')
    .find((p) => p.startsWith('s='))
    ?.slice(2) ?? null;

/** The scenario and the RMSE of the page's last run. */
const lastRun = (page) => page.evaluate(() => ({ scenario: window.__mbkf.lastScenario, rmse: window.__mbkf.lastSummary.map((m) => [m.method, m.rmse]) }));

/** The scenario a partial one stands for: `patch` over the defaults (objects merged field by field). */
function over(defaults, patch) {
  const out = structuredClone(defaults);
  for (const [k, v] of Object.entries(patch)) out[k] = v && typeof v === 'object' && !Array.isArray(v) ? { ...out[k], ...v } : v;
  return out;
}

test('a hand-written JSON link (URL-encoded or as typed) puts its scenario in the form, the rest at the defaults, and runs the numbers of the compact link', {
  timeout: 300_000,
}, async () => {
  const defaults = env.api.defaultScenario();
  const compact = await env.open(`#s=${b64(PATCH)}`);
  await waitForRuns(compact, 1);
  const want = await lastRun(compact);
  assert.deepEqual(want.scenario, over(defaults, PATCH));
  await compact.close();

  for (const [form, hash] of [
    ['URL-encoded', `#s=${encodeURIComponent(JSON.stringify(PATCH))}`],
    // A `+` in the JSON is a plus sign (here an exponent's).
    ['as typed, with blanks', '#s={"mechanism": "five-bar", "sensors": "gyro-crank", "duration": 1.2e+1, "warmup": 3}'],
  ]) {
    const page = await env.open(hash);
    await waitForRuns(page, 1);
    assert.equal(await page.inputValue('#f-mechanism'), 'five-bar', form);
    assert.equal(await page.inputValue('#f-sensors'), 'gyro-crank', form);
    assert.equal(await page.inputValue('#f-duration'), '12', form);
    assert.equal(await page.inputValue('#f-warmup'), '3', form);
    // Fields the JSON leaves out keep the default.
    assert.equal(await page.inputValue('#f-filter-mlWindow'), String(defaults.filter.mlWindow), form);
    assert.equal(await page.inputValue('#f-seed'), String(defaults.seed), form);
    const got = await lastRun(page);
    assert.deepEqual(got.scenario, want.scenario, form);
    assert.deepEqual(got.rmse, want.rmse, `${form}: the compact link's numbers`);
    assert.equal(await page.locator('.notice.warn').count(), 0, form);
    // The URL keeps the readable form (JSON as written, no base64), also after an edit.
    assert.deepEqual(JSON.parse(decodeURIComponent(rawS(page.url()))), PATCH, form);
    if (form === 'URL-encoded') {
      await typeInto(page, '#f-duration', '10');
      await waitForRuns(page, 2);
      await page.waitForFunction(() => decodeURIComponent(location.hash).includes('"duration":10'));
      assert.deepEqual(JSON.parse(decodeURIComponent(rawS(page.url()))), { ...PATCH, duration: 10 });
    }
    assert.deepEqual(page.errors, [], form);
    await page.close();
  }

  // An embed takes the same link.
  const embed = await env.open(`?embed=1&view=accuracy#s=${encodeURIComponent(JSON.stringify(PATCH))}`);
  await waitForRuns(embed, 1);
  assert.deepEqual((await lastRun(embed)).rmse, want.rmse, 'embed');
  assert.deepEqual(embed.errors, []);
  await embed.close();
});

test('a bad JSON link says why (naming the field), keeps what was typed in the address bar and the notice, and the page stays usable', {
  timeout: 300_000,
}, async () => {
  // A value the scenario validation refuses: the notice names the field.
  const typed = '{"mechanism":"five-bar","duration":-5}';
  const page = await env.open(`#s=${typed}`);
  await waitReady(page);
  await page.waitForSelector('.notice.warn');
  let text = await page.textContent('#notices');
  assert.match(text, /This link could not be used: its scenario is invalid \(duration: /);
  assert.match(text, /Showing the paper’s default scenario instead/);
  assert.ok(text.includes(typed), `the notice quotes the link's JSON: ${text}`);
  assert.equal(await page.inputValue('#f-duration'), '180');
  assert.equal(await page.inputValue('#f-mechanism'), 'four-bar');
  // The default runs, and the address bar still holds the link as typed (also after a change of view).
  await waitForRuns(page, 1);
  assert.equal(decodeURIComponent(rawS(page.url())), typed);
  await showView(page, 'accuracy');
  await page.waitForFunction(() => location.hash.includes('view=accuracy'));
  assert.equal(decodeURIComponent(rawS(page.url())), typed);
  await screenshot(page, 'course-bad-json-link');
  // Reset is a choice of scenario: the kept link goes.
  await page.click('#reset');
  await waitForRuns(page, 2);
  await page.waitForFunction(() => !/(^#|&)s=/.test(location.hash));
  assert.equal(rawS(page.url()), null, 'after Reset the link holds no scenario');

  // Corrected in the address bar: the page follows it.
  await page.evaluate(() => (location.hash = 's={"mechanism":"five-bar","duration":12,"warmup":3}'));
  await waitForRuns(page, 3);
  assert.equal(await page.inputValue('#f-mechanism'), 'five-bar');
  assert.equal(await page.inputValue('#f-duration'), '12');

  // Broken JSON typed over a working scenario: the reason with where, the form left as it was, the text kept.
  const broken = '{"mechanism":"five-bar","duration":12,}';
  await page.evaluate((s) => (location.hash = `s=${s}`), broken);
  await page.locator('.notice.warn', { hasText: 'not valid JSON' }).waitFor();
  text = await page.locator('.notice.warn', { hasText: 'not valid JSON' }).textContent();
  assert.match(text, /not valid JSON \(.*position \d+/);
  assert.match(text, /The scenario was left as it was/);
  assert.ok(text.includes(broken), text);
  assert.equal(await page.inputValue('#f-duration'), '12');
  assert.equal(await page.inputValue('#f-mechanism'), 'five-bar');
  await showView(page, 'histories');
  await page.waitForFunction(() => location.hash.includes('view=histories'));
  assert.equal(decodeURIComponent(rawS(page.url())), broken, 'the typed text stays in the address bar');
  assert.equal(await page.isDisabled('#run'), false);

  // The page stays usable: an edit runs, and the URL then holds the form's scenario (still readable).
  await typeInto(page, '#f-duration', '11');
  await waitForRuns(page, 4);
  await page.waitForFunction(() => decodeURIComponent(location.hash).includes('"duration":11'));
  assert.deepEqual(JSON.parse(decodeURIComponent(rawS(page.url()))), { mechanism: 'five-bar', duration: 11, warmup: 3 });
  assert.equal((await lastRun(page)).scenario.duration, 11);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the Share dialog gives the compact and the readable JSON link, each copied from the keyboard; the JSON link opens the same run', {
  timeout: 300_000,
}, async () => {
  await env.browser.context.grantPermissions(['clipboard-read', 'clipboard-write'], { origin: new URL(env.url).origin });
  const page = await env.open(`#s=${b64({ duration: 12, warmup: 3 })}`);
  await waitForRuns(page, 1);
  await page.selectOption('#f-sensors', 'gyro-crank');
  await waitForRuns(page, 2);
  const shown = await lastRun(page);

  await page.focus('#share');
  await page.keyboard.press('Enter');
  await page.waitForSelector('#share-dialog[open]');
  const compact = await page.inputValue('#share-link');
  const json = await page.inputValue('#share-json-link');
  assert.match(rawS(compact), /^[A-Za-z0-9_-]+$/, compact);
  // Readable: the JSON as written (it parses without decoding), only the fields that differ.
  assert.deepEqual(JSON.parse(rawS(json)), { sensors: 'gyro-crank', duration: 12, warmup: 3 });
  assert.equal(new URL(json).pathname, new URL(compact).pathname);
  // The dialog says that #s= takes both, with the rule and a hand-written example.
  const hint = await page.textContent('#share-forms');
  assert.match(hint, /#s=\{"mechanism":"five-bar","sensors":"gyro-crank"\}/);
  assert.match(hint, /starts with \{ \(or %7B, encoded\) is JSON/);
  assert.equal(await page.getAttribute('#share-json-link', 'aria-describedby'), 'share-forms');
  assert.match(await page.textContent('label[for="share-json-link"]'), /JSON/);

  // From the keyboard: Tab to each copy button, Enter or Space copies its link.
  const active = () => page.evaluate(() => document.activeElement?.id);
  assert.equal(await active(), 'share-link');
  await page.keyboard.press('Tab');
  assert.equal(await active(), 'copy-link');
  await page.keyboard.press('Space');
  await page.waitForFunction(() => document.querySelector('#copy-link').textContent === 'Copied ✓');
  assert.equal(await page.evaluate(() => navigator.clipboard.readText()), compact);
  await page.keyboard.press('Tab');
  assert.equal(await active(), 'share-json-link');
  await page.keyboard.press('Tab');
  assert.equal(await active(), 'copy-json-link');
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => document.querySelector('#copy-json-link').textContent === 'Copied ✓');
  assert.equal(await page.evaluate(() => navigator.clipboard.readText()), json);
  await screenshot(page, 'share-dialog', '#share-dialog');
  await page.keyboard.press('Escape');
  await page.waitForSelector('#share-dialog:not([open])', { state: 'attached' });

  // The JSON link round-trips: the same scenario, the same numbers.
  const again = await openPage(env.browser.context, json);
  await waitForRuns(again, 1);
  const got = await lastRun(again);
  assert.deepEqual(got.scenario, shown.scenario);
  assert.deepEqual(got.rmse, shown.rmse);
  assert.equal(await again.locator('.notice.warn').count(), 0);
  assert.deepEqual(again.errors, []);
  await again.close();
  assert.deepEqual(page.errors, []);
  await page.close();
});

/** Rules that apply to any page: the fixes for the embed's missing h1 and the heatmap's contrast are checked by these. */
const PAGE_RULES = ['page-has-heading-one', 'color-contrast', 'landmark-one-main'];

/** No violation, and axe did check: the rules `applied` applied and passed. */
async function assertAccessible(page, where, applied = []) {
  const { violations, passes } = await axe(page);
  assert.deepEqual(violations, [], where);
  for (const rule of applied) assert.ok(passes.includes(rule), `${where}: ${rule} not among the passes (${passes.join(', ')})`);
}

test('axe-core finds no violation: the embed of every view, the full page on every view (with the studies run), the Share dialog and a bad-link notice', {
  timeout: 900_000,
}, async () => {
  const short = b64({ duration: 8, warmup: 2 });
  for (const id of VIEWS) {
    const page = await env.open(`?embed=1&view=${id}#s=${short}`);
    await page.setViewportSize({ width: 820, height: 640 });
    await waitForRuns(page, 1);
    await page.waitForSelector(`#view-${id}:not([hidden])`);
    // The embed's h1 (visually hidden) names the page as the iframe's title does.
    assert.match(await page.textContent('h1#embed-title'), /^mbkf playground: \S/);
    assert.equal(await page.isVisible('#embed-title'), true);
    await assertAccessible(page, `embed ${id}`, PAGE_RULES);
    assert.deepEqual(page.errors, [], id);
    await page.close();
  }

  // The full page on a scenario that shows most of it: two DOFs, smoothing, a method without a smoother.
  const page = await env.open(
    `#s=${b64({ mechanism: 'five-bar', sensors: 'gyro-crank', smooth: true, methods: ['errorEKF', 'AerrorEKF_SH', 'UKF'], duration: 8, warmup: 2 })}`,
  );
  await waitForRuns(page, 1);
  await assertAccessible(page, 'full page', [...PAGE_RULES, 'label', 'heading-order', 'th-has-data-cells']);
  for (const id of VIEWS) {
    await page.click(`#tab-${id}`);
    await page.waitForSelector(`#view-${id}:not([hidden])`);
    await page.waitForTimeout(300);
    if (id === 'sweep') {
      await typeInto(page, '#sweep-duration', '12');
      await page.click('#view-sweep button.primary');
      await page.waitForSelector('#view-sweep[data-study="done"]', { state: 'attached', timeout: 300_000 });
    }
    if (id === 'paper') {
      await page.selectOption('#paper-length', 'quick');
      await page.click('#view-paper button.primary');
      await page.waitForSelector('#view-paper[data-study="done"]', { state: 'attached', timeout: 300_000 });
    }
    await assertAccessible(page, `full page, ${id}`, [...PAGE_RULES, 'label']);
  }
  await page.click('#share');
  await page.waitForSelector('#share-dialog[open]');
  // Modal: the rest of the page is inert, axe checks the dialog alone.
  await assertAccessible(page, 'the Share dialog', ['color-contrast', 'label', 'button-name']);
  await page.keyboard.press('Escape');
  await page.evaluate(() => (location.hash = 's={"duration":"long"}'));
  await page.waitForSelector('.notice.warn');
  await assertAccessible(page, 'a bad-link notice', PAGE_RULES);
  assert.deepEqual(page.errors, []);
  await page.close();
});
