// The slider presets on the page (docs/ALGORITHMS.md, "Sliders";
// docs/PLAYGROUND.md, "Use it"), in headless Chromium: each is listed,
// chosen in the form and run with every method; the Mechanism view draws
// its guide and its block where the simulation puts the sliding point; a
// slider DOF (the offset slider-crank's piston) is in m, m/s, m/s² and N on
// the cards, the RMSE table, the plots, the form and the summary CSV, while
// the four-bar's crank stays in rad and N m.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { playground, b64, showView, waitForRuns, screenshot } from './helpers.mjs';
import { asDofUnit, asDofsUnit } from '../../www/js/format.js';

const env = playground({ api: true });

const SLIDER_PRESETS = ['slider-crank', 'offset-slider-crank', 'inverted-slider-crank'];
const SHORT = { duration: 20, warmup: 5 };

/** The y-axis label of every chart drawn in view `id`. */
function axisLabels(page, id) {
  return page.$$eval(`#view-${id} .plot-body`, (bodies) => bodies.map((b) => b.chart?.u?.axes?.[1]?.label ?? null));
}

/** The summary cards' unit column, per method: [unit of each level]. */
function cardUnits(page) {
  return page.$$eval('#summary .method-card', (cards) =>
    Object.fromEntries(cards.map((c) => [c.dataset.method, [...c.querySelectorAll('.card-table td.unit')].map((u) => u.textContent)])),
  );
}

test('a unit the core writes for an angle DOF, in a slider DOF’s units; several DOFs under one heading', () => {
  assert.deepEqual(
    ['rad', 'rad/s', 'rad/s²', 'N m', 'N m s/rad', 'rad²/s⁴', 'rad^2/s^3', 'm/s^2', 's'].map((u) => asDofUnit(u, 'slider')),
    ['m', 'm/s', 'm/s²', 'N', 'N s/m', 'm²/s⁴', 'm^2/s^3', 'm/s^2', 's'],
  );
  for (const u of ['rad', 'N m', 'N m s/rad', 'rad²/s⁴']) assert.equal(asDofUnit(u, 'angle'), u);
  assert.equal(asDofUnit('N m', undefined), 'N m', 'no kind: an angle');
  assert.equal(asDofsUnit('rad', ['angle', 'angle']), 'rad');
  assert.equal(asDofsUnit('N m', ['angle', 'slider']), 'N m, N', 'each DOF’s, in their order');
  assert.equal(asDofsUnit('rad', []), 'rad');
});

