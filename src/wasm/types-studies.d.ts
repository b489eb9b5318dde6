// TypeScript definitions of the wasm API's studies, metadata and trust
// figures, appended to mbkf.d.ts after types.d.ts (src/wasm/mod.rs).
/** The window grid of a sweep (default: sweepGrid()). */
export interface SweepGrid {
  shWindows?: number[];
  mlWindows?: number[];
}
/** AerrorEKF_SH at one pair of windows. */
export interface SweepCell {
  shWindow: number;
  mlWindow: number;
  rmse: Rmse;
  innovation: Whiteness;
  observerSeconds: number;
}
/** The window study of one scenario (Tables 4-5, Figures 3-5). */
export interface Sweep {
  scenario: Scenario;
  dofs: string[];
  sensorLabels: string[];
  shWindows: number[];
  mlWindows: number[];
  /** Row-major: for each SH window, every ML window. */
  cells: SweepCell[];
  /** The errorEKF on the same simulations. */
  errorEkf: MethodSummary;
  /** The tables as Markdown, with the paper's values where it has them. */
  markdown: string;
}
/** One method on one scenario of the comparison. */
export interface PaperRow {
  mechanism: string;
  sensors: string;
  method: MethodName;
  dofs: string[];
  sensorLabels: string[];
  summary: MethodSummary;
}
/** The comparison of Section 3.2 (Figures 10, 14, 15 and 16). */
export interface PaperStudy {
  rows: PaperRow[];
  markdown: string;
}
export interface ReferenceSweep {
  /** "Table 4", "Table 5" */
  table: string;
  mechanism: string;
  sensors: string;
  shWindows: number[];
  mlWindows: number[];
  /** AerrorEKF_SH, [sensor][sh][ml]. */
  lag1: number[][][];
  /** errorEKF, per sensor. */
  errorEkfLag1: number[];
  decimals: number;
}
export interface ReferenceCost {
  mechanism: string;
  method: MethodName;
  ratio: number;
}
/** What the paper reports as numbers. */
export interface PaperReference {
  sweeps: ReferenceSweep[];
  costRatios: ReferenceCost[];
  /** rad */
  encoderStd: number;
  shWindow: number;
  mlWindow: number;
}

export interface SessionState {
  position: Float64Array;
  velocity: Float64Array;
  acceleration: Float64Array;
  /** "not estimated" for a method without force states. */
  force: Float64Array | NotEstimated;
  coordinates: Float64Array;
  /** NaN where no reading was taken at this step. */
  innovation: Float64Array;
  psi: Float64Array;
  plantNoise: Float64Array;
  covariance: Float64Array;
}
export interface SessionTruth {
  position: Float64Array;
  velocity: Float64Array;
  acceleration: Float64Array;
  /** Truth: the reference force; model: empty. */
  force: Float64Array;
  coordinates: Float64Array;
}

