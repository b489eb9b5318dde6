// Shared set-up of the browser tests: build dist/ (fast when up to date),
// serve it with scripts/serve.mjs on a free port, drive Debian's Chromium
// with playwright-core, and collect console errors per page.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync, existsSync, statSync, readdirSync, cpSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { before, after } from 'node:test';
import { launchChromium, serveInChild } from '../../scripts/browser-harness.mjs';

export const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const SHOTS = join(ROOT, 'artifacts', 'screenshots');

let snapshot = null;

/**
 * Builds dist/ (fast when up to date) and copies it to a private folder:
 * dist/ is shared, and a rebuild by someone else during the tests must not
 * change what they serve. Returns that folder.
 */
export function buildSite() {
  if (!(process.env.MBKF_SKIP_BUILD === '1' && existsSync(join(ROOT, 'dist', 'pkg', 'mbkf_bg.wasm')))) {
    execFileSync(join(ROOT, 'scripts', 'build-site.sh'), { cwd: ROOT, stdio: ['ignore', 'inherit', 'inherit'] });
  }
  snapshot = mkdtempSync(join(tmpdir(), 'mbkf-site-'));
  cpSync(join(ROOT, 'dist'), snapshot, { recursive: true });
  process.once('exit', () => rmSync(snapshot, { recursive: true, force: true }));
  return snapshot;
}

/** A scenario as the page's `#s=` value (JSON, base64url). */
export const b64 = (obj) => Buffer.from(JSON.stringify(obj)).toString('base64url');

/**
 * The set-up every browser test file shares, as node:test hooks of the
 * file: before its tests build and snapshot dist/, serve it, launch
 * Chromium (and, with `api`, load the wasm API under Node); after them
 * close and stop everything, then call `onClose`. Returns the handles
 * (filled in once the hooks ran) and `open(path)`, a page at the served
 * site's `path` (for example `#view=paper`).
 */
export function playground({ api = false, onClose } = {}) {
  const env = {
    server: null,
    browser: null,
    api: null,
    get url() {
      return env.server.url;
    },
    open: (path = '') => openPage(env.browser.context, `${env.server.url}${path}`),
  };
  before(
    async () => {
      buildSite();
      env.server = await startServer();
      env.browser = await launch();
      if (api) env.api = await nodeApi();
    },
    { timeout: 900_000 },
  );
  after(async () => {
    await env.browser?.close();
    await env.server?.stop();
    await onClose?.();
  });
  return env;
}

/** Shows a view by its tab and waits until it has drawn. */
export async function showView(page, id) {
  await page.click(`#tab-${id}`);
  await page.waitForSelector(`#view-${id}:not([hidden])[data-drawn="1"]`);
}

/** Starts scripts/serve.mjs on a free port; resolves {url, stop}. */
export function startServer(dir = snapshot ?? join(ROOT, 'dist'), env = {}) {
  return serveInChild(dir, env);
}

/** Chromium as every browser test uses it (downloads accepted, for the export tests). */
export function launch() {
  return launchChromium({ acceptDownloads: true });
}

