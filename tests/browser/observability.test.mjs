// The observability note before a run (docs/PLAYGROUND.md, "Observability
// before a run") in headless Chromium: at the sensor field, in the linkage
// editor and beside the Observers view's table, each against the core's
// own answer for the same scenario (the wasm API under Node), so that the
// page says what `observability(scenario)` says, family by family.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { axe, b64, openPage, playground, screenshot, waitReady } from './helpers.mjs';

const env = playground({ api: true });

/** Every method of the table: both families shown. */
const allMethods = () => env.api.presets().methodDetails.map((m) => m.name);

/** The page's scenario of a `#s=` patch: the defaults with the patch's fields. */
const scenarioOf = (patch) => ({ ...env.api.defaultScenario(), ...patch });

/**
 * What the core says of `scenario`, as the page should show it: the
 * families of its methods, each with its reasons, and whether every DOF of
 * them is observed.
 */
function expected(scenario) {
  const obs = env.api.observability(scenario);
  const families = obs.families.filter((f) => f.methods.length > 0);
  const reasons = families.map((f) => f.dofs.map((d) => d.reason).filter(Boolean));
  return { obs, families, reasons, observed: reasons.every((r) => r.length === 0) };
}

/**
 * Waits for the note `sel` to show a check later than `after` (data-seq)
 * with no later one under way for a while (an edit's intermediate states
 * pass); returns what it shows.
 */
async function note(page, sel, after = -1) {
  const settled = ([s, n]) => {
    const el = document.querySelector(s);
    return el && Number(el.dataset.seq) > n && ['done', 'failed', 'blocked'].includes(el.dataset.state) ? Number(el.dataset.seq) : null;
  };
  let seq = (await page.waitForFunction(settled, [sel, after], { timeout: 60_000, polling: 50 })).jsonValue();
  for (;;) {
    const at = await seq;
    await page.waitForTimeout(600);
    const now = await page.evaluate(settled, [sel, after]);
    if (now === at) break;
    seq = (await page.waitForFunction(settled, [sel, at - 1], { timeout: 60_000, polling: 50 })).jsonValue();
  }
  return page.$eval(sel, (el) => ({
    state: el.dataset.state,
    observed: el.dataset.observed,
    seq: Number(el.dataset.seq),
    text: el.textContent,
    reasons: [...el.querySelectorAll('.observability-reasons li')].map((li) => li.textContent),
    families: [...el.querySelectorAll('.observability-family')].map((s) => s.textContent),
    problems: [...el.querySelectorAll('.observability-problems li')].map((li) => li.textContent),
    role: el.getAttribute('role'),
    live: el.getAttribute('aria-live'),
  }));
}

/** The note shows what the core says: every family's reasons, the family named when one is short. */
function assertShows(shown, want, what) {
  assert.equal(shown.state, 'done', `${what}: ${shown.text}`);
  assert.equal(shown.observed, want.observed ? 'all' : 'partly', `${what}: ${shown.text}`);
  assert.deepEqual(shown.reasons, want.reasons.flat(), what);
  if (want.observed) assert.match(shown.text, /Every DOF observed\./, what);
  else {
    const label = { forceStates: 'with force states', forceFree: 'force-free' };
    for (const f of want.families) {
      const head = shown.families.find((t) => t.includes(label[f.family]));
      assert.ok(head, `${what}: ${f.family} named in ${shown.families}`);
      assert.ok(head.includes(`rank ${f.rank} of ${f.states}`), `${what}: ${f.family}'s rank in ${head}`);
    }
  }
}

/** Clicks the drawing at world coordinates (m), as the drawing maps them (as tests/browser/editor.test.mjs does). */
async function clickAt(page, x, y) {
  const { left, top, sx, sy } = await page.evaluate(
    ([wx, wy]) => {
      const el = document.querySelector('#ed-svg');
      const r = el.getBoundingClientRect();
      const { scale, ox, oy } = el.dataset;
      const k = r.width / 640;
      return { left: r.left, top: r.top, sx: (Number(ox) + wx * Number(scale)) * k, sy: (Number(oy) - wy * Number(scale)) * k };
    },
    [x, y],
  );
  await page.mouse.click(left + sx, top + sy);
}

/** Types into a side-form field of the editor and leaves it (the editor checks the drawing then). */
async function setField(page, id, text) {
  await page.fill(id, text);
  await page.press(id, 'Enter');
  await page.locator(id).blur();
}

