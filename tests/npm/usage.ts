// Type-checked (tsc --noEmit, strict) against the installed package: the
// generated mbkf.d.ts and its custom sections must describe the API.
import init, {
  defaultScenario, presets, validateScenario, runScenario, runSweep, runPaper,
  sweepGrid, sweepScenario, paperScenarios, paperReference, Session, randomSeed, version,
  observeReadings, readingsCsv, paperTables, checkLinkage,
} from "mbkf";
import type {
  Scenario, Presets, RunResult, FieldError, MbkfError, Motion, Sweep, PaperStudy,
  PaperReference, SessionState, ProgressCallback, MethodName, ParameterInfo,
  ObservedRun, ReadingsInfo, PaperTables, TableCell, SmoothedSummary, SmoothedHistory,
  LinkageCheck, LinkageDescription, Averaged, LostTrack,
} from "mbkf";

export async function main(): Promise<void> {
  await init();
  const s: Scenario = defaultScenario();
  s.duration = 10;
  s.mechanism = "five-bar";
  s.sensors = [{ kind: "accelerometer", bar: "left-crank", distance: 0.5, axisAngle: Math.PI / 2 }];
  s.methods = ["errorEKF", "AerrorEKF_SH"];
  s.modelErrors = { gravity: 1, onset: { time: 5, torque: 0.5 } };

  const problems: FieldError[] = validateScenario(s);
  const fromText: FieldError[] = validateScenario(JSON.stringify(s));
  const onProgress: ProgressCallback = (fraction: number, stage: string) => fraction < 1 || stage !== "x";
  const r: RunResult = runScenario(s, onProgress, { maxPoints: 1000 });
  runScenario(s);
  runScenario(s, () => {});
  const csv: string = readingsCsv(s);
  const observed: ObservedRun = observeReadings(s, csv, onProgress, { maxPoints: 1000 });
  const info: ReadingsInfo = observed.readings;
  const rows: number = info.rows;
  const truthColumns: string[] = info.truthColumns;
  const asRun: RunResult = observeReadings(JSON.stringify(s), csv);
  void rows; void truthColumns; void asRun;
  const position: Float64Array = r.history.methods[0].motion.position[0];
  const truth: Motion = r.history.truth;
  const lag1: number = r.methods[0].innovation.lag1Autocorrelation[0];
  const ratio: number | undefined = r.methods[1].costRatio;
  const p: Presets = presets();
  const param: ParameterInfo = p.parameters[0];
  const max: number | null = param.max;
  const x: number = p.mechanisms[0].points[0].x;
  const m: MethodName = p.methods[0];
  const drawn: LinkageDescription = p.mechanisms[0].description;
  const lc: LinkageCheck = checkLinkage(drawn);
  const assembled: number | undefined = lc.points?.[2].x;
  const where: string[] = checkLinkage(JSON.stringify(drawn)).problems.map((e: FieldError) => e.path);
  const grid = sweepGrid();
  const sw: Sweep = runSweep(sweepScenario("four-bar", "encoder"), undefined, { shWindows: grid.shWindows.slice(0, 1) });
  const paper: PaperStudy = runPaper(() => false);
  const ref: PaperReference = paperReference();
  const all: Scenario[] = paperScenarios();
  const session = new Session(s, "AerrorEKF");
  const other = new Session(JSON.stringify(s));
  session.step();
  const k: number = session.stepMany(10);
  const state: SessionState = session.state();
  const t: number = session.time + session.stepIndex + session.steps;
  const force: Float64Array = session.truth().force;
  const reading: Float64Array | null = session.reading();
  const seed: number = randomSeed();
  const v: string = version();
  try {
    runScenario({ dt: 0 });
  } catch (e) {
    const err = e as MbkfError;
    const paths: string[] = (err.problems ?? []).map((q) => q.path);
    console.log(err.kind, err.message, paths);
  }
  console.log(problems, fromText, position, truth, lag1, ratio, param, max, x, m, sw, paper, ref, all, k, state, t, force, reading, seed, v, other);

  // The Paper view's tables of a run (any subset of the paper's runs).
  const tables: PaperTables = paperTables([r], [sw], null);
  const cell: TableCell = tables.groups[0].tables[0].rows[0][1];
  if (cell.kind === "pair") console.log(cell.value ?? "…", cell.paper, tables.csv.length);

  // Smoothing: the scenario's field, the option, the results and the methods that have one.
  const smoothing: Scenario = { ...s, smooth: true };
  const sm: RunResult = runScenario(smoothing, undefined, { smooth: true, maxPoints: 100 });
  observeReadings(s, csv, undefined, { smooth: false });
  const smoothed: SmoothedSummary | undefined = sm.methods[0].smoothed;
  const smoothedForce: number[] | "not estimated" | undefined = smoothed?.rmse.force;
  const backward: number | undefined = smoothed?.seconds;
  const series: SmoothedHistory | undefined = sm.history.methods[0].smoothed;
  const smoothedPosition: Float64Array | undefined = series?.motion.position[0];
  const smoothedP: Float64Array | undefined = series?.covariance[0];
  const smooths: boolean = p.methodDetails[0].smooths;
  console.log(smoothedForce, backward, smoothedPosition, smoothedP, smooths);

  // Consistency and the flags of every method's run.
  const nees: Averaged | undefined = r.methods[0].consistency.nees;
  const nisInside: boolean | undefined = r.methods[0].consistency.nis && r.methods[0].consistency.nis.average <= r.methods[0].consistency.nis.upper;
  const lost: LostTrack | undefined = r.methods[0].flags.lostTrack;
  const inconsistent: string | undefined = r.methods[0].flags.inconsistent;
  console.log(nees?.lower, nisInside, lost?.dof, lost?.time, inconsistent);

  // The typings are precise, not `any`:
  // @ts-expect-error smooth is a boolean
  runScenario(s, undefined, { smooth: "yes" });
  // @ts-expect-error the smoothed series are Float64Arrays, not number[]
  const wrongSmoothed: number[] | undefined = sm.history.methods[0].smoothed?.motion.force[0];
  console.log(wrongSmoothed);
  // @ts-expect-error dt is a number
  runScenario({ dt: "fast" });
  // @ts-expect-error no such method
  new Session(s, "KF");
  // @ts-expect-error unknown sensor kind
  s.sensors = [{ kind: "lidar" }];
  // @ts-expect-error histories are Float64Arrays, not number[]
  const wrong: number[] = r.history.time;
  console.log(wrong);
}
