#!/usr/bin/env bash
# Sound Speed Manager's own library against a running mbemud (CTest ssm_sis5 / ssm_sis4):
#   ssm_check.sh sis5|sis4 MBEMUD SSM_DIR TERRAIN_BAG
# Starts mbemud on free loopback ports with the built-in navigation over the JD211 survey, runs
# SSM_DIR/run.sh --sis5|--sis4 --request (SSM listens to the KMALL or .all output, transmits an S01
# profile to the K-Controller port (SIS 5) or the profile port (SIS 4), waits for it to come back
# and asks for the current profile) and requires "tx_confirmed": true, "request_answered": true and
# no listener error in its RESULT line. Prints CTest's skip marker when SSM or the data is absent.
set -euo pipefail
mode=$1 mbemud=$2 ssm=$3 bag=$4
bag=$(realpath -m "$bag")
skip() { echo "MBEMU-SKIPPED: $*"; exit 0; }
[[ -x "$ssm/run.sh" ]] || skip "Sound Speed Manager is not in $ssm"
[[ -f "$bag" ]] || skip "data file $bag is missing"
[[ -x "$mbemud" ]] || { echo "no $mbemud"; exit 1; }
command -v python3 > /dev/null || skip "python3 is not installed"

dir=$(mktemp -d "${TMPDIR:-/tmp}/mbemu-ssm-XXXXXX")
pid=
cleanup() {
  if [[ -n "$pid" ]]; then kill "$pid" 2> /dev/null || true; wait "$pid" 2> /dev/null || true; fi
  rm -rf "$dir"
}
trap cleanup EXIT

# Three free UDP ports on loopback (bound and released).
read -r listen_port kctrl_port svp_port < <(python3 -c '
import socket
ss = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(3)]
for s in ss: s.bind(("127.0.0.1", 0))
print(" ".join(str(s.getsockname()[1]) for s in ss))')

if [[ $mode == sis5 ]]; then
  outputs="  kmall_udp: {enabled: true, destination_address: 127.0.0.1, destination_port: $listen_port}"
  ssm_args=(--sis5 --svp-port "$kctrl_port")
else
  outputs="  kmall_udp: {enabled: false}
  all_udp: {enabled: true, destination_address: 127.0.0.1, destination_port: $listen_port}"
  ssm_args=(--sis4 --svp-port "$svp_port")
fi
cat > "$dir/ssm.yaml" <<YAML
sonar: {preset: em2040}
terrain: {file: $bag}
sound_velocity: {constant_speed_m_s: 1480, udp_listen_address: 127.0.0.1, udp_listen_port: $svp_port}
ping: {max_rate_hz: 2}
navigation:
  inputs:
    - name: nav
      type: builtin
      builtin:
        waypoints_deg: [[65.3083176, -168.4078415], [65.3076116, -168.3671228]]
outputs:
$outputs
kcontroller: {enabled: true, bind_address: 127.0.0.1, port: $kctrl_port}
status: {log_level: warning}
YAML
# A cast as SSM reads it (Kongsberg .asvp): warm surface water over a thermocline.
cat > "$dir/cast.asvp" <<ASVP
( SoundVelocity  1.0 0 202612170930 65.30650000 -168.38760000 -1 0 0 MVS01_00000 P 0005 )
0.00 1495.20
10.00 1494.80
20.00 1486.40
35.00 1478.10
50.00 1476.90
ASVP

"$mbemud" --config "$dir/ssm.yaml" --duration-s 150 > "$dir/mbemud.log" 2>&1 &
pid=$!
result=$("$ssm/run.sh" "${ssm_args[@]}" --listen-port "$listen_port" --listen-s 5 --wait 20 \
           --profile "$dir/cast.asvp" --request 2> "$dir/ssm.err" | grep '^RESULT ' || true)
if [[ -z "$result" ]]; then
  echo "no RESULT line from SSM"; tail -n 30 "$dir/ssm.err"; tail -n 30 "$dir/mbemud.log"; exit 1
fi
echo "$result"
python3 - "$result" <<'PY'
import json, sys
r = json.loads(sys.argv[1][len("RESULT "):])
bad = []
if r.get("tx_confirmed") is not True: bad.append("tx_confirmed is not true")
if r.get("request_answered") is not True: bad.append("request_answered is not true")
if r.get("listener_errors"): bad.append("listener errors: %s" % r["listener_errors"])
if bad:
    print("FAILED: " + "; ".join(bad)); sys.exit(1)
print("ok: SSM's transmission confirmed and its request answered")
PY
