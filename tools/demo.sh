#!/usr/bin/env bash
# The README's main job: set up (packages, build), then run mbemud on the embedded demo: an
# EM 2040 over the bundled NAVO JD211 survey with the built-in navigation source, KMALL over UDP
# to 127.0.0.1:6020, the 7k server on 127.0.0.1:7000, Modbus on 127.0.0.1:1502, the web console
# on 127.0.0.1:8080 and recordings in out/. The console shows the web console's URL (with its
# token) and one status line; the log goes to out/mbemud.log.
# Ctrl-C stops it and leaves complete files. Extra arguments go to mbemud (e.g. --duration-s 60).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --build-dir build
mkdir -p out
echo "mbemud: KMALL -> udp://127.0.0.1:6020, 7k server on 127.0.0.1:7000, Modbus on 127.0.0.1:1502,"
echo "        web console on http://127.0.0.1:8080/, recording to out/, log in out/mbemud.log."
echo "        Ctrl-C to stop."
log=out/mbemud.log
touch "$log"
start_bytes=$(stat -c %s "$log")
build/mbemud --config config/mbemud-demo.yaml "$@" 2>>"$log" &
pid=$!
trap 'kill -INT "$pid" 2>/dev/null || true' INT TERM
# The console's URL (with the token mbemud drew at start), from this run's part of the log.
for _ in $(seq 1 100); do
  url=$(tail -c +"$((start_bytes + 1))" "$log" | grep -o 'web console: http://[^ ]*' | head -n 1 || true)
  if [[ -n $url ]]; then echo "$url"; break; fi
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
status=0
wait "$pid" || status=$?
# Ctrl-C interrupts the first wait; wait again for the clean stop (recordings completed).
while kill -0 "$pid" 2>/dev/null; do wait "$pid" || status=$?; done
exit "$status"
