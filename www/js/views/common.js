// Pieces shared by the views, and the contract every view module keeps.
import { h } from '../dom.js';

/**
 * What a view module exports (one object, listed in tabs.js VIEWS).
 * @typedef {object} View
 * @property {string} id the tab's id, also `?view=` in the URL
 * @property {string} title the tab's text
 * @property {string[]} [params] the URL parameters (in the hash) the view
 *   owns, besides `view` and `s`
 * @property {boolean} [needsResult] false: drawn once at start, without a
 *   result (the studies); otherwise drawn for each new result
 * @property {(el: HTMLElement, ctx: ViewContext) => ViewInstance} render
 *   fills `el` (the view's panel); charts are created in later tasks
 *   (plot.js ChartSet), and tabs.js sets `el.dataset.drawn = '1'` once the
 *   last of them is drawn
 */

/**
 * What `render` returns: the hooks the page calls (tabs.js, runs.js).
 * @typedef {object} ViewInstance
 * @property {() => void} [destroy] before the view is drawn for another
 *   result: free charts, stop timers
 * @property {() => void} [show] the view's tab became visible
 * @property {() => void} [hide] the tab was left, or a run started
 */

/**
 * What tabs.js gives a view. Read-only: a view changes the page only
 * through the functions here.
 * @typedef {object} ViewContext
 * @property {object} result the displayed RunResult (null for views with
 *   needsResult: false)
 * @property {object} meta the API's metadata (meta.js normalizeMeta)
 * @property {object} submitted the scenario of the result, as sent
 * @property {boolean} still embed mode with ?play=0: no animation
 * @property {boolean} embed
 * @property {() => object} currentScenario the form's scenario now
 * @property {(r: object) => boolean} isCurrent whether `r` is still the displayed result
 * @property {(scenario: object) => Promise<{path: string, message: string}[]>} validate
 * @property {(scenario: object) => Promise<object>} runOnOneWorker a run's
 *   summaries with every method in sequence on one worker
 * @property {object} saved what this view saved last (frozen; {} at first)
 * @property {(patch: object) => void} save keeps `patch` for the view's
 *   next render (preferences that outlive a result)
 * @property {() => Record<string, string>} params the view's URL parameters
 *   (those its `params` names) as the page's URL has them, unchecked
 * @property {(patch: Record<string, string | null>) => void} setParams sets
 *   (null: removes) the view's URL parameters; every URL the page writes
 *   (its own, the share links) keeps them
 * @property {(text: string, kind?: 'info' | 'warn' | 'error') => void} notice
 *   a message at the top of the page
 */

/** A draw hook that shades the warm-up and marks the onset of a fault. */
export function timeDecor(scenario) {
  const warm = scenario.warmup ?? 0;
  const onset = scenario.modelErrors?.onset?.time;
  return (u, c) => {
    const top = u.bbox.top,
      hgt = u.bbox.height;
    const px = (v) => u.valToPos(v, 'x', true);
    c.save();
    if (warm > 0) {
      const a = Math.max(u.bbox.left, px(0)),
        b = Math.min(u.bbox.left + u.bbox.width, px(warm));
      if (b > a) {
        c.fillStyle = 'rgba(0,0,0,0.05)';
        c.fillRect(a, top, b - a, hgt);
        if (b - a > 60) {
          c.fillStyle = '#777';
          c.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
          c.textBaseline = 'top';
          c.fillText('warm-up', a + 4 * devicePixelRatio, top + 4 * devicePixelRatio);
        }
      }
    }
    if (onset != null) {
      const x = px(onset);
      if (x >= u.bbox.left && x <= u.bbox.left + u.bbox.width) {
        c.strokeStyle = '#D55E00';
        c.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
        c.lineWidth = 1.5 * devicePixelRatio;
        c.beginPath();
        c.moveTo(x, top);
        c.lineTo(x, top + hgt);
        c.stroke();
        c.fillStyle = '#D55E00';
        c.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
        c.textBaseline = 'top';
        c.fillText('fault', x + 4 * devicePixelRatio, top + 4 * devicePixelRatio);
      }
    }
    c.restore();
  };
}

/** A note for an empty view. */
export const emptyNote = (text) => h('p', { class: 'empty-view', text });

/** A segmented toggle; returns {el, value()}. */
export function segmented(name, options, value, onPick) {
  let current = value;
  const buttons = options.map(([v, text]) => {
    const b = h('button', { type: 'button', class: 'seg', 'aria-pressed': String(v === value), text });
    b.addEventListener('click', () => {
      current = v;
      for (const x of buttons) x.setAttribute('aria-pressed', String(x === b));
      onPick(v);
    });
    return b;
  });
  return { el: h('div', { class: 'segmented', role: 'group', 'aria-label': name }, buttons), value: () => current };
}
