#!/usr/bin/env bash
# The README's main job: set up, build, and run the demo.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --build-dir build
exec build/mbemu --help
