// The linkage editor in headless Chromium, used as a person would
// (docs/PLAYGROUND.md, "The linkage editor"): a four-bar drawn from an
// empty drawing by clicks and the side form runs the numbers of the same
// mechanism written as JSON; a wrong drawing says why at the drawing, runs
// nothing and is kept; the keyboard alone moves a point, grounds it and
// uses the result; axe-core finds no violation with the editor open.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { axe, playground, b64, openPage, waitForRuns, screenshot } from './helpers.mjs';

const env = playground({ api: true });

/** A short run (the default's methods and sensors). */
const SHORT = { duration: 20, warmup: 5 };

/** The paper's four-bar as JSON, as the editor names a new drawing. */
const FOUR_BAR = {
  name: 'drawn',
  gravity: [0, -9.81],
  points: [
    { name: 'A', x: 0, y: 0, fixed: true },
    { name: 'B', x: 10, y: 0, fixed: true },
    { name: 'P1', x: 0, y: 2, fixed: false },
    { name: 'P2', x: 10, y: 5, fixed: false },
  ],
  bars: [
    { name: 'crank', from: 'A', to: 'P1', mass: 2, length: 2 },
    { name: 'coupler', from: 'P1', to: 'P2', mass: 8, length: 8 },
    { name: 'rocker', from: 'B', to: 'P2', mass: 5, length: 5 },
  ],
  dofs: [{ bar: 'crank', angle: Math.PI / 3 }],
};

const lastRun = (page) => page.evaluate(() => ({ scenario: window.__mbkf.lastScenario, rmse: window.__mbkf.lastSummary.map((m) => [m.method, m.rmse]) }));
const runCount = (page) => page.evaluate(() => window.__mbkf.runs.length);

async function openEditor(page) {
  await page.click('#edit-mechanism');
  await page.waitForSelector('#editor-dialog[open]');
  await checked(page);
}

/** Waits for the editor's check of the drawing (checkLinkage, validateScenario) and its observability note to settle. */
async function checked(page) {
  await page.waitForTimeout(50);
  await page.waitForSelector('#editor-dialog[data-check="done"]', { state: 'attached' });
  // And the observability note under the drawing, which the check starts.
  await page.waitForFunction(() => !['waiting', 'checking'].includes(document.querySelector('#ed-observability')?.dataset.state));
}

/** Clicks the drawing at world coordinates (m), as the drawing maps them (its data-scale, -ox, -oy). */
async function clickAt(page, x, y, modifiers = []) {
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
  await page.mouse.move(left + sx, top + sy);
  for (const m of modifiers) await page.keyboard.down(m);
  await page.mouse.down();
  await page.mouse.up();
  for (const m of modifiers) await page.keyboard.up(m);
}

/** Where the four-bar's points are drawn (m): by the editor's names, then by the names given. */
const AUTO = { P1: [0, 0], P2: [10, 0], P3: [0, 2], P4: [10, 5] };
const AT = { A: [0, 0], B: [10, 0], P1: [0, 2], P2: [10, 5] };

/** Drags with the mouse from one world point to another (m), in steps. */
async function dragFrom(page, [x0, y0], [x1, y1]) {
  const px = (x, y) =>
    page.evaluate(
      ([wx, wy]) => {
        const el = document.querySelector('#ed-svg');
        const r = el.getBoundingClientRect();
        const { scale, ox, oy } = el.dataset;
        const k = r.width / 640;
        return [r.left + (Number(ox) + wx * Number(scale)) * k, r.top + (Number(oy) - wy * Number(scale)) * k];
      },
      [x, y],
    );
  const a = await px(x0, y0);
  const b = await px(x1, y1);
  await page.mouse.move(...a);
  await page.mouse.down();
  await page.mouse.move(...b, { steps: 8 });
  await page.mouse.up();
}

const element = (page, kind, name) => page.locator(`#ed-svg [data-kind="${kind}"][data-name="${name}"]`);

/** Types into a side-form field and commits it (change on leaving the field). */
async function setField(page, id, text) {
  await page.fill(id, text);
  await page.press(id, 'Enter');
  await page.locator(id).blur();
  await checked(page);
}

