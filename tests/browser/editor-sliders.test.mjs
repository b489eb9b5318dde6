// Sliders in the linkage editor (docs/PLAYGROUND.md, "The linkage
// editor"): the slider-crank drawn from an empty drawing by keyboard runs
// the preset's numbers; each slider preset loaded into the editor and used
// comes back unchanged with the preset's numbers; the core's slider
// problems show at the slider (a zero direction, drawn by the mouse tool;
// a point on two guides; a DOF on a moving guide; a count that does not
// match; a start that does not assemble); axe-core finds no violation with
// a slider open in the editor.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { axe, playground, b64, waitForRuns, screenshot } from './helpers.mjs';

const env = playground({ api: true });

/** A short run (the default's methods and sensors). */
const SHORT = { duration: 20, warmup: 5 };
const SLIDER_PRESETS = ['slider-crank', 'offset-slider-crank', 'inverted-slider-crank'];

const lastRun = (page) => page.evaluate(() => ({ scenario: window.__mbkf.lastScenario, rmse: window.__mbkf.lastSummary.map((m) => [m.method, m.rmse]) }));
const element = (page, kind, name) => page.locator(`#ed-svg [data-kind="${kind}"][data-name="${name}"]`);
const preset = (name) => env.api.presets().mechanisms.find((m) => m.name === name);

/** Waits for the editor's check of the drawing (checkLinkage, validateScenario) and its observability note to settle. */
async function checked(page) {
  await page.waitForTimeout(50);
  await page.waitForSelector('#editor-dialog[data-check="done"]', { state: 'attached' });
  // And the observability note under the drawing, which the check starts.
  await page.waitForFunction(() => !['waiting', 'checking'].includes(document.querySelector('#ed-observability')?.dataset.state));
}

async function openEditor(page) {
  await page.click('#edit-mechanism');
  await page.waitForSelector('#editor-dialog[open]');
  await checked(page);
}

/** Types into a side-form field and commits it (change on leaving the field). */
async function setField(page, id, text) {
  await page.fill(id, text);
  await page.press(id, 'Enter');
  await page.locator(id).blur();
  await checked(page);
}

/** Focuses a drawn element and presses `key` on it (Enter selects; D, G, Delete). */
async function press(page, kind, name, key) {
  await element(page, kind, name).focus();
  await page.keyboard.press(key);
  await checked(page);
}

/** Clicks the drawing at world coordinates (m), as the drawing maps them (as editor.test.mjs does). */
async function clickAt(page, x, y) {
  const [px, py] = await page.evaluate(
    ([wx, wy]) => {
      const el = document.querySelector('#ed-svg');
      const r = el.getBoundingClientRect();
      const { scale, ox, oy } = el.dataset;
      const k = r.width / 640;
      return [r.left + (Number(ox) + wx * Number(scale)) * k, r.top + (Number(oy) - wy * Number(scale)) * k];
    },
    [x, y],
  );
  await page.mouse.click(px, py);
}

/** The page opened on a preset's description as the form's own mechanism, with the preset's tuned plant noise. */
async function openOn(name, extra = {}) {
  const defaults = env.api.defaultScenario();
  const m = preset(name);
  const scenario = { ...SHORT, mechanism: m.description, filter: { ...defaults.filter, plantNoise: m.plantNoise }, ...extra };
  const page = await env.open(`#s=${b64(scenario)}`);
  await waitForRuns(page, 1);
  return page;
}

/** A mechanism (a preset's name or a description) run under Node with the scenario's sensors and filter: [method, rmse] per method. */
function presetRun(mechanism, scenario) {
  const defaults = env.api.defaultScenario();
  const json = { ...defaults, ...SHORT, mechanism, sensors: scenario.sensors, filter: scenario.filter };
  return env.api.runScenario(json, undefined, { maxPoints: 2 }).methods.map((m) => [m.method, m.rmse]);
}

