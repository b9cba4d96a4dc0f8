# Kongsberg EM 2040 (single head): 0.2-0.4 MHz, up to 400 beams per swath, dual swath,
# +-70 deg, up to 50 Hz. Nominal values of the public product description; adjust per system.
description: Kongsberg EM 2040, 300 kHz, 1 x 1 deg, dual swath
model_name: EM2040
model_number: 2040
vendor: kongsberg
beams_per_swath: 400
swaths_per_ping: 2
swath_deg: 140
beam_width_along_deg: 1.0
beam_width_across_deg: 1.0
spacing: equidistant
frequency_hz: 300000
min_frequency_hz: 200000
max_frequency_hz: 400000
bandwidth_hz: 12000
pulse_length_s: 0.0001
source_level_db: 215
noise_level_db: -30
detection_threshold_db: 10
max_ping_rate_hz: 50
ping_overhead_s: 0.003
max_range_m: 1200
min_depth_m: 0.5
max_depth_m: 600
rays_per_beam: 25
detection: auto
phase_detection_from_deg: 35
sample_rate_hz: 40000
si_sample_rate_hz: 15318.6
max_si_samples_per_beam: 32
bs_normal_db: -15
bs_oblique_db: -30
specular_width_deg: 10
# Transmit sectors as the real EM 2040 #MRZ of data/vendor/em2040_MRZ_versionF.kmall (this 300 kHz
# dual-swath mode) has them: port, centre and starboard sectors at 260 / 320 / 260 kHz, 101 us CW,
# 14 283 Hz, all transmitted at once (delay 0), serving beams 0-93, 94-307 and 308-399 of 400
# (the edges below put the same beams in each sector). The sample's tilts (-9.2, -2.4, +5.9 deg)
# are that ping's pitch and yaw stabilisation; the simulated beams are pitch stabilised to 0 and
# the nominal tilts are 0.
tx_sectors:
  - {across_from_deg: -70, across_to_deg: -55.6, centre_frequency_hz: 260000, bandwidth_hz: 14283, signal_length_s: 0.000101}
  - {across_from_deg: -55.6, across_to_deg: 56.1, centre_frequency_hz: 320000, bandwidth_hz: 14283, signal_length_s: 0.000101}
  - {across_from_deg: 56.1, across_to_deg: 70, centre_frequency_hz: 260000, bandwidth_hz: 14283, signal_length_s: 0.000101}