export interface BarInfo {
  name: string;
  from: string;
  to: string;
  /** m */
  length: number;
  /** kg */
  mass: number;
}
export interface PointInfo {
  name: string;
  /** Assembled initial position (m). */
  x: number;
  y: number;
  fixed: boolean;
}
export interface MechanismInfo {
  name: MechanismName;
  /** For a list, e.g. "Pendulum (2 m, 5 kg)". */
  label: string;
  /** One of the paper's two mechanisms (its studies run on these alone). */
  inPaper: boolean;
  /** The named sensor set to start from. */
  defaultSensors: SensorSetName;
  description: LinkageDescription;
  /** The errorEKF family's plant noise (rad^2/s^4): hand-tuned for the paper's, `mbkf tune` for the others. */
  plantNoise: number;
  /** The DOF bars. */
  dofs: string[];
  /** Each DOF's kind: "angle" (rad, N m) or "slider" (m, N). */
  dofKinds: DofKind[];
  bars: BarInfo[];
  points: PointInfo[];
  coordinates: string[];
  /** What each named sensor set is on this mechanism. */
  sensorSets: { name: SensorSetName; sensors: SensorSpec[] }[];
}
export interface SensorSetInfo {
  name: SensorSetName;
  label: string;
  help: string;
}
export interface SensorFieldInfo {
  name: string;
  label: string;
  type: "integer" | "number" | "bar" | "point" | "slider" | "choice" | "boolean";
  /** The values of a "choice". */
  options?: string[];
  unit: string;
  default?: number;
  min?: number;
  help: string;
}
export interface SensorKindInfo {
  kind: SensorSpec["kind"];
  label: string;
  unit: string;
  defaultStd: number;
  fields: SensorFieldInfo[];
}
export interface MethodInfo {
  name: MethodName;
  label: string;
  /** One line: what the method adds. */
  description: string;
  adapts: boolean;
  shapes: boolean;
  /** The state augmented with coloured-noise states (the earlier shaping filter). */
  augmented: boolean;
  /** One of the paper's three methods (the default scenario's). */
  inPaper: boolean;
  /** Whether it estimates the force; if not, its `rmse.force` is "not estimated". */
  estimatesForce: boolean;
  /** The unit of its `filter.plantNoise` (the errorEKF family's random-walk variance rad²/s⁴, the force-free filters' intensity rad²/s³). */
  plantNoiseUnit: string;
  /** Whether it has the fixed-interval smoother (a scenario with `smooth: true` gives its `smoothed` results). */
  smooths: boolean;
}
/** A scalar field of the scenario with its default and valid range. */
export interface ParameterInfo {
  path: string;
  label: string;
  unit: string;
  /** null: none (optional field, or the preset's value). */
  default: number | null;
  min: number | null;
  max: number | null;
  exclusiveMin: boolean;
  exclusiveMax: boolean;
  /** The upper bound is another value: "duration", or "readings" (duration / dt / sampleEvery). */
  maxField: string | null;
  integer: boolean;
  /** The field may be absent. */
  optional: boolean;
  help: string;
}
export interface ModelErrorKind {
  name: string;
  label: string;
  help: string;
  parameters: string[];
}
export interface Presets {
  mechanisms: MechanismInfo[];
  sensorSets: SensorSetInfo[];
  sensorKinds: SensorKindInfo[];
  /** The paper's three methods (the default scenario's). */
  methods: MethodName[];
  /** Every method (the paper's and the additions), with its add-ons. */
  methodDetails: MethodInfo[];
  /** The shaping rules of AerrorEKF_SH (filter.shapingRule), the default first. */
  shapingRules: { name: "paper" | "robust"; description: string }[];
  parameters: ParameterInfo[];
  /** The levels of the evaluation, in the tables' order: the keys of Rmse. */
  levels: LevelInfo[];
  /** Fields of an entry of modelErrors.bars (paths relative to it). */
  barErrorParameters: ParameterInfo[];
  modelErrorKinds: ModelErrorKind[];
  limits: { maxSteps: number; minSteps: number; maxHistoryPoints: number };
}
/** A level of the evaluation (src/experiment/levels.rs). */
export interface LevelInfo {
  key: "position" | "velocity" | "acceleration" | "force";
  /** As a heading, e.g. "Position". */
  label: string;
  /** The unit of its RMSE, e.g. "rad/s²". */
  unit: string;
}
/** A column of `mbkf run --history` (historyColumns). */
export interface HistoryColumn {
  /** The CLI's column name, e.g. "gt.crank.position". */
  name: string;
  /** Dotted path of the series in RunResult.history, e.g. "truth.position.0". */
  path: string;
}
/** The summary part of a run (a RunResult has it), for seedsStudy. */
export interface RunSummary {
  scenario: Scenario;
  labels: Labels;
  methods: MethodSummary[];
}
/** A figure over seeds: mean, sample std (0 for one seed), every seed's value. */
export interface SeedStat {
  mean: number;
  std: number;
  seeds: number[];
}
export interface RmseStats {
  position: SeedStat[];
  velocity: SeedStat[];
  acceleration: SeedStat[];
  force: SeedStat[];
}
/** The per-seed ratio of a row's RMSE to another row's on the same set. */
export interface SeedRatio {
  to: MethodName;
  /** The other row's shaping rule (AerrorEKF_SH only). */
  toRule?: "paper" | "robust";
  rmse: RmseStats;
}
/** One method (and, for AerrorEKF_SH, rule) on one set, over the seeds. */
export interface SeedsRow {
  mechanism: string;
  sensors: string;
  method: MethodName;
  shapingRule?: "paper" | "robust";
  dofs: string[];
  sensorLabels: string[];
  rmse: RmseStats;
  lag1Autocorrelation: SeedStat[];
  ksDistance: SeedStat[];
  samples: number;
  ratios: SeedRatio[];
}
/** The comparison over seeds (src/study/seeds.rs). */
export interface SeedsStudy {
  seeds: number[];
  rows: SeedsRow[];
}
/** How the page writes a number of the Paper view's tables (src/study/report.rs `NumberFormat`). */
export type TableFormat =
  | { kind: "sig3" }
  | { kind: "fixed"; decimals: number; suffix: string }
  | { kind: "decimals"; decimals: number };
/** A piece of a claim's detail: text, or a number in its format. */
export type ClaimPiece = { text: string } | { value: number; format: TableFormat };
/** One of the paper's statements checked on the runs. */
export interface Claim {
  statement: string;
  detail: ClaimPiece[];
  holds: boolean;
}
export interface Claims {
  caption: string;
  claims: Claim[];
}
export interface TableHeaderCell {
  text: string;
  colspan: number;
  rowspan: number;
}
/** A body cell: the row's header, text, a value (`mean ± std` with `std`), or ours over the paper's. */
export type TableCell =
  | { kind: "head"; text: string }
  | { kind: "text"; text: string }
  | { kind: "value"; value: number | null; std: number | null }
  | { kind: "pair"; value: number | null; paper: number | null; rowspan: number };
