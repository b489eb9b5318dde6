// The methods' colours and dashes: twelve methods told apart by colour and
// by line style. Two groups of six, each colour-blind safe on its own: the
// first in solid lines and plain bars (Okabe-Ito's six strong colours:
// errorEKF, AerrorEKF and AerrorEKF_SH keep the colours of the paper's
// figures), the second in dotted lines and hatched bars (Paul Tol's muted
// set, its pale sand left out: weak on white). Inside each group, every two
// colours stay apart under simulated protanopia, deuteranopia and
// tritanopia (tests/browser/palette.test.mjs; docs/PLAYGROUND.md,
// "Colours"). A method beyond these twelve takes the next free pair.

export const SOLID = ['#0072B2', '#E69F00', '#009E73', '#CC79A7', '#D55E00', '#56B4E9'];
export const DOTTED = ['#332288', '#882255', '#999933', '#AA4499', '#44AA99', '#117733'];
/** The dash of the dotted group's lines (CSS px at width 1). */
export const DOT = [2, 3];

/** Every method in presets().methodDetails order: [name, colour, dotted]. */
const ORDER = [
  'errorEKF',
  'AerrorEKF',
  'AerrorEKF_SH',
  'errorEKF_SHaug',
  'AerrorEKF_SHaug',
  'errorEKF_CF',
  'errorEKF_EJ',
  'DEKF',
  'UKF',
  'CEKF',
  'CEKF_TR',
  'SCKF',
];

const styles = new Map();
ORDER.forEach((name, i) => styles.set(name, styleAt(i)));

function styleAt(i) {
  const k = i % 12;
  return k < 6 ? { color: SOLID[k], dotted: false } : { color: DOTTED[k - 6], dotted: true };
}

/** {color, dotted} of a method; an unknown name gets the next free pair. */
export function methodStyle(name) {
  if (!styles.has(name)) styles.set(name, styleAt(styles.size));
  return styles.get(name);
}

/**
 * The dash of a method's line: none or DOT for its forward estimate;
 * `smoothed`: its smoother's, long dashes (with a dot between them for the
 * dotted group), so that the two stay apart.
 */
export function methodDash(name, smoothed = false) {
  const { dotted } = methodStyle(name);
  if (smoothed) return dotted ? [7, 3, 2, 3] : [7, 4];
  return dotted ? DOT : undefined;
}

/** Whether `name` is a method's (one of the twelve, or one painted at start-up). */
export const isMethodName = (name) => styles.has(name);
