// TypeScript definitions of the structured values of the wasm API: the
// scenario, a run and its result; appended to mbkf.d.ts with
// types-studies.d.ts (src/wasm/mod.rs includes both).
/** The paper's methods. */
export type MethodName = "errorEKF" | "AerrorEKF" | "AerrorEKF_SH" | "errorEKF_SHaug" | "AerrorEKF_SHaug" | "errorEKF_CF" | "errorEKF_EJ" | "DEKF" | "UKF" | "CEKF" | "CEKF_TR" | "SCKF";
/** A level the method does not estimate (docs/API.md, "Levels a method does not estimate"). */
export type NotEstimated = "not estimated";
/** The preset mechanisms: the paper's two, then mbkf's own. */
export type MechanismName = "four-bar" | "five-bar" | "pendulum" | "crank-rocker" | "heavy-five-bar" | "disc-crank-four-bar" | "watt-six-bar" | "slider-crank" | "offset-slider-crank" | "inverted-slider-crank";
/** The paper's named sensor sets, defined for any linkage from its DOF bars. */
export type SensorSetName = "encoder" | "gyro-crank" | "gyro-coupler" | "accelerometers" | "piston";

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
/** What a DOF's coordinate is: a bar's angle (rad, N m) or a slider's displacement along its fixed guide (m, N). */
export type DofKind = "angle" | "slider";
export interface DofSpec {
  /** An angle DOF: a bar with one fixed end, or a body whose first or second point is fixed. */
  bar?: string;
  /** A slider DOF: a slider on a fixed guide, instead of `bar`. */
  slider?: string;
  /** rad; default: the angle of the initial points. */
  angle?: number;
  /** A slider DOF's start, m along the guide's direction from `through`; default: the point's. */
  position?: number;
  /** rad/s (m/s for a slider DOF) */
  velocity?: number;
  /** N m s/rad (N s/m for a slider DOF) */
  damping?: number;
  /** N m (N for a slider DOF) */
  torque?: number;
}
/** A point sliding along a fixed guide (`through`, `direction`) or along the line of a bar's first two points (`bar`). */
export interface SliderSpec {
  name: string;
  /** The moving point that slides. */
  point: string;
  /** A fixed guide: a point of its line, m. */
  through?: [number, number];
  /** A fixed guide: its direction, not zero. */
  direction?: [number, number];
  /** A moving guide: a bar or body. */
  bar?: string;
  /** kg, the block's point mass at `point`; default 0. */
  mass?: number;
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
  sliders?: SliderSpec[];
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
  | { kind: "angularAccelerometer"; bar: string; /** rad/s^2 */ std?: number }
  /** A slider's displacement along its guide (m). */
  | { kind: "linearEncoder"; slider: string; /** m */ std?: number }
  | {
      kind: "sliderAccelerometer";
      /** along the slider's guide */
      slider: string;
      /** true (default): specific force; false: kinematic acceleration */
      gravity?: boolean;
      /** m/s^2 */
      std?: number;
    };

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
/** A filter value for every method (a number) or per method (an object keyed by method name; the others take their default). */
export type PerMethod<M extends string = MethodName> = number | Partial<Record<M, number>>;
export interface FilterParams {
  /** rad^2/s^4 (the errorEKF family) or rad^2/s^3 (the force-free methods); a number for every method or an object keyed by method name; absent: the preset's tuned value. */
  plantNoise?: PerMethod;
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
  /** s; CEKF and CEKF_TR: the reading intensity Rc = tau Rv of every sensor as the time tau, a number or per method; absent: the preset's per sensor kind (1 s, Rc = Rv, for a custom linkage). */
  readingTime?: PerMethod<"CEKF" | "CEKF_TR">;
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
  /** Each DOF's kind: "angle" (rad, rad/s, rad/s², N m) or "slider" (m, m/s, m/s², N); absent when every DOF is an angle. */
  dofKinds?: DofKind[];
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
  /** Time-averaged NEES and NIS over t >= warmup with their 95 % bands (docs/ALGORITHMS.md, "Consistency: NEES and NIS"). */
  consistency: Consistency;
  /** Lost track and inconsistent, each absent when it does not apply (docs/ALGORITHMS.md, "Lost track"). */
  flags: MethodFlags;
}
/** A time-averaged normalized squared error and its two-sided 95 % chi-square band. */
export interface Averaged {
  average: number;
  lower: number;
  upper: number;
  samples: number;
  /** The dimension of one sample (the mean when it varies). */
  dimension: number;
}
export interface Consistency {
  /** On the DOF blocks the method has, against the truth; absent without a truth. */
  nees?: Averaged;
  /** Of the corrections' innovations; absent without a correction. */
  nis?: Averaged;
}
export interface LostTrack {
  /** The DOF's name (labels.dofs). */
  dof: string;
  /** When the test first failed (s). */
  time: number;
  reason: string;
}
export interface MethodFlags {
  /** The estimate left the mechanism: its figures are not a working observer's and no ranking takes them. */
  lostTrack?: LostTrack;
  /** Why the NEES or the NIS lies outside its band. */
  inconsistent?: string;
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
  /** Rows off the grid of dt, applied at their nearest step. */
  offGrid: number;
  /** Readings replaced by a later one of the same sensor in the same step. */
  replaced: number;
  /** Intervals between steps with a reading over twice the most common one. */
  gaps: number;
  /** The longest interval between steps with a reading (s). */
  longestGap: number;
}

/** Options of `new LiveObserver(scenario, options)`. */
export interface LiveOptions {
  /** The method observed (default: the scenario's first). */
  method?: MethodName;
  /** Seconds of estimates the ring keeps (default 10; at most 64 MB of them). */
  historySeconds?: number;
}

/** `LiveObserver.pushMany(times, readings)`: what the batch did. */
export interface LivePushed {
  /** Steps completed by the batch. */
  steps: number;
  /** The rows skipped (as `push` would refuse them): their index in `times`, the field at fault (`times[i]`, `readings[i]`), why. */
  skipped: { index: number; path: string; message: string }[];
}

/** `LiveObserver.estimates()`: the ring, oldest step first. */
export interface LiveEstimates {
  /** `t`, `reading.<j>`, then the method's columns (`mbkf observe --history`'s names). */
  columns: string[];
  /** One series per column, over the steps the ring holds. */
  series: Float64Array[];
}

/** `LiveObserver.close()`: what the stream was. */
export interface LiveSummary {
  /** Steps observed: the step of the last reading. */
  steps: number;
  /** s */
  duration: number;
  /** Pushes accepted. */
  rows: number;
  /** Readings applied per sensor. */
  readings: number[];
  replaced: number;
  offGrid: number;
  gaps: number;
  longestGap: number;
  /** Pushes refused (a time going back, a bad value). */
  skipped: number;
  /** The method's RMSE after the warm-up: NaN, no truth is pushed. */
  methods: { method: MethodName; rmse: Rmse }[];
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
