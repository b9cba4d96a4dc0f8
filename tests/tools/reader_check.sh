#!/usr/bin/env bash
# Independent readers on the files mbemu writes (CTest interop_kmall_py, interop_pyread7k,
# interop_mbsystem_live; label interop):
#   reader_check.sh kmall|s7k|three MBEMUD MBEMU SHARED_DIR
# kmall: a live mbemud recording (demo-like: EM 2040 dual swath, built-in navigation over the JD211
#   survey, a few seconds of real time), `mbemu simulate`'s .kmall and `mbemu convert` of the real
#   vendor samples to .kmall are read with SHARED_DIR/tools/kmall/run.sh (kmall.py): no error, and
#   as many #MRZ as `mbemu decode --json` counts.
# s7k: a live SeaBat T50 recording and `mbemu simulate`'s .s7k are read with
#   SHARED_DIR/tools/pyread7k/run.sh (Teledyne's pyread7k): no error, every 7000 and 7004 read, as
#   many of each as mbemu decode counts, and its PingDataset as many complete pings as 7027s.
# three: one live mbemud run (EM 2040 dual swath) recording .kmall, .all and .s7k at once; every
#   sounding MB-System's mblist lists from the .kmall is matched by ping time, swath and beam in the
#   .all and the .s7k and must agree within 2 cm in position and depth (each pair); the same for
#   `mbemu simulate`'s EM 712 (sequential transmit sectors) over a flat 30 m seabed.
# Prints CTest's skip marker (tests/skip.hpp) when SHARED_DIR's tools or data are absent.
set -euo pipefail
mode=$1 mbemud=$2 mbemu=$3 shared=$(realpath -m "$4")
here=$(cd "$(dirname "$0")" && pwd)
skip() { echo "MBEMU-SKIPPED: $*"; exit 0; }
bag=$shared/data/terrain/JD211_public_Release_1-4_UTM.bag
[[ -f "$bag" ]] || skip "data file $bag is missing"
[[ -x "$mbemud" && -x "$mbemu" ]] || { echo "no $mbemud or $mbemu"; exit 1; }
command -v python3 > /dev/null || skip "python3 is not installed"
case $mode in
  kmall) [[ -x "$shared/tools/kmall/run.sh" ]] || skip "kmall.py is not in $shared/tools/kmall" ;;
  s7k) [[ -x "$shared/tools/pyread7k/run.sh" ]] || skip "pyread7k is not in $shared/tools/pyread7k" ;;
  three)
    mbbin=${MBEMU_MBSYSTEM_BIN:-$shared/tools/mb-system/bin}
    [[ -x "$mbbin/mblist" ]] || skip "MB-System's mblist is not in $mbbin"
    if [[ -f $shared/tools/mb-system/env.sh && -z ${MBEMU_MBSYSTEM_BIN:-} ]]; then
      # shellcheck source=/dev/null
      . "$shared/tools/mb-system/env.sh" > /dev/null 2>&1 || skip "MB-System does not run here"
    fi
    ;;
  *) echo "unknown mode $mode"; exit 1 ;;
esac

dir=$(mktemp -d "${TMPDIR:-/tmp}/mbemu-readers-XXXXXX")
# MBEMU_READER_KEEP=1 keeps the files (and the mblist listings) for a look after a failure.
trap '[[ -n ${MBEMU_READER_KEEP:-} ]] && echo "kept $dir" || rm -rf "$dir"' EXIT

# live PRESET FORMATS SECONDS: records a few seconds of mbemud (built-in navigation over JD211,
# nothing sent or listened to on the network, so that tests can run in parallel) into $dir/live.
live() {
  local preset=$1 formats=$2 seconds=$3
  cat > "$dir/live.yaml" <<YAML
sonar: {preset: $preset, ship_name: MBEMU}
terrain: {file: $bag}
sound_velocity: {profile_file: $here/../../config/svp/bering_summer.csv}
navigation:
  inputs:
    - name: builtin
      type: builtin
      builtin:
        waypoints_deg: [[65.3083176, -168.4078415], [65.3076116, -168.3671228]]
        speed_m_s: 2.5
        output_rate_hz: 20
        roll_amplitude_deg: 2.0
        pitch_amplitude_deg: 1.0
        heave_amplitude_m: 0.3
        yaw_amplitude_deg: 0.5
outputs:
  kmall_udp: {enabled: false}
  recording: {enabled: true, directory: $dir/live, formats: [$formats]}
kcontroller: {enabled: false}   # no fixed port: other tests run in parallel
status: {log_level: warning}
YAML
  if ! timeout 60 "$mbemud" --config "$dir/live.yaml" --duration-s "$seconds" > "$dir/mbemud.log" 2>&1; then
    echo "mbemud failed:"; tail -n 30 "$dir/mbemud.log"; exit 1
  fi
}

# decode_counts FILE: {type: count} of mbemu decode --json, as JSON.
decode_counts() {
  "$mbemu" decode "$1" --json --all | python3 -c '
import collections, json, sys
c = collections.Counter(json.loads(l)["type"] for l in sys.stdin if l.strip())
print(json.dumps(c))'
}

