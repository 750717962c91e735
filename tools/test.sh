#!/usr/bin/env bash
# Installs what is missing, builds into build/, and runs every test through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/setup.sh
wavefit_install_packages "${WAVEFIT_PACKAGES[@]}"
wavefit_build build
cd build
ctest --output-on-failure -j"$(nproc)"
