#!/usr/bin/env bash
# Soak run of mbemud (design: docs/reliability.md, "Soak"). For --duration-s seconds: mbemud at
# its highest physics-limited rate (tools/soak/mbemud-soak.yaml.in), navigation over UDP from
# `mbemu navgen`, a 7k client subscribed and reading (`mbemu s7k-client`), the UDP outputs
# drained, the Modbus status polled, and hostile input on every input port at a steady trickle
# (tools/soak/soak_peer.py); everything on 127.0.0.1. Then prints missed pings, the VmRSS slope,
# dropped records and whether every recorded file reads back whole (`mbemu decode`, and
# MB-System's mbinfo when ../shared/tools/mb-system is there).
# Exit 0 when every check passed, 1 when one failed, 2 on bad usage or missing binaries.
set -euo pipefail

usage() {
  cat <<'USAGE'
usage: tools/soak.sh --duration-s N [--build-dir DIR] [--work-dir DIR] [--hostile-hz HZ]
                     [--rotate-s S] [--keep]
  --duration-s N   length of the run (s), at least 30
  --build-dir DIR  where mbemud and mbemu are (default build)
  --work-dir DIR   config, logs and recordings (default: a new directory under /tmp)
  --hostile-hz HZ  hostile items per second over all ports (default 8)
  --rotate-s S     recording rotation (default 600)
  --keep           keep the work directory (kept anyway when a check fails)
USAGE
}

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
duration_s=""; build_dir="$repo/build"; work=""; hostile_hz=8; rotate_s=600; keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --duration-s) duration_s=${2:?}; shift 2 ;;
    --build-dir) build_dir=$(cd "${2:?}" && pwd); shift 2 ;;
    --work-dir) work=${2:?}; shift 2 ;;
    --hostile-hz) hostile_hz=${2:?}; shift 2 ;;
    --rotate-s) rotate_s=${2:?}; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "soak: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ "$duration_s" =~ ^[0-9]+$ ]] && [ "$duration_s" -ge 30 ] || { usage >&2; exit 2; }
for b in mbemud mbemu; do
  [ -x "$build_dir/$b" ] || { echo "soak: $build_dir/$b missing (cmake --build $build_dir --target mbemud mbemu)" >&2; exit 2; }
done
[ -n "$work" ] || work=$(mktemp -d /tmp/mbemu-soak.XXXXXX)
mkdir -p "$work/rec"
work=$(cd "$work" && pwd)

# ---- Every child is ours: stop them all on any exit -------------------------------------------
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---- Free loopback ports and the configuration ------------------------------------------------
read -r nav_port svp_port kmall_port all_port s7k_port modbus_port kctrl_port < <(python3 - <<'PY'
import socket
socks = []
for kind in ("udp", "udp", "udp", "udp", "tcp", "tcp", "udp"):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM if kind == "udp" else socket.SOCK_STREAM)
    s.bind(("127.0.0.1", 0)); socks.append(s)
print(" ".join(str(s.getsockname()[1]) for s in socks))
PY
)
sed -e "s|@REPO@|$repo|g" -e "s|@WORK@|$work|g" -e "s|@NAV_PORT@|$nav_port|" \
    -e "s|@SVP_PORT@|$svp_port|" -e "s|@KMALL_PORT@|$kmall_port|" -e "s|@ALL_PORT@|$all_port|" \
    -e "s|@S7K_PORT@|$s7k_port|" -e "s|@MODBUS_PORT@|$modbus_port|" -e "s|@KCTRL_PORT@|$kctrl_port|" -e "s|@ROTATE_S@|$rotate_s|" \
    "$repo/tools/soak/mbemud-soak.yaml.in" > "$work/mbemud-soak.yaml"
"$build_dir/mbemud" --config "$work/mbemud-soak.yaml" --check-config > "$work/check-config.log" 2>&1 \
  || { cat "$work/check-config.log" >&2; exit 2; }
"$build_dir/mbemu" s7k-client --request-out "$work/s7k-request.bin"

