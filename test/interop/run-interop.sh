#!/bin/sh
# ctest entry: node-ar-drone against `quadtrack-sim serve` on loopback.
# Exit 77 (ctest: skipped) with a reason when node or node_modules is missing,
# except in CI (CI=true): there the interop test may not vanish, it fails.
# usage: run-interop.sh QUADTRACK_SIM CONFIG
here=$(cd "$(dirname "$0")" && pwd)
skip() {
  if [ "${CI:-}" = "true" ]; then
    echo "FAIL: $1 (CI=true: the interop test may not be skipped)"
    exit 1
  fi
  echo "SKIPPED: $1"
  exit 77
}
if ! command -v node >/dev/null 2>&1; then
  skip "node is not installed (Debian package nodejs)"
fi
if [ ! -f "$here/node_modules/ar-drone/package.json" ]; then
  skip "node-ar-drone is not installed; run: npm ci --prefix test/interop --ignore-scripts"
fi
exec node "$here/node_ar_drone_interop.js" "$@"
