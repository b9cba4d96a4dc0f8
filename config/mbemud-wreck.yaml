# mbemud wreck demo: the demo survey (config/mbemud-demo.yaml: an EM 2040 over the bundled NAVO
# JD211 survey, BAG, UTM zone 2N, about 52 m deep) with objects on the seabed (docs/objects.md):
# a 60 m cargo-ship wreck (data/objects/wreck.ply, about 10^5 triangles, made by
# tools/make_wreck.py) lying with a list under the middle line, a pipeline crossing all three
# lines, a container and a mine-like contact. Records .kmall, .all and .s7k to out/wreck/.
# Run: build/mbemud --config config/mbemud-wreck.yaml. Ctrl-C stops cleanly.
# Objects can be shown, hidden and moved while it runs: Modbus holding registers 8..11.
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
    directory: ../out/wreck
    formats: [kmall, all, s7k]
    rotate_after_s: 600

# Objects on the seabed, in the terrain's CRS (UTM 2N: x_north_m = northing, y_east_m = easting)
# or by latitude/longitude. Schema: config/schema.md (scene).
scene:
  objects:
    - name: wreck
      mesh_file: ../data/objects/wreck.ply   # x forward, y port, z up, metres
      x_north_m: 7245100
      y_east_m: 621700
      heading_deg: 35
      roll_deg: 12           # lying with a list to starboard
      pitch_deg: -2
      on_seabed: true
      burial_m: 0.5
      backscatter: steel
    - name: pipeline
      cylinder_radius_m: 0.4
      path_m: [[7244850, 621300], [7245100, 621330], [7245350, 621380]]
      max_span_m: 30         # bridges drops narrower than this (free spans)
      backscatter: concrete
    - {name: c1, box_m: [12.2, 2.4, 2.6], x_north_m: 7244905, y_east_m: 621950, heading_deg: 80, on_seabed: true}
    - {name: contact, sphere_radius_m: 0.6, x_north_m: 7245300, y_east_m: 622200, on_seabed: true, visible: false}

modbus:
  enabled: true
  bind_address: 127.0.0.1
  port: 1502

# $KSSIS commands and Sound Speed Manager's S01 profiles (docs/kcontroller.md).
kcontroller:
  enabled: true
  bind_address: 127.0.0.1
  port: 14002

status:
  log_interval_s: 1.0
  console_status: true
