# Teledyne SeaBat T50: 190-420 kHz, up to 1024 beams (ultra-high density), 150 deg swath.
description: Teledyne SeaBat T50, 400 kHz, 1 along x 0.5 across deg, 1024 beams
model_name: SeaBat T50
model_number: 50
vendor: teledyne
beams_per_swath: 1024
swaths_per_ping: 1
swath_deg: 150
beam_width_along_deg: 1.0
beam_width_across_deg: 0.5
spacing: equidistant
frequency_hz: 400000
min_frequency_hz: 190000
max_frequency_hz: 420000
bandwidth_hz: 20000
pulse_length_s: 0.00005
source_level_db: 220
noise_level_db: -20
detection_threshold_db: 10
max_ping_rate_hz: 50
ping_overhead_s: 0.003
max_range_m: 575
min_depth_m: 0.5
max_depth_m: 450
rays_per_beam: 9
detection: auto
phase_detection_from_deg: 35
sample_rate_hz: 34000
si_sample_rate_hz: 34000
max_si_samples_per_beam: 16
bs_normal_db: -15
bs_oblique_db: -30
specular_width_deg: 10
