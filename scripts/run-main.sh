#!/usr/bin/env bash
# Installs what is missing (Debian packages), builds the dynkern tool in
# Release and runs the main job: the paper's experiment, quick preset.
# Results go to out/quick (an interrupted run resumes where it stopped).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target dynkern_cli
./build/cli/dynkern experiment --preset quick --out out/quick "$@"
