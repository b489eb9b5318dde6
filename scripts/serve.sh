#!/usr/bin/env bash
# README command one: installs the tools (idempotent), builds the
# playground into dist/ and serves it on http://127.0.0.1:8080/ (or the
# port given as the first argument or in $PORT).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build-site.sh
exec node scripts/serve.mjs "${1:-${PORT:-8080}}" dist
