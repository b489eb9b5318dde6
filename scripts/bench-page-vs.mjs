#!/usr/bin/env node
// Two built sites side by side in headless Chromium, for the page's targets
// as ratios (docs/PERFORMANCE.md): a benchmark, not a test.
//
//   node scripts/bench-page-vs.mjs [--repeat 3] OLD_DIST NEW_DIST
//
// An older commit's page has none of the state attributes that
// scripts/bench-page.mjs waits on, so this one reads what every version of
// the page shows: (a) the click on #run to the status line's next
// "Done in ..." and (b) the click on the Paper view's "Run the paper's
// study" to its "Done: N jobs in ...", both in the page's clock (a
// MutationObserver). The sites alternate, each repeat on a fresh Chromium
// profile, so that a slow spell of this shared machine falls on both; the
// ratio of the medians is printed. Build an old site with
// `git worktree add /tmp/old COMMIT && (cd /tmp/old && ./scripts/setup.sh && ./scripts/build-site.sh)`.
import { loadavg } from 'node:os';
import { launchChromium, serveInChild } from './browser-harness.mjs';

const argv = process.argv.slice(2);
const at = argv.indexOf('--repeat');
const repeat = at >= 0 ? Number(argv[at + 1]) : 3;
const dirs = at >= 0 ? argv.filter((_, i) => i !== at && i !== at + 1) : argv;
if (dirs.length !== 2 || !Number.isInteger(repeat) || repeat < 1) {
  console.error('usage: node scripts/bench-page-vs.mjs [--repeat N] OLD_DIST NEW_DIST');
  process.exit(2);
}
const TIMEOUT_MS = 900_000;

/**
 * Clicks the first of `buttons` (a selector) whose text matches `label`
 * and resolves the milliseconds until `scope`'s text matches `pattern` and
 * differs from what it was at the click.
 */
function timeClick(page, buttons, label, scope, pattern) {
  return page.evaluate(
    ([buttons, label, scope, pattern]) =>
      new Promise((resolve) => {
        const el = document.querySelector(scope);
        const re = new RegExp(pattern);
        const before = el.textContent;
        const t0 = performance.now();
        const watch = new MutationObserver(() => {
          if (re.test(el.textContent) && el.textContent !== before) {
            watch.disconnect();
            resolve(performance.now() - t0);
          }
        });
        watch.observe(el, { childList: true, subtree: true, characterData: true });
        [...document.querySelectorAll(buttons)].find((b) => new RegExp(label).test(b.textContent)).click();
      }),
    [buttons, label, scope, pattern],
  );
}

async function measure(url) {
  const browser = await launchChromium();
  try {
    const page = await browser.context.newPage();
    await page.goto(url);
    await page.waitForFunction(() => /^Done in/.test(document.querySelector('#status')?.textContent ?? ''), null, { timeout: TIMEOUT_MS });
    const run = await timeClick(page, '#run', '', '#status', '^Done in');
    await page.goto(`${url}?view=paper`);
    const ready = () => [...document.querySelectorAll('#view-paper button')].some((b) => /Run the paper/.test(b.textContent) && !b.disabled);
    await page.waitForFunction(ready, null, { timeout: TIMEOUT_MS });
    const paper = await timeClick(page, '#view-paper button', 'Run the paper', '#view-paper', 'Done: \\d+ jobs');
    return { run: run / 1000, paper: paper / 1000 };
  } finally {
    await browser.close();
  }
}

const servers = await Promise.all(dirs.map((d) => serveInChild(d)));
const results = dirs.map(() => ({ run: [], paper: [] }));
const load = [loadavg()[0]];
try {
  for (let k = 0; k < repeat; k++) {
    for (let i = 0; i < dirs.length; i++) {
      const r = await measure(servers[i].url);
      results[i].run.push(r.run);
      results[i].paper.push(r.paper);
      load.push(loadavg()[0]);
      console.error(`bench-page-vs: ${dirs[i]} repeat ${k + 1}: run ${r.run.toFixed(2)} s, paper ${r.paper.toFixed(2)} s`);
    }
  }
} finally {
  await Promise.all(servers.map((s) => s.stop()));
}
const median = (a) => {
  const s = [...a].sort((x, y) => x - y);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};
const fmt = (a) => `${Math.min(...a).toFixed(2)} / ${median(a).toFixed(2)}`;
console.log(
  `Headless Chromium, ${repeat} alternating repeat(s), load ${Math.min(...load).toFixed(1)}-${Math.max(...load).toFixed(1)}; seconds, best / median:\n`,
);
console.log('| site | (a) default run, click to "Done in" | (b) Paper study, click to "Done: N jobs" |');
console.log('| --- | ---: | ---: |');
dirs.forEach((d, i) => console.log(`| ${d} | ${fmt(results[i].run)} | ${fmt(results[i].paper)} |`));
console.log(
  `| new / old (medians) | ${(median(results[1].run) / median(results[0].run)).toFixed(2)} | ${(median(results[1].paper) / median(results[0].paper)).toFixed(2)} |`,
);
