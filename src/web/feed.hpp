#pragma once
// What the daemon's io thread hands to the web console: the latest ping (decimated) and a status
// sample, each through a LatestSlot (latest_slot.hpp), so the ping path never waits for the web
// thread. Plain data, filled on the io thread, read (copied) on the web thread.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "src/daemon/control.hpp"
#include "src/daemon/status.hpp"
#include "src/model/time.hpp"
#include "src/web/latest_slot.hpp"

namespace mbemu::web {

/// Detection class of a beam as the swath page colours it.
enum class BeamClass : std::uint8_t { amplitude = 0, phase = 1, extra = 2, invalid = 3 };

/// One beam of the latest ping, in the vessel frame at transmit.
struct BeamSample {
  float across_m = 0.0F;         ///< starboard re the reference point (m)
  float depth_m = 0.0F;          ///< below the waterline (m)
  float delta_lat_deg = 0.0F;    ///< sounding minus ping latitude
  float delta_lon_deg = 0.0F;
  float quality = 0.0F;          ///< Ifremer quality factor (lower is better)
  BeamClass beam_class = BeamClass::amplitude;
};

/// The latest ping, as much as the pages show.
struct PingSample {
  std::uint64_t sequence = 0;    ///< pings handed to the outputs before this one
  std::uint32_t ping_counter = 0;
  model::UtcNs t_utc_ns = 0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  float heading_deg = 0.0F;
  std::vector<BeamSample> beams;  ///< port to starboard
};

/// One navigation input's counters.
struct InputSample {
  std::string name;
  daemon::InputCounters counters;
};

/// One output's counters.
struct OutputSample {
  std::string name;
  daemon::OutputCounters counters;
};

/// Everything the status page shows, taken on the io thread.
struct StatusSample {
  daemon::StatusSnapshot snapshot;
  daemon::DaemonCounters counters;
  daemon::ControlState controls;
  std::string clock_source = "system";  ///< system, zda, zda+pps
  bool clock_set = true;                ///< zda: a first offset has been decided
  double clock_offset_s = 0.0;          ///< sonar minus local time
  bool pps_configured = false;
  std::uint64_t pps_edges = 0;
  std::uint64_t pps_used = 0;
  double worker_cpu_share = 0.0;        ///< ping worker CPU time / wall time over the last second
  std::vector<InputSample> inputs;
  std::vector<OutputSample> outputs;
};

/// The two slots, and what the publisher could not hand over (the reader held a slot).
struct ConsoleFeed {
  LatestSlot<PingSample> ping;
  LatestSlot<StatusSample> status;
  std::atomic<std::uint64_t> pings_not_published{0};
};

}  // namespace mbemu::web
