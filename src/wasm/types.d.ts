// TypeScript definitions of the structured values of the wasm API,
// appended to mbkf.d.ts (src/wasm/mod.rs includes this file).
/** The paper's methods. */
export type MethodName = "errorEKF" | "AerrorEKF" | "AerrorEKF_SH" | "errorEKF_SHaug" | "AerrorEKF_SHaug" | "errorEKF_CF" | "errorEKF_EJ" | "DEKF" | "UKF" | "CEKF" | "CEKF_TR" | "SCKF";
/** A level the method does not estimate (docs/API.md, "Levels a method does not estimate"). */
export type NotEstimated = "not estimated";
/** The preset mechanisms: the paper's two, then mbkf's own. */
export type MechanismName = "four-bar" | "five-bar" | "pendulum" | "crank-rocker" | "heavy-five-bar" | "disc-crank-four-bar" | "watt-six-bar";
/** The paper's named sensor sets, defined for any linkage from its DOF bars. */
export type SensorSetName = "encoder" | "gyro-crank" | "gyro-coupler" | "accelerometers";

export interface PointSpec {
  name: string;
  /** m; for a moving point, the initial guess for assembly. */
  x: number;
  y: number;
  fixed?: boolean;
}
export interface BarSpec {
  name: string;
  from: string;
  to: string;
  /** kg */
  mass: number;
  /** m; default: the distance between the initial points. */
  length?: number;
}
/** A rigid body of two or more points; frame: origin points[0], x towards points[1]. */
export interface BodySpec {
  name: string;
  /** At least two point names, at most one of them fixed. */
  points: string[];
  /** kg */
  mass: number;
  /** m, between points[0] and points[1]; default: the described distance. */
  length?: number;
  /** [along, across] in m, in the body's frame; default: the outline's centre. */
  centre?: [number, number];
  /** kg m^2 about the centre; default: the outline's (m l^2 / 12 for two points). */
  inertia?: number;
}
export interface DofSpec {
  /** A bar with one fixed end, or a body whose first or second point is fixed. */
  bar: string;
  /** rad; default: the angle of the initial points. */
  angle?: number;
  /** rad/s */
  velocity?: number;
  /** N m s/rad */
  damping?: number;
  /** N m */
  torque?: number;
}
/** A planar linkage of uniform slender bars and rigid bodies. */
export interface LinkageDescription {
  name?: string;
  /** m/s^2, default [0, -9.81]. */
  gravity?: [number, number];
  points: PointSpec[];
  bars: BarSpec[];
  bodies?: BodySpec[];
  dofs: DofSpec[];
}

export type SensorSpec =
  | { kind: "encoder"; /** 0-based DOF index */ dof: number; /** rad */ std?: number }
  | { kind: "gyroscope"; bar: string; /** rad/s */ std?: number }
  | {
      kind: "accelerometer";
      bar: string;
      /** m from the bar's `from` point */
      distance: number;
      /** m normal to the bar, +90 degrees from its direction; default 0 */
      offsetAcross?: number;
      /** rad from the bar direction (0 along, pi/2 normal) */
      axisAngle: number;
      /** true (default): specific force; false: kinematic acceleration */
      gravity?: boolean;
      /** m/s^2 */
      std?: number;
    }
  | { kind: "inclinometer"; bar: string; /** rad */ std?: number }
  | {
      kind: "marker" | "markerVelocity";
      /** a linkage point, or */
      point?: string;
      /** a point of a bar: distance m along it from its `from` point, offsetAcross m normal to it */
      bar?: string;
      distance?: number;
      offsetAcross?: number;
      axis: "x" | "y";
      /** m (marker) or m/s (markerVelocity) */
      std?: number;
    }
  | { kind: "angularAccelerometer"; bar: string; /** rad/s^2 */ std?: number };

