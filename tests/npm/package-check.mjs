// Checks the npm package in PKG before it is published: the fields a
// registry user expects in package.json, every "exports" target present
// with its own types, the module within its size budget, and `npm publish --dry-run` (its --json report and
// stderr, written by tests/npm/test.sh) clean, with exactly these files.
//
//   node tests/npm/package-check.mjs PKG PUBLISH.json PUBLISH.err
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { join } from 'node:path';

const [pkgDir, reportFile, errFile] = process.argv.slice(2);
const pkg = JSON.parse(readFileSync(join(pkgDir, 'package.json'), 'utf8'));

for (const key of ['name', 'version', 'description', 'license', 'repository', 'homepage', 'bugs', 'keywords', 'engines', 'exports', 'types']) {
  assert.ok(pkg[key], `package.json has ${key}`);
}
assert.equal(pkg.sideEffects, false);
assert.equal(pkg.type, 'module');
assert.match(pkg.repository.url, /^git\+https:\/\/.+\.git$/);
assert.match(pkg.engines.node, /^>=\d+/);
assert.ok(pkg.keywords.includes('wasm') && pkg.keywords.includes('kalman'));

// Every condition of every export: a file of the package, and, for code,
// its own `types` listed first (TypeScript takes the first match).
const targets = [];
const walk = (entry, where) => {
  if (typeof entry === 'string') {
    targets.push([where, entry]);
    return;
  }
  const keys = Object.keys(entry);
  if (keys.includes('default') && keys.some((k) => k === 'default' && typeof entry[k] === 'string' && entry[k].endsWith('.js'))) {
    assert.equal(keys[0], 'types', `${where}: "types" first`);
  }
  for (const k of keys) walk(entry[k], `${where}.${k}`);
};
for (const [sub, entry] of Object.entries(pkg.exports)) walk(entry, sub);
for (const [where, file] of targets) assert.ok(existsSync(join(pkgDir, file)), `exports ${where}: ${file} exists`);
assert.ok(targets.some(([w, f]) => w === '..node.types' && f === './node.d.ts'), 'the node condition has its types');
assert.ok(targets.some(([w, f]) => w === '..default.types' && f === './mbkf.d.ts'), 'the default condition has its types');

// The size budget of the module (docs/PERFORMANCE.md, "Size"):
// a property of the build, not a timing. gzip -9 as the docs measure it.
const WASM_GZIP_BUDGET = 490_000;
const gz = gzipSync(readFileSync(join(pkgDir, 'mbkf_bg.wasm')), { level: 9 }).length;
assert.ok(gz <= WASM_GZIP_BUDGET, `mbkf_bg.wasm is ${gz} B gzipped, over its budget of ${WASM_GZIP_BUDGET} B`);

// npm publish --dry-run: no warning, exactly the package's files.
const stderr = readFileSync(errFile, 'utf8');
// The one warning allowed: no npm login on this machine (a dry run needs none).
const warnings = stderr.split('\n').filter((l) => /warn|error/i.test(l) && !/requires you to be logged in .*\(dry-run\)/.test(l));
assert.deepEqual(warnings, [], `npm publish --dry-run printed warnings:\n${stderr}`);
const report = JSON.parse(readFileSync(reportFile, 'utf8'));
const published = (report[pkg.name] ?? report).files.map((f) => f.path).sort();
const expected = [
  'LICENSE-APACHE', 'LICENSE-MIT', 'README.md', 'mbkf.d.ts', 'mbkf.js', 'mbkf_bg.wasm', 'mbkf_bg.wasm.d.ts',
  'node.d.ts', 'node.js', 'package.json',
];
assert.deepEqual(published, expected, 'the published files');
console.log(`ok package.json fields, exports, wasm ${gz} B gzipped and npm publish --dry-run: ${published.length} files`);