test('a four-bar drawn from an empty drawing (clicks and the side form) runs the numbers of the same mechanism as JSON', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${b64(SHORT)}`);
  await waitForRuns(page, 1);
  await openEditor(page);
  await page.selectOption('#ed-start', '-empty');
  await checked(page);
  assert.equal(await page.locator('#ed-svg [data-kind]').count(), 0);

  // Four points, clicked on the drawing.
  await page.click('#ed-tool-point');
  for (const [x, y] of [
    [0, 0],
    [10, 0],
    [0, 2],
    [10, 5],
  ])
    await clickAt(page, x, y);
  await checked(page);
  await page.click('#ed-tool-select');
  // Names and ground in the side form.
  for (const [auto, name, fixed] of [
    ['P1', 'A', true],
    ['P2', 'B', true],
    ['P3', 'P1', false],
    ['P4', 'P2', false],
  ]) {
    await clickAt(page, ...AUTO[auto]);
    await setField(page, '#ed-point-name', name);
    if (fixed) {
      await page.click('#ed-point-fixed');
      await checked(page);
    }
    assert.match(await element(page, 'point', name).getAttribute('aria-label'), fixed ? /fixed to the ground/ : /moving/);
  }
  // Bars: select two points (the second with Shift), Join, then name, mass and length.
  for (const [from, to, name, mass, length] of [
    ['A', 'P1', 'crank', '2', '2'],
    ['P1', 'P2', 'coupler', '8', '8'],
    ['B', 'P2', 'rocker', '5', '5'],
  ]) {
    await clickAt(page, ...AT[from]);
    await clickAt(page, ...AT[to], ['Shift']);
    await page.click('#ed-join');
    await checked(page);
    await setField(page, '#ed-bar-name', name);
    await setField(page, '#ed-bar-mass', mass);
    await setField(page, '#ed-bar-length', length);
  }
  assert.equal(await page.textContent('[data-testid="mobility"]'), 'mobility 1 (2 × 2 moving points − 3 bars)');
  assert.match(await page.textContent('#ed-status'), /0 DOFs chosen/);
  assert.equal(await page.isDisabled('#ed-use'), true, 'no DOF yet');
  // The crank is the DOF, at pi/3.
  await clickAt(page, 0, 1);
  await page.click('#ed-bar-dof');
  await checked(page);
  await setField(page, '#ed-dof-angle', 'pi/3');
  const status = await page.textContent('#ed-status');
  assert.match(status, /^mobility 1 \(2 × 2 moving points − 3 bars\) · 1 DOF chosen · assembles/);
  // The assembled position (crank at 60 degrees) is drawn dashed over the drawn one.
  assert.ok((await page.locator('#ed-svg .ed-assembled line').count()) === 3);
  // A gyroscope on the coupler, by clicking it with the sensor tool: the form's encoder set becomes a list with it.
  await page.click('#ed-tool-sensor');
  await page.selectOption('#ed-sensor-kind', 'gyroscope');
  await clickAt(page, 5, 3.5);
  await checked(page);
  assert.match(await page.textContent('#ed-sensors'), /Sensors \(2\)/);
  await screenshot(page, 'editor-four-bar', '#editor-dialog');
  assert.equal(await page.isDisabled('#ed-use'), false);
  await page.click('#ed-use');
  await waitForRuns(page, 2);
  await page.waitForSelector('#editor-dialog:not([open])', { state: 'attached' });

  const got = await lastRun(page);
  assert.deepEqual(got.scenario.mechanism, FOUR_BAR);
  const sensors = [
    { kind: 'encoder', dof: 0, std: got.scenario.sensors[0].std },
    { kind: 'gyroscope', bar: 'coupler', std: got.scenario.sensors[1].std },
  ];
  assert.deepEqual(got.scenario.sensors, sensors);
  assert.ok(sensors.every((x) => x.std > 0));
  // The same mechanism as JSON (with the four-bar's tuned plant noise, which the editor kept) under Node.
  const defaults = env.api.defaultScenario();
  const tuned = env.api.presets().mechanisms.find((m) => m.name === 'four-bar').plantNoise;
  assert.equal(got.scenario.filter.plantNoise, tuned);
  const json = { ...defaults, ...SHORT, mechanism: FOUR_BAR, sensors, filter: { ...defaults.filter, plantNoise: tuned } };
  const node = env.api.runScenario(json, undefined, { maxPoints: 2 });
  assert.deepEqual(
    got.rmse,
    node.methods.map((m) => [m.method, m.rmse]),
  );
  // And the preset's numbers: the drawing is the paper's four-bar.
  const preset = env.api.runScenario({ ...defaults, ...SHORT, sensors }, undefined, { maxPoints: 2 });
  assert.deepEqual(
    got.rmse,
    preset.methods.map((m) => [m.method, m.rmse]),
  );
  assert.match(await page.inputValue('#f-mechanism'), /custom/);

  // The scenario file holds it, and opened (Open…) in a fresh page it is the form's mechanism again.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-scenario')]);
  const file = readFileSync(await download.path(), 'utf8');
  assert.deepEqual(JSON.parse(file).mechanism, FOUR_BAR);
  const opened = await env.open(`#s=${b64(SHORT)}`);
  await waitForRuns(opened, 1);
  await opened.setInputFiles('#import-scenario', { name: 'drawn.json', mimeType: 'application/json', buffer: Buffer.from(file) });
  await opened.waitForFunction(() => document.querySelector('#f-mechanism')?.value === 'custom');
  await opened.click('#edit-mechanism');
  await opened.waitForSelector('#editor-dialog[data-check="done"]', { state: 'attached' });
  assert.equal(await opened.locator('#ed-svg [data-kind="bar"]').count(), 3);
  assert.match(await opened.textContent('#ed-status'), /1 DOF chosen · assembles/);
  assert.deepEqual(opened.errors, []);
  await opened.close();

  // The link holds the drawn mechanism: a new page opened with it runs the same numbers.
  await page.waitForFunction(() => /(^#|&)s=/.test(location.hash));
  const again = await openPage(env.browser.context, page.url());
  await waitForRuns(again, 1);
  assert.deepEqual((await lastRun(again)).scenario.mechanism, FOUR_BAR);
  assert.deepEqual((await lastRun(again)).rmse, got.rmse);
  assert.deepEqual(again.errors, []);
  await again.close();
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a disc crank drawn as a body (three points, its centre, inertia and DOF angle in the side form) runs the disc-crank preset’s numbers', {
  timeout: 300_000,
}, async () => {
  const page = await env.open(`#s=${b64(SHORT)}`);
  await waitForRuns(page, 1);
  await openEditor(page);
  // The four-bar's crank bar out, a third point of the disc in.
  await page.click('#ed-tool-select');
  await clickAt(page, 0, 1);
  await page.click('#ed-delete');
  await checked(page);
  await page.click('#ed-tool-point');
  await clickAt(page, 1, 1);
  await checked(page);
  await page.click('#ed-tool-select');
  await clickAt(page, ...AT.A);
  await clickAt(page, ...AT.P1, ['Shift']);
  await clickAt(page, 1, 1, ['Shift']);
  await page.click('#ed-join');
  await checked(page);
  await setField(page, '#ed-body-mass', '2');
  await setField(page, '#ed-body-centre', '0, 0');
  await setField(page, '#ed-body-inertia', '4');
  await page.click('#ed-body-dof');
  await checked(page);
  await setField(page, '#ed-dof-angle', 'pi/3');
  assert.match(await page.textContent('#ed-status'), /1 DOF chosen · assembles/);
  await page.click('#ed-use');
  await waitForRuns(page, 2);
  const got = await lastRun(page);
  const [disc] = got.scenario.mechanism.bodies;
  assert.deepEqual(disc.points.slice(0, 2), ['A', 'P1']);
  assert.equal(disc.points.length, 3);
  assert.deepEqual([disc.mass, disc.centre, disc.inertia], [2, [0, 0], 4]);
  assert.deepEqual(got.scenario.mechanism.dofs, [{ bar: disc.name, angle: Math.PI / 3 }]);
  // The preset with the same plant noise: the third point carries no mass,
  // so the numbers agree to round-off (more coordinates, other sums).
  const defaults = env.api.defaultScenario();
  const preset = env.api.runScenario(
    {
      ...defaults,
      ...SHORT,
      mechanism: 'disc-crank-four-bar',
      sensors: got.scenario.sensors,
      filter: { ...defaults.filter, plantNoise: got.scenario.filter.plantNoise },
    },
    undefined,
    { maxPoints: 2 },
  );
  const want = preset.methods.map((m) => [m.method, m.rmse]);
  assert.equal(got.rmse.length, want.length);
  for (const [k, [method, rmse]] of got.rmse.entries()) {
    assert.equal(method, want[k][0]);
    for (const level of ['position', 'velocity', 'acceleration']) {
      for (const [j, v] of rmse[level].entries()) {
        const w = want[k][1][level][j];
        assert.ok(Math.abs(v - w) <= 1e-6 * Math.abs(w), `${method} ${level}: ${v} vs ${w}`);
      }
    }
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a wrong drawing says why at the drawing, runs nothing, and is kept; a sensor placed by clicking, then left on a deleted bar, is flagged', {
  timeout: 300_000,
}, async () => {
  const page = await env.open(`#s=${b64(SHORT)}`);
  await waitForRuns(page, 1);
  await openEditor(page);
  // It starts from the form's four-bar.
  assert.equal(await page.textContent('[data-testid="mobility"]'), 'mobility 1 (2 × 2 moving points − 3 bars)');
  assert.match(await page.textContent('#ed-status'), /1 DOF chosen · assembles/);

  // A gyroscope placed by clicking the coupler: the named set becomes an explicit list with it.
  await page.click('#ed-tool-sensor');
  await page.selectOption('#ed-sensor-kind', 'gyroscope');
  await clickAt(page, 5, 3.5);
  await checked(page);
  assert.match(await page.textContent('#ed-sensors'), /Sensors \(2\)/);
  assert.match(await page.textContent('#ed-sensors li[data-sensor="1"]'), /gyroscope on bar coupler/);

  // A coupler too short to close the loop: valid, but it does not assemble at the start; put back, it does.
  await page.click('#ed-tool-select');
  await clickAt(page, 5, 3.5);
  await setField(page, '#ed-bar-length', '1');
  assert.match(await page.textContent('[data-testid="assembly"]'), /^does not assemble$/);
  assert.match(await page.textContent('#ed-problems'), /cannot be assembled at its initial angles/);
  assert.equal(await page.isDisabled('#ed-use'), true);
  await setField(page, '#ed-bar-length', '8');
  assert.equal(await page.textContent('[data-testid="assembly"]'), 'assembles');

  // Three points joined: a rigid body, drawn; deleted again.
  await page.click('#ed-tool-select');
  await clickAt(page, 0, 2);
  await clickAt(page, 10, 5, ['Shift']);
  await clickAt(page, 10, 0, ['Shift']);
  await page.click('#ed-join');
  await checked(page);
  assert.equal(await page.locator('#ed-svg .ed-body').count(), 1);
  await page.click('#ed-delete');
  await checked(page);
  await clickAt(page, 5, -1);
  assert.equal(await page.locator('#ed-svg [aria-pressed="true"]').count(), 0, 'a click on the background clears the selection');

  // One bar too few: the mobility no longer matches the DOF.
  await element(page, 'bar', 'rocker').focus();
  await page.keyboard.press('Delete');
  await checked(page);
  assert.equal(await page.textContent('[data-testid="mobility"]'), 'mobility 2 (2 × 2 moving points − 2 bars)');
  assert.match(await page.textContent('[data-testid="mobility-advice"]'), /1 DOF chosen but the mobility is 2: choose 1 more DOF or add a bar/);
  assert.match(await page.textContent('#ed-problems'), /under-constrained/, 'the core says so too');
  assert.equal(await page.isDisabled('#ed-use'), true);
  assert.match(await page.textContent('#ed-use-reason'), /Can’t use it yet: 1 DOF chosen but the mobility is 2/);

  // A DOF on a bar with no fixed end: the core's error at that bar.
  await element(page, 'bar', 'coupler').focus();
  await page.keyboard.press('d');
  await checked(page);
  assert.match(await element(page, 'bar', 'coupler').getAttribute('class'), /invalid/);
  assert.match(await element(page, 'bar', 'coupler').locator('.ed-problem').textContent(), /not hinged at a fixed point/);
  assert.match(await element(page, 'bar', 'coupler').getAttribute('aria-label'), /problem: .*not hinged at a fixed point/);
  await page.keyboard.press('d');
  await checked(page);
  // The gyroscope on a deleted bar: the core's message at the sensor.
  await element(page, 'bar', 'coupler').focus();
  await page.keyboard.press('Delete');
  await checked(page);
  assert.match(await page.textContent('#ed-sensors li[data-sensor="1"]'), /no bar named "coupler"/);
  await screenshot(page, 'editor-wrong', '#editor-dialog');

  // A point dragged to a new place, once the observability note under the
  // drawing has settled (the dialog is centred: a note that grows moves it).
  await page.waitForFunction(() => !['waiting', 'checking'].includes(document.querySelector('#ed-observability')?.dataset.state));
  await page.waitForTimeout(300);
  await page.click('#ed-tool-select');
  await dragFrom(page, [10, 5], [9, 4.5]);
  await checked(page);
  assert.equal(await element(page, 'point', 'P2').getAttribute('aria-label'), 'point P2 at (9, 4.5) m, moving');

  // No run happened, the form is as it was; closed and opened again, the drawing is kept.
  assert.equal(await runCount(page), 1);
  await page.click('#ed-cancel');
  assert.equal(await page.inputValue('#f-mechanism'), 'four-bar');
  await openEditor(page);
  assert.equal(await element(page, 'bar', 'rocker').count(), 0);
  assert.equal(await element(page, 'bar', 'coupler').count(), 0);
  assert.equal(await element(page, 'bar', 'crank').count(), 1);
  assert.match(await page.textContent('#ed-status'), /unfinished drawing/);
  assert.equal(await element(page, 'point', 'P2').getAttribute('aria-label'), 'point P2 at (9, 4.5) m, moving');
  assert.equal(await runCount(page), 1);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('keyboard only: Tab to a point, arrows move it, G grounds and frees it, Enter selects it, and the result is used', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${b64(SHORT)}`);
  await waitForRuns(page, 1);
  await page.focus('#f-mechanism');
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'edit-mechanism');
  await page.keyboard.press('Enter');
  await page.waitForSelector('#editor-dialog[open]');
  await checked(page);
  const focusedPoint = () => page.evaluate(() => (document.activeElement?.dataset?.kind === 'point' ? document.activeElement.dataset.name : null));
  const active = () => page.evaluate(() => document.activeElement?.id || document.activeElement?.dataset?.name || '');
  // Every tool is reached by Tab on the way to the drawing.
  const reached = new Set([await active()]);
  for (let i = 0; i < 60 && (await focusedPoint()) !== 'P1'; i++) {
    await page.keyboard.press('Tab');
    reached.add(await active());
  }
  for (const id of ['ed-tool-select', 'ed-tool-point', 'ed-tool-sensor', 'ed-sensor-kind', 'ed-join', 'ed-ground', 'ed-dof', 'ed-delete', 'ed-start'])
    assert.ok(reached.has(id), `Tab reaches ${id}: ${[...reached].join(', ')}`);
  assert.equal(await focusedPoint(), 'P1');
  for (let i = 0; i < 3; i++) await page.keyboard.press('ArrowRight');
  await page.keyboard.press('Shift+ArrowUp');
  await checked(page);
  assert.equal(await focusedPoint(), 'P1', 'the point keeps the focus');
  assert.equal(await element(page, 'point', 'P1').getAttribute('aria-label'), 'point P1 at (0.3, 3) m, moving');
  await page.keyboard.press('g');
  await checked(page);
  assert.equal(await element(page, 'point', 'P1').getAttribute('aria-label'), 'point P1 at (0.3, 3) m, fixed to the ground');
  assert.equal(await page.textContent('[data-testid="mobility"]'), 'mobility -1 (2 × 1 moving point − 3 bars)');
  assert.equal(await page.isDisabled('#ed-use'), true);
  await page.keyboard.press('g');
  await checked(page);
  assert.match(await element(page, 'point', 'P1').getAttribute('aria-label'), /moving$/);
  await page.keyboard.press('Enter');
  assert.equal(await element(page, 'point', 'P1').getAttribute('aria-pressed'), 'true');
  assert.equal(await page.textContent('#ed-side h3'), 'Point P1');
  assert.equal(await page.inputValue('#ed-point-x'), '0.3');
  // On to Use, by Tab.
  for (let i = 0; i < 60 && (await active()) !== 'ed-use'; i++) await page.keyboard.press('Tab');
  assert.equal(await active(), 'ed-use');
  await page.keyboard.press('Enter');
  await waitForRuns(page, 2);
  const { scenario } = await lastRun(page);
  assert.deepEqual(
    scenario.mechanism.points.find((p) => p.name === 'P1'),
    { name: 'P1', x: 0.3, y: 3, fixed: false },
  );
  assert.equal(scenario.mechanism.points.length, 4);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('axe-core finds no violation with the editor open: a bar selected, a problem shown, the sensors listed', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${b64({ ...SHORT, sensors: 'gyro-coupler' })}`);
  await waitForRuns(page, 1);
  await openEditor(page);
  let r = await axe(page);
  assert.deepEqual(r.violations, [], 'the editor as it opens');
  for (const rule of ['button-name', 'label', 'color-contrast']) assert.ok(r.passes.includes(rule), `${rule} among the passes`);
  await page.click('#ed-tool-sensor');
  await clickAt(page, 10, 5);
  await checked(page);
  assert.match(await page.textContent('#ed-sensors li[data-sensor="1"]'), /marker on point P2/);
  await page.click('#ed-tool-select');
  await element(page, 'bar', 'rocker').focus();
  await page.keyboard.press('Delete');
  await checked(page);
  await clickAt(page, 0, 1);
  assert.equal(await element(page, 'bar', 'crank').getAttribute('aria-pressed'), 'true');
  assert.equal(await page.textContent('#ed-side h3'), 'Bar crank (A → P1)');
  await screenshot(page, 'editor-problem-sensors', '#editor-dialog');
  r = await axe(page);
  assert.deepEqual(r.violations, [], 'with a selection, a problem and a sensor list');
  assert.deepEqual(page.errors, []);
  await page.close();
});