echo "soak: ${duration_s} s in $work (nav udp $nav_port, svp udp $svp_port, kmall udp $kmall_port," \
     "all udp $all_port, 7k tcp $s7k_port, modbus tcp $modbus_port, k-controller udp $kctrl_port)"

# ---- The run -----------------------------------------------------------------------------------
waypoints="65.3083176,-168.4078415;65.3076116,-168.3671228;65.3058190,-168.3673018;65.3065249,-168.4080178"
"$build_dir/mbemu" navgen --udp "$nav_port" --waypoints "$waypoints" --attitude-hz 20 \
  --duration-s $((duration_s + 30)) > "$work/navgen.log" 2>&1 &
pids+=($!)
python3 "$repo/tools/soak/soak_peer.py" --nav-port "$nav_port" --svp-port "$svp_port" \
  --s7k-port "$s7k_port" --modbus-port "$modbus_port" --kmall-port "$kmall_port" \
  --all-port "$all_port" --kctrl-port "$kctrl_port" --duration-s "$duration_s" --hostile-hz "$hostile_hz" \
  --s7k-request "$work/s7k-request.bin" --csv-out "$work/modbus.csv" \
  --summary-out "$work/peer.json" > "$work/peer.log" 2>&1 &
peer_pid=$!; pids+=($peer_pid)
"$build_dir/mbemud" --config "$work/mbemud-soak.yaml" --duration-s "$duration_s" \
  > "$work/mbemud.out" 2> "$work/mbemud.log" &
mbemud_pid=$!; pids+=($mbemud_pid)
"$build_dir/mbemu" s7k-client --port "$s7k_port" --duration-s "$duration_s" \
  > "$work/s7k-client.log" 2>&1 &
client_pid=$!; pids+=($client_pid)

# VmRSS every 5 s while mbemud runs (bounded by its --duration-s).
echo "t_s,vmrss_kib" > "$work/rss.csv"
t0=$(date +%s)
while kill -0 "$mbemud_pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$mbemud_pid/status" 2>/dev/null || true)
  [ -n "$rss" ] && echo "$(( $(date +%s) - t0 )),$rss" >> "$work/rss.csv"
  sleep 5
  [ $(( $(date +%s) - t0 )) -le $((duration_s + 120)) ] || { echo "soak: mbemud did not stop" >&2; break; }
done
mbemud_rc=0; wait "$mbemud_pid" || mbemud_rc=$?
client_rc=0; wait "$client_pid" || client_rc=$?
wait "$peer_pid" || true

# ---- Figures -----------------------------------------------------------------------------------
files_ok=1
files_report=""
mbs=0
if [ -f "$repo/../shared/tools/mb-system/env.sh" ]; then
  # shellcheck disable=SC1091
  if . "$repo/../shared/tools/mb-system/env.sh" 2>>"$work/mbsystem.log"; then mbs=1; fi
fi
for f in "$work"/rec/*; do
  [ -f "$f" ] || continue
  name=$(basename "$f")
  summary=$("$build_dir/mbemu" decode "$f" 2>&1 | grep -E "bad datagram" | tail -1 || true)
  bad=$(sed -n 's/.* \([0-9][0-9]*\) bad datagram.*/\1/p' <<<"$summary")
  verdict="decode: ${bad:-?} bad"
  [ "${bad:-x}" = "0" ] || files_ok=0
  if [ "$mbs" = 1 ]; then
    case "$name" in *.kmall) fmt=261 ;; *.all) fmt=58 ;; *.s7k) fmt=89 ;; *) fmt="" ;; esac
    if [ -n "$fmt" ]; then
      if info=$(mbinfo -F"$fmt" -I "$f" 2>&1); then
        pings=$(sed -n 's/^Number of Records: *\([0-9]*\).*/\1/p' <<<"$info" | head -1)
        verdict="$verdict; mbinfo -F$fmt: ${pings:-?} records"
        [ -n "$pings" ] && [ "$pings" -gt 0 ] || files_ok=0
      else
        verdict="$verdict; mbinfo -F$fmt FAILED"; files_ok=0
      fi
    fi
  fi
  files_report+="    $name ($(stat -c %s "$f") B): $verdict"$'\n'