export interface BarError {
  /** A bar or a body. */
  bar: string;
  massScale?: number;
  lengthScale?: number;
  /** Bodies only: with the mass factor and the length factor squared. */
  inertiaScale?: number;
}
export interface Onset {
  /** s */
  time: number;
  /** N m s/rad */
  damping?: number;
  /** N m */
  torque?: number;
}
export interface ModelErrors {
  /** Model gravity minus true gravity along y (m/s^2). */
  gravity?: number;
  /** rad */
  initialAngle?: number;
  /** rad/s */
  initialVelocity?: number;
  bars?: BarError[];
  /** N m s/rad, in the real mechanism only */
  damping?: number;
  /** N m, in the real mechanism only */
  torque?: number;
  onset?: Onset;
}
export interface FilterParams {
  /** rad^2/s^4; absent: the preset's tuned value. */
  plantNoise?: number;
  initialCovariance?: number;
  mlWindow?: number;
  shWindow?: number;
  initialPsi?: number;
  shThreshold?: number;
  /** AerrorEKF_SH's rule for psi: "paper" (default, Eqs. 21-23) or "robust" (presets().shapingRules). */
  shapingRule?: "paper" | "robust";
  /** The augmented shaping filter (errorEKF_SHaug, AerrorEKF_SHaug): window of the weights. */
  shAugWindow?: number;
  shAugInitialWeight?: number;
  /** rad^2/s^4 per DOF; absent: the preset's. */
  shAugNoise?: number[];
  shAugInitialCovariance?: number;
  /** s; CEKF and CEKF_TR: the reading intensity Rc = tau Rv of every sensor as the time tau; absent: the preset's per sensor kind (1 s, Rc = Rv, for a custom linkage). */
  readingTime?: number;
}
/** A three-simulation scenario: every field has a default (the paper's). */
export interface Scenario {
  mechanism?: MechanismName | (string & {}) | LinkageDescription;
  sensors?: SensorSetName | (string & {}) | SensorSpec[];
  methods?: MethodName[];
  modelErrors?: ModelErrors;
  /** s */
  dt?: number;
  /** s */
  duration?: number;
  /** s */
  warmup?: number;
  /** u32 */
  seed?: number;
  sampleEvery?: number;
  filter?: FilterParams;
  /** Also run the fixed-interval smoother of each method that has one (methodDetails' `smooths`) after its forward pass; default false. */
  smooth?: boolean;
}

/** One problem with an input, located by a field path such as `filter.mlWindow`. */
export interface FieldError {
  path: string;
  message: string;
}
/** What checkLinkage answers: a linkage description checked before any run. */
export interface LinkageCheck {
  /** The core's problems, paths inside the description (`bars[2].from`); "" for an assembly failure. */
  problems: FieldError[];
  /** Valid, and assembles at its initial DOF angles. */
  assembles: boolean;
  /** Moving points as the core counts them (a valid description), else null. */
  moving: number | null;
  /** Every point at the assembled initial position (m), when it assembles; else null. */
  points: { name: string; x: number; y: number; fixed: boolean }[] | null;
}
/** What every function of mbkf throws. */
export interface MbkfError extends Error {
  kind: "invalid" | "parse" | "numerical" | "cancelled" | "internal";
  /** For "invalid" and "parse": every problem. */
  problems?: FieldError[];
}
/** Called at most every 50 ms, and once with (1, "done"); return false to cancel. */
export type ProgressCallback = (fraction: number, stage: string) => boolean | void;

