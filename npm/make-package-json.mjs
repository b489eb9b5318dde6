// Writes pkg/package.json for the npm package `mbkf` from Cargo.toml's
// [package] fields: node npm/make-package-json.mjs <Cargo.toml> <out-dir>.
import { readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";

const [cargoToml, outDir] = process.argv.slice(2);
const text = readFileSync(cargoToml, "utf8");
// The [package] table: from its header to the next table header.
const start = text.indexOf("[package]");
const end = text.indexOf("\n[", start + 1);
const table = text.slice(start, end < 0 ? undefined : end);
const field = (name) => {
  const m = table.match(new RegExp(`^${name}\\s*=\\s*(.+)$`, "m"));
  if (!m) throw new Error(`Cargo.toml: no [package] ${name}`);
  return JSON.parse(m[1].trim());
};

const repository = field("repository");
const pkg = {
  name: field("name"),
  version: field("version"),
  description: field("description"),
  license: field("license"),
  repository: { type: "git", url: `git+${repository}.git` },
  homepage: `${repository}/blob/main/docs/API.md`,
  bugs: { url: `${repository}/issues` },
  keywords: [...field("keywords"), "kalman-filter", "webassembly", "multibody-dynamics"],
  type: "module",
  main: "./mbkf.js",
  module: "./mbkf.js",
  types: "./mbkf.d.ts",
  // Each condition with its own types, so TypeScript (nodenext, bundler)
  // resolves the declarations of the file it will load.
  exports: {
    ".": {
      node: { types: "./node.d.ts", default: "./node.js" },
      default: { types: "./mbkf.d.ts", default: "./mbkf.js" },
    },
    "./web": { types: "./mbkf.d.ts", default: "./mbkf.js" },
    "./node": { types: "./node.d.ts", default: "./node.js" },
    "./mbkf_bg.wasm": "./mbkf_bg.wasm",
    "./package.json": "./package.json",
  },
  files: [
    "mbkf.js", "mbkf.d.ts", "mbkf_bg.wasm", "mbkf_bg.wasm.d.ts", "node.js", "node.d.ts",
    "README.md", "LICENSE-MIT", "LICENSE-APACHE",
  ],
  // node.js initialises the module on import, but an import of it whose
  // bindings go unused needs none: bundlers may drop it like any module.
  sideEffects: false,
  engines: { node: ">=18" },
};
writeFileSync(join(outDir, "package.json"), JSON.stringify(pkg, null, 2) + "\n");
console.log(`${pkg.name}@${pkg.version}`);
