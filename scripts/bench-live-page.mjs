#!/usr/bin/env node
// Does the page's Live source keep up with 1,000 readings a second? A
// benchmark for docs/PERFORMANCE.md ("The page's Live source"), not a test.
//
//   ./scripts/build-site.sh && node scripts/bench-live-page.mjs [--seconds 30] [--rate 1000] [--dir dist]
//
// The five-bar (preset sensors) with errorEKF at dt = 1 / rate: its
// simulated readings (the wasm API's readingsCsv under Node, the truth
// columns dropped) are streamed by a WebSocket server at their own times,
// `rate` lines a second in messages every 10 ms, into the page's Live
// panel in headless Chromium. Every second it samples the steps the page
// has observed against the readings sent (the lag, s); at the end the
// main thread's longest task (PerformanceObserver "longtask") during the
// stream, the page's heap, and the steps observed per second of wall time.
import { existsSync } from 'node:fs';
import { loadavg } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, serveInChild } from './browser-harness.mjs';
import { socketServer } from './websocket-server.mjs';

const ROOT = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const option = (name, fallback) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 && i + 1 < argv.length ? argv[i + 1] : fallback;
};
const seconds = Number(option('seconds', '30'));
const rate = Number(option('rate', '1000'));
const dir = option('dir', join(ROOT, 'dist'));
if (!existsSync(join(dir, 'pkg', 'mbkf_bg.wasm'))) {
  console.error(`bench-live-page: ${dir} has no pkg/mbkf_bg.wasm: build the site with ./scripts/build-site.sh`);
  process.exit(1);
}

const api = await import(join(ROOT, 'www', 'pkg', 'node.js'));
const scenario = { mechanism: 'five-bar', methods: ['errorEKF'], dt: 1 / rate, duration: seconds + 1, warmup: 1 };
const full = api.readingsCsv(scenario).trimEnd().split('\n');
const keep = full[0]
  .split(',')
  .map((c, i) => (c === 't' || c.startsWith('reading.') ? i : -1))
  .filter((i) => i >= 0);
const lines = full.map((l) => {
  const cells = l.split(',');
  return keep.map((i) => cells[i]).join(',');
});

let sentAt = null;
let sentLines = 0;
const ws = await socketServer(async (socket) => {
  socket.send(lines[0]);
  const t0 = performance.now();
  sentAt = t0;
  let i = 1;
  while (i < lines.length) {
    const elapsed = (performance.now() - t0) / 1000;
    const batch = [];
    while (i < lines.length && Number(lines[i].split(',', 1)[0]) <= elapsed) batch.push(lines[i++]);
    if (batch.length) socket.send(batch.join('\n'));
    sentLines = i - 1;
    await new Promise((r) => setTimeout(r, 10));
  }
  socket.send('end');
});
const server = await serveInChild(dir);
const browser = await launchChromium();
const page = await browser.context.newPage();
const b64 = Buffer.from(JSON.stringify(scenario)).toString('base64url');
await page.goto(`${server.url}#s=${b64}`);
await page.waitForFunction(() => window.__mbkf?.ready === true, null, { timeout: 60_000 });
// The page's own first run and its drawing are not the Live source's: they end before it starts.
await page.waitForFunction(() => window.__mbkf.runs.length >= 1, null, { timeout: 120_000 });
await new Promise((r) => setTimeout(r, 2000));
await page.click('#live-button');
await page.waitForSelector('#live-panel:not([hidden]) #live-method option', { state: 'attached' });
await page.fill('#live-url', ws.url);
const longBefore = await page.evaluate(() => window.__mbkf.longTasks.length);
const startedAt = await page.evaluate(() => performance.now());
await page.click('#live-start');
const samples = [];
for (;;) {
  await new Promise((r) => setTimeout(r, 1000));
  const live = await page.evaluate(() => ({
    state: window.__mbkf.live.state,
    steps: window.__mbkf.live.stepsDone,
    heap: performance.memory?.usedJSHeapSize,
  }));
  if (sentAt !== null) samples.push({ wall: (performance.now() - sentAt) / 1000, sent: sentLines, observed: live.steps, heap: live.heap });
  if (live.state === 'closed') break;
}
const end = await page.evaluate(() => ({ live: window.__mbkf.live, long: window.__mbkf.longTasks, now: performance.now() }));
const long = end.long.slice(longBefore);
const longest = long.reduce((m, t) => Math.max(m, t.duration), 0);
const wall = (performance.now() - sentAt) / 1000;
const lags = samples.filter((s) => s.sent < lines.length - 1).map((s) => (s.sent - s.observed) / rate);
console.log(
  JSON.stringify(
    {
      scenario: 'five-bar, preset sensors, errorEKF',
      rate,
      steps: end.live.summary?.steps,
      skipped: end.live.skipped,
      wallSeconds: Number(wall.toFixed(2)),
      streamSeconds: (lines.length - 1) / rate,
      stepsPerSecond: Math.round((end.live.summary?.steps ?? 0) / wall),
      lagSeconds: { median: lags.sort((a, b) => a - b)[Math.floor(lags.length / 2)] ?? null, max: lags.at(-1) ?? null },
      longestMainThreadTaskMs: longest,
      // The page's JS heap (MB, Chromium's performance.memory) after the first second, at the middle and at the end of the stream.
      heapMB: [samples[0], samples[samples.length >> 1], samples.at(-1)].map((x) => Math.round((x?.heap ?? 0) / 1e6)),
      // Each long task: when it began (s after Start, of the page's clock) and how long it took (ms).
      longTasks: long.map((t) => [Number(((t.start - startedAt) / 1000).toFixed(2)), t.duration]),
      endedAtSeconds: Number(((end.now - startedAt) / 1000).toFixed(2)),
      load: loadavg().map((x) => x.toFixed(2)),
    },
    null,
    1,
  ),
);
await browser.close();
await server.stop();
ws.stop();
