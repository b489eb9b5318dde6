#!/usr/bin/env bash
# Builds the playground into dist/: a self-contained static folder with
# relative paths (index.html, js/, css/, pkg/ with the wasm, vendor/uplot/),
# for GitHub Pages, a course server or any static host.
#
#   ./scripts/build-site.sh            build the wasm when src/ changed, then assemble dist/
#   MBKF_SKIP_WASM=1 ./scripts/build-site.sh   reuse www/pkg as it is
#   MBKF_FORCE_WASM=1 ./scripts/build-site.sh  always rebuild the wasm
set -euo pipefail
cd "$(dirname "$0")/.."

say() { printf '\033[1mbuild-site:\033[0m %s\n' "$*" >&2; }

wasm=www/pkg/mbkf_bg.wasm
needs_wasm() {
  [ "${MBKF_FORCE_WASM:-}" = 1 ] && return 0
  [ -f "$wasm" ] && [ -f www/pkg/mbkf.js ] || return 0
  # Rebuild when any input of the crate is newer than the package.
  [ -n "$(find src Cargo.toml Cargo.lock -newer "$wasm" -print -quit 2>/dev/null)" ]
}

if [ "${MBKF_SKIP_WASM:-}" != 1 ] && needs_wasm; then
  say "building the wasm package (the npm package build: release, wasm-opt on)"
  ./scripts/build-pkg.sh www/pkg
fi
[ -f "$wasm" ] || { say "www/pkg/mbkf_bg.wasm is missing: run without MBKF_SKIP_WASM"; exit 1; }

say "vendoring uPlot from node_modules"
[ -f node_modules/uplot/dist/uPlot.esm.js ] || { say "node_modules/uplot is missing: run ./scripts/setup.sh (npm install)"; exit 1; }
mkdir -p www/vendor/uplot
cp node_modules/uplot/dist/uPlot.esm.js node_modules/uplot/dist/uPlot.min.css node_modules/uplot/LICENSE www/vendor/uplot/

say "assembling dist/"
rm -rf dist
mkdir -p dist/pkg dist/vendor/uplot
cp www/index.html www/favicon.svg dist/
cp -r www/js www/css dist/
cp www/pkg/mbkf.js www/pkg/mbkf_bg.wasm dist/pkg/
cp www/vendor/uplot/* dist/vendor/uplot/
# For hosts that honour it (Netlify, Cloudflare Pages): the wasm MIME type
# and a CSP header that also covers the workers.
cat > dist/_headers <<'HEADERS'
/*
  X-Content-Type-Options: nosniff
  Referrer-Policy: no-referrer
/pkg/*.wasm
  Content-Type: application/wasm
HEADERS
# GitHub Pages: serve files as they are (no Jekyll processing).
touch dist/.nojekyll

size=$(du -sh dist | cut -f1)
wasm_kb=$(( $(stat -c %s dist/pkg/mbkf_bg.wasm) / 1024 ))
say "done: dist/ ($size; wasm ${wasm_kb} KiB). Serve it with: node scripts/serve.mjs"
