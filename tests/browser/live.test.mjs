// The page's Live source (www/js/live/; docs/PLAYGROUND.md, "The Live
// source") in headless Chromium: a WebSocket server inside the test streams
// the example rig's file and the page's final estimates are
// observeReadings' on it, and so does a stand-in serial port; malformed
// lines, a dropped socket and a closed port give their
// messages; synthetic DeviceMotionEvents drive the observer and a silence
// gives its message; each time the recording is offered and downloads.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT, axe, b64, launch, openPage, playground, screenshot, waitReady } from './helpers.mjs';
import { socketServer } from '../../scripts/websocket-server.mjs';

const env = playground({ api: true });
const scenario = JSON.parse(readFileSync(join(ROOT, 'examples', 'readings', 'rig.json'), 'utf8'));
const rigCsv = readFileSync(join(ROOT, 'examples', 'readings', 'rig-jittered.csv'), 'utf8');

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function openLive(page, source) {
  await waitReady(page);
  await page.click('#live-button');
  await page.waitForSelector('#live-panel:not([hidden]) #live-method option', { state: 'attached' });
  await page.selectOption('#live-source', source);
}

/** Clicks a recording's download button; resolves the file's text. */
async function downloaded(page, what) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(`#live-record button[data-file="${what}"]`)]);
  return readFileSync(await dl.path(), 'utf8');
}

const liveState = (page) => page.evaluate(() => window.__mbkf.live);

