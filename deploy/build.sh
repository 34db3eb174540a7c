#!/usr/bin/env bash
# Configures and builds Colocate into ${COLOCATE_BUILD_DIR:-build} (Release, warnings as errors).
# Extra CMake arguments are passed through, e.g. -DCOLOCATE_SANITIZE=ON.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/install-deps.sh"
build="${COLOCATE_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCOLOCATE_WERROR=ON "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
