#!/usr/bin/env bash
# Sets up (packages, build with warnings as errors) and runs the whole test suite with CTest.
# Where ../shared/tools/mb-system exists (the project's machines and CI), its MB-System readers are
# put on PATH first, so the interop tests really run; elsewhere those tests are reported SKIPPED.
# The run ends with a summary line of the skipped tests and then CTest's own closing line.
# Usage: tools/test.sh [extra ctest arguments, e.g. -L core or -R kmall]
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --werror --build-dir build

# Independent readers: env.sh installs their runtime packages and puts them on PATH.
mbsystem_env=../shared/tools/mb-system/env.sh
if [[ -f $mbsystem_env ]]; then
  # shellcheck source=/dev/null
  if . "$mbsystem_env"; then
    echo "test: MB-System readers from $MBSYSTEM_BIN"
  else
    echo "test: MB-System in $mbsystem_env does not run here: its interop tests will be SKIPPED"
  fi
else
  echo "test: no $mbsystem_env: the MB-System interop tests will be SKIPPED"
fi

cd build
log=ctest.log
set +e
ctest --output-on-failure -j "$(nproc)" --timeout 600 "$@" 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
set -e

# CTest lists skipped tests under "The following tests did not run:" as "<n> - <name> (Skipped)".
mapfile -t skipped < <(sed -n 's/^[[:space:]]*[0-9]\+ - \(.*\) (Skipped)$/\1/p' "$log")
echo
echo "test: ${#skipped[@]} tests SKIPPED (they could not run here; each test's output says why)"
for name in "${skipped[@]}"; do echo "test:   skipped: $name"; done
# CTest's closing line again, last, for whoever judges the run by it.
grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$log" | tail -1 || true
exit "$rc"
