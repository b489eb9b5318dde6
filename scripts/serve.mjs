#!/usr/bin/env node
// A tiny static file server for the playground (no dependencies): correct
// MIME types (application/wasm included), bound to 127.0.0.1.
//
//   node scripts/serve.mjs [PORT] [DIR]     defaults: $PORT or 8080, dist/
//   PORT=0 picks a free port; the first line printed is the URL.
//   SERVE_WASM_TYPE=application/octet-stream serves .wasm with a wrong type,
//   as some hosts do (the browser tests check that the page still works).
import { createServer } from 'node:http';
import { stat, readFile } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = fileURLToPath(new URL('.', import.meta.url));
const args = process.argv.slice(2);
const portArg = args.find((a) => /^\d+$/.test(a));
const dirArg = args.find((a) => !/^\d+$/.test(a));
const port = Number(portArg ?? process.env.PORT ?? 8080);
const root = resolve(dirArg ?? join(here, '..', 'dist'));
const host = process.env.HOST ?? '127.0.0.1';

const WASM_TYPE = process.env.SERVE_WASM_TYPE || 'application/wasm';
const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': WASM_TYPE,
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
  '.md': 'text/markdown; charset=utf-8',
  '.map': 'application/json; charset=utf-8',
};

try {
  if (!(await stat(root)).isDirectory()) throw new Error('not a directory');
} catch {
  console.error(`serve: ${root} does not exist; build it with ./scripts/build-site.sh`);
  process.exit(1);
}

const server = createServer(async (req, res) => {
  try {
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      res.writeHead(405, { Allow: 'GET, HEAD' }).end();
      return;
    }
    const url = new URL(req.url, 'http://localhost');
    let rel = decodeURIComponent(url.pathname);
    if (rel.includes('\0')) throw Object.assign(new Error('bad path'), { code: 'EBADPATH' });
    let file = normalize(join(root, rel));
    if (file !== root && !file.startsWith(root + sep)) {
      res.writeHead(403).end('forbidden');
      return;
    }
    let info = await stat(file).catch(() => null);
    if (info?.isDirectory()) {
      if (!rel.endsWith('/')) {
        res.writeHead(301, { Location: `${url.pathname}/${url.search}` }).end();
        return;
      }
      file = join(file, 'index.html');
      info = await stat(file).catch(() => null);
    }
    if (!info?.isFile()) {
      res.writeHead(404, { 'Content-Type': 'text/plain; charset=utf-8' }).end('not found');
      return;
    }
    const body = await readFile(file);
    res.writeHead(200, {
      'Content-Type': TYPES[extname(file).toLowerCase()] ?? 'application/octet-stream',
      'Content-Length': body.length,
      'Cache-Control': 'no-cache',
      'X-Content-Type-Options': 'nosniff',
    });
    res.end(req.method === 'HEAD' ? undefined : body);
  } catch (e) {
    if (res.headersSent) return res.destroy();
    const status = e.code === 'EBADPATH' || e instanceof URIError ? 400 : e.code === 'ENOENT' || e.code === 'EISDIR' ? 404 : 500;
    res.writeHead(status, { 'Content-Type': 'text/plain; charset=utf-8' }).end(status === 404 ? 'not found' : '');
  }
});

server.on('error', (e) => {
  console.error(`serve: ${e.code === 'EADDRINUSE' ? `port ${port} is in use; pass another: node scripts/serve.mjs 8081` : e.message}`);
  process.exit(1);
});
server.listen(port, host, () => {
  const { port: actual } = server.address();
  console.log(`http://${host}:${actual}/`);
  console.error(`serving ${root} (Ctrl+C to stop)`);
});
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => server.close(() => process.exit(0)));
