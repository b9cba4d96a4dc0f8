# mbemu simulate: an example simulation configuration. Every key carries its unit.
# Usage: mbemu simulate --config config/sim-example.yaml --nav plan:... --terrain FILE --out DIR
description: EM 2040 on a small survey vessel, realistic sensor errors

# A preset name (config/sonars/<name>.yaml) or a path to a preset file.
sonar: em2040
seed: 42                  # same seed, same output bit for bit
# Optional overrides of the preset:
rays_per_beam: 9
# detection: auto         # auto | first_arrival | energy_weighted | centre_ray
# beams_per_swath: 256
# frequency_hz: 300000
trace_threads: 1          # >1: rays of a ping traced on that many threads

# Installation the sonar is told (and reports in the datagrams). Body frame: x forward,
# y starboard, z down, metres re the vessel reference point; angles in degrees.
installation:
  serial_number: 2040001
  ship_name: MBEMU
  waterline_z_m: -0.5     # waterline 0.5 m above the reference point
  tx: {x_m: 1.20, y_m: 0.00, z_m: 1.50, roll_deg: 0.0, pitch_deg: 0.0, heading_deg: 0.0}
  rx: {x_m: 1.00, y_m: 0.00, z_m: 1.50, roll_deg: 0.0, pitch_deg: 0.0, heading_deg: 0.0}
  motion_sensor: {x_m: 0.0, y_m: 0.0, z_m: 0.0}
  position_antenna: {x_m: -2.0, y_m: 0.5, z_m: -6.0}

# Sea water for absorption (Francois-Garrison).
water: {temperature_c: 10.0, salinity_psu: 35.0, ph: 8.0}

# Error models. Each channel is a sum of optional parts, in the channel's unit:
#   bias, white_sigma, gauss_markov_sigma + gauss_markov_tau_s,
#   random_walk_sigma_per_sqrt_s, sine_amplitude + sine_period_s + sine_phase_deg (phase at
#   the Unix epoch; continuous across midnight).
errors:
  roll_deg: {bias: 0.01, white_sigma: 0.01, gauss_markov_sigma: 0.01, gauss_markov_tau_s: 30}
  pitch_deg: {white_sigma: 0.01}
  heading_deg: {gauss_markov_sigma: 0.03, gauss_markov_tau_s: 120}
  roll_scale_factor: 0.0005      # sensor calibration: measured roll = true roll * (1 + this)
  pitch_scale_factor: 0.0
  mount_roll_deg: {bias: 0.02}   # true mounting minus the installation above
  mount_pitch_deg: {bias: 0.0}
  mount_heading_deg: {bias: 0.0}
  north_m: {gauss_markov_sigma: 0.05, gauss_markov_tau_s: 60}   # GNSS
  east_m: {gauss_markov_sigma: 0.05, gauss_markov_tau_s: 60}
  height_m: {gauss_markov_sigma: 0.1, gauss_markov_tau_s: 60}
  heave_m: {white_sigma: 0.02}
  latency_s: 0.0                 # the sonar stamps nav/attitude this late
  svp_offset_m_s: 0.0            # the sonar's SVP = true + offset + gradient * depth
  svp_gradient_per_s: 0.0
  surface_sound_speed_m_s: {white_sigma: 0.1}   # probe at the transducer (beam steering)
  twtt_noise_scale: 1.0          # travel-time noise from SNR and echo spread (0 = off)
  speckle: true                  # Rayleigh speckle on backscatter and seabed image

# Objects on the seabed (docs/objects.md; keys: config/schema.md, `scene`), traced with the
# terrain by `mbemu simulate`, e.g.:
# scene:
#   objects:
#     - {name: c1, box_m: [12.2, 2.4, 2.6], lat_deg: 59.451, lon_deg: 10.48, heading_deg: 30, on_seabed: true}

# Water column (docs/water-column.md; every key: config/schema.md, `water_column`). Off unless
# enabled here or `mbemu simulate --water-column`. Targets are geo-referenced; a loud one in front
# of the seabed also wins its beams' bottom detection.
water_column:
  enabled: false
  phase: "off"                   # off | 8bit | 16bit
  decimation: 4                  # 40 kHz / 4 = 10 kHz
  range_after_bottom_percent: 10
  side_lobe_db: -30              # the side-lobe arc's level
  # sv_profile: [{depth_m: 0, sv_db: -95}, {depth_m: 300, sv_db: -72}, {depth_m: 400, sv_db: -72}]
  # points: [{lat_deg: 45.001, lon_deg: -60.0, depth_m: 25, ts_db: -10}]
  # schools: [{lat_deg: 45.0012, lon_deg: -60.0001, depth_m: 20, length_m: 20, width_m: 10,
  #            height_m: 6, heading_deg: 0, density_per_m3: 0.5, ts_db: -40}]
  # plumes: [{lat_deg: 45.0008, lon_deg: -59.9998, source_depth_m: 50, top_depth_m: 5,
  #           rise_speed_m_s: 0.25, drift_north_m_s: 0.05, bubbles_per_m: 4, ts_db: -45}]