/** A new page that records console errors, page errors and failed requests. */
export async function openPage(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => errors.push(`requestfailed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => {
    if (r.status() >= 400) errors.push(`http ${r.status()}: ${r.url()}`);
  });
  page.errors = errors;
  if (url) await page.goto(url);
  return page;
}

/**
 * Waits until the page has finished `n` runs (perf.runs.length >= n), or
 * has settled on a failure: body[data-state] failed or fatal with no form
 * check going on and no automatic run scheduled (www/js/state.js
 * setPageState), so that the failure of an earlier run does not count.
 */
export async function waitForRuns(page, n = 1, timeout = 90_000) {
  await page.waitForFunction(
    (k) => {
      const d = document.body.dataset;
      const failed = (d.state === 'failed' || d.state === 'fatal') && d.form !== 'checking' && d.autorun !== 'scheduled';
      return window.__mbkf && (window.__mbkf.runs.length >= k || failed);
    },
    n,
    { timeout, polling: 100 },
  );
  if ((await page.evaluate(() => window.__mbkf.runs.length)) >= n) return;
  const text = await page.evaluate(() => `${document.querySelector('#run-error')?.textContent} ${document.querySelector('#notices')?.textContent}`);
  throw new Error(`the run failed: ${text}`);
}

/** Waits for body[data-state] to be `state` (www/js/state.js setPageState). */
export async function waitForState(page, state, timeout = 90_000) {
  await page.waitForSelector(`body[data-state="${state}"]`, { state: 'attached', timeout });
}

export async function waitReady(page) {
  await page.waitForFunction(() => window.__mbkf?.ready === true, null, { timeout: 30_000 });
}

/** The RMSE values shown in the summary strip: {method: {position, ...}}. */
export function summary(page) {
  return page.evaluate(() =>
    Object.fromEntries(
      [...document.querySelectorAll('#summary .method-card')].map((c) => [
        c.dataset.method,
        Object.fromEntries([...c.querySelectorAll('[data-testid^="rmse-"]')].map((d) => [d.dataset.testid.replace('rmse-', ''), Number(d.dataset.value)])),
      ]),
    ),
  );
}

/**
 * How much each canvas of a view has drawn: the number of saturated
 * (coloured) pixels, i.e. data series and not axes or grid lines.
 */
export function coloredPixels(page, selector) {
  return page.evaluate(
    (sel) =>
      [...document.querySelectorAll(`${sel} canvas`)].map((c) => {
        const ctx = c.getContext('2d');
        if (!ctx || !c.width || !c.height) return 0;
        const { data } = ctx.getImageData(0, 0, c.width, c.height);
        let n = 0;
        for (let i = 0; i < data.length; i += 16) {
          const [r, g, b, a] = [data[i], data[i + 1], data[i + 2], data[i + 3]];
          if (a < 128) continue;
          const mx = Math.max(r, g, b),
            mn = Math.min(r, g, b);
          if (mx - mn > 60) n++;
        }
        return n;
      }),
    selector,
  );
}

export async function screenshot(page, name, locator) {
  mkdirSync(SHOTS, { recursive: true });
  const path = join(SHOTS, `${name}.png`);
  if (locator) await page.locator(locator).screenshot({ path });
  else await page.screenshot({ path, fullPage: true });
  return path;
}

/** Sets a text field like a user: select all, type, and let the page react. */
export async function typeInto(page, selector, text) {
  const el = page.locator(selector);
  await el.click();
  await el.fill(text);
}

/**
 * The `mbkf` CLI built from the current sources: a release or debug binary
 * newer than src/, else a release build made now (cargo build --release
 * --bin mbkf; a stale binary could disagree with the wasm for reasons that
 * are not the page's).
 */
export function cli() {
  const newest = (dir) =>
    readdirSync(dir, { withFileTypes: true, recursive: true })
      .filter((e) => e.isFile())
      .reduce((t, e) => Math.max(t, statSync(join(e.parentPath ?? e.path, e.name)).mtimeMs), 0);
  const src = Math.max(newest(join(ROOT, 'src')), statSync(join(ROOT, 'Cargo.toml')).mtimeMs);
  for (const kind of ['release', 'debug']) {
    const bin = join(ROOT, 'target', kind, 'mbkf');
    try {
      if (statSync(bin).mtimeMs > src) return bin;
    } catch {
      /* not built */
    }
  }
  execFileSync('cargo', ['build', '--release', '--quiet', '--bin', 'mbkf'], { cwd: ROOT, stdio: ['ignore', 'inherit', 'inherit'] });
  return join(ROOT, 'target', 'release', 'mbkf');
}

/**
 * The wasm API under Node (the npm package's Node entry that
 * scripts/build-pkg.sh put in www/pkg with the page's wasm): the page's
 * numbers computed again without the page.
 */
export const nodeApi = () => import(join(ROOT, 'www', 'pkg', 'node.js'));

/**
 * A number as the page's tables show it (three significant digits; ×10ⁿ
 * below 1e-3 and from 1e5; a real minus sign), written out here from that
 * rule rather than imported from www/js/format.js.
 */
export function shown3(v) {
  const minus = (t) => t.replace(/^-/, '\u2212');
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a < 1e-3 || a >= 1e5) {
    const [m, e] = v.toExponential(2).split('e');
    const sup = {
      '-': '\u207b',
      '+': '',
      0: '\u2070',
      1: '\u00b9',
      2: '\u00b2',
      3: '\u00b3',
      4: '\u2074',
      5: '\u2075',
      6: '\u2076',
      7: '\u2077',
      8: '\u2078',
      9: '\u2079',
    };
    return `${minus(m)}\u00d710${[...e].map((c) => sup[c]).join('')}`;
  }
  return minus(String(Number(v.toPrecision(3))));
}

let axeSource = null;

/**
 * axe-core's run on the page as it is now: {violations: ["rule (impact):
 * element: why", ...], passes: [rule ids]}. The page's CSP (script-src
 * 'self', no inline script) refuses an injected <script> (addScriptTag), so
 * axe's source is evaluated through the DevTools protocol, which the CSP
 * does not govern: the page is checked with its real policy.
 */
export async function axe(page) {
  axeSource ??= readFileSync(join(ROOT, 'node_modules', 'axe-core', 'axe.min.js'), 'utf8');
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) await page.evaluate(axeSource);
  return page.evaluate(async () => {
    const r = await window.axe.run(document);
    return {
      violations: r.violations.flatMap((v) => v.nodes.map((n) => `${v.id} (${v.impact}): ${n.target.join(' ')}: ${n.failureSummary.replace(/\s+/g, ' ')}`)),
      passes: r.passes.map((p) => p.id),
    };
  });
}
