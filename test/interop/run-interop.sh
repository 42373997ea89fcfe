#!/bin/sh
# ctest entry: node-ar-drone against `quadtrack-sim serve` on loopback.
# Exit 77 (ctest: skipped) with a reason when node or node_modules is missing.
# usage: run-interop.sh QUADTRACK_SIM CONFIG
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null 2>&1; then
  echo "SKIPPED: node is not installed (Debian package nodejs)"
  exit 77
fi
if [ ! -f "$here/node_modules/ar-drone/package.json" ]; then
  echo "SKIPPED: node-ar-drone is not installed; run: npm ci --prefix test/interop --ignore-scripts"
  exit 77
fi
exec node "$here/node_ar_drone_interop.js" "$@"