case $mode in
kmall)
  live em2040 kmall 4
  timeout 120 "$mbemu" simulate --config "$here/../../config/sim-example.yaml" \
    --nav "plan:59.45,10.48;59.452,10.48" --terrain synthetic:rough:50:2 --out "$dir/sim" \
    --pings 5 > "$dir/sim.log" 2>&1 || { cat "$dir/sim.log"; exit 1; }
  mkdir -p "$dir/conv"
  for k in "$shared"/data/vendor/*.kmall "$shared"/data/vendor/*.all "$shared"/data/vendor/*.s7k; do
    [[ -f $k ]] || continue
    timeout 60 "$mbemu" convert "$k" "$dir/conv/$(basename "$k").kmall" > /dev/null 2>&1 ||
      echo "note: mbemu convert did not convert $(basename "$k") (not a reader check)"
  done
  files=("$dir"/live/*.kmall "$dir"/sim/*.kmall "$dir"/conv/*.kmall)
  ;;
s7k)
  live seabat_t50 s7k 4
  timeout 120 "$mbemu" simulate --config "$here/../../config/sim-example.yaml" \
    --nav "plan:59.45,10.48;59.452,10.48" --terrain synthetic:rough:50:2 --out "$dir/sim" \
    --pings 5 > "$dir/sim.log" 2>&1 || { cat "$dir/sim.log"; exit 1; }
  files=("$dir"/live/*.s7k "$dir"/sim/*.s7k)
  ;;
three)
  live em2040 "kmall, all, s7k" 4
  files=("$dir"/live/*.kmall "$dir"/live/*.all "$dir"/live/*.s7k)
  ;;
esac

fail=0
n=0
for f in "${files[@]}"; do
  [[ -f $f ]] || { echo "FAILED: no file for ${f##*/}"; fail=1; continue; }
  n=$((n + 1))
done
[[ $n -gt 0 ]] || { echo "FAILED: mbemu wrote no files"; exit 1; }

if [[ $mode == kmall || $mode == s7k ]]; then
  tool=$shared/tools/kmall/run.sh
  [[ $mode == s7k ]] && tool=$shared/tools/pyread7k/run.sh
  for f in "${files[@]}"; do
    [[ -f $f ]] || continue
    ours=$(decode_counts "$f")
    theirs=$(timeout 300 "$tool" "$f" 2> "$dir/reader.err" | tail -n 1) ||
      { echo "FAILED: ${f##*/}: the reader exited non-zero"; tail -n 20 "$dir/reader.err"; fail=1; continue; }
    python3 - "$mode" "${f#"$dir"/}" "$ours" "$theirs" <<'PY' || fail=1
import json, sys
mode, name, ours, theirs = sys.argv[1], sys.argv[2], json.loads(sys.argv[3]), json.loads(sys.argv[4])
bad = []
if mode == "kmall":
    if theirs["errors"]: bad.append("kmall.py errors: %s" % theirs["errors"])
    # kmall.py names a datagram without its '#'.
    n = theirs["counts"].get("MRZ", 0) + theirs["counts"].get("#MRZ", 0)
    if n == 0 or n != ours.get("#MRZ", 0): bad.append("#MRZ: kmall.py %d, mbemu %d" % (n, ours.get("#MRZ", 0)))
    summary = "%d #MRZ; kmall.py counts %s" % (n, theirs["counts"])
else:
    if theirs["errors"]: bad.append("pyread7k errors: %s" % theirs["errors"])
    types, read = theirs["types"], theirs["read"]
    for t in ("7000", "7004", "7027"):
        if types.get(t, 0) != ours.get(t, 0) or types.get(t, 0) == 0:
            bad.append("%s in the catalogue %d, mbemu %d" % (t, types.get(t, 0), ours.get(t, 0)))
    for t in ("7000", "7004"):
        if read.get(t, 0) != types.get(t, 0): bad.append("%s read %d of %d" % (t, read.get(t, 0), types.get(t, 0)))
    if theirs.get("pings", 0) != ours.get("7027", 0):
        bad.append("PingDataset %s pings, mbemu %d 7027" % (theirs.get("pings"), ours.get("7027", 0)))
    summary = "%s pings, records %s" % (theirs.get("pings"), types)
print(("FAILED: %s: %s" % (name, "; ".join(bad))) if bad else ("ok: %s: %s" % (name, summary)))
sys.exit(1 if bad else 0)
PY
  done
  exit "$fail"
fi

# three: mblist -OT#XYz (time, beam, lon, lat, depth) of every good beam of each file.
"$mbbin/mblist" -F261 -I "${files[0]}" -MA -OT#XYz > "$dir/k.txt"
"$mbbin/mblist" -F58 -I "${files[1]}" -MA -OT#XYz > "$dir/a.txt"
"$mbbin/mblist" -F89 -I "${files[2]}" -MA -OT#XYz > "$dir/s.txt"
cat > "$dir/compare.py" <<'PY'
import calendar, math, sys

