# Kongsberg EM 2040 (single head) in its 600 kHz mode, single swath: the mode of the real #MRZ in
# data/vendor/em2040_MRZ_versionH.kmall. Otherwise as em2040.yaml.
description: Kongsberg EM 2040, 600 kHz mode, single swath, 2 tx sectors
model_name: EM2040
model_number: 2040
vendor: kongsberg
beams_per_swath: 400
swaths_per_ping: 1
swath_deg: 140
beam_width_along_deg: 1.0
beam_width_across_deg: 1.0
spacing: equidistant
frequency_hz: 600000
min_frequency_hz: 200000
max_frequency_hz: 700000
bandwidth_hz: 1930
pulse_length_s: 0.0006
source_level_db: 215
noise_level_db: -30
detection_threshold_db: 10
max_ping_rate_hz: 50
ping_overhead_s: 0.003
max_range_m: 300
min_depth_m: 0.5
max_depth_m: 150
rays_per_beam: 25
detection: auto
phase_detection_from_deg: 35
sample_rate_hz: 40000
si_sample_rate_hz: 15318.6
max_si_samples_per_beam: 32
bs_normal_db: -15
bs_oblique_db: -30
specular_width_deg: 10
# Transmit sectors as the real versionH #MRZ has them: port and starboard sectors at 575 / 605 kHz,
# 600 us CW, 1 930 Hz, transmitted at once, serving beams 0-200 and 201-399 of 400. The sample's
# tilts (-3.25, +4.83 deg) are that ping's stabilisation; the nominal tilts are 0.
tx_sectors:
  - {across_from_deg: -70, across_to_deg: 0.8, centre_frequency_hz: 575000}
  - {across_from_deg: 0.8, across_to_deg: 70, centre_frequency_hz: 605000}