test('a WebSocket streams the example rig: the final estimates are observeReadings’, the recording observes again to the same numbers', {
  timeout: 240_000,
}, async (t) => {
  const lines = rigCsv.trimEnd().split('\n');
  const server = await socketServer(async (ws) => {
    // A message of a few lines each, as a rig's bridge would send them, then the line `end`.
    for (let i = 0; i < lines.length; i += 40) {
      ws.send(lines.slice(i, i + 40).join('\n'));
      await sleep(2);
    }
    ws.send('end');
  });
  t.after(server.stop);
  const page = await env.open(`#s=${b64(scenario)}`);
  await openLive(page, 'socket');
  await page.fill('#live-url', server.url);
  await page.click('#live-start');
  await page.waitForFunction(() => window.__mbkf.live.state === 'closed', null, { timeout: 120_000 });
  const live = await liveState(page);

  const batch = env.api.observeReadings(scenario, rigCsv);
  const m = batch.history.methods[0];
  assert.equal(m.method, scenario.methods[0]);
  const last = batch.history.time.length - 1;
  assert.equal(
    live.summary.steps,
    Math.round(batch.history.time[last] / scenario.dt),
    JSON.stringify({ message: live.message, rows: live.summary.rows, skipped: live.skipped }),
  );
  assert.equal(live.latest.t, batch.history.time[last]);
  assert.equal(live.latest['errorEKF.crank.position'], m.motion.position[0][last]);
  assert.equal(live.latest['errorEKF.crank.velocity'], m.motion.velocity[0][last]);
  assert.equal(live.skipped, 0);
  assert.match(await page.textContent('#live-status'), /Stopped/);
  await page.waitForSelector('#live-plots canvas');
  await screenshot(page, 'live-socket-desktop', '#live-panel');

  // The recording: the readings in the readings format, observed in batch to the same estimates.
  const readings = await downloaded(page, 'readings');
  assert.equal(readings.split('\n')[0], 't,reading.0,reading.1');
  assert.equal(readings.trimEnd().split('\n').length, lines.length);
  const again = env.api.observeReadings(scenario, readings);
  assert.equal(again.history.methods[0].motion.position[0][last], m.motion.position[0][last]);
  const estimates = (await downloaded(page, 'estimates')).trimEnd().split('\n');
  assert.equal(estimates.length - 1, live.summary.steps);
  const header = estimates[0].split(',');
  const lastRow = estimates.at(-1).split(',');
  assert.equal(Number(lastRow[header.indexOf('errorEKF.crank.position')]), live.latest['errorEKF.crank.position']);

  // The panel with its plots and the recording's buttons: no accessibility violation.
  assert.deepEqual((await axe(page)).violations, []);

  await page.setViewportSize({ width: 390, height: 900 });
  await sleep(300);
  await screenshot(page, 'live-socket-390', '#live-panel');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a gap longer than the ring: every step is recorded, each the batch observer’s', { timeout: 120_000 }, async (t) => {
  // The rig's first 3 s, then 3 s of it 10 s later: 13 s without a reading, more than the ring's 10 s.
  const [head, ...rows] = rigCsv.trimEnd().split('\n');
  const time = (l) => Number(l.split(',', 1)[0]);
  const later = rows.filter((l) => time(l) > 6 && time(l) <= 9).map((l) => `${(time(l) + 10).toFixed(4)}${l.slice(l.indexOf(','))}`);
  const text = [head, ...rows.filter((l) => time(l) <= 3), ...later].join('\n');
  const server = await socketServer(async (ws) => {
    ws.send(text);
    ws.send('end');
  });
  t.after(server.stop);
  const errorEKF = { ...scenario, methods: ['errorEKF'] };
  const page = await env.open(`#s=${b64(errorEKF)}`);
  await openLive(page, 'socket');
  await page.fill('#live-url', server.url);
  await page.click('#live-start');
  await page.waitForFunction(() => window.__mbkf.live.state === 'closed', null, { timeout: 60_000 });
  const live = await liveState(page);
  const batch = env.api.observeReadings(errorEKF, `${text}\n`);
  const position = batch.history.methods[0].motion.position[0];
  assert.equal(live.summary.steps, position.length - 1, live.message);
  assert.equal(live.summary.rows, text.split('\n').length - 1, 'the rows read, none of the gap’s');
  const estimates = (await downloaded(page, 'estimates')).trimEnd().split('\n');
  const column = estimates[0].split(',').indexOf('errorEKF.crank.position');
  assert.equal(estimates.length - 1, live.summary.steps);
  // Row k is step k: the steps in the gap only predict, as in the batch.
  estimates.slice(1).forEach((row, i) => assert.equal(Number(row.split(',')[column]), position[i + 1], `step ${i + 1}`));
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('malformed lines are skipped and counted, a dropped socket says so and keeps the recording', { timeout: 120_000 }, async (t) => {
  const lines = rigCsv.trimEnd().split('\n').slice(0, 201);
  const bad = [...lines.slice(0, 100), '0.5,abc,1', '0.001,0.1,0.2,3,4', 'nonsense', ...lines.slice(100)];
  const server = await socketServer(async (ws) => {
    ws.send(bad.join('\n'));
    await sleep(300);
    ws.close();
  });
  t.after(server.stop);
  const page = await env.open(`#s=${b64(scenario)}`);
  await openLive(page, 'socket');
  await page.fill('#live-url', server.url);
  await page.click('#live-start');
  await page.waitForFunction(() => window.__mbkf.live.state === 'closed', null, { timeout: 60_000 });
  assert.match(await page.textContent('#live-message'), /socket .* closed.*recording so far is kept/);
  const live = await liveState(page);
  assert.equal(live.skipped, 3);
  assert.match(await page.textContent('#live-status'), /3 lines skipped, the last: .*nonsense/);
  const readings = (await downloaded(page, 'readings')).trimEnd().split('\n');
  assert.equal(readings.length, 201, 'the header and the 200 good rows');
  await screenshot(page, 'live-socket-dropped', '#live-panel');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a serial port (Web Serial, a stand-in port) streams the rig until it closes: its estimates are observeReadings’, the closing says so and keeps the recording', {
  timeout: 120_000,
}, async () => {
  // The browser's own Web Serial needs a device and the user's pick; the
  // stand-in gives the page's serial source what a port gives it: open(),
  // a readable stream of bytes in pieces that cut lines, close().
  const lines = rigCsv.trimEnd().split('\n').slice(0, 1201);
  const page = await openPage(env.browser.context);
  await page.addInitScript(
    (text) => {
      const bytes = new TextEncoder().encode(text);
      let at = 0;
      const readable = new ReadableStream({
        async pull(c) {
          if (at >= bytes.length) return c.close();
          await new Promise((r) => setTimeout(r, 1));
          c.enqueue(bytes.slice(at, at + 777));
          at += 777;
        },
      });
      const port = {
        readable,
        opened: null,
        open: async (o) => {
          port.opened = o;
        },
        close: async () => {},
      };
      window.__serialPort = port;
      Object.defineProperty(navigator, 'serial', { value: { requestPort: async () => port }, configurable: true });
    },
    `${lines.join('\n')}\n`,
  );
  await page.goto(`${env.url}#s=${b64(scenario)}`);
  await openLive(page, 'serial');
  await page.click('#live-start');
  await page.waitForFunction(() => window.__mbkf.live.state === 'closed', null, { timeout: 60_000 });
  assert.match(await page.textContent('#live-message'), /serial port closed/);
  assert.deepEqual(await page.evaluate(() => window.__serialPort.opened), { baudRate: 115200 });
  const live = await liveState(page);
  assert.equal(live.skipped, 0);
  const batch = env.api.observeReadings(scenario, `${lines.join('\n')}\n`);
  const m = batch.history.methods[0];
  const last = batch.history.time.length - 1;
  assert.equal(live.latest.t, batch.history.time[last]);
  assert.equal(live.latest['errorEKF.crank.position'], m.motion.position[0][last]);
  const readings = (await downloaded(page, 'readings')).trimEnd().split('\n');
  assert.equal(readings.length, lines.length, 'the header and every row the port gave');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('Replay a file in real time: the estimates arrive, Stop keeps the recording, which observes again to the same numbers', {
  timeout: 120_000,
}, async () => {
  const page = await env.open(`#s=${b64(scenario)}`);
  await openLive(page, 'replay');
  await page.setInputFiles('#live-file', join(ROOT, 'examples', 'readings', 'rig-jittered.csv'));
  await page.selectOption('#live-speed', '10');
  await page.click('#live-start');
  // 20 s of readings at 10×: stopped at about half.
  await page.waitForFunction(() => window.__mbkf.live.stepsDone > 1500, null, { timeout: 30_000 });
  await page.click('#live-stop');
  await page.waitForFunction(() => window.__mbkf.live.state === 'closed');
  const live = await liveState(page);
  assert.ok(live.summary.steps > 1500 && live.summary.steps < 3900, `stopped before the end: ${live.summary.steps} steps`);
  assert.match(await page.textContent('#live-status'), /^The file rig-jittered\.csv: .*Stopped/);
  // The readings recorded are the file's first rows, as they were sent.
  const readings = (await downloaded(page, 'readings')).trimEnd().split('\n');
  assert.equal(readings.length - 1, live.summary.rows);
  const file = rigCsv.trimEnd().split('\n');
  for (const i of [1, readings.length - 1]) {
    assert.deepEqual(readings[i].split(',').map(Number), file[i].split(',').slice(0, 3).map(Number), `row ${i}`);
  }
  const estimates = (await downloaded(page, 'estimates')).trimEnd().split('\n');
  assert.equal(estimates.length - 1, live.summary.steps);
  const again = env.api.observeReadings(scenario, `${readings.join('\n')}\n`);
  const position = again.history.methods[0].motion.position[0];
  assert.equal(position.length - 1, live.summary.steps);
  const column = estimates[0].split(',').indexOf('errorEKF.crank.position');
  assert.equal(Number(estimates.at(-1).split(',')[column]), position.at(-1));
  assert.equal(live.latest['errorEKF.crank.position'], position.at(-1));
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('synthetic DeviceMotionEvents drive the observer as the coupler’s gyroscope; a silent sensor gives its message and the recording', {
  timeout: 120_000,
}, async () => {
  const page = await env.open(`#s=${b64(scenario)}`);
  await openLive(page, 'motion');
  assert.deepEqual(await page.$$eval('#live-bar option', (os) => os.map((o) => o.value)), ['coupler']);
  await page.click('#live-start');
  await page.waitForFunction(() => window.__mbkf.live.state === 'running');
  const sent = await page.evaluate(async () => {
    const rates = [];
    for (let i = 0; i < 60; i++) {
      const alpha = 20 * Math.sin(i / 10); // deg/s
      rates.push(alpha);
      window.dispatchEvent(new DeviceMotionEvent('devicemotion', { rotationRate: { alpha, beta: 0, gamma: 0 }, interval: 10 }));
      await new Promise((r) => setTimeout(r, 10));
    }
    return rates;
  });
  await page.waitForFunction(() => window.__mbkf.live.stepsDone > 50);
  // The silence: no event for 2 s.
  await page.waitForFunction(() => /No readings for 2 s/.test(document.querySelector('#live-message').textContent), null, { timeout: 10_000 });
  assert.match(await page.textContent('#live-message'), /motion sensors stopped/);
  const readings = (await downloaded(page, 'readings')).trimEnd().split('\n');
  assert.equal(readings[0], 't,reading.0,reading.1');
  assert.equal(readings.length - 1, sent.length);
  // Rad/s in the gyroscope's column, nothing for the encoder.
  const [, encoder, gyro] = readings[5].split(',');
  assert.equal(encoder, '');
  assert.ok(Math.abs(Number(gyro) - (sent[4] * Math.PI) / 180) < 1e-12, readings[5]);
  await page.click('#live-stop');
  await page.waitForFunction(() => window.__mbkf.live.state === 'closed');
  const live = await liveState(page);
  assert.equal(live.summary.readings[1], sent.length);
  assert.equal(live.summary.readings[0], 0);
  assert.deepEqual(page.errors, []);
  await page.close();
});

/** The rig's rows `copies` times over, each copy 20 s after the one before: a long stream of the same rig. */
function longStream(copies) {
  const [, ...rows] = rigCsv.trimEnd().split('\n');
  const out = [];
  for (let c = 0; c < copies; c++) {
    for (const l of rows) {
      const comma = l.indexOf(',');
      out.push(`${(Number(l.slice(0, comma)) + 20 * c).toFixed(4)}${l.slice(comma)}`);
    }
  }
  return out;
}

/**
 * Streams `rows` but the last 50 (the rig's header first), keeps the
 * socket open and the page streaming; `send(lines)` sends more.
 */
async function streamOpen(rows) {
  const header = rigCsv.split('\n', 1)[0];
  let socket = null;
  const server = await socketServer(async (ws) => {
    socket = ws;
    ws.send(header);
    for (let i = 0; i < rows.length - 50; i += 500) {
      ws.send(rows.slice(i, Math.min(i + 500, rows.length - 50)).join('\n'));
      await sleep(5);
    }
  });
  return { ...server, send: (lines) => socket.send(lines.join('\n')) };
}

/** Resolves once the page has recorded `n` readings rows (the page's counts in the failure otherwise). */
async function recorded(page, n) {
  await page
    .waitForFunction((k) => window.__mbkf.live.recorded === k, n, { timeout: 120_000 })
    .catch(async (e) => assert.fail(`${e.message} ${JSON.stringify({ ...(await liveState(page)), latest: null, columns: null })}`));
}

/**
 * Opens the page, streams until every row is recorded, closes the tab
 * without Stop; resolves the page's counts then. The last 25 rows come
 * alone just after the 25 before them: a tick shorter than a chunk, too
 * soon after the last copy for another (recorder.js, TAIL_MS), so only
 * the tail's copy on `pagehide` holds them.
 */
async function recordAndClose(t, rows, scenario, { open = env.open, before = async () => {} } = {}) {
  const server = await streamOpen(rows);
  t.after(server.stop);
  const page = await open(`#s=${b64(scenario)}`);
  await before(page);
  await openLive(page, 'socket');
  await page.fill('#live-url', server.url);
  await page.click('#live-start');
  await recorded(page, rows.length - 50);
  server.send(rows.slice(-50, -25));
  await recorded(page, rows.length - 25);
  server.send(rows.slice(-25));
  await recorded(page, rows.length);
  const live = await liveState(page);
  assert.equal(live.state, 'running', 'still streaming when the tab closes');
  assert.deepEqual(page.errors, []);
  await page.close();
  return live;
}

/** A kept recording's Save button; resolves the downloaded file's text. */
async function savedKept(page, id, what) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(`#live-kept [data-kept="${id}"] button[data-file="${what}"]`)]);
  return readFileSync(await dl.path(), 'utf8');
}

/** The streamed rows as the recording writes them: t and the two readings, as numbers. */
const asNumbers = (line) =>
  line
    .split(',')
    .slice(0, 3)
    .map((v) => (v === '' ? null : Number(v)));

test('a tab closed without Stop keeps the whole recording in IndexedDB: the next visit offers it, Save downloads it as recorded, Discard removes it', {
  timeout: 300_000,
}, async (t) => {
  // 22,000 rows: with their estimates some 7 M characters, more than localStorage's 5 MB would hold.
  const rows = longStream(11);
  const errorEKF = { ...scenario, methods: ['errorEKF'] };
  const live = await recordAndClose(t, rows, errorEKF);

  const page = await env.open(`#s=${b64(errorEKF)}`);
  await waitReady(page);
  const item = `#live-kept [data-kept="${live.recordingId}"]`;
  await page.waitForSelector(item);
  assert.match(await page.textContent(item), new RegExp(`${rows.length.toLocaleString('en')} readings, was kept when its tab closed`));
  assert.deepEqual((await axe(page)).violations, []);
  await screenshot(page, 'live-kept', '#live-panel');

  const readings = (await savedKept(page, live.recordingId, 'readings')).trimEnd().split('\n');
  assert.equal(readings[0], 't,reading.0,reading.1');
  assert.equal(readings.length - 1, rows.length, 'every row streamed, the tail of the last chunk too');
  for (let i = 0; i < rows.length; i++) assert.deepEqual(asNumbers(readings[i + 1]), asNumbers(rows[i]), `row ${i + 1}`);
  const estimates = await savedKept(page, live.recordingId, 'estimates');
  assert.ok(readings.join('\n').length + estimates.length > 5 * 1024 * 1024, 'more than localStorage holds');
  const steps = estimates.trimEnd().split('\n');
  assert.equal(steps.length - 1, live.stepsDone, 'a row per step done when the tab closed');
  // The estimates are the batch observer's on the readings: a step's only depend on the readings before it.
  const batch = env.api.observeReadings(errorEKF, `${readings.slice(0, 2001).join('\n')}\n`);
  const position = batch.history.methods[0].motion.position[0];
  const column = steps[0].split(',').indexOf('errorEKF.crank.position');
  for (const k of [1, 1000, 3000]) assert.equal(Number(steps[k].split(',')[column]), position[k], `step ${k}`);
  // Both files saved: the copy is gone, the next visit offers nothing of it.
  await page.waitForSelector(item, { state: 'detached' });
  assert.deepEqual(page.errors, []);
  await page.close();
  const again = await env.open(`#s=${b64(errorEKF)}`);
  await waitReady(again);
  await sleep(500);
  assert.equal(await again.$(item), null);
  await again.close();

  // Discard: a second closed tab's recording, offered, then gone for good.
  const second = await recordAndClose(t, rows.slice(0, 3000), errorEKF);
  const third = await env.open(`#s=${b64(errorEKF)}`);
  await waitReady(third);
  const secondItem = `#live-kept [data-kept="${second.recordingId}"]`;
  await third.click(`${secondItem} button[data-discard]`);
  await third.waitForSelector(secondItem, { state: 'detached' });
  await third.reload();
  await waitReady(third);
  await sleep(500);
  assert.equal(await third.$(secondItem), null);
  assert.deepEqual(third.errors, []);
  await third.close();
});

test('a full storage stops the closed-tab copy with a message, not the recording; the copy kept is the first rows, whole', { timeout: 300_000 }, async (t) => {
  const rows = longStream(4);
  const errorEKF = { ...scenario, methods: ['errorEKF'] };
  // A browser of its own, with a profile the other tests have not written to: the database's files grow in steps, with its history.
  const own = await launch();
  t.after(own.close);
  const open = (path) => openPage(own.context, `${env.url}${path}`);
  // The origin's quota: what it uses once the page has opened its database, and 2 MB more (some 4,500 of the 8,000 rows).
  const before = async (page) => {
    await waitReady(page);
    await page.waitForFunction(() => indexedDB.databases().then((d) => d.some((x) => x.name === 'mbkf-live')));
    const usage = await page.evaluate(async () => (await navigator.storage.estimate()).usage);
    const cdp = await own.context.newCDPSession(page);
    await cdp.send('Storage.overrideQuotaForOrigin', { origin: new URL(env.url).origin, quotaSize: usage + 2 * 1024 * 1024 });
  };
  const live = await recordAndClose(t, rows, errorEKF, { open, before });
  const stopped = live.copyStopped.match(/^The closed-tab copy stopped at ([\d,]+) rows: the storage is full\./);
  assert.ok(stopped, live.copyStopped);
  const kept = Number(stopped[1].replaceAll(',', ''));
  assert.ok(kept > 0 && kept < rows.length, `${kept} rows kept`);
  assert.equal(live.recorded, rows.length, 'the recording in memory goes on');

  const page = await open(`#s=${b64(errorEKF)}`);
  await waitReady(page);
  const item = `#live-kept [data-kept="${live.recordingId}"]`;
  assert.match(await page.textContent(item), new RegExp(`${stopped[1]} readings, was kept`));
  const readings = (await savedKept(page, live.recordingId, 'readings')).trimEnd().split('\n');
  assert.equal(readings.length - 1, kept);
  for (let i = 0; i < kept; i++) assert.deepEqual(asNumbers(readings[i + 1]), asNumbers(rows[i]), `row ${i + 1}`);
  await page.click(`${item} button[data-discard]`);
  await page.waitForSelector(item, { state: 'detached' });
  assert.deepEqual(page.errors, []);
  await page.close();
});
