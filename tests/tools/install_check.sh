#!/usr/bin/env bash
# The installed mbemu (docs/install.md; CTest install_prefix, install_deb, install_unit):
#   install_check.sh prefix|deb|unit BUILD_DIR
# prefix: `cmake --install` into a temporary prefix; the FHS layout is there, the service
#   configuration names only files inside the prefix, the installed copy of the demo configuration
#   checks out, a preset named in a configuration outside the prefix is found in the installed
#   share/mbemu/config, and the installed mbemud runs on the installed etc/mbemud/mbemud.yaml
#   (its ports moved to free ones, kcontroller to port 0) for a few seconds: it pings, records
#   .kmall that the installed mbemu decodes, stops cleanly, and writes no console status line
#   (its stdout is not a terminal).
# deb: `cpack -G DEB` into a temporary directory; the control fields (Depends: the Debian runtime
#   packages, no -dev package; the conffile) and the file list; nothing is installed.
# unit: `systemd-analyze verify` on the unit installed into a temporary prefix.
# Prints CTest's skip marker (tests/skip.hpp) when a tool is missing.
set -euo pipefail
mode=$1 build=$(realpath "$2")
skip() { echo "MBEMU-SKIPPED: $*"; exit 0; }
fail() { echo "FAIL: $*"; exit 1; }
dir=$(mktemp -d "${TMPDIR:-/tmp}/mbemu-install-XXXXXX")
# MBEMU_INSTALL_KEEP=1 keeps the prefix and logs for a look after a failure.
trap '[[ -n ${MBEMU_INSTALL_KEEP:-} ]] && echo "kept $dir" || rm -rf "$dir"' EXIT
prefix=$dir/prefix

install_prefix() {
  cmake --install "$build" --prefix "$prefix" > "$dir/install.log" 2>&1 ||
    { tail -n 20 "$dir/install.log"; fail "cmake --install failed"; }
}

