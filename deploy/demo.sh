#!/usr/bin/env bash
# Installs what is missing, builds, and runs the end-to-end demo (`colocate demo`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/build.sh" >&2
build="${COLOCATE_BUILD_DIR:-$root/build}"
exec "$build/clients/cli/colocate" demo "$@"
