#!/usr/bin/env bash
# The npm tarball test: `npm publish --dry-run` of pkg/ (built by
# scripts/build-pkg.sh) is clean and publishes exactly the expected files
# (tests/npm/package-check.mjs, which also checks package.json's fields);
# then packs it, installs the tarball into an empty temporary project
# (offline: it has no dependencies), runs tests/npm/smoke.mjs there with
# plain Node, type-checks tests/npm/usage.ts with tsc --noEmit
# (moduleResolution nodenext and bundler) against the installed package,
# and bundles a small app with esbuild that runs the default scenario in
# headless Chromium (tests/npm/bundle-browser.mjs).
#
#   tests/npm/test.sh [PKG_DIR]      (default: pkg; relative to the top or absolute)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
arg="${1:-pkg}"
case "$arg" in /*) ;; *) arg="$root/$arg" ;; esac
pkg="$(cd "$arg" && pwd)"
here="$root/tests/npm"
tsc="$root/node_modules/.bin/tsc"
[ -f "$pkg/package.json" ] || { echo "no package in $pkg: run scripts/build-pkg.sh" >&2; exit 1; }
[ -x "$tsc" ] || { echo "typescript missing: run npm install (scripts/setup.sh)" >&2; exit 1; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
say() { printf '\033[1mnpm test:\033[0m %s\n' "$*" >&2; }

say "npm publish --dry-run $pkg"
(cd "$pkg" && npm publish --dry-run --json --ignore-scripts >"$tmp/publish.json" 2>"$tmp/publish.err") \
  || { cat "$tmp/publish.err" >&2; exit 1; }
node "$here/package-check.mjs" "$pkg" "$tmp/publish.json" "$tmp/publish.err"

say "npm pack $pkg"
tarball="$(cd "$pkg" && npm pack --silent --pack-destination "$tmp")"
tarball="$tmp/$(basename "$tarball")"
listing="$(tar -tzf "$tarball" | sort | tr '\n' ' ')"
say "tarball $(basename "$tarball"): $listing"
for f in package/package.json package/mbkf.js package/mbkf.d.ts package/mbkf_bg.wasm package/node.js package/README.md; do
  case " $listing " in *" $f "*) ;; *) echo "missing from the tarball: $f" >&2; exit 1 ;; esac
done

mkdir "$tmp/project"
cd "$tmp/project"
printf '{ "name": "mbkf-npm-test", "private": true, "type": "module" }\n' >package.json
say "npm install $(basename "$tarball") (offline)"
npm install --offline --no-audit --no-fund --loglevel=error "$tarball"

cp "$here/smoke.mjs" "$here/usage.ts" "$here/tsconfig.json" "$here/tsconfig.bundler.json" .
say "node smoke.mjs"
node smoke.mjs
say "tsc --noEmit (nodenext)"
"$tsc" -p tsconfig.json
say "tsc --noEmit (bundler)"
"$tsc" -p tsconfig.bundler.json
say "esbuild bundle in headless Chromium"
node "$here/bundle-browser.mjs" "$tmp/project"
say "passed"
