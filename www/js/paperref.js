// What the paper reports (ALGORITHMS.md section 10), used when the API's
// paperReference() does not say it in a shape the page knows.
export const PAPER_FALLBACK = {
  costRatios: {
    'four-bar': { errorEKF: 1, AerrorEKF: 1.82, AerrorEKF_SH: 2.41 },
    'five-bar': { errorEKF: 1, AerrorEKF: 1.92, AerrorEKF_SH: 2.62 },
  },
  // Table 4: four-bar, encoder: lag-1 autocorrelation of the innovation.
  table4: {
    errorEKF: 0.0034,
    shByMl: { 50: [0.056, 0.057], 250: [0.004, 0.004], 500: [0.0075, 0.0075] },
    note: 'AerrorEKF_SH: 0.056–0.057 with ML window 50, about 0.004 with 250 and 0.0075 with 500, almost independent of the SH window.',
  },
  // Table 5: five-bar, gyroscopes on the cranks (sensor 1, sensor 2).
  table5: {
    errorEKF: [0.824, 0.443],
    sh500ml500: [0.110, 0.059],
    sh50ml50: [0.628, 0.187],
  },
  windows: { sh: [50, 250, 500, 750], ml: [50, 250, 500] },
};

/** Reads the API's paperReference() where it has the same facts; falls back per item. */
export function paperRef(api) {
  const r = api ?? {};
  const pick = (...keys) => keys.map((k) => k.split('.').reduce((v, p) => v?.[p], r)).find((v) => v != null);
  return {
    costRatios: pick('costRatios', 'cost', 'costRatio') ?? PAPER_FALLBACK.costRatios,
    table4: pick('table4') ?? PAPER_FALLBACK.table4,
    table5: pick('table5') ?? PAPER_FALLBACK.table5,
    windows: pick('windows') ?? PAPER_FALLBACK.windows,
    raw: api,
  };
}
