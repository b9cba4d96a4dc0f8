# mbemud demo: an EM 2040 surveying the bundled NAVO JD211 survey (BAG, UTM zone 2N, about
# 52 m deep, with holes), driven by the built-in navigation source over the survey's valid area,
# sending KMALL over UDP to 127.0.0.1:6020, serving 7k on 127.0.0.1:7000 and recording to out/.
# Run: tools/demo.sh (or build/mbemud --config config/mbemud-demo.yaml). Ctrl-C stops cleanly.
# Schema: config/schema.md. Relative paths are relative to this file's directory.

sonar:
  simulation_file: sim-example.yaml   # EM 2040 preset, installation, realistic sensor errors
  ship_name: MBEMU

terrain:
  file: ../data/terrain/JD211_public_Release_1-4_UTM.bag

sound_velocity:
  profile_file: svp/bering_summer.csv
  watch_file: ../out/svp_push.csv     # copy a profile here while running to push it
  watch_interval_s: 1.0
  udp_listen_address: 127.0.0.1       # or send the text of a profile to this port
  udp_listen_port: 4010

ping:
  interval_s: 0          # from the sonar's physics (two-way travel time plus overhead)
  max_rate_hz: 0         # the preset's maximum only

navigation:
  stale_after_s: 2.0
  on_stale: stop
  inputs:
    - name: builtin
      type: builtin
      builtin:
        # Three east-west lines 200 m apart over the valid part of the survey (UTM 2N
        # northings 7245300, 7245100, 7244900 m, eastings 620800 to 622700 m).
        waypoints_deg:
          - [65.3083176, -168.4078415]
          - [65.3076116, -168.3671228]
          - [65.3058190, -168.3673018]
          - [65.3065249, -168.4080178]
          - [65.3047323, -168.4081941]
          - [65.3040264, -168.3674809]
        speed_m_s: 2.5
        output_rate_hz: 20
        roll_amplitude_deg: 2.0
        pitch_amplitude_deg: 1.0
        heave_amplitude_m: 0.3
        yaw_amplitude_deg: 0.5
    # An external INS feed can be added next to it, e.g.:
    # - name: gnss
    #   type: udp
    #   listen_address: 127.0.0.1
    #   listen_port: 5602

outputs:
  kmall_udp:
    enabled: true
    destination_address: 127.0.0.1
    destination_port: 6020
  s7k_server:
    enabled: true
    bind_address: 127.0.0.1
    port: 7000
  recording:
    enabled: true
    directory: ../out
    formats: [kmall, s7k]
    rotate_after_s: 600

modbus:
  enabled: true
  bind_address: 127.0.0.1
  port: 1502

# $KSSIS commands and Sound Speed Manager's S01 profiles (docs/kcontroller.md).
kcontroller:
  enabled: true
  bind_address: 127.0.0.1
  port: 14002

# The live web console (docs/web.md): open the URL with the token that mbemud logs at start
# ("web console: http://127.0.0.1:8080/?token=..."); without the token the pages are read-only.
web:
  enabled: true
  bind_address: 127.0.0.1
  port: 8080

status:
  log_interval_s: 1.0
  console_status: true
