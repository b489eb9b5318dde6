// Loads the three packages that a plain `wasm-pack build --release
// --target nodejs|web|bundler` makes (scripts/test-wasm-pack.sh builds them
// into DIR/{nodejs,web,bundler}) and runs a short scenario with each:
//   nodejs   require() of the CommonJS package (it loads its .wasm itself)
//   web      the ES module with an explicit initSync from the .wasm bytes
//   bundler  bundled by esbuild (the npm dev dependency), the .wasm import
//            linked by a small plugin as a bundler's wasm integration does,
//            and the bundle run in Node
// A wasm-opt that corrupts the output fails here at instantiation.
//
//   node tests/npm/wasm-pack-targets.mjs DIR
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join, resolve, dirname } from 'node:path';
import { pathToFileURL } from 'node:url';
import * as esbuild from 'esbuild';

const dir = resolve(process.argv[2] ?? 'target/wasm-pack-test');
const require = createRequire(import.meta.url);
const short = { duration: 3, warmup: 1, filter: { mlWindow: 100, shWindow: 100 } };

function check(target, api) {
  const version = JSON.parse(readFileSync(join(dir, target, 'package.json'), 'utf8')).version;
  assert.equal(api.version(), version, `${target}: version()`);
  const r = api.runScenario({ ...api.defaultScenario(), ...short, mechanism: 'five-bar', sensors: 'gyro-crank' });
  assert.deepEqual(r.methods.map((m) => m.method), ['errorEKF', 'AerrorEKF', 'AerrorEKF_SH'], target);
  for (const m of r.methods) assert.ok(m.rmse.position.length === 2 && m.rmse.position.every(Number.isFinite), `${target} ${m.method}`);
  assert.ok(r.history.time instanceof Float64Array && r.history.time.length === 601, `${target}: history`);
  assert.deepEqual(api.validateScenario({ dt: 0 }).map((p) => p.path), ['dt'], `${target}: validateScenario`);
  console.log(`ok ${target}: version ${version}, five-bar position RMSE ${r.methods.map((m) => m.rmse.position[0].toExponential(3)).join(', ')}`);
}

// nodejs: CommonJS, reads mbkf_bg.wasm next to itself on require.
check('nodejs', require(join(dir, 'nodejs', 'mbkf.js')));

// web: the ES module needs init; from bytes under Node.
{
  const web = await import(pathToFileURL(join(dir, 'web', 'mbkf.js')).href);
  web.initSync({ module: readFileSync(join(dir, 'web', 'mbkf_bg.wasm')) });
  check('web', web);
}

// bundler: `import * as wasm from "./mbkf_bg.wasm"` (the ES module
// integration of wasm). esbuild has no built-in loader for it; this plugin
// does what a bundler's wasm support does: compile the bytes, instantiate
// with the glue module mbkf_bg.js as the import object, re-export.
{
  const wasmIntegration = {
    name: 'wasm-esm-integration',
    setup(build) {
      build.onResolve({ filter: /\.wasm$/ }, (args) => {
        if (args.namespace === 'wasm-stub') return { path: args.path, namespace: 'wasm-binary' };
        return { path: resolve(args.resolveDir, args.path), namespace: 'wasm-stub' };
      });
      build.onLoad({ filter: /.*/, namespace: 'wasm-stub' }, (args) => {
        const module = new WebAssembly.Module(readFileSync(args.path));
        const imports = [...new Set(WebAssembly.Module.imports(module).map((i) => i.module))];
        const exports = WebAssembly.Module.exports(module).map((e) => e.name);
        const code = [
          `import bytes from ${JSON.stringify(args.path)};`,
          ...imports.map((m, i) => `import * as i${i} from ${JSON.stringify(resolve(dirname(args.path), m))};`),
          `const instance = new WebAssembly.Instance(new WebAssembly.Module(bytes), { ${imports.map((m, i) => `${JSON.stringify(m)}: i${i}`).join(', ')} });`,
          ...exports.map((e) => `export const ${e} = instance.exports[${JSON.stringify(e)}];`),
        ].join('\n');
        return { contents: code, resolveDir: dirname(args.path) };
      });
      build.onLoad({ filter: /.*/, namespace: 'wasm-binary' }, (args) => ({ contents: readFileSync(args.path), loader: 'binary' }));
    },
  };
  const out = join(dir, 'bundler-app');
  mkdirSync(out, { recursive: true });
  writeFileSync(join(out, 'app.mjs'), `export * from ${JSON.stringify(join(dir, 'bundler', 'mbkf.js'))};\n`);
  await esbuild.build({
    entryPoints: [join(out, 'app.mjs')],
    bundle: true,
    format: 'esm',
    platform: 'neutral',
    target: 'node18',
    outfile: join(out, 'bundle.mjs'),
    plugins: [wasmIntegration],
    logLevel: 'warning',
  });
  check('bundler', await import(pathToFileURL(join(out, 'bundle.mjs')).href));
}
console.log('wasm-pack targets: 3 passed, 0 failed');
