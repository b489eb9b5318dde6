#!/usr/bin/env bash
# Builds the npm package `mbkf` into pkg/ (or the directory given):
# wasm-pack, --target web, release profile, wasm-opt on (flags in
# Cargo.toml's [package.metadata.wasm-pack.profile.release]); then the
# package.json (name, version, description, license, repository from
# Cargo.toml; types, exports, files), the Node entry and the README.
#
# wasm-pack downloads nothing: it uses the wasm-bindgen CLI on PATH (its
# version must equal the `=` pin in Cargo.toml) and the wasm-opt put first
# on PATH below.
#
#   scripts/build-pkg.sh [OUT_DIR]      (default: pkg)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-pkg}"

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
opt_dir="$(cd "$(dirname "$opt")" && pwd)"
say "wasm-opt $(opt_version "$opt") from $opt_dir"

say "wasm-pack build --release --target web -> $out/"
rm -rf "$out"
PATH="$opt_dir:$PATH" wasm-pack --log-level warn build --release --target web --no-pack --out-dir "$out" --out-name mbkf
# wasm-pack writes a .gitignore of "*" into the package: not wanted in it.
rm -f "$out/.gitignore"

cp npm/node.js npm/node.d.ts npm/README.md "$out/"
node npm/make-package-json.mjs Cargo.toml "$out" >/dev/null

# The package must load (a broken optimizer shows here, not in a user's page).
node --input-type=module -e "const m = await import('./$out/node.js'); if (m.version() !== process.argv[1]) throw new Error('version ' + m.version());" "$(node -p "require('./$out/package.json').version")"

raw=$(wc -c <"$out/mbkf_bg.wasm")
gz=$(gzip -9 -c "$out/mbkf_bg.wasm" | wc -c)
say "$(node -p "require('./$out/package.json').name + '@' + require('./$out/package.json').version") in $out/: mbkf_bg.wasm $raw bytes, $gz gzip -9"
