#!/usr/bin/env bash
# The README's main job: set up (packages, build), then run mbemud on the embedded demo: an
# EM 2040 over the bundled NAVO JD211 survey with the built-in navigation source, KMALL over UDP
# to 127.0.0.1:6020, the 7k server on 127.0.0.1:7000, Modbus on 127.0.0.1:1502 and recordings
# in out/. The console shows one status line; the log goes to out/mbemud.log.
# Ctrl-C stops it and leaves complete files. Extra arguments go to mbemud (e.g. --duration-s 60).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --build-dir build
mkdir -p out
echo "mbemud: KMALL -> udp://127.0.0.1:6020, 7k server on 127.0.0.1:7000, Modbus on 127.0.0.1:1502,"
echo "        recording to out/, log in out/mbemud.log. Ctrl-C to stop."
exec build/mbemud --config config/mbemud-demo.yaml "$@" 2>>out/mbemud.log
