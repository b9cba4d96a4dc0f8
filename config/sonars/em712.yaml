# Kongsberg EM 712: 40-100 kHz, 400 beams per swath, dual swath, up to 3600 m.
description: Kongsberg EM 712, 70 kHz, 1 x 1 deg, dual swath
model_name: EM712
model_number: 712
vendor: kongsberg
beams_per_swath: 400
swaths_per_ping: 2
swath_deg: 140
beam_width_along_deg: 1.0
beam_width_across_deg: 1.0
spacing: equidistant
frequency_hz: 70000
min_frequency_hz: 40000
max_frequency_hz: 100000
bandwidth_hz: 5000
pulse_length_s: 0.0005
source_level_db: 222
noise_level_db: -35
detection_threshold_db: 10
max_ping_rate_hz: 30
ping_overhead_s: 0.01
max_range_m: 6000
min_depth_m: 3
max_depth_m: 3600
rays_per_beam: 16
detection: auto
phase_detection_from_deg: 35
sample_rate_hz: 10000
si_sample_rate_hz: 10000
max_si_samples_per_beam: 32
bs_normal_db: -15
bs_oblique_db: -30
specular_width_deg: 10
# Transmit sectors: sequential, as em304.yaml explains (the real EM 120 sample's pattern: port and
# starboard edges alternately towards the centre, pulse + 1 ms apart, frequencies spread over the
# band); public EM 712 documents give no count. 6 sectors per swath.
tx_sectors:
  - {across_from_deg: -70, across_to_deg: -46.67, centre_frequency_hz: 64000, transmit_delay_s: 0.0}
  - {across_from_deg: -46.67, across_to_deg: -23.33, centre_frequency_hz: 68000, transmit_delay_s: 0.003}
  - {across_from_deg: -23.33, across_to_deg: 0, centre_frequency_hz: 72000, transmit_delay_s: 0.006}
  - {across_from_deg: 0, across_to_deg: 23.33, centre_frequency_hz: 74000, transmit_delay_s: 0.0075}
  - {across_from_deg: 23.33, across_to_deg: 46.67, centre_frequency_hz: 70000, transmit_delay_s: 0.0045}
  - {across_from_deg: 46.67, across_to_deg: 70, centre_frequency_hz: 66000, transmit_delay_s: 0.0015}
