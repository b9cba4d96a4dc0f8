# mbemud timing benchmark (not a test): an EM 2040 (config/sim-example.yaml: 256 beams, 9 rays
# per beam, realistic sensor errors) pinging at a fixed 50 Hz over the JD211 survey, built-in
# navigation, KMALL over UDP to 127.0.0.1:6020 and the 7k server on 127.0.0.1:7000.
# The same with ping.realtime_priority: 50 (SCHED_FIFO). Run: build/mbemud --config tests/daemon/timing_em2040_50hz_rt.yaml --duration-s 600 --timing-report
# Figures: docs/performance.md (daemon timing).
sonar: {simulation_file: ../../config/sim-example.yaml}
terrain: {file: ../../data/terrain/JD211_public_Release_1-4_UTM.bag}
sound_velocity: {profile_file: ../../config/svp/bering_summer.csv}
ping: {interval_s: 0.02, realtime_priority: 50}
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
  s7k_server: {enabled: true, bind_address: 127.0.0.1, port: 7000}
status: {log_level: warning}
