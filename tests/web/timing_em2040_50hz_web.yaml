# mbemud timing benchmark with the web console (not a test): tests/daemon/timing_em2040_50hz.yaml
# (EM 2040 at a fixed 50 Hz over the JD211 survey) plus the web console on 127.0.0.1:18080,
# the K-Controller port on a free port, no 7k server. Ten WebSocket clients:
#   node tests/web/ws_clients.js 18080 10 60 &   (NODE_PATH=build/tests/web/browser/node_modules)
#   build/mbemud --config tests/web/timing_em2040_50hz_web.yaml --duration-s 60 --timing-report
# Figures: docs/performance.md (the web console at 50 Hz).
sonar: {simulation_file: ../../config/sim-example.yaml}
terrain: {file: ../../data/terrain/JD211_public_Release_1-4_UTM.bag}
sound_velocity: {profile_file: ../../config/svp/bering_summer.csv}
ping: {interval_s: 0.02}
navigation:
  stale_after_s: 2.0
  inputs:
    - name: builtin
      type: builtin
      builtin:
        waypoints_deg: [[65.3083176, -168.4078415], [65.3076116, -168.3671228]]
        output_rate_hz: 20
outputs:
  kmall_udp: {enabled: true, destination_address: 127.0.0.1, destination_port: 6020}
  s7k_server: {enabled: false}
kcontroller: {port: 0}
web: {enabled: true, bind_address: 127.0.0.1, port: 18080}
status: {log_level: warning}
