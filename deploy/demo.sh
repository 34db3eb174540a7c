#!/usr/bin/env bash
# Installs what is missing, builds, and runs the end-to-end demo (`colocate demo`).
# With `--security DIR` and no PKI in DIR yet, deploy/pki.sh makes one there first (a DIR that
# has one keeps it: its CA and identities are reused).
# COLOCATE_DEMO_NO_BUILD=1 skips the install-and-build step (a build already made in
# ${COLOCATE_BUILD_DIR:-build}, e.g. by the test of this script, tests/deploy/demo_sh_test.cpp).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ "${COLOCATE_DEMO_NO_BUILD:-0}" != 1 ]]; then
  "$root/deploy/build.sh" >&2
fi
build="${COLOCATE_BUILD_DIR:-$root/build}"
args=("$@")
for ((i = 0; i + 1 < ${#args[@]}; i++)); do
  if [[ "${args[i]}" == --security && ! -f "${args[i + 1]}/ca/ca.cert.pem" ]]; then
    "$root/deploy/pki.sh" "${args[i + 1]}" >&2
  fi
done
exec "$build/clients/cli/colocate" demo "$@"
