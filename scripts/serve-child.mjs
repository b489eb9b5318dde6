// scripts/serve.mjs as a child process on a free port, for the browser
// tests and the benchmarks (one copy of the start-up handshake: the
// server prints its URL as its first line).
import { spawn } from 'node:child_process';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const SERVE = join(fileURLToPath(new URL('.', import.meta.url)), 'serve.mjs');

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
