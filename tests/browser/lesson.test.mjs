// The page on a phone and in a lesson, in headless Chromium
// (docs/PLAYGROUND.md, "Phones and tablets", "Printing"): at 390×844 the
// Run button and a result are on the first screen with no horizontal
// scroll and the form in a sheet; a short hand-written link opens its
// scenario; axe-core finds nothing in light and dark, full page and embed,
// phone and desktop; the print media shows the cards and no form; an
// exported SVG parses and holds the chart's series; a disc is drawn as one.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { axe, b64, openPage, playground, screenshot, showView, typeInto, waitForRuns } from './helpers.mjs';
import { defaultWarmup } from '../../www/js/scenario.js';

const env = playground({ api: true });
const PHONE = { width: 390, height: 844 };
const TABLET = { width: 768, height: 1024 };
const DESKTOP = { width: 1400, height: 1000 };
const SHORT = b64({ duration: 8, warmup: 2 });

/** A page at `size`, in `colorScheme`, opened at `path`. */
async function at(size, path, colorScheme = 'light') {
  const page = await openPage(env.browser.context);
  await page.setViewportSize(size);
  await page.emulateMedia({ colorScheme });
  await page.goto(`${env.url}${path}`);
  return page;
}

/** The viewport-relative box of `sel`'s first match. */
const box = (page, sel) =>
  page.evaluate((s) => {
    const r = document.querySelector(s).getBoundingClientRect();
    return { top: r.top, bottom: r.bottom, height: r.height, width: r.width };
  }, sel);
const overflow = (page) => page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);

test('phone, 390×844: Run and the RMSE cards on the first screen, no horizontal scroll, the form in a sheet; tablet side by side', {
  timeout: 300_000,
}, async () => {
  const page = await at(PHONE, '');
  await waitForRuns(page, 1);
  const run = await box(page, '#run');
  const cardBox = await box(page, '#summary .method-card');
  assert.ok(run.bottom <= PHONE.height, `Run ends at ${run.bottom}`);
  assert.ok(cardBox.top + 40 <= PHONE.height, `the first card starts at ${cardBox.top}`);
  assert.ok(run.height >= 44, `Run is ${run.height} px high`);
  assert.ok((await box(page, '#open-scenario')).height >= 44);
  assert.equal(await overflow(page), 0, 'no horizontal scroll');
  assert.equal(await page.isVisible('#controls-form'), false, 'the form waits in its sheet');
  assert.match(await page.textContent('#scenario-text'), /180 s/);
  await screenshot(page, 'phone-first-screen');
  for (const id of ['histories', 'accuracy', 'innovation']) {
    await showView(page, id);
    assert.equal(await overflow(page), 0, `no horizontal scroll in ${id}`);
  }
  await page.click('#open-scenario');
  assert.equal(await page.isVisible('#controls-form'), true);
  assert.equal(await page.getAttribute('#open-scenario', 'aria-expanded'), 'true');
  await screenshot(page, 'phone-scenario-sheet');
  await page.click('#close-scenario');
  assert.equal(await page.isVisible('#controls-form'), false);
  assert.deepEqual(page.errors, []);
  await page.close();

  const tablet = await at(TABLET, '');
  await waitForRuns(tablet, 1);
  assert.equal(await tablet.isVisible('#controls-form'), true, 'the form beside the results');
  assert.ok((await box(tablet, '#run')).bottom <= TABLET.height);
  assert.ok((await box(tablet, '#summary .method-card')).top + 40 <= TABLET.height);
  assert.equal(await overflow(tablet), 0);
  await screenshot(tablet, 'tablet-first-screen');
  await tablet.close();
});

