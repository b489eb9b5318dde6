// Runs in an empty project where the packed tarball of mbkf was installed:
// `node smoke.mjs`. Plain Node, no test framework: exits non-zero on the
// first failed check.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import init, {
  defaultScenario, presets, validateScenario, runScenario, runSweep, sweepGrid,
  paperScenarios, paperReference, Session, randomSeed, version,
  observeReadings, readingsCsv, paperTables,
} from "mbkf";

const require = createRequire(import.meta.url);
const pkg = JSON.parse(readFileSync(require.resolve("mbkf/package.json"), "utf8"));
assert.equal(version(), pkg.version);
await init(); // harmless under Node (already initialised on import)

const short = { duration: 4, warmup: 1, filter: { mlWindow: 200, shWindow: 200 } };

// 1. A scenario on each mechanism: finite RMSE for the three methods.
for (const [mechanism, sensors] of [["four-bar", "encoder"], ["five-bar", "gyro-crank"]]) {
  const s = { ...defaultScenario(), ...short, mechanism, sensors };
  let calls = 0;
  const r = runScenario(s, () => { calls++; });
  assert.deepEqual(r.methods.map((m) => m.method), ["errorEKF", "AerrorEKF", "AerrorEKF_SH"]);
  for (const m of r.methods) {
    for (const key of ["position", "velocity", "acceleration", "force"]) {
      assert.ok(m.rmse[key].length > 0 && m.rmse[key].every(Number.isFinite), `${mechanism} ${m.method} rmse.${key}`);
    }
  }
  assert.ok(calls >= 1, "onProgress called (at least the final 'done')");
  const h = r.history;
  assert.ok(h.time instanceof Float64Array && h.time.length === 801, "time is a Float64Array");
  assert.ok(h.methods[2].motion.force[0] instanceof Float64Array);
  assert.ok(h.truth.coordinates.every((c) => c instanceof Float64Array));
  console.log(`ok ${mechanism}/${sensors}: position RMSE ${r.methods.map((m) => m.rmse.position[0].toExponential(3)).join(", ")}`);
}

// 2. Bad scenarios throw Errors naming the field.
const throws = (fn, path, kind) => {
  let caught;
  try { fn(); } catch (e) { caught = e; }
  assert.ok(caught instanceof Error, `threw an Error for ${path}`);
  assert.ok(caught.message.startsWith(`${path}:`), `message names ${path}: ${caught.message}`);
  assert.equal(caught.kind, kind);
  return caught;
};
let e = throws(() => runScenario({ dt: 0 }), "dt", "invalid");
assert.deepEqual(e.problems.map((p) => p.path), ["dt"]);
e = throws(() => runScenario({ ...short, filter: { mlWindow: 1 } }), "filter.mlWindow", "invalid");
throws(() => runScenario('{"filter": {"mlWindow": "big"}}'), "filter.mlWindow", "parse");
throws(() => runScenario({ mechanism: "six-bar" }), "mechanism", "invalid");
throws(() => runScenario({ sensors: [{ kind: "gyroscope", bar: "nope" }] }), "sensors[0].bar", "invalid");
throws(() => runScenario({ dt: NaN }), "dt", "parse");
throws(() => new Session(short, "KF"), "method", "invalid");
assert.deepEqual(validateScenario(defaultScenario()), []);
assert.deepEqual(validateScenario({ dt: 0, warmup: -1 }).map((p) => p.path), ["dt", "warmup"]);
// onProgress returning false cancels.
assert.throws(() => runScenario({ ...defaultScenario(), duration: 600 }, () => false), (err) => err instanceof Error && err.message === "cancelled" && err.kind === "cancelled");
console.log("ok errors name their fields");

