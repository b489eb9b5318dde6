#!/usr/bin/env bash
# Builds the npm package `mbkf` into pkg/ (or the directory given, relative
# to the top of the repository or absolute): wasm-pack, --target web,
# release profile (no wasm-opt: see Cargo.toml), then wasm-opt -O3 from the
# npm binaryen (>= 116) here; then the package.json (name, version,
# description, license, repository from Cargo.toml; types, exports, files:
# npm/make-package-json.mjs), the Node entry, the README and the licenses.
#
# wasm-pack downloads nothing: it uses the wasm-bindgen CLI on PATH (its
# version must equal the `=` pin in Cargo.toml).
#
#   scripts/build-pkg.sh [OUT_DIR]      (default: pkg)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-pkg}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

say() { printf '\033[1mbuild-pkg:\033[0m %s\n' "$*" >&2; }

pin=$(sed -n 's/^wasm-bindgen = "=\([0-9.]*\)".*/\1/p' Cargo.toml)
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')
if [ -z "$have" ] || [ "$have" != "$pin" ]; then
  say "wasm-bindgen CLI ${have:-missing} does not match the pin $pin in Cargo.toml: run scripts/setup.sh" && exit 1
fi
# wasm-opt: binaryen before 116 (Debian 12 ships 108) corrupts wasm-bindgen's
# externref table (its export ends up on the funcref table, and init()
# fails with "WebAssembly.Table.set(): Argument 1 is invalid"), so take a
# recent one: node_modules' (if package.json has binaryen), else the npm
# package binaryen installed once into target/npm-tools (a registry
# package, through npm), else a system wasm-opt >= 116.
BINARYEN_VERSION=132.0.0
opt_version() { "$1" --version 2>/dev/null | grep -oE '[0-9]+' | head -1; }
pick_wasm_opt() {
  for c in node_modules/.bin/wasm-opt target/npm-tools/node_modules/.bin/wasm-opt "$(command -v wasm-opt || true)"; do
    [ -n "$c" ] && [ -x "$c" ] && [ "$(opt_version "$c")" -ge 116 ] 2>/dev/null && { echo "$c"; return 0; }
  done
  return 1
}
if ! opt=$(pick_wasm_opt); then
  say "installing binaryen@$BINARYEN_VERSION (npm) into target/npm-tools for a wasm-opt >= 116"
  npm install --prefix target/npm-tools --no-audit --no-fund --loglevel=error "binaryen@$BINARYEN_VERSION" >&2
  opt=$(pick_wasm_opt) || { say "no wasm-opt >= 116 available"; exit 1; }
fi
say "wasm-opt $(opt_version "$opt"): $opt"

say "wasm-pack build --release --target web -> $out/"
find "$out" -mindepth 1 -delete
wasm-pack --log-level warn build --release --target web --no-pack --out-dir "$out" --out-name mbkf
# wasm-pack writes a .gitignore of "*" into the package: not wanted in it.
rm -f "$out/.gitignore"

# The features rustc enables for wasm32 (reference types and multi-value
# since Rust 1.82, bulk memory, ...) must be enabled for wasm-opt to keep them.
before=$(wc -c <"$out/mbkf_bg.wasm")
"$opt" -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
  --enable-mutable-globals --enable-reference-types --enable-multivalue \
  "$out/mbkf_bg.wasm" -o "$out/mbkf_bg.opt.wasm"
mv "$out/mbkf_bg.opt.wasm" "$out/mbkf_bg.wasm"
say "wasm-opt -O3: $before -> $(wc -c <"$out/mbkf_bg.wasm") bytes"

cp npm/node.js npm/node.d.ts npm/README.md LICENSE-MIT LICENSE-APACHE "$out/"
node npm/make-package-json.mjs Cargo.toml "$out" >/dev/null

# The package must load (a broken optimizer shows here, not in a user's page).
node --input-type=module -e "const m = await import(process.argv[1] + '/node.js'); if (m.version() !== process.argv[2]) throw new Error('version ' + m.version());" "$out" "$(node -p "require(process.argv[1] + '/package.json').version" "$out")"

raw=$(wc -c <"$out/mbkf_bg.wasm")
gz=$(gzip -9 -c "$out/mbkf_bg.wasm" | wc -c)
say "$(node -p "const p = require(process.argv[1] + '/package.json'); p.name + '@' + p.version" "$out") in $out/: mbkf_bg.wasm $raw bytes, $gz gzip -9"
