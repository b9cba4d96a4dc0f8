# The HASRM paper's set-up (section 3): 128 beams over a 120 deg swath, each beam 1 x 1 deg,
# 4 to 400 rays per beam (25 here), deep water.
description: HASRM paper MBES, 128 beams, 120 deg, 1 x 1 deg
model_name: PAPER128
model_number: 128
vendor: kongsberg
beams_per_swath: 128
swaths_per_ping: 1
swath_deg: 120
beam_width_along_deg: 1.0
beam_width_across_deg: 1.0
spacing: equiangular
frequency_hz: 30000
min_frequency_hz: 12000
max_frequency_hz: 100000
bandwidth_hz: 2000
pulse_length_s: 0.002
source_level_db: 232
noise_level_db: -40
detection_threshold_db: 6
max_ping_rate_hz: 5
ping_overhead_s: 0.05
max_range_m: 6000
min_depth_m: 5
max_depth_m: 3000
rays_per_beam: 25
detection: auto
phase_detection_from_deg: 35
sample_rate_hz: 2000
si_sample_rate_hz: 2000
max_si_samples_per_beam: 16
bs_normal_db: -15
bs_oblique_db: -30
specular_width_deg: 10