done
[ -n "$files_report" ] || { files_ok=0; files_report="    (no recordings)"$'\n'; }

last_status=$(grep "status:" "$work/mbemud.log" | tail -1 || true)
rc=0
python3 - "$work" "$duration_s" "$mbemud_rc" "$client_rc" "$files_ok" "$mbs" "$last_status" \
  "$files_report" <<'PY' || rc=$?
import csv, json, re, sys
work, duration_s, mbemud_rc, client_rc, files_ok, mbs, status, files = sys.argv[1:9]
ok = True
def check(cond, text):
    global ok
    ok &= bool(cond)
    print("  [%s] %s" % ("ok" if cond else "FAIL", text))

def field(pattern, default=0):
    m = re.search(pattern, status)
    return int(m.group(1)) if m else default

pings = field(r"\| pings (\d+)")
missed = field(r"missed (\d+)")
overrun = field(r"overrun (\d+)")
stale = field(r" stale (\d+)")
outputs = re.findall(r"\| out (\S+): (\d+) sent, (\d+) dropped", status)
rows = [(float(t), float(k)) for t, k in csv.reader(open(work + "/rss.csv")) if t != "t_s"]
warm = [r for r in rows if r[0] >= min(60.0, 0.2 * float(duration_s))]
slope = None
if len(warm) >= 3:
    n = len(warm); mt = sum(t for t, _ in warm) / n; mk = sum(k for _, k in warm) / n
    den = sum((t - mt) ** 2 for t, _ in warm)
    slope = sum((t - mt) * (k - mk) for t, k in warm) / den if den > 0 else 0.0
peer = json.load(open(work + "/peer.json")) if __import__("os").path.exists(work + "/peer.json") else {}
client = open(work + "/s7k-client.log").read().strip().splitlines()
print("soak results (%s s, work dir %s)" % (duration_s, work))
print("  pings %d (%.2f Hz), missed %d, overruns %d, stale-skipped %d" %
      (pings, pings / float(duration_s), missed, overrun, stale))
if rows:
    print("  VmRSS %d KiB at %d s -> %d KiB at %d s; slope after warm-up %s" %
          (rows[0][1], rows[0][0], rows[-1][1], rows[-1][0],
           "%.1f KiB/min (%.2f MiB/h)" % (slope * 60, slope * 3600 / 1024) if slope is not None else "n/a"))
for name, sent, dropped in outputs:
    print("  out %-14s %s sent, %s dropped" % (name, sent, dropped))
for line in client:
    print("  " + line)
if peer:
    print("  udp sinks: " + ", ".join("%s %d datagrams" % (n, s["datagrams"]) for n, s in peer["udp_sinks"].items()))
    print("  modbus polls: %d answered, %d failed, slowest reply %.1f ms" %
          (peer["modbus_polls_ok"], peer["modbus_polls_failed"], 1000 * peer["modbus_max_latency_s"]))
    print("  hostile items sent: " + ", ".join("%s %d" % kv for kv in peer["hostile_sent"].items()) +
          " (modbus answered %d, closed %d)" % (peer["hostile_modbus_answered"], peer["hostile_modbus_closed"]))
print("  recordings%s:" % ("" if mbs == "1" else " (MB-System not available: mbinfo part skipped)"))
print(files, end="")
check(mbemud_rc == "0", "mbemud exited cleanly (status %s)" % mbemud_rc)
check(pings > 0, "pings were made")
check(client_rc == "0", "the 7k client got records and no broken one")
check(peer and peer["modbus_polls_failed"] == 0, "every Modbus status poll was answered")
check(files_ok == "1", "every recorded file reads back whole")
sys.exit(0 if ok else 1)
PY
if [ "$rc" -eq 0 ] && [ "$keep" = 0 ]; then rm -rf "$work"; else echo "soak: kept $work"; fi
exit "$rc"