// 3. Presets, studies, session, seeds.
const p = presets();
assert.deepEqual(p.mechanisms.map((m) => m.name), ["four-bar", "five-bar", "pendulum", "crank-rocker", "heavy-five-bar", "disc-crank-four-bar", "watt-six-bar", "slider-crank", "offset-slider-crank", "inverted-slider-crank"]);
assert.deepEqual(p.mechanisms.filter((m) => m.inPaper).map((m) => m.name), ["four-bar", "five-bar"]);
assert.ok(p.parameters.some((x) => x.path === "filter.mlWindow" && x.integer && x.min === 2));
assert.deepEqual(sweepGrid(), { shWindows: [50, 250, 500, 750], mlWindows: [50, 250, 500] });
assert.equal(paperScenarios().length, 8);
assert.equal(paperReference().sweeps[0].table, "Table 4");
const sweep = runSweep({ ...short }, undefined, { shWindows: [50, 100], mlWindows: [50] });
assert.equal(sweep.cells.length, 2);
assert.ok(sweep.markdown.includes("|"));
// The Paper view's tables of the runs there are: the four-bar encoder run
// gives the encoder claim, the rest waits (null), the paper's values are in.
{
  const run = runScenario({ ...short, methods: ["errorEKF", "AerrorEKF", "AerrorEKF_SH"] }, undefined, { maxPoints: 2 });
  const t = paperTables([run], [], null);
  assert.equal(t.accuracy[0].claims.claims[0].holds, Math.max(...run.methods.map((m) => m.rmse.position[0])) < paperReference().encoderStd);
  const t4 = t.groups.find((g) => g.tables[0].id === "paper-table4").tables[0];
  assert.deepEqual([t4.rows[0][1].value, t4.rows[0][1].paper], [null, 0.0566]);
  assert.deepEqual(t.csvHeader.slice(4, 7), ["errorEKF", "AerrorEKF", "AerrorEKF_SH"]);
}
const session = new Session({ ...short, mechanism: "five-bar", sensors: "gyro-crank" }, "AerrorEKF_SH");
assert.equal(session.stepMany(100), 100);
assert.equal(session.stepIndex, 100);
assert.ok(Math.abs(session.time - 0.5) < 1e-12);
const st = session.state();
assert.ok(st.position instanceof Float64Array && st.position.length === 2 && st.psi.length === 6);
assert.equal(session.truth().coordinates.length, 8);
session.free();
const seed = randomSeed();
assert.ok(Number.isInteger(seed) && seed >= 0 && seed <= 0xffffffff);
console.log("ok presets, studies, session");

// 4. Recorded readings: a run's readings observed again give the run's numbers.
{
  const s = { ...short, sensors: "accelerometers", sampleEvery: 2 };
  const r = runScenario(s);
  const csv = readingsCsv(s);
  assert.ok(csv.startsWith("t,reading.0,reading.1,gt.crank.position,"));
  const o = observeReadings(s, csv);
  for (const [i, m] of r.methods.entries()) {
    assert.deepEqual(o.methods[i].rmse, m.rmse, `${m.method} RMSE`);
    assert.deepEqual(o.methods[i].innovation, m.innovation, `${m.method} whiteness`);
    assert.deepEqual(o.history.methods[i].motion.position, r.history.methods[i].motion.position);
  }
  assert.equal(o.readings.rows, 800);
  assert.deepEqual(o.readings.readings, [400, 400]);
  // Without the truth columns: the same estimates, no RMSE.
  const bare = csv.split("\n").map((l) => l.split(",").slice(0, 3).join(",")).join("\n");
  const b = observeReadings(JSON.stringify(s), bare, () => {});
  assert.ok(Number.isNaN(b.methods[0].rmse.position[0]));
  assert.deepEqual(b.methods[0].innovation, r.methods[0].innovation);
  assert.deepEqual(b.readings.truthColumns, []);
  const bad = throws(() => observeReadings(s, "t,reading.0,reading.1\n0.005,1,x\n"), "row 2, column reading.1", "invalid");
  assert.equal(bad.message, 'row 2, column reading.1: "x" is not a number');
  console.log("ok observeReadings reproduces runScenario");
}

// 5. The browser build (mbkf/web) in Node, given the bytes.
const web = await import("mbkf/web");
web.initSync({ module: readFileSync(require.resolve("mbkf/mbkf_bg.wasm")) });
assert.equal(web.version(), pkg.version);
console.log("ok mbkf/web with initSync");
console.log("all npm package checks passed");
