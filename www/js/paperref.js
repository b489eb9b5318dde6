// What the paper reports, in the shape of the API's paperReference()
// (src/study.rs `PaperReference`). The page uses the API's value when it
// has one and these same numbers (the paper's Tables 4-5 and Figure 16)
// otherwise.
const FALLBACK = {
  sweeps: [
    {
      table: 'Table 4', mechanism: 'four-bar', sensors: 'encoder',
      shWindows: [50, 250, 500, 750], mlWindows: [50, 250, 500],
      // AerrorEKF_SH, [sensor][sh][ml]
      lag1: [[[0.0566, 0.0038, 0.0075], [0.0567, 0.0040, 0.0080], [0.0559, 0.0038, 0.0074], [0.0563, 0.0038, 0.0074]]],
      errorEkfLag1: [0.0034],
      decimals: 4,
    },
    {
      table: 'Table 5', mechanism: 'five-bar', sensors: 'gyro-crank',
      shWindows: [50, 250, 500, 750], mlWindows: [50, 250, 500],
      lag1: [
        [[0.628, 0.135, 0.116], [0.222, 0.126, 0.113], [0.221, 0.126, 0.110], [0.221, 0.126, 0.110]],
        [[0.187, 0.064, 0.056], [0.109, 0.067, 0.061], [0.108, 0.065, 0.059], [0.108, 0.064, 0.059]],
      ],
      errorEkfLag1: [0.824, 0.443],
      decimals: 3,
    },
  ],
  costRatios: [
    { mechanism: 'four-bar', method: 'AerrorEKF', ratio: 1.82 },
    { mechanism: 'five-bar', method: 'AerrorEKF', ratio: 1.92 },
    { mechanism: 'four-bar', method: 'AerrorEKF_SH', ratio: 2.41 },
    { mechanism: 'five-bar', method: 'AerrorEKF_SH', ratio: 2.62 },
  ],
  encoderStd: 1.745e-2,
  shWindow: 500,
  mlWindow: 500,
};

/** The paper's reference values: the API's where it gives them. */
export function paperRef(api) {
  const r = api && typeof api === 'object' ? api : {};
  const sweeps = Array.isArray(r.sweeps) && r.sweeps.length ? r.sweeps : FALLBACK.sweeps;
  const costRatios = Array.isArray(r.costRatios) && r.costRatios.length ? r.costRatios : FALLBACK.costRatios;
  return {
    sweeps,
    costRatios,
    encoderStd: r.encoderStd ?? FALLBACK.encoderStd,
    shWindow: r.shWindow ?? FALLBACK.shWindow,
    mlWindow: r.mlWindow ?? FALLBACK.mlWindow,
    windows: { sh: sweeps[0].shWindows, ml: sweeps[0].mlWindows },
    /** The paper's cost ratio of a method on a mechanism (1 for errorEKF). */
    cost(mechanism, method) {
      if (method === 'errorEKF') return costRatios.some((c) => c.mechanism === mechanism) ? 1 : null;
      return costRatios.find((c) => c.mechanism === mechanism && c.method === method)?.ratio ?? null;
    },
    sweep(mechanism, sensors) {
      return sweeps.find((s) => s.mechanism === mechanism && s.sensors === sensors) ?? null;
    },
  };
}