test('the paper’s four-bar with the encoder: every DOF observed at the sensor field, which follows a change of the sensors (a named set, a custom list)', {
  timeout: 300_000,
}, async () => {
  const page = await env.open('');
  const first = await note(page, '#sensor-observability');
  const want = expected(env.api.defaultScenario());
  assert.equal(want.observed, true, 'the core observes the paper’s default');
  assertShows(first, want, 'the default');
  assert.equal(first.role, 'status');
  assert.equal(first.live, 'polite');
  // The glossary's entry, from the note.
  await page.click('#sensor-observability [data-glossary="observability"]');
  await page.waitForSelector('#glossary-dialog[open] #term-observability.current');
  await page.keyboard.press('Escape');

  // With a force-free method too, the set as a custom list (its encoder), made an angular accelerometer: the note follows, and the crank is now short with force states.
  await page.click('#f-method-errorEKF_CF');
  const methods = allMethods().filter((m) => [...env.api.defaultScenario().methods, 'errorEKF_CF'].includes(m));
  await note(page, '#sensor-observability', first.seq);
  await page.selectOption('#f-sensors', 'custom');
  await page.waitForSelector('#f-sensor-0-kind');
  const listed = await note(page, '#sensor-observability', first.seq);
  await page.selectOption('#f-sensor-0-kind', 'angularAccelerometer');
  const std = env.api
    .presets()
    .sensorKinds.find((k) => k.kind === 'angularAccelerometer')
    .fields.find((f) => f.name === 'std').default;
  const changed = await note(page, '#sensor-observability', listed.seq);
  assertShows(
    changed,
    expected(scenarioOf({ sensors: [{ kind: 'angularAccelerometer', bar: 'crank', std }], methods })),
    'an angular accelerometer from the custom list',
  );
  assert.equal(changed.observed, 'partly');

  // The named set of accelerometers (Figure 13's): both families, as the core says.
  await page.selectOption('#f-sensors', 'accelerometers');
  const accelerometers = await note(page, '#sensor-observability', changed.seq);
  assertShows(accelerometers, expected(scenarioOf({ sensors: 'accelerometers', methods })), 'accelerometers');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('an angular accelerometer alone on the four-bar: with force states the crank’s position is not observed, force-free only weakly; each family named', {
  timeout: 300_000,
}, async () => {
  const patch = { sensors: [{ kind: 'angularAccelerometer', bar: 'crank' }], methods: ['errorEKF', 'errorEKF_CF', 'DEKF'] };
  const want = expected(scenarioOf(patch));
  // The error state's acceleration is what the sensor reads: nothing of the angle (docs/ALGORITHMS.md, "Observability").
  const withForce = want.obs.families.find((f) => f.family === 'forceStates');
  assert.equal(withForce.dofs[0].position.verdict, 'notObserved');
  assert.deepEqual(
    want.families.map((f) => f.methods),
    [['errorEKF'], ['errorEKF_CF', 'DEKF']],
  );
  const page = await env.open(`#s=${b64(patch)}`);
  const shown = await note(page, '#sensor-observability');
  assertShows(shown, want, 'angular accelerometer');
  assert.match(shown.text, /crank: position not observed/);
  // The families' verdicts differ: each has its own line, its methods named.
  assert.equal(shown.families.length, 2, shown.text);
  assert.match(shown.families[0], /^with force states \(errorEKF\)/);
  assert.match(shown.families[1], /^force-free \(errorEKF_CF, DEKF\)/);
  assert.match(shown.text, /force-free \(errorEKF_CF, DEKF\) · rank 2 of 2: crank: position weakly observed/);
  await screenshot(page, 'observability-sensor-field', '#sensor-observability');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('one gyroscope on one crank of the five-bar: the sensor field and the editor, before Use, say what the core says', { timeout: 300_000 }, async () => {
  const patch = { mechanism: 'five-bar', sensors: [{ kind: 'gyroscope', bar: 'left-crank' }], methods: allMethods() };
  const want = expected(scenarioOf(patch));
  const page = await env.open(`#s=${b64(patch)}`);
  const field = await note(page, '#sensor-observability');
  assertShows(field, want, 'the five-bar’s one gyroscope at the sensor field');

  const runs = await page.evaluate(() => window.__mbkf.runs.length);
  await page.click('#edit-mechanism');
  await page.waitForSelector('#editor-dialog[open]');
  const drawn = await note(page, '#ed-observability');
  // The drawing is a custom linkage: its plant noise is not the preset's
  // tuned one, so the variance left differs; the verdicts and reasons do not.
  const words = (t) => t.replace(/\(\d+ % of its [^)]*\)/g, '(…)');
  assert.equal(words(drawn.text), words(field.text));
  assert.match(drawn.text, /right-crank: position not observed/);
  // Shown before Use: nothing ran for it.
  assert.equal(await page.evaluate(() => window.__mbkf.runs.length), runs);
  await screenshot(page, 'observability-editor', '#editor-dialog');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a drawing that does not assemble: the editor’s note gives the core’s message, not a throw; put back, the verdict returns', {
  timeout: 300_000,
}, async () => {
  const page = await env.open('');
  await page.click('#edit-mechanism');
  await page.waitForSelector('#editor-dialog[open]');
  const good = await note(page, '#ed-observability');
  assert.equal(good.observed, 'all', good.text);
  // The coupler too short to close the loop (as tests/browser/editor.test.mjs makes it).
  await clickAt(page, 5, 3.5);
  await setField(page, '#ed-bar-length', '1');
  const bad = await note(page, '#ed-observability', good.seq);
  assert.equal(bad.state, 'failed', bad.text);
  assert.match(bad.problems[0], /^mechanism: the linkage cannot be assembled/, bad.problems.join('; '));
  assert.match(await page.textContent('[data-testid="assembly"]'), /does not assemble/);
  await setField(page, '#ed-bar-length', '8');
  const back = await note(page, '#ed-observability', bad.seq);
  assert.equal(back.observed, 'all', back.text);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the Observers view: each studied sensor set’s verdict beside the table, as the core says', { timeout: 600_000 }, async () => {
  const sets = ['encoder', 'accelerometers'];
  const methods = ['errorEKF', 'DEKF'];
  const page = await env.open(`#view=observers&obs-sets=${sets.join(',')}&obs-methods=${methods.join(',')}&obs-duration=5`);
  await page.waitForSelector('#view-observers:not([hidden]) #obs-run');
  await page.click('#obs-run');
  await page.waitForSelector('#view-observers[data-study="done"]', { state: 'attached', timeout: 300_000 });
  const labels = env.api.presets().sensorSets;
  for (const [i, set] of sets.entries()) {
    const sel = `[data-testid="observability-list"] .observability:nth-child(${i + 1})`;
    const shown = await note(page, sel);
    const d = env.api.defaultScenario();
    const scenario = { ...d, sensors: set, methods, duration: 5, warmup: Math.min(d.warmup ?? 0, 1) };
    assertShows(shown, expected(scenario), `Observers, ${set}`);
    assert.match(shown.text, new RegExp(`^${labels.find((s) => s.name === set).label} · observability`));
  }
  // Next to the table, above it.
  const order = await page.evaluate(() => {
    const list = document.querySelector('[data-testid="observability-list"]');
    const table = document.querySelector('[data-testid="obs-table"]');
    return Boolean(list.compareDocumentPosition(table) & Node.DOCUMENT_POSITION_FOLLOWING);
  });
  assert.ok(order, 'the verdicts come before the table');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('on a phone (390 px) the note fits the scenario drawer, and axe-core finds no violation in it', { timeout: 300_000 }, async () => {
  const patch = { mechanism: 'five-bar', sensors: [{ kind: 'encoder', dof: 0 }] };
  const page = await openPage(env.browser.context);
  await page.setViewportSize({ width: 390, height: 844 });
  await page.goto(`${env.url}#s=${b64(patch)}`);
  await waitReady(page);
  await page.click('#open-scenario');
  const shown = await note(page, '#sensor-observability');
  assertShows(shown, expected(scenarioOf(patch)), 'phone');
  const box = await page.locator('#sensor-observability').boundingBox();
  assert.ok(box && box.x >= 0 && box.x + box.width <= 390, `the note at ${JSON.stringify(box)}`);
  assert.equal(await page.evaluate(() => document.documentElement.scrollWidth <= 390), true, 'no sideways scrolling');
  await page.locator('#sensor-observability').scrollIntoViewIfNeeded();
  await screenshot(page, 'observability-phone');
  const { violations } = await axe(page);
  assert.deepEqual(violations, []);
  assert.deepEqual(page.errors, []);
  await page.close();
});
