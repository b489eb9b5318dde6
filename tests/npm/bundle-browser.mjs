// The bundler smoke test: in PROJECT (an empty project where the packed
// tarball of mbkf is installed, see tests/npm/test.sh), esbuild (the npm
// dev dependency) bundles a small app that imports "mbkf"; the bundle
// runs the paper's default scenario in headless Chromium.
//
// esbuild keeps `new URL("mbkf_bg.wasm", import.meta.url)` as it is (it
// copies no assets), so, as docs/API.md says, the .wasm goes next to the
// bundle.
//
//   node tests/npm/bundle-browser.mjs PROJECT
import assert from 'node:assert/strict';
import { copyFileSync, mkdirSync, writeFileSync, statSync } from 'node:fs';
import { join, resolve } from 'node:path';
import * as esbuild from 'esbuild';
import { startServer, launch, openPage } from '../browser/helpers.mjs';

const project = resolve(process.argv[2]);
const out = join(project, 'site');
mkdirSync(out, { recursive: true });
writeFileSync(join(project, 'app.js'), `
import init, { defaultScenario, runScenario, version } from "mbkf";
try {
await init();
const scenario = defaultScenario();
const t0 = performance.now();
const result = runScenario(scenario);
window.__result = {
  version: version(),
  seconds: (performance.now() - t0) / 1000,
  duration: result.scenario.duration,
  methods: result.methods.map((m) => ({ method: m.method, position: m.rmse.position[0], force: m.rmse.force[0] })),
  points: result.history.time.length,
};
document.body.textContent = JSON.stringify(window.__result);
} catch (e) {
  window.__error = String(e && e.stack || e);
}
`);
const built = await esbuild.build({
  entryPoints: [join(project, 'app.js')],
  absWorkingDir: project,
  bundle: true,
  format: 'esm',
  platform: 'browser',
  target: 'es2022',
  minify: true,
  outfile: join(out, 'app.js'),
  logLevel: 'warning',
  metafile: true,
});
const inputs = Object.keys(built.metafile.inputs);
assert.ok(inputs.some((p) => p.endsWith('node_modules/mbkf/mbkf.js')), `the browser build was bundled: ${inputs}`);
assert.ok(!inputs.some((p) => p.endsWith('node.js')), 'not the Node entry');
copyFileSync(join(project, 'node_modules', 'mbkf', 'mbkf_bg.wasm'), join(out, 'mbkf_bg.wasm'));
writeFileSync(join(out, 'index.html'), '<!doctype html><meta charset="utf-8"><title>mbkf bundle</title><link rel="icon" href="data:,"><script type="module" src="app.js"></script>\n');
console.log(`esbuild: app.js ${statSync(join(out, 'app.js')).size} bytes + mbkf_bg.wasm ${statSync(join(out, 'mbkf_bg.wasm')).size} bytes`);

const server = await startServer(out);
const browser = await launch();
try {
  const page = await openPage(browser.context, server.url);
  await page.waitForFunction(() => window.__result || window.__error, null, { timeout: 120_000 });
  const [r, error] = await page.evaluate(() => [window.__result, window.__error]);
  assert.equal(error, undefined, 'the app ran');
  assert.deepEqual(page.errors, [], 'no console or page errors');
  assert.equal(r.duration, 180, 'the default scenario');
  assert.deepEqual(r.methods.map((m) => m.method), ['errorEKF', 'AerrorEKF', 'AerrorEKF_SH']);
  for (const m of r.methods) {
    // Better than the encoder's own noise (1 degree = 1.745e-2 rad).
    assert.ok(m.position > 0 && m.position < 1.745e-2, `${m.method} position RMSE ${m.position}`);
    assert.ok(Number.isFinite(m.force), `${m.method} force RMSE`);
  }
  assert.ok(r.points > 100, 'a history');
  console.log(`ok bundle in Chromium: mbkf ${r.version}, default scenario in ${r.seconds.toFixed(2)} s, position RMSE ${r.methods.map((m) => m.position.toExponential(3)).join(', ')}`);
} finally {
  await browser.close();
  await server.stop();
}