case $mode in
  prefix)
    command -v python3 > /dev/null || skip "python3 is not installed"
    install_prefix
    for f in bin/mbemu bin/mbemud etc/mbemud/mbemud.yaml lib/systemd/system/mbemud.service \
             share/mbemu/config/mbemud-demo.yaml share/mbemu/config/sim-example.yaml \
             share/mbemu/config/sonars/em2040.yaml share/mbemu/config/sonars/seabat_t50.yaml \
             share/mbemu/config/svp/bering_summer.csv share/mbemu/config/schema.md \
             share/mbemu/data/terrain/JD211_public_Release_1-4_UTM.bag \
             share/mbemu/data/navlogs/polarx2.log share/mbemu/data/vendor/em2040_MRZ_versionH.kmall \
             share/doc/mbemu/README.md share/doc/mbemu/docs/install.md; do
      [[ -e $prefix/$f ]] || fail "$f is not installed"
    done
    [[ -x $prefix/bin/mbemud && -x $prefix/bin/mbemu ]] || fail "bin/ is not executable"
    conf=$prefix/etc/mbemud/mbemud.yaml
    # Every path the service configuration names is inside the prefix.
    paths=$(sed -n 's/^ *\(simulation_file\|preset_file\|file\|profile_file\|watch_file\|directory\): *\([^ #]*\).*/\2/p' "$conf")
    [[ $(wc -l <<< "$paths") -ge 5 ]] || fail "expected 5 paths in $conf, got: $paths"
    while read -r p; do
      [[ $p == "$prefix"/* ]] || fail "$conf names $p, outside the prefix"
    done <<< "$paths"
    grep -q "directory: $prefix/var/lib/mbemud" "$conf" || fail "recordings not in var/lib/mbemud"
    grep -q "^ExecStart=$prefix/bin/mbemud --config $conf\$" "$prefix/lib/systemd/system/mbemud.service" ||
      fail "the unit's ExecStart is not $prefix/bin/mbemud --config $conf"
    # The installed demo configuration (relative paths into share/mbemu/data) checks out.
    "$prefix/bin/mbemud" --config "$prefix/share/mbemu/config/mbemud-demo.yaml" --check-config \
      > "$dir/demo-check.log" 2>&1 || { cat "$dir/demo-check.log"; fail "installed demo config"; }
    grep -q "terrain: $prefix/share/mbemu/data/terrain/" "$dir/demo-check.log" ||
      { cat "$dir/demo-check.log"; fail "the installed demo does not use the installed terrain"; }
    # A preset named in a configuration elsewhere is the installed one.
    mkdir -p "$dir/elsewhere"
    cat > "$dir/elsewhere/by-name.yaml" <<YAML
sonar: {preset: em2040}
terrain: {file: $prefix/share/mbemu/data/terrain/JD211_public_Release_1-4_UTM.bag}
navigation:
  inputs:
    - {name: builtin, type: builtin, builtin: {waypoints_deg: [[65.3083, -168.4078], [65.3076, -168.3671]]}}
outputs: {kmall_udp: {enabled: false}}
kcontroller: {enabled: false}
YAML
    "$prefix/bin/mbemud" --config "$dir/elsewhere/by-name.yaml" --check-config > "$dir/name-check.log" 2>&1 ||
      { cat "$dir/name-check.log"; fail "configuration with a preset name"; }
    grep -q "sonar: EM2040 ($prefix/share/mbemu/config/sonars/em2040.yaml)" "$dir/name-check.log" ||
      { cat "$dir/name-check.log"; fail "the preset name did not resolve to the installed preset"; }

    # The service configuration with free loopback ports (K-Controller and web on 0: ephemeral).
    ports=$(python3 - <<'PY'
import socket
socks = []
for _ in range(8):
    t = socket.socket(socket.AF_INET, socket.SOCK_STREAM); t.bind(("127.0.0.1", 0))
    port = t.getsockname()[1]
    u = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        u.bind(("127.0.0.1", port))
    except OSError:
        continue
    socks += [t, u]
    print(port)
PY
)
    awk -v ports="$ports" '
      BEGIN { n = split(ports, free, "\n"); k = 0 }
      /^[a-z_]+:/ { section = $1 }
      match($0, /^ *([a-z_]+_)?port: *[0-9]+/) {
        value = (section == "kcontroller:" || section == "web:") ? 0 : free[++k]
        sub(/port: *[0-9]+/, "port: " value)
      }
      { print }' "$conf" > "$dir/run.yaml"
    grep -q "port: 14002\|port: 7000\|port: 1502" "$dir/run.yaml" && fail "ports not replaced"
    rc=0
    timeout 90 "$prefix/bin/mbemud" --config "$dir/run.yaml" --duration-s 5 \
      > "$dir/stdout.log" 2> "$dir/stderr.log" || rc=$?
    [[ $rc -eq 0 ]] || { tail -n 30 "$dir/stderr.log"; fail "installed mbemud exited with $rc"; }
    pings=$(sed -n 's/.*mbemud: stopped after \([0-9]*\) pings.*/\1/p' "$dir/stderr.log")
    [[ -n $pings && $pings -gt 0 ]] || { tail -n 30 "$dir/stderr.log"; fail "no pings"; }
    if grep -q $'\r' "$dir/stdout.log" || grep -q "pings" "$dir/stdout.log"; then
      fail "a console status line was written to a stdout that is not a terminal"
    fi
    kmall=$(ls "$prefix"/var/lib/mbemud/*.kmall 2> /dev/null | head -n 1)
    [[ -n $kmall ]] || fail "no .kmall recorded in $prefix/var/lib/mbemud"
    mrz=$("$prefix/bin/mbemu" decode "$kmall" --json --all | grep -c '"type": *"#MRZ"' || true)
    [[ $mrz -gt 0 ]] || fail "the installed mbemu decodes no #MRZ in $kmall"
    echo "installed mbemud: $pings pings, $mrz #MRZ recorded in $kmall"
    ;;

  deb)
    command -v cpack > /dev/null || skip "cpack is not installed"
    command -v dpkg-deb > /dev/null || skip "dpkg-deb is not installed"
    command -v dpkg-shlibdeps > /dev/null || skip "dpkg-shlibdeps is not installed (dpkg-dev)"
    (cd "$dir" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$dir/pkg") \
      > "$dir/cpack.log" 2>&1 || { tail -n 30 "$dir/cpack.log"; fail "cpack failed"; }
    deb=$(ls "$dir"/pkg/*.deb | head -n 1)
    [[ -n $deb ]] || fail "cpack made no .deb"
    dpkg-deb -I "$deb" > "$dir/info.txt"
    dpkg-deb -f "$deb" Package Version Architecture Depends > "$dir/fields.txt"
    cat "$dir/fields.txt"
    grep -q "^Package: mbemu$" "$dir/fields.txt" || fail "Package is not mbemu"
    grep -q "^Architecture: $(dpkg --print-architecture)$" "$dir/fields.txt" || fail "Architecture"
    depends=$(sed -n 's/^Depends: //p' "$dir/fields.txt")
    # The libraries mbemu and mbemud link, as Debian runtime packages.
    for p in libc6 libstdc++6 libgcc-s1 libyaml-cpp0.7 libmodbus5 libgdal32 zlib1g; do
      [[ ", $depends," == *", $p "* || ", $depends," == *", $p,"* ]] || fail "Depends lacks $p: $depends"
    done
    [[ $depends != *-dev* ]] || fail "Depends names a -dev package: $depends"
    grep -q "conffiles" "$dir/info.txt" || fail "no conffiles"
    dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx "/etc/mbemud/mbemud.yaml" ||
      fail "/etc/mbemud/mbemud.yaml is not a conffile"
    dpkg-deb -c "$deb" | awk '{print $6}' > "$dir/files.txt"
    for f in ./usr/bin/mbemu ./usr/bin/mbemud ./etc/mbemud/mbemud.yaml \
             ./usr/lib/systemd/system/mbemud.service ./usr/share/mbemu/config/sonars/em2040.yaml \
             ./usr/share/mbemu/config/svp/bering_summer.csv ./usr/share/mbemu/config/mbemud-demo.yaml \
             ./usr/share/mbemu/data/terrain/JD211_public_Release_1-4_UTM.bag \
             ./usr/share/doc/mbemu/README.md; do
      grep -qx "$f" "$dir/files.txt" || fail "$f is not in the package"
    done
    grep -v -e '^\./usr/' -e '^\./etc/mbemud/' -e '^\./$' -e '^\./etc/$' "$dir/files.txt" &&
      fail "files outside /usr and /etc/mbemud"
    # The packaged configuration and unit name /usr and /etc paths.
    dpkg-deb --fsys-tarfile "$deb" | tar -xO ./etc/mbemud/mbemud.yaml > "$dir/mbemud.yaml"
    grep -q "file: /usr/share/mbemu/data/terrain/JD211" "$dir/mbemud.yaml" || fail "packaged config paths"
    grep -q "directory: /var/lib/mbemud" "$dir/mbemud.yaml" || fail "packaged recording directory"
    dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/lib/systemd/system/mbemud.service > "$dir/unit"
    grep -qx "ExecStart=/usr/bin/mbemud --config /etc/mbemud/mbemud.yaml" "$dir/unit" || fail "ExecStart"
    grep -qx 'ExecReload=/bin/kill -HUP $MAINPID' "$dir/unit" || fail "ExecReload"
    echo "package $(basename "$deb"): $(wc -l < "$dir/files.txt") entries"
    ;;

  unit)
    command -v systemd-analyze > /dev/null || skip "systemd-analyze is not installed (systemd)"
    install_prefix
    unit=$prefix/lib/systemd/system/mbemud.service
    out=$(systemd-analyze verify "$unit" 2>&1) || fail "systemd-analyze verify: $out"
    [[ -z $out ]] || fail "systemd-analyze verify reports: $out"
    echo "systemd-analyze verify: $unit is clean"
    ;;
  *) fail "unknown mode $mode" ;;
esac