test('the slider presets are listed; each, chosen in the form, runs with every method and draws its guide and block where the simulation puts the sliding point', {
  timeout: 900_000,
}, async () => {
  const methods = env.api.presets().methodDetails.map((d) => d.name);
  const page = await env.open(`#s=${b64({ ...SHORT, methods })}&view=mechanism`);
  await waitForRuns(page, 1, 300_000);
  const listed = await page.$$eval('#f-mechanism option', (os) => os.map((o) => o.value));
  for (const p of SLIDER_PRESETS) assert.ok(listed.includes(p), `${p} listed (${listed})`);
  let runs = 1;
  for (const preset of SLIDER_PRESETS) {
    await page.selectOption('#f-mechanism', preset);
    await waitForRuns(page, ++runs, 300_000);
    assert.equal((await page.evaluate(() => window.__mbkf.lastScenario)).mechanism, preset);
    const cards = await page.$$eval('#summary .method-card', (cs) =>
      cs.map((c) => ({ method: c.dataset.method, position: Number(c.querySelector('[data-testid="rmse-position"]')?.dataset.value) })),
    );
    assert.deepEqual(
      cards.map((c) => c.method),
      methods,
      `${preset}: a card for every method`,
    );
    for (const c of cards) assert.ok(Number.isFinite(c.position), `${preset} ${c.method}: a position RMSE (${c.position})`);

    await showView(page, 'mechanism');
    const layers = ['truth', 'model', ...methods];
    const drawn = async () =>
      page.$eval('#view-mechanism .mech-canvas', (c) => ({ sliders: c.sliders, joints: c.joints, projection: JSON.parse(c.dataset.projection) }));
    const slider = env.api.presets().mechanisms.find((m) => m.name === preset).description.sliders[0];
    for (const frame of [0, 250]) {
      await page.$eval(
        '#view-mechanism input[type="range"]',
        (r, v) => {
          r.value = String(v);
          r.dispatchEvent(new Event('input'));
        },
        frame,
      );
      const { sliders, joints, projection: pr } = await drawn();
      assert.deepEqual(
        sliders.blocks.map((b) => b.layer),
        layers,
        `${preset}: a block in every layer`,
      );
      for (const b of sliders.blocks) {
        // The block sits at the sliding point of its layer at the frame shown.
        const j = joints.find((x) => x.layer === b.layer && x.point === slider.point);
        assert.ok(Math.hypot(b.x - j.x, b.y - j.y) < 1e-6, `${preset} ${b.layer} frame ${frame}: block at ${slider.point}`);
        if (slider.bar == null) {
          assert.ok(Math.abs(b.angle) < 1e-12 || Math.abs(Math.abs(b.angle) - Math.PI) < 1e-12, `${preset}: the block along the horizontal guide (${b.angle})`);
        } else {
          // Along its guide bar C-D (C fixed): it turns with the bar.
          const c = [pr.ox + (1.5 - pr.x0) * pr.sc, pr.oy + pr.y1 * pr.sc];
          const d = joints.find((x) => x.layer === b.layer && x.point === 'D');
          assert.ok(Math.abs(b.angle - Math.atan2(d.y - c[1], d.x - c[0])) < 1e-9, `${preset} ${b.layer} frame ${frame}: along the guide bar`);
        }
      }
      if (slider.bar == null) {
        // One fixed guide, over the travel of every block in the run, on the guide's line.
        assert.equal(sliders.guides.length, 1, `${preset}: its guide`);
        const [a, b] = sliders.guides[0].ends;
        const lineY = pr.oy + (pr.y1 - slider.through[1]) * pr.sc;
        assert.ok(Math.abs(a[1] - lineY) < 1e-6 && Math.abs(b[1] - lineY) < 1e-6, `${preset}: the guide at y = ${slider.through[1]}`);
        assert.ok(b[0] - a[0] > 20, `${preset}: the guide spans the travel (${a[0]}..${b[0]} px)`);
        for (const blk of sliders.blocks) assert.ok(blk.x >= a[0] - 1e-6 && blk.x <= b[0] + 1e-6, `${preset} ${blk.layer}: block within the drawn guide`);
      } else assert.equal(sliders.guides.length, 0, `${preset}: no fixed guide, the bar is the guide`);
    }
    await screenshot(page, `sliders-${preset}`, '#view-mechanism .mech-wrap');
    assert.deepEqual(page.errors, [], `${preset}: no console errors`);
  }
  await page.close();
});

