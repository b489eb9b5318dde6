// What the browser tests and the benchmarks share on the Node side: the
// static server (scripts/serve.mjs) as a child process on a free port, and
// Debian's Chromium on a fresh profile (playwright-core). One copy each of
// the server's start-up handshake (it prints its URL as its first line) and
// of the switches this closed network needs.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const SERVE = join(fileURLToPath(new URL('.', import.meta.url)), 'serve.mjs');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
// Without the background-networking switches Chromium keeps dialling
// hosts this machine's network refuses.
const SWITCHES = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

/** Serves `dir` on 127.0.0.1 with `env` added to the environment; resolves {url, stop}. */
export function serveInChild(dir, env = {}) {
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [SERVE, '0', dir], {
      stdio: ['ignore', 'pipe', 'pipe'],
      env: { ...process.env, ...env },
    });
    let out = '';
    const timer = setTimeout(() => reject(new Error(`serve.mjs did not start: ${out}`)), 10_000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = /http:\/\/127\.0\.0\.1:(\d+)\//.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: m[0],
          stop: () =>
            new Promise((r) => {
              if (child.exitCode !== null) return r();
              child.once('exit', r);
              child.kill('SIGTERM');
            }),
        });
      }
    });
    child.stderr.on('data', (d) => (out += d));
    child.once('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`serve.mjs exited (${code}): ${out}`));
    });
  });
}

/**
 * Headless Chromium ($CHROMIUM, else /usr/bin/chromium) on a new empty
 * profile, removed again by `close()`; `args` are added to the switches,
 * `options` to playwright's launch options. Resolves {context, version, close}.
 */
export async function launchChromium({ args = [], ...options } = {}) {
  const profile = mkdtempSync(join(tmpdir(), 'mbkf-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: [...SWITCHES, ...args],
    viewport: { width: 1400, height: 1000 },
    deviceScaleFactor: 1,
    ...options,
  });
  return {
    context,
    version: context.browser()?.version() ?? null,
    close: async () => {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}
