// Observer speed under Node (the npm package in pkg/) against the native
// CLI, per method, on both mechanisms: a figure for docs, not a test.
//
//   scripts/build-pkg.sh && cargo build --release --bin mbkf
//   node tests/npm/bench.mjs [--duration 60] [--repeat 3]
//
// Both sides run the same scenario (same histories kept) and report the
// wall time of the observer loop alone (`observerSeconds`, without the
// ground-truth and model simulations); the best of the repeats counts.
// MBKF_BIN: the native binary (default target/release/mbkf).
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";

const root = fileURLToPath(new URL("../..", import.meta.url));
const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? Number(process.argv[i + 1]) : fallback;
};
const duration = arg("duration", 60);
const repeat = arg("repeat", 3);
const bin = process.env.MBKF_BIN ?? join(root, "target/release/mbkf");

const mbkf = await import(join(root, "pkg/node.js"));
const cases = [["four-bar", "encoder"], ["five-bar", "gyro-crank"]];
const dir = mkdtempSync(join(tmpdir(), "mbkf-bench-"));
const rows = [];
for (const [mechanism, sensors] of cases) {
  const scenario = { ...mbkf.defaultScenario(), mechanism, sensors, duration, warmup: Math.min(20, duration / 4) };
  const steps = Math.round(duration / scenario.dt);
  const best = (runs) => Object.fromEntries(runs[0].map((m, i) => [m.method, Math.min(...runs.map((r) => r[i].observerSeconds))]));
  const wasmRuns = [];
  for (let k = 0; k < repeat; k++) wasmRuns.push(mbkf.runScenario(scenario).methods);
  const wasm = best(wasmRuns);
  let native = null;
  if (existsSync(bin)) {
    const file = join(dir, `${mechanism}.json`);
    writeFileSync(file, JSON.stringify(scenario));
    const nativeRuns = [];
    for (let k = 0; k < repeat; k++) nativeRuns.push(JSON.parse(execFileSync(bin, ["run", file, "--json"], { encoding: "utf8", maxBuffer: 1 << 26 })).methods);
    native = best(nativeRuns);
  }
  for (const method of Object.keys(wasm)) {
    const us = (s) => (1e6 * s) / steps;
    rows.push({
      mechanism, sensors, method,
      native: native ? us(native[method]) : NaN,
      wasm: us(wasm[method]),
    });
  }
}
console.log(`Observer loop, microseconds per step (best of ${repeat}, ${duration} s = ${Math.round(duration / 0.005)} steps; Node ${process.version}):\n`);
console.log("| mechanism | sensors | method | native (µs/step) | wasm in Node (µs/step) | wasm / native |");
console.log("| --- | --- | --- | ---: | ---: | ---: |");
for (const r of rows) {
  console.log(`| ${r.mechanism} | ${r.sensors} | ${r.method} | ${r.native.toFixed(2)} | ${r.wasm.toFixed(2)} | ${(r.wasm / r.native).toFixed(2)} |`);
}
if (!existsSync(bin)) console.log(`\n(no native binary at ${bin}: cargo build --release --bin mbkf)`);