test('the offset slider-crank’s piston DOF is in m, m/s, m/s² and N on the cards, the RMSE table, the plots, the readout, the form and the summary CSV', {
  timeout: 600_000,
}, async () => {
  const scenario = { ...SHORT, mechanism: 'offset-slider-crank', methods: ['errorEKF', 'errorEKF_CF'] };
  const page = await env.open(`#s=${b64(scenario)}&view=accuracy`);
  await waitForRuns(page, 1, 300_000);
  const units = ['m', 'm/s', 'm/s²', 'N'];
  assert.deepEqual(await cardUnits(page), { errorEKF: units, errorEKF_CF: units });
  const summaryText = await page.textContent('#summary');
  assert.doesNotMatch(summaryText, /rad|N m/, 'no angle unit on the cards');
  assert.match(summaryText, /plant noise [0-9.]+ m²\/s⁴/);
  assert.match(summaryText, /plant noise [0-9.]+ m²\/s³/, 'the force-free filter’s intensity');

  await page.waitForSelector('#view-accuracy[data-drawn="1"]');
  const heads = await page.$$eval('#view-accuracy [data-testid="rmse-table"] thead th', (ths) => ths.map((t) => t.textContent));
  assert.deepEqual(heads, ['method', 'Position (m)', 'Velocity (m/s)', 'Acceleration (m/s²)', 'Force (N)']);
  await page.waitForFunction(() => [...document.querySelectorAll('#view-accuracy .plot-body')].every((b) => b.chart));
  assert.deepEqual(
    await axisLabels(page, 'accuracy'),
    units.map((u) => `RMSE (${u})`),
  );
  const intro = await page.textContent('#view-accuracy .view-intro');
  assert.match(intro, /encoder σ = [0-9.e×⁻]+ m\b/, 'the encoder on the piston reads metres');

  await showView(page, 'histories');
  await page.waitForFunction(() => document.querySelectorAll('#view-histories .plot-body').length >= 4);
  await page.evaluate(() => document.querySelectorAll('#view-histories .plot-body').forEach((b) => b.scrollIntoView()));
  await page.waitForFunction(() => [...document.querySelectorAll('#view-histories .plot-body')].every((b) => b.chart));
  assert.deepEqual(await axisLabels(page, 'histories'), ['position (m)', 'velocity (m/s)', 'acceleration (m/s²)', 'force (N)']);

  await showView(page, 'mechanism');
  const readout = await page.textContent('#view-mechanism .readout');
  assert.match(readout, /displacement of the truth/);
  assert.match(readout, /piston displacement \(estimates: error\)/);
  assert.match(readout, /[0-9] m\b/);
  assert.doesNotMatch(readout, /rad|angle/);

  // The form: the per-DOF fields in the piston's units.
  const unitOf = (path) => page.$eval(`[data-path="${path}"]`, (i) => i.closest('.field').querySelector('label .unit')?.textContent);
  assert.equal(await unitOf('modelErrors.initialAngle'), 'm');
  assert.equal(await unitOf('modelErrors.initialVelocity'), 'm/s');
  assert.equal(await unitOf('modelErrors.damping'), 'N s/m');
  assert.equal(await unitOf('modelErrors.torque'), 'N');
  assert.equal(await unitOf('filter.plantNoise'), 'm²/s⁴');
  assert.equal(await unitOf('modelErrors.gravity'), 'm/s²', 'gravity is no DOF unit');
  assert.match(await page.textContent('[data-path="mechanism"] ~ .hint'), /1 DOF \(piston displacement\)/);

  // The summary CSV: each row in its DOF's unit.
  const [d] = await Promise.all([page.waitForEvent('download'), page.click('#export-summary')]);
  const csv = readFileSync(await d.path(), 'utf8');
  assert.match(csv, /^rmse,errorEKF,piston,position,[0-9.e-]+,m$/m);
  assert.match(csv, /^rmse,errorEKF,piston,acceleration,[0-9.e-]+,m\/s²$/m);
  assert.match(csv, /^rmse,errorEKF,piston,force,[0-9.e-]+,N$/m);
  assert.doesNotMatch(csv, /,rad|,N m/);
  await screenshot(page, 'sliders-offset-units');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the four-bar’s crank still says rad, rad/s, rad/s² and N m', { timeout: 300_000 }, async () => {
  const page = await env.open(`#s=${b64({ ...SHORT, methods: ['errorEKF'] })}&view=accuracy`);
  await waitForRuns(page, 1);
  assert.deepEqual(await cardUnits(page), { errorEKF: ['rad', 'rad/s', 'rad/s²', 'N m'] });
  assert.match(await page.textContent('#summary'), /plant noise [0-9.]+ rad²\/s⁴/);
  await page.waitForSelector('#view-accuracy[data-drawn="1"]');
  const heads = await page.$$eval('#view-accuracy [data-testid="rmse-table"] thead th', (ths) => ths.map((t) => t.textContent));
  assert.deepEqual(heads, ['method', 'Position (rad)', 'Velocity (rad/s)', 'Acceleration (rad/s²)', 'Force (N m)']);
  await page.waitForFunction(() => [...document.querySelectorAll('#view-accuracy .plot-body')].every((b) => b.chart));
  assert.deepEqual(await axisLabels(page, 'accuracy'), ['RMSE (rad)', 'RMSE (rad/s)', 'RMSE (rad/s²)', 'RMSE (N m)']);
  await showView(page, 'mechanism');
  assert.match(await page.textContent('#view-mechanism .readout'), /angle of the truth[\s\S]*crank angle \(estimates: error\)[\s\S]*rad/);
  const canvasSliders = await page.$eval('#view-mechanism .mech-canvas', (c) => c.sliders);
  assert.deepEqual(canvasSliders, { blocks: [], guides: [] }, 'no slider drawn on the four-bar');
  const unitOf = (path) => page.$eval(`[data-path="${path}"]`, (i) => i.closest('.field').querySelector('label .unit')?.textContent);
  assert.equal(await unitOf('modelErrors.damping'), 'N m s/rad');
  assert.equal(await unitOf('filter.plantNoise'), 'rad²/s⁴');
  assert.deepEqual(page.errors, []);
  await page.close();
});
