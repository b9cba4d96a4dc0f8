# Kongsberg EM 304: 26-34 kHz, 512 beams per swath, dual swath, full ocean depth.
description: Kongsberg EM 304, 30 kHz, 1 x 1 deg, dual swath
model_name: EM304
model_number: 304
vendor: kongsberg
beams_per_swath: 512
swaths_per_ping: 2
swath_deg: 140
beam_width_along_deg: 1.0
beam_width_across_deg: 1.0
spacing: equidistant
frequency_hz: 30000
min_frequency_hz: 26000
max_frequency_hz: 34000
bandwidth_hz: 2000
pulse_length_s: 0.002
source_level_db: 236
noise_level_db: -40
detection_threshold_db: 10
max_ping_rate_hz: 10
ping_overhead_s: 0.05
max_range_m: 25000
min_depth_m: 10
max_depth_m: 11000
rays_per_beam: 16
detection: auto
phase_detection_from_deg: 35
sample_rate_hz: 2000
si_sample_rate_hz: 2000
max_si_samples_per_beam: 16
bs_normal_db: -15
bs_oblique_db: -30
specular_width_deg: 10
# Transmit sectors: a deep-water Kongsberg transmits its sectors one after the other, each at its
# own frequency in the band. The real EM 120 'f' datagrams of data/vendor/em120_nbp1403_filtered.all
# show the pattern: sectors 16 ms apart (pulse 15 ms + 1 ms), started from the port edge and the
# starboard edge alternately towards the centre, frequencies spread over the band. The public EM 304
# documents say the fan is split into several sectors with independent steering but give no count
# or frequencies; this layout (6 sectors per swath, pulse + 1 ms apart) follows the EM 120 pattern.
tx_sectors:
  - {across_from_deg: -70, across_to_deg: -46.67, centre_frequency_hz: 28000, transmit_delay_s: 0.0}
  - {across_from_deg: -46.67, across_to_deg: -23.33, centre_frequency_hz: 30000, transmit_delay_s: 0.006}
  - {across_from_deg: -23.33, across_to_deg: 0, centre_frequency_hz: 32000, transmit_delay_s: 0.012}
  - {across_from_deg: 0, across_to_deg: 23.33, centre_frequency_hz: 33000, transmit_delay_s: 0.015}
  - {across_from_deg: 23.33, across_to_deg: 46.67, centre_frequency_hz: 31000, transmit_delay_s: 0.009}
  - {across_from_deg: 46.67, across_to_deg: 70, centre_frequency_hz: 29000, transmit_delay_s: 0.003}