export interface Labels {
  dofs: string[];
  sensors: string[];
  sensorUnits: string[];
  coordinates: string[];
}
export interface Rmse {
  /** rad, per DOF */
  position: number[];
  /** rad/s */
  velocity: number[];
  /** rad/s^2 */
  acceleration: number[];
  /** N m; "not estimated" for a method without force states */
  force: number[] | NotEstimated;
}
export interface Whiteness {
  lag1Autocorrelation: number[];
  ksDistance: number[];
  band: number[];
  samples: number;
}
export interface MethodSummary {
  method: MethodName;
  rmse: Rmse;
  innovation: Whiteness;
  /** Wall time of the observer loop alone (s). */
  observerSeconds: number;
  /** Relative to errorEKF's, when errorEKF ran. */
  costRatio?: number;
  /** The plant noise it started with, per DOF, in its unit (methodDetails' plantNoiseUnit). */
  plantNoise: number[];
  /** What the method leaves of the constraints over t >= warmup (SCKF only): the largest |Phi| and |Phi_q qd| at any step, and their RMS over constraints and steps. */
  constraintResidual?: ConstraintResidualSummary;
  /** The fixed-interval smoother's results, when the run smoothed and the method has a smoother (methodDetails' `smooths`); absent otherwise. */
  smoothed?: SmoothedSummary;
}
/** What the smoother gives of a run. */
export interface SmoothedSummary {
  /** The smoothed estimates' RMSE over the same steps as the filter's (force "not estimated" where the filter's is). */
  rmse: Rmse;
  /** Wall time of the backward pass (s). */
  seconds: number;
}
/** A method's smoothed series at the same recorded steps as its filtered ones. */
export interface SmoothedHistory {
  /** Position, velocity, acceleration and (where estimated) force per DOF; `coordinates` is empty. */
  motion: Motion;
  /** Diagonal of the smoothed covariance per state (3g; NaN where the filter has no state). */
  covariance: Float64Array[];
}
export interface ConstraintResidualSummary {
  positionMax: number;
  positionRms: number;
  velocityMax: number;
  velocityRms: number;
}
/** Per-DOF series (one Float64Array per DOF) at the recorded steps. */
export interface Motion {
  position: Float64Array[];
  velocity: Float64Array[];
  acceleration: Float64Array[];
  /** Truth: the reference force; a method: its estimate; model: empty. */
  force: Float64Array[];
  /** Every coordinate of q (labels.coordinates). */
  coordinates: Float64Array[];
}
export interface Periodogram {
  /** cycles per sample */
  frequencies: Float64Array;
  values: Float64Array;
  band: number;
  ksDistance: number;
}
export interface MethodHistory {
  method: MethodName;
  motion: Motion;
  /** Per sensor; NaN at steps without a reading. */
  innovation: Float64Array[];
  /** Per DOF. */
  plantNoise: Float64Array[];
  /** Per state (3g). */
  psi: Float64Array[];
  /** Diagonal of P per state (3g). */
  covariance: Float64Array[];
  /** Per sensor. */
  periodograms: (Periodogram | null)[];
  /** The smoother's series, when the method smoothed; absent otherwise. */
  smoothed?: SmoothedHistory;
}
export interface History {
  stride: number;
  time: Float64Array;
  truth: Motion;
  model: Motion;
  methods: MethodHistory[];
}
/** A method that failed during a run (the others' results are kept). */
export interface MethodFailure {
  method: MethodName;
  /** s */
  time: number;
  reason: string;
}
export interface RunResult {
  scenario: Scenario;
  labels: Labels;
  /** The methods that completed. */
  methods: MethodSummary[];
  /** The methods that failed numerically, with when and why. */
  failures: MethodFailure[];
  /** The sensors read (a named set as the core expands it). */
  sensors: SensorSpec[];
  history: History;
}

/** What observeReadings read (docs/READINGS.md). */
export interface ReadingsInfo {
  /** Rows of the file. */
  rows: number;
  /** Steps observed: the step of the last row. */
  steps: number;
  /** The time of the last row (s): the run's duration. */
  duration: number;
  /** Readings per sensor. */
  readings: number[];
  /** The truth columns given (gt.<dof>.<quantity>); none: every RMSE is NaN. */
  truthColumns: string[];
}
/**
 * observeReadings' result: runScenario's, with RMSE NaN where the file gives no truth, truth
 * histories only for the quantities it gives (empty arrays otherwise, no coordinates), and what was read.
 */
export interface ObservedRun extends RunResult {
  readings: ReadingsInfo;
}

/** Options of runScenario and observeReadings. */
export interface RunOptions {
  /** Samples kept per history series, 2 ..= limits.maxHistoryPoints (default the maximum). */
  maxPoints?: number;
  /**
   * runScenario: `false` skips the model's open-loop simulation (its only
   * use is `history.model`, then empty series); the methods' results are the
   * same. Default true.
   */
  openLoop?: boolean;
  /** Replaces the scenario's `smooth` field when given (runScenario and observeReadings). */
  smooth?: boolean;
}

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
  type: "integer" | "number" | "bar" | "point" | "choice" | "boolean";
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
/** One quantity of one DOF: its verdict and the posterior over prior variance. */
export interface StateVerdict {
  verdict: ObservabilityVerdict;
  varianceRatio: number;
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