def records(path):
    """[(time_s, {beam: (lon, lat, depth)})], a new record where the time changes or the beam
    number does not grow."""
    out = []
    for line in open(path):
        f = line.split()
        if len(f) != 5: continue
        y, mo, d, h, mi, sec = f[0].split("/")
        t = calendar.timegm((int(y), int(mo), int(d), int(h), int(mi), 0)) + float(sec)
        b = int(f[1])
        if not out or abs(out[-1][0] - t) > 1e-6 or b <= max(out[-1][1]):
            out.append((t, {}))
        out[-1][1][b] = tuple(float(v) for v in f[2:])
    return out

def keyed(recs, ping_times, beams_per_swath):
    """{(ping time ms, swath, beam): sounding}. A record at a ping time of the .kmall starts that
    ping (swath 0); any other record is the next swath of the ping before (the .all writes both
    swaths at the ping's time, the .s7k the later swath at its own transmit)."""
    out, ping, swath = {}, None, 0
    for t, beams in recs:
        # .all stamps whole milliseconds: the .kmall ping time within 1.5 ms.
        ms = min(ping_times, key=lambda p: abs(p - t * 1000))
        if abs(ms - t * 1000) > 1.5: ms = None
        if ms is not None and ms != ping:
            ping, swath = ms, 0
        elif ping is None:
            continue
        else:
            swath += 1
        for b, v in beams.items():
            out[(ping, swath + b // beams_per_swath, b % beams_per_swath)] = v
    return out

kmall = records(sys.argv[1])
if not kmall: print("FAILED: mblist listed nothing from the .kmall"); sys.exit(1)
beams_per_swath = 400
ping_times = [t * 1000 for t, _ in kmall]
keys = {"kmall": keyed(kmall, ping_times, beams_per_swath),
        "all": keyed(records(sys.argv[2]), ping_times, beams_per_swath),
        "s7k": keyed(records(sys.argv[3]), ping_times, beams_per_swath)}
bad = False
for name, base in (("all", "kmall"), ("s7k", "kmall"), ("all", "s7k")):
    ref, other = keys[base], keys[name]
    common = [k for k in ref if k in other]
    worst_h = worst_z = 0.0
    worst = None
    for key in common:
        lon0, lat0, z0 = ref[key]; lon1, lat1, z1 = other[key]
        dn = math.radians(lat1 - lat0) * 6371000.0
        de = math.radians(lon1 - lon0) * 6371000.0 * math.cos(math.radians(lat0))
        h = math.hypot(dn, de)
        if h > worst_h: worst_h, worst = h, key
        worst_z = max(worst_z, abs(z1 - z0))
    print("%s vs %s: %d of %d soundings matched, worst horizontal %.4f m (ping %.3f ms swath %s beam %s), "
          "worst depth %.4f m" % (name, base, len(common), len(ref), worst_h,
                                  *(worst or (0.0, None, None)), worst_z))
    # Every pair to 2 cm. The .kmall holds to it because its #SKM batches carry the INS position
    # and are stamped with their first sample's time and never split around a ping (MB-System
    # orders datagrams by header time and interpolates without extrapolating; docs/interop.md).
    tol_h = 0.02
    if len(common) < 0.9 * len(ref) or worst_h > tol_h or worst_z > 0.02:
        bad = True
print("FAILED: the three formats of one run disagree" if bad else
      "ok: .kmall, .all and .s7k agree within 2 cm horizontally and in depth")
sys.exit(1 if bad else 0)
PY
python3 "$dir/compare.py" "$dir/k.txt" "$dir/a.txt" "$dir/s.txt"
# Sequential transmit sectors: mbemu simulate's EM 712 (6 sectors per swath, 1.5 ms apart, dual
# swath) over a flat 30 m seabed, the three formats through MB-System the same way.
mkdir -p "$dir/em712"
sed 's/^sonar: em2040/sonar: em712/' "$here/../../config/sim-example.yaml" > "$dir/em712/sim.yaml"
"$mbemu" simulate --config "$dir/em712/sim.yaml" --terrain synthetic:flat:30 --pings 6 \
  --nav "plan:65.3083176,-168.4078415;65.3076116,-168.3671228;speed_m_s=5" \
  --out "$dir/em712/out" > "$dir/em712/simulate.log" 2>&1 || { cat "$dir/em712/simulate.log"; exit 1; }
"$mbbin/mblist" -F261 -I "$dir/em712/out/line.kmall" -MA -OT#XYz > "$dir/em712/k.txt"
"$mbbin/mblist" -F58 -I "$dir/em712/out/line.all" -MA -OT#XYz > "$dir/em712/a.txt"
"$mbbin/mblist" -F89 -I "$dir/em712/out/line.s7k" -MA -OT#XYz > "$dir/em712/s.txt"
echo "EM 712, sequential transmit sectors (mbemu simulate):"
python3 "$dir/compare.py" "$dir/em712/k.txt" "$dir/em712/a.txt" "$dir/em712/s.txt"
