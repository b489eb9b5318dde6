// Observer speed of the wasm module against the native CLI, per method, on
// both mechanisms: a figure for docs/PERFORMANCE.md, not a test (nothing
// here asserts a time).
//
//   scripts/build-pkg.sh && cargo build --release --bin mbkf
//   node tests/npm/bench.mjs [--duration 180] [--repeat 5] [--browser]
//                            [--pkg DIR]... [--no-native]
//
// Each repeat runs every case once on every side, one side after the other
// (wasm, then native), so that a slow spell of this shared machine falls on
// both; the best of the repeats counts. Both sides run the same scenario
// and report the wall time of the observer loops alone (`observerSeconds`,
// without the ground-truth and model simulations).
//   --browser    the wasm runs in headless Chromium (playwright-core,
//                /usr/bin/chromium or $CHROMIUM), on the page's main thread,
//                instead of this Node process.
//   --pkg DIR    a package directory (default pkg/); given more than once,
//                the packages alternate too (codegen variants built with
//                scripts/build-pkg.sh OUT_DIR) and are compared with the
//                first: in one process the self-noise of this ratio is
//                about 1 % (the same package twice).
//   --no-native  only the packages.
// MBKF_BIN: the native binary (default target/release/mbkf).
import { execFileSync } from 'node:child_process';
import { cpSync, existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { loadavg, tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, serveInChild } from '../../scripts/browser-harness.mjs';

const root = fileURLToPath(new URL('../..', import.meta.url));
const argv = process.argv.slice(2);
const option = (name, fallback) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < argv.length ? Number(argv[i + 1]) : fallback;
};
const duration = option('duration', 180);
const repeat = option('repeat', 5);
const browser = argv.includes('--browser');
const native = !argv.includes('--no-native');
const pkgs = argv.flatMap((a, i) => (argv[i - 1] === '--pkg' ? [resolve(a)] : []));
if (pkgs.length === 0) pkgs.push(join(root, 'pkg'));
const bin = process.env.MBKF_BIN ?? join(root, 'target/release/mbkf');
const fail = (message) => {
  console.error(`bench: ${message}`);
  process.exit(2);
};
if (!(duration > 0) || !Number.isInteger(repeat) || repeat < 1) fail('--duration must be positive and --repeat a whole number >= 1');
for (const p of pkgs) if (!existsSync(join(p, 'mbkf_bg.wasm'))) fail(`${p} has no mbkf_bg.wasm: scripts/build-pkg.sh ${p}`);
if (native && !existsSync(bin)) fail(`no native binary at ${bin}: cargo build --release --bin mbkf (or --no-native)`);

const dir = mkdtempSync(join(tmpdir(), 'mbkf-bench-'));
const sides = browser ? await inChromium(pkgs, dir) : await inNode(pkgs);
const cases = [
  ['four-bar', 'encoder'],
  ['four-bar', 'accelerometers'],
  ['five-bar', 'gyro-crank'],
  ['five-bar', 'encoder'],
];
const load = [loadavg()[0]];
const rows = [];
const base = await sides.defaultScenario();
const dt = base.dt;
for (const [mechanism, sensors] of cases) {
  const scenario = { ...base, mechanism, sensors, duration, warmup: Math.min(20, duration / 4) };
  const steps = Math.round(duration / dt);
  const file = join(dir, `${mechanism}-${sensors}.json`);
  writeFileSync(file, JSON.stringify(scenario));
  const names = [...pkgs.map((_, i) => `wasm${i}`), ...(native ? ['native'] : [])];
  const best = Object.fromEntries(names.map((n) => [n, {}]));
  const take = (name, methods) => {
    for (const m of methods) best[name][m.method] = Math.min(best[name][m.method] ?? Infinity, (1e6 * m.observerSeconds) / steps);
  };
  for (let k = 0; k < repeat; k++) {
    for (let i = 0; i < pkgs.length; i++) take(`wasm${i}`, await sides.run(i, scenario));
    if (native) take('native', JSON.parse(execFileSync(bin, ['run', file, '--json'], { encoding: 'utf8', maxBuffer: 1 << 28 })).methods);
    load.push(loadavg()[0]);
  }
  for (const method of Object.keys(best.wasm0)) rows.push({ mechanism, sensors, method, us: Object.fromEntries(names.map((n) => [n, best[n][method]])) });
}
await sides.close();
rmSync(dir, { recursive: true, force: true });

const where = browser ? `Chromium ${sides.version}` : `Node ${process.version}`;
console.log(
  `Observer loop, µs per step, best of ${repeat} alternating runs of ${duration} s (${Math.round(duration / dt)} steps); wasm in ${where}; load ${Math.min(...load).toFixed(1)}-${Math.max(...load).toFixed(1)}`,
);
pkgs.forEach((p, i) => console.log(`  wasm${i}: ${p}`));
console.log('');
const head = ['mechanism', 'sensors', 'method', ...(native ? ['native'] : []), ...pkgs.map((_, i) => `wasm${i}`)];
const ratios = [...(native ? pkgs.map((_, i) => `wasm${i} / native`) : []), ...pkgs.slice(1).map((_, i) => `wasm${i + 1} / wasm0`)];
console.log(`| ${[...head, ...ratios].join(' | ')} |`);
console.log(`| ${[...head, ...ratios].map((_, i) => (i < 3 ? '---' : '---:')).join(' | ')} |`);
for (const r of rows) {
  const cells = [r.mechanism, r.sensors, r.method, ...(native ? [r.us.native] : []), ...pkgs.map((_, i) => r.us[`wasm${i}`])].map((v) =>
    typeof v === 'number' ? v.toFixed(2) : v,
  );
  const rs = [...(native ? pkgs.map((_, i) => r.us[`wasm${i}`] / r.us.native) : []), ...pkgs.slice(1).map((_, i) => r.us[`wasm${i + 1}`] / r.us.wasm0)];
  console.log(`| ${[...cells, ...rs.map((v) => v.toFixed(2))].join(' | ')} |`);
}

/** The packages imported into this process. */
async function inNode(dirs) {
  const mods = await Promise.all(dirs.map((d) => import(join(d, 'node.js'))));
  return {
    defaultScenario: () => mods[0].defaultScenario(),
    run: (i, s) => mods[i].runScenario(s, undefined, { openLoop: false }).methods,
    close: async () => {},
  };
}

/** The packages served to one headless Chromium page, each under /p<i>/. */
async function inChromium(dirs, tmp) {
  const site = join(tmp, 'site');
  dirs.forEach((d, i) => cpSync(d, join(site, `p${i}`), { recursive: true }));
  writeFileSync(join(site, 'index.html'), '<!doctype html><meta charset="utf-8"><title>bench</title>');
  const server = await serveInChild(site);
  const browser = await launchChromium();
  const page = await browser.context.newPage();
  await page.goto(server.url);
  await page.evaluate(async (n) => {
    window.mbkf = [];
    for (let i = 0; i < n; i++) {
      const m = await import(`./p${i}/mbkf.js`);
      await m.default();
      window.mbkf.push(m);
    }
  }, dirs.length);
  return {
    version: browser.version,
    defaultScenario: () => page.evaluate(() => window.mbkf[0].defaultScenario()),
    run: (i, s) =>
      page.evaluate(
        ([i, s]) =>
          window.mbkf[i].runScenario(s, undefined, { openLoop: false }).methods.map((m) => ({ method: m.method, observerSeconds: m.observerSeconds })),
        [i, s],
      ),
    close: async () => {
      await browser.close();
      await server.stop();
    },
  };
}