test('a short hand-written link opens its scenario, the warm-up scaled to its duration', { timeout: 300_000 }, async () => {
  const page = await at(DESKTOP, '#s={"mechanism":"pendulum","duration":12}');
  await waitForRuns(page, 1);
  const s = await page.evaluate(() => window.__mbkf.lastScenario);
  assert.equal(s.mechanism, 'pendulum');
  assert.equal(s.duration, 12);
  assert.equal(s.warmup, 2.4, 'min(20 s, duration / 5)');
  assert.equal(await page.locator('.notice.warn').count(), 0);
  assert.equal(await page.isDisabled('#run'), false);
  assert.equal(await page.inputValue('#f-warmup'), '2.4');
  // In the form: a warm-up on the rule follows the duration; one typed off it stays.
  await typeInto(page, '#f-duration', '10');
  assert.equal(await page.inputValue('#f-warmup'), '2');
  await page.waitForSelector('body[data-form="valid"]', { state: 'attached' });
  assert.equal(await page.isDisabled('#run'), false, 'a 10 s run can run');
  await typeInto(page, '#f-warmup', '3');
  await typeInto(page, '#f-duration', '30');
  assert.equal(await page.inputValue('#f-warmup'), '3');
  // An explicit warm-up too long is an error at its field.
  await typeInto(page, '#f-warmup', '40');
  await page.waitForSelector('body[data-form="invalid"]', { state: 'attached' });
  assert.match(await page.textContent('#f-warmup-err'), /\S/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the page’s warm-up rule is the core’s (defaultWarmup of the wasm API)', () => {
  for (const d of [0.05, 1, 7.3, 10, 12, 99.99, 100, 100.01, 180, 3600]) assert.equal(defaultWarmup(d), env.api.defaultWarmup(d), `duration ${d}`);
  assert.equal(env.api.defaultScenario().warmup, 20);
});

test('axe-core finds no violation in light and dark, full page and embed, phone and desktop', { timeout: 600_000 }, async () => {
  for (const scheme of ['light', 'dark'])
    for (const [name, size] of [
      ['phone', PHONE],
      ['desktop', DESKTOP],
    ])
      for (const path of [`#s=${SHORT}`, `?embed=1&view=accuracy#s=${SHORT}`]) {
        const page = await at(size, path, scheme);
        await waitForRuns(page, 1);
        await page.waitForTimeout(300);
        const where = `${scheme} ${name} ${path.startsWith('?') ? 'embed' : 'full page'}`;
        const { violations, passes } = await axe(page);
        assert.deepEqual(violations, [], where);
        assert.ok(passes.includes('color-contrast'), `${where}: color-contrast checked`);
        if (!path.startsWith('?')) {
          await page.click('#glossary-open');
          await page.waitForSelector('#glossary-dialog[open]');
          assert.deepEqual((await axe(page)).violations, [], `${where}, glossary`);
          await page.keyboard.press('Escape');
          if (name === 'phone') {
            await page.click('#open-scenario');
            assert.deepEqual((await axe(page)).violations, [], `${where}, scenario sheet`);
          }
        }
        await screenshot(page, `axe-${scheme}-${name}-${path.startsWith('?') ? 'embed' : 'full'}`);
        assert.deepEqual(page.errors, [], where);
        await page.close();
      }
});

test('the theme toggle switches light and dark whatever the system says', { timeout: 120_000 }, async () => {
  const page = await at(DESKTOP, `#s=${SHORT}`, 'light');
  await waitForRuns(page, 1);
  const bg = () => page.evaluate(() => getComputedStyle(document.documentElement).backgroundColor);
  try {
    const light = await bg();
    await page.click('#theme'); // auto -> light
    assert.equal(await bg(), light);
    await page.click('#theme'); // light -> dark
    assert.notEqual(await bg(), light);
    assert.deepEqual((await axe(page)).violations, [], 'dark by the toggle');
    await page.click('#theme'); // back to auto
    assert.equal(await bg(), light);
  } finally {
    // The choice is kept in localStorage, which the tests' pages share.
    await page.evaluate(() => localStorage.removeItem('mbkf-theme'));
    await page.close();
  }
});

test('print: a handout with the scenario, the cards and the current view, without the controls', { timeout: 300_000 }, async () => {
  const page = await at(DESKTOP, '#view=accuracy');
  await waitForRuns(page, 1);
  await page.waitForSelector('#view-accuracy[data-drawn="1"]');
  await page.emulateMedia({ media: 'print' });
  assert.equal(await page.isVisible('#summary .method-card'), true);
  assert.equal(await page.isVisible('#view-accuracy .plot-card'), true);
  assert.match(await page.textContent('#scenario-text'), /180 s/);
  assert.equal(await page.isVisible('#scenario-text'), true);
  for (const sel of ['#controls-form', '#run', '#tabs', '#exports', '#share']) assert.equal(await page.isVisible(sel), false, sel);
  await screenshot(page, 'print-accuracy');
  await page.close();
});

test('SVG export: a line chart and a bar chart download as SVG that parses and holds their series', { timeout: 300_000 }, async () => {
  const page = await at(DESKTOP, `#view=histories&s=${SHORT}`);
  await waitForRuns(page, 1);
  for (const [view, kind] of [
    ['histories', 'polyline'],
    ['accuracy', 'rect'],
  ]) {
    await showView(page, view);
    await page.waitForFunction((v) => document.querySelector(`#view-${v} .plot-body`)?.chart, view);
    const labels = await page.evaluate(
      (v) =>
        document
          .querySelector(`#view-${v} .plot-body`)
          .chart.u.series.slice(1)
          .filter((s) => s.show !== false)
          .map((s) => s.label),
      view,
    );
    const [download] = await Promise.all([page.waitForEvent('download'), page.click(`#view-${view} .plot-card .svg-button`)]);
    assert.match(download.suggestedFilename(), /\.svg$/);
    const text = readFileSync(await download.path(), 'utf8');
    const parsed = await page.evaluate((t) => {
      const doc = new DOMParser().parseFromString(t, 'image/svg+xml');
      return {
        error: doc.querySelector('parsererror')?.textContent ?? null,
        root: doc.documentElement.localName,
        series: [...doc.querySelectorAll('[data-series]')].map((g) => ({ label: g.getAttribute('data-series'), marks: g.children.length })),
      };
    }, text);
    assert.equal(parsed.error, null);
    assert.equal(parsed.root, 'svg');
    assert.deepEqual(
      parsed.series.map((s) => s.label),
      labels,
      view,
    );
    for (const s of parsed.series) assert.ok(s.marks > 0, `${view}: ${s.label} drew`);
    assert.ok(text.includes(`<${kind} `), `${view}: ${kind}s`);
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the disc of disc-crank-four-bar is a disc in the editor; AerrorEKF_SH’s forgotten force has its note', { timeout: 300_000 }, async () => {
  const page = await at(DESKTOP, `#view=histories&s=${b64({ mechanism: 'disc-crank-four-bar', duration: 8, warmup: 2 })}`);
  await waitForRuns(page, 1);
  await page.click('#edit-mechanism');
  await page.waitForSelector('#editor-dialog[open]');
  assert.equal(await page.locator('#ed-svg circle.ed-body[data-name="disc"]').count(), 1);
  assert.equal(await page.locator('#ed-svg text.ed-body-label').textContent(), 'disc');
  await screenshot(page, 'editor-disc', '#ed-svg');
  await page.keyboard.press('Escape');
  await page.close();

  // The paper's default: psi stays near 0 on the four-bar with the encoder.
  const paper = await at(DESKTOP, '#view=histories');
  await waitForRuns(paper, 1);
  await paper.waitForSelector('#view-histories[data-drawn="1"]');
  const notes = await paper.$$eval('#view-histories .psi-note', (ns) => ns.map((n) => n.dataset.method));
  assert.deepEqual(notes, ['AerrorEKF_SH']);
  await paper.close();
});