export interface PaperTable {
  /** Names the table (the page's data-testid). */
  id: string;
  caption: string | null;
  header: TableHeaderCell[][];
  rows: TableCell[][];
  format: TableFormat;
}
export interface TableGroup {
  title: string;
  note: string | null;
  /** Wider than a page: scrolls on its own. */
  wide: boolean;
  tables: PaperTable[];
  claims: Claims | null;
}
/** One bar chart of the accuracy section: `values[method][category]`. */
export interface LevelChart {
  level: "position" | "velocity" | "acceleration" | "force";
  label: string;
  unit: string;
  values: (number | null)[][];
}
/** The accuracy of one mechanism over the sensor sets (the paper's Figures 10 and 15). */
export interface AccuracySection {
  mechanism: string;
  title: string;
  dofs: string[];
  categories: { sensors: string; dof: string }[];
  methods: MethodName[];
  charts: LevelChart[];
  claims: Claims;
}
/** A cell of the comparison CSV (`{mean, std}`: a figure over seeds). */
export type CsvCell = null | string | number | { mean: number; std: number };
/** The Paper view's tables (paperTables, src/study/tables/). */
export interface PaperTables {
  accuracy: AccuracySection[];
  /** Over seeds (per mechanism), the window tables (Tables 4-5), the cost (Figure 16). */
  groups: TableGroup[];
  csvHeader: string[];
  csv: CsvCell[][];
}
/** The verdict on one state over the observability window. */
export type ObservabilityVerdict = "observed" | "weakly" | "notObserved";
/** One quantity of one DOF: its verdict and its figures. */
export interface StateVerdict {
  verdict: ObservabilityVerdict;
  /** With the family's plant noise: the worst filtered over open-loop variance (an angle: also over its prior) in the window's second half. */
  varianceRatio: number;
  /** The Gramian's (no plant noise): the initial error's posterior over prior variance. */
  gramianRatio: number;
}
/** One DOF in one method family. */
export interface DofVerdict {
  dof: string;
  position: StateVerdict;
  velocity: StateVerdict;
  /** The force at the DOF; null in the force-free family (not estimated). */
  force: StateVerdict | null;
  /** Why the DOF is not fully observed, naming the sensors; null when it is. */
  reason: string | null;
}
/** One method family's Gramian and verdicts. */
export interface FamilyObservability {
  family: "forceStates" | "forceFree";
  /** The scenario's methods in this family. */
  methods: MethodName[];
  /** The method whose plant noise the recursion takes (errorEKF, errorEKF_CF), and that value. */
  representative: MethodName;
  plantNoise: number;
  states: number;
  rank: number;
  /** Of the prior-normalized Gramian; null when singular. */
  condition: number | null;
  dofs: DofVerdict[];
}
/** What observability answers (docs/ALGORITHMS.md, "Observability"). */
export interface Observability {
  /** The window (s) and its steps with readings. */
  window: number;
  readings: number;
  families: FamilyObservability[];
}
/** tuneScenario's options. */
export interface TuneOptions {
  /** The scenario's methods to tune; absent: all of them. */
  methods?: MethodName[];
  /** Called at most every 50 ms and once with (1, "done"); returning false cancels. */
  onProgress?: ProgressCallback;
  /** Aborting it cancels the tuning at its next run (the promise rejects with kind "cancelled"). */
  signal?: AbortSignal;
}
/** One value tried on the tuning seed. */
export interface TunedValue {
  value: number;
  /** null: its run failed. */
  score: number | null;
  failure?: string;
}
/** One field's search (docs/ALGORITHMS.md, "Tuning on any scenario"). */
export interface FieldTuning {
  tuned: "plantNoise" | "readingTime";
  unit: string;
  /** The scenario's own value; null: the tuned reading time of each sensor kind. */
  start: number | null;
  /** In the order tried: 5 coarse points, then up to 3 rounds of 2. */
  tried: TunedValue[];
  chosen: number;
}
/** One method's tuning. */
export interface MethodTuning {
  method: MethodName;
  plantNoise: FieldTuning;
  /** CEKF and CEKF_TR only. */
  readingTime?: FieldTuning;
  /** [seed, score or null if it failed] on the judging seeds 2-10. */
  judged: [number, number | null][];
  judgedScore: { mean: number; std: number; seeds: number[] } | null;
}
/** tuneScenario's result. */
export interface ScenarioTuning {
  /** "rmse": geometric mean of RMSE / RMSE_start (1: as good as the scenario's own values). */
  score: "rmse" | "nll";
  methods: MethodTuning[];
  /** Merge into the scenario: its values become each method's. */
  patch: { filter: { plantNoise: Partial<Record<MethodName, number>>; readingTime?: Partial<Record<"CEKF" | "CEKF_TR", number>> } };
  /** Scenario runs made. */
  runs: number;
}