/** The same methods with every RMSE within `rel` of the other's. */
function assertClose(got, want, rel) {
  assert.deepEqual(
    got.map(([m]) => m),
    want.map(([m]) => m),
  );
  for (const [k, [method, rmse]] of got.entries())
    for (const level of ['position', 'velocity', 'acceleration', 'force'])
      for (const [j, v] of (rmse[level] ?? []).entries()) {
        const w = want[k][1][level][j];
        assert.ok(Math.abs(v - w) <= rel * Math.abs(w), `${method} ${level}[${j}]: ${v} vs ${w}`);
      }
}

test('the slider-crank drawn from an empty drawing by keyboard (points, bars, a guide, its DOF) runs the preset’s numbers', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${b64(SHORT)}`);
  await waitForRuns(page, 1);
  await openEditor(page);
  await page.selectOption('#ed-start', '-empty');
  await checked(page);
  // Three points by the side form, named and the pivot grounded by keys.
  for (const [x, y] of [
    ['0', '0'],
    ['0.25', '0.433'],
    ['2.203', '0'],
  ]) {
    await page.fill('#ed-new-x', x);
    await page.fill('#ed-new-y', y);
    await page.press('#ed-add-point', 'Enter');
    await checked(page);
  }
  for (const [auto, name] of [
    ['P1', 'O'],
    ['P2', 'A'],
    ['P3', 'B'],
  ]) {
    await press(page, 'point', auto, 'Enter');
    await setField(page, '#ed-point-name', name);
    await press(page, 'point', name, 'Enter');
  }
  await press(page, 'point', 'O', 'g');
  // The crank and the rod: Enter on two points, then Join.
  for (const [from, to, name, mass, length] of [
    ['O', 'A', 'crank', '2', '0.5'],
    ['A', 'B', 'rod', '4', '2'],
  ]) {
    await press(page, 'point', from, 'Enter');
    await press(page, 'point', to, 'Enter');
    await page.press('#ed-join', 'Enter');
    await checked(page);
    await setField(page, '#ed-bar-name', name);
    await setField(page, '#ed-bar-mass', mass);
    await setField(page, '#ed-bar-length', length);
  }
  await press(page, 'bar', 'rod', 'Enter');
  assert.equal(await page.textContent('[data-testid="mobility"]'), 'mobility 2 (2 × 2 moving points − 2 bars)');
  // B on the horizontal guide through the pivot, a 3 kg piston.
  await press(page, 'point', 'B', 'Enter');
  assert.equal(await page.textContent('#ed-new-slider summary'), 'Make B slide…');
  await page.focus('#ed-new-slider summary');
  await page.keyboard.press('Enter');
  await page.fill('#ed-new-slider-through', '0, 0');
  await page.fill('#ed-new-slider-angle', '0');
  await page.fill('#ed-new-slider-mass', '3');
  await screenshot(page, 'editor-new-slider-form', '#editor-dialog');
  await page.press('#ed-add-slider', 'Enter');
  await checked(page);
  await setField(page, '#ed-slider-name', 'piston');
  assert.equal(await page.textContent('[data-testid="mobility"]'), 'mobility 1 (2 × 2 moving points − 2 bars − 1 slider)');
  assert.match(
    await element(page, 'slider', 'piston').getAttribute('aria-label'),
    /^slider piston: point B on the fixed guide through \(0, 0\) m along \(1, 0\), 3 kg$/,
  );
  // The crank's angle is the DOF, at pi/3.
  await press(page, 'slider', 'piston', 'Enter');
  await press(page, 'bar', 'crank', 'd');
  await press(page, 'bar', 'crank', 'Enter');
  await setField(page, '#ed-dof-angle', 'pi/3');
  assert.match(await page.textContent('#ed-status'), /^mobility 1 \(.*\) · 1 DOF chosen · assembles/);
  await page.click('#ed-fit');
  await screenshot(page, 'editor-slider-crank', '#editor-dialog');
  await page.press('#ed-use', 'Enter');
  await waitForRuns(page, 2);
  const got = await lastRun(page);
  const want = preset('slider-crank').description;
  const { mechanism } = got.scenario;
  assert.deepEqual(mechanism.bars, want.bars);
  assert.deepEqual(mechanism.sliders, want.sliders);
  assert.deepEqual(mechanism.dofs, [{ bar: 'crank', angle: Math.PI / 3 }]);
  // The drawn points are the preset's to the millimetre; the assembly closes them to the same
  // start but for the last bits.
  assertClose(got.rmse, presetRun('slider-crank', got.scenario), 1e-12);
  assert.deepEqual(page.errors, []);
  await page.close();
});

for (const name of SLIDER_PRESETS) {
  test(`${name}: chosen, then opened in the editor and used, it comes back unchanged and runs the preset’s numbers`, { timeout: 300_000 }, async () => {
    const page = await env.open(`#s=${b64({ ...SHORT, mechanism: name })}`);
    await waitForRuns(page, 1);
    const chosen = await lastRun(page);
    await openEditor(page);
    const slider = preset(name).description.sliders[0];
    assert.equal(await element(page, 'slider', slider.name).count(), 1);
    assert.equal(await page.locator('#ed-svg .ed-slider .guide').count(), slider.bar == null ? 1 : 0, 'a fixed guide is drawn, a bar is its own');
    assert.match(await page.textContent('#ed-status'), /^mobility 1 \(.* − 1 slider\) · 1 DOF chosen · assembles/);
    await page.click('#ed-use');
    await waitForRuns(page, 2);
    const got = await lastRun(page);
    assert.deepEqual(got.scenario.mechanism, preset(name).description);
    assert.equal(got.scenario.filter.plantNoise, preset(name).plantNoise, 'the preset’s tuned plant noise goes with it');
    // The numbers of the description sent back, exactly, and of the preset
    // as chosen: the core's two ways differ in the last bits on the offset
    // slider-crank.
    assert.deepEqual(got.rmse, presetRun(preset(name).description, got.scenario));
    assertClose(got.rmse, chosen.rmse, 1e-12);
    assert.deepEqual(page.errors, []);
    await page.close();
  });
}

