# The water-column demonstration (docs/water-column.md): the EM 2040 of sim-example.yaml over a
# 50 m seabed with a point target, a fish school and a gas plume on the line
# plan:45.0,-60.0;45.002,-60.0 (north at 4 m/s), water column on.
#   mbemu simulate --config config/sim-water-column.yaml \
#     --nav "plan:45.0,-60.0;45.002,-60.0;speed_m_s=4" --terrain synthetic:rough:50:5 \
#     --out /tmp/wc --formats none
#   mbemu plot --water-column /tmp/wc/water_column.mbwc --ping 40 --out /tmp/wc/plots
description: EM 2040 water column with a float, a fish school and a gas seep
sonar: em2040
rays_per_beam: 9
seed: 11
installation:
  rx: {x_m: 0.0, y_m: 0.0, z_m: 1.5}
  tx: {x_m: 0.0, y_m: 0.0, z_m: 1.5}
  waterline_z_m: -0.5
errors:
  twtt_noise_scale: 1.0
  speckle: true
water_column:
  enabled: true
  points:
    - {lat_deg: 45.0004, lon_deg: -59.99985, depth_m: 22, ts_db: -5}
  schools:
    - {lat_deg: 45.0009, lon_deg: -60.0002, depth_m: 18, length_m: 25, width_m: 12, height_m: 6,
       heading_deg: 10, density_per_m3: 1.0, ts_db: -42}
  plumes:
    - {lat_deg: 45.0014, lon_deg: -59.99990, source_depth_m: 50, top_depth_m: 8,
       rise_speed_m_s: 0.2, drift_north_m_s: 0.08, drift_east_m_s: 0.03, bubbles_per_m: 6,
       radius_m: 0.6, ts_db: -42}
