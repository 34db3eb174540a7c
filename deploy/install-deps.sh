#!/usr/bin/env bash
# Installs Colocate's build and test dependencies from Debian 12's archive when any is missing.
# Safe to run repeatedly: it only calls apt-get when a package is not installed yet.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libsqlite3-dev sqlite3 nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  openssl libssl-dev clang-format
  chromium  # the report's browser test (tests/e2e/report_cli_test.cpp), headless
  clang libclang-rt-14-dev  # the sanitizer job and libFuzzer (deploy/sanitize.sh)
  gdb  # a hung test prints its stacks (tests/clients/cli/hang_watchdog.hpp)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