test('the core’s slider problems show at the slider: a zero direction (the mouse tool), a point on two guides, a DOF on a moving guide, the count, a start that does not assemble', {
  timeout: 300_000,
}, async () => {
  const page = await openOn('slider-crank');
  await openEditor(page);
  // The piston's guide drawn again with the mouse: B, then the same place twice.
  await press(page, 'slider', 'piston', 'Delete');
  assert.equal(await page.textContent('[data-testid="mobility"]'), 'mobility 2 (2 × 2 moving points − 2 bars)');
  await page.click('#ed-tool-slider');
  const B = preset('slider-crank').description.points.find((p) => p.name === 'B');
  await clickAt(page, B.x, B.y);
  await clickAt(page, 1, 0);
  assert.equal(await page.locator('#ed-svg .ed-pending').count(), 1, 'the first place is marked');
  await clickAt(page, 1, 0);
  await checked(page);
  const guide = element(page, 'slider', 'slider1');
  assert.match(await guide.getAttribute('class'), /invalid/);
  assert.match(await guide.locator('.ed-problem').textContent(), /direction must not be zero/);
  assert.match(await guide.getAttribute('aria-label'), /through \(1, 0\) m of zero direction, 1 kg; problem: the guide's direction must not be zero/);
  assert.match(await page.textContent('#ed-problems'), /slider slider1: the guide's direction must not be zero/);
  assert.equal(await page.isDisabled('#ed-use'), true);
  await screenshot(page, 'editor-slider-zero-direction', '#editor-dialog');
  // Its direction by the side form: a second click to the right, as the angle.
  await page.click('#ed-tool-select');
  assert.equal(await page.textContent('#ed-side h3'), 'Slider slider1 (B on a fixed guide)', 'the new slider is selected');
  await setField(page, '#ed-slider-angle', '0');
  assert.equal(await page.inputValue('#ed-slider-direction'), '1, 0');
  assert.match(await page.textContent('#ed-status'), /1 DOF chosen · assembles/);

  // The guide far above the crank: no start, and the rod is the element to look at.
  await setField(page, '#ed-slider-through', '1, 5');
  assert.equal(await page.textContent('[data-testid="assembly"]'), 'does not assemble');
  assert.match(await element(page, 'bar', 'rod').locator('.ed-problem').textContent(), /farthest from closure/);
  await setField(page, '#ed-slider-through', '1, 0');
  assert.equal(await page.textContent('[data-testid="assembly"]'), 'assembles');

  // B on the crank's line as well (a click at the crank's middle): a point on two guides, at the second slider.
  await page.click('#ed-tool-slider');
  await clickAt(page, B.x, B.y);
  await clickAt(page, 0.125, 0.2165);
  await checked(page);
  assert.match(await element(page, 'slider', 'slider2').locator('.ed-problem').textContent(), /already slides on sliders\[0\]/);
  await page.click('#ed-tool-select');
  await press(page, 'slider', 'slider2', 'Delete');

  // Its displacement as a second DOF: the count no longer matches.
  await press(page, 'slider', 'slider1', 'd');
  assert.match(await page.textContent('[data-testid="mobility-advice"]'), /2 DOFs chosen but the mobility is 1/);
  assert.match(await page.textContent('#ed-problems'), /over-constrained/);
  await press(page, 'bar', 'crank', 'd');
  assert.match(await page.textContent('#ed-status'), /1 DOF chosen · assembles/, 'the piston alone drives it');
  assert.deepEqual(page.errors, []);
  await page.close();

  // On the inverted slider-crank the block's guide turns: its slide is no DOF.
  const inv = await openOn('inverted-slider-crank');
  await openEditor(inv);
  await press(inv, 'slider', 'block', 'Enter');
  assert.equal(await inv.locator('#ed-slider-dof').count(), 0, 'the form offers no DOF on a moving guide');
  await press(inv, 'bar', 'crank', 'd');
  await press(inv, 'slider', 'block', 'd');
  assert.match(await element(inv, 'slider', 'block').locator('.ed-problem').textContent(), /on a moving guide/);
  assert.equal(await inv.isDisabled('#ed-use'), true);
  await screenshot(inv, 'editor-slider-moving-guide-dof', '#editor-dialog');
  assert.deepEqual(inv.errors, []);
  await inv.close();
});

test('axe-core finds no violation with a slider open in the editor, its form, and a point’s new-slider form; an encoder and a linear encoder go on a slider', {
  timeout: 300_000,
}, async () => {
  const page = await openOn('offset-slider-crank');
  await openEditor(page);
  await press(page, 'slider', 'piston', 'Enter');
  assert.equal(await page.textContent('#ed-side h3'), 'Slider piston (B on a fixed guide)');
  assert.equal(await page.isChecked('#ed-slider-dof'), true);
  assert.equal(await page.inputValue('#ed-slider-through'), '0, 0.2');
  await screenshot(page, 'editor-offset-slider-crank', '#editor-dialog');
  let r = await axe(page);
  assert.deepEqual(r.violations, [], 'a slider selected');
  await press(page, 'slider', 'piston', 'Enter');
  await press(page, 'point', 'A', 'Enter');
  assert.equal(await page.locator('#ed-add-slider').count(), 1);
  r = await axe(page);
  assert.deepEqual(r.violations, [], 'a point with its new-slider form');
  // An encoder placed on the piston's guide reads its DOF, the displacement.
  await page.click('#ed-tool-sensor');
  await page.selectOption('#ed-sensor-kind', 'encoder');
  await clickAt(page, 1, 0.2);
  await checked(page);
  assert.match(await page.textContent('#ed-sensors li[data-sensor="1"]'), /encoder on DOF 0/);
  // A linear encoder on it names the slider; a bar takes none.
  await page.selectOption('#ed-sensor-kind', 'linearEncoder');
  await clickAt(page, 1, 0.2);
  await checked(page);
  assert.match(await page.textContent('#ed-sensors li[data-sensor="2"]'), /linearEncoder on slider piston/);
  assert.equal(await page.locator('#ed-svg .ed-sensor[data-sensor="2"]').count(), 1, 'its badge at the block');
  assert.deepEqual(await page.evaluate(() => document.querySelector('#ed-sensors li[data-sensor="2"] .field-error')?.textContent ?? null), null);
  r = await axe(page);
  assert.deepEqual(r.violations, [], 'with sensors on the slider');
  assert.deepEqual(page.errors, []);
  await page.close();
});
