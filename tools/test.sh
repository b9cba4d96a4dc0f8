#!/usr/bin/env bash
# Sets up (packages, build with warnings as errors) and runs the whole test suite with CTest.
# Usage: tools/test.sh [extra ctest arguments, e.g. -L core or -R kmall]
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --werror --build-dir build
cd build
ctest --output-on-failure -j "$(nproc)" --timeout 600 "$@"
