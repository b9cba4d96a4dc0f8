#!/usr/bin/env bash
# Coverage-guided fuzzing of every decoder and parser (fuzz/, docs/reliability.md "Fuzzing"): builds
# the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs each for SECONDS, one at a
# time at the lowest CPU priority, on its corpus fuzz/corpus/<target>/. Afterwards the corpus is
# replaced by the minimised merge (-merge=1) of itself and the new inputs. A crash, hang or broken
# invariant stops that target; the input is kept in build-fuzz/crashes/<target>/: fix the decoder,
# then keep the input in fuzz/regressions/<target>/ (the CTest replay runs it in every build).
# A tool, not a CI gate. Usage: tools/fuzz.sh [SECONDS] [TARGET...]   (default 60 s, all targets)
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
[[ $# -gt 0 ]] && shift
targets=(kmall all s7k s7k_frames nav_lexer nmea_sentence attitude_binary nav_decoder config_yaml
         svp_file modbus_pdu)
[[ $# -gt 0 ]] && targets=("$@")
# The largest input per target (libFuzzer's -max_len), in bytes: a little above the largest frame
# or seed the target needs (an NMEA sentence, a KM binary frame of kKmbMaxBytes, a Modbus PDU of
# 253 bytes); merged at these, s7k keeps all but 2 of the edges its 8 KiB seeds reach, all and
# nav_decoder all but 3. Longer inputs only slow every execution down and grow the corpus.
declare -A max_len_bytes=([kmall]=2048 [all]=4096 [s7k]=2048 [s7k_frames]=2048 [nav_lexer]=2048
  [nmea_sentence]=256 [attitude_binary]=640 [nav_decoder]=512 [config_yaml]=2048 [svp_file]=1024
  [modbus_pdu]=256)

# The project's build dependencies, then clang and its libFuzzer runtime (only for fuzzing).
tools/setup.sh --deps-only
missing=()
for p in clang libclang-rt-14-dev python3 time; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}"
fi

build=build-fuzz
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMBEMU_FUZZ=ON -DMBEMU_TESTS=OFF >/dev/null
cmake --build "$build" -j 2 --target "${targets[@]/#/fuzz_}"

export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# While fuzzing, ASan records no allocation stacks and keeps a 16 MiB quarantine: the stack
# depot and fresh quarantine pages cost config_yaml (yaml-cpp allocates per node) a third of its
# CPU. A finding is re-run below with the full reports (allocation and free stacks).
full_asan=alloc_dealloc_mismatch=0
export ASAN_OPTIONS=$full_asan:malloc_context_size=0:quarantine_size_mb=16
summary=()
for t in "${targets[@]}"; do
  corpus=fuzz/corpus/$t
  if [[ ! -d $corpus ]] || [[ -z $(ls -A "$corpus") ]]; then
    # Seeds come from data/ and from mbemu's own output (needs the normal build's mbemu).
    [[ -x build/mbemu ]] || cmake --build build --target mbemu
    python3 fuzz/seed_corpus.py build
  fi
  new=$build/new/$t crashes=$build/crashes/$t log=$build/logs/$t.log
  rm -rf "$new"
  mkdir -p "$new" "$crashes" "$build/logs"
  max_len=${max_len_bytes[$t]:-16384}
  echo "fuzz: $t for ${seconds}s, inputs up to $max_len bytes"
  rc=0
  # CPU seconds too: on a shared machine at nice 19 exec/s measures the load as much as the target.
  nice -n 19 /usr/bin/time -o "$build/logs/$t.cpu" -f "%U %S" \
    "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$crashes/" "$new" "$corpus" \
    >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cpu_s=$(awk '/^[0-9.]+ [0-9.]+$/ {print $1 + $2}' "$build/logs/$t.cpu" | tail -1)
  cpu_rate=$(awk -v n="${execs:-0}" -v s="${cpu_s:-0}" 'BEGIN { if (s > 0) printf "%.0f", n / s; else print 0 }')
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
  # Minimise: keep the smallest set of inputs that covers the edges corpus and new inputs cover
  # (-use_counters=0: hit counts are left for the next run to find again; this keeps the
  # committed corpus a quarter of the size with the same edges).
  min=$build/min/$t
  rm -rf "$min"
  mkdir -p "$min"
  if nice -n 19 "$build/fuzz/fuzz_$t" -merge=1 -use_counters=0 -max_len="$max_len" "$min" "$corpus" "$new" \
    >"$build/logs/$t.merge.log" 2>&1; then
    rm -rf "$corpus"
    mv "$min" "$corpus"
  else
    echo "fuzz: $t: merge failed (see $build/logs/$t.merge.log); corpus left as it was"
  fi
  line="$t: ${execs:-0} executions in ${seconds}s (${rate:-0}/s; ${cpu_s:-?} CPU s, ${cpu_rate}/CPU s), ${cov:-no coverage}, corpus $(ls "$corpus" | wc -l) inputs"
  line+=" ($(du -sk --apparent-size "$corpus" | cut -f1) KiB)"
  if [[ $rc -ne 0 ]]; then
    line+=", FOUND a problem (exit $rc): $(ls "$crashes" | tr '\n' ' ')see $log"
    # The newest finding again, with ASan's allocation and free stacks.
    finding=$(ls -t "$crashes"/* 2>/dev/null | head -n 1 || true)
    if [[ -n $finding ]]; then
      ASAN_OPTIONS=$full_asan "$build/fuzz/fuzz_$t" "$finding" >"$log.full" 2>&1 || true
      line+=" (full report: $log.full)"
    fi
  fi
  echo "fuzz: $line"
  summary+=("$line")
done
echo
printf 'fuzz: %s\n' "${summary[@]}"
