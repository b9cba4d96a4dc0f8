// mbemu replay LOG: sends a recorded navigation log (gpsd logs, logger-stamped openrvdas logs,
// `mbemu navgen --stamped` output) to UDP, one datagram per sentence or frame, with the log's
// original timing, N times faster, or as fast as possible; optionally moved so that its first
// position lands on a chosen origin (positions in GGA/RMC/GLL/GNS/KMB are shifted, checksums
// recomputed) and, with --start, moved in time (sentence times and dates rewritten). Prints the log's counters when done.
// Exit 0 on success, 1 when the log cannot be read or cannot be replayed (nothing to send, or no
// times to pace it by without --fast), 2 on bad usage.

#include <chrono>
#include <iostream>
#include <string>
#include <thread>

#include <boost/asio/io_context.hpp>

#include "drivers/nav_log.hpp"
#include "drivers/transports.hpp"
#include "src/model/config_error.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {
namespace {

void parse_origin(const std::string& s, drivers::ReplayOptions& o) {
  const auto comma = s.find(',');
  if (comma == std::string::npos) throw UsageError("--origin: '" + s + "' is not LAT,LON");
  char* end = nullptr;
  const std::string lat = s.substr(0, comma), lon = s.substr(comma + 1);
  const double la = std::strtod(lat.c_str(), &end);
  if (lat.empty() || end != lat.c_str() + lat.size() || la < -90 || la > 90)
    throw UsageError("--origin: bad latitude '" + lat + "'");
  const double lo = std::strtod(lon.c_str(), &end);
  if (lon.empty() || end != lon.c_str() + lon.size() || lo < -180 || lo > 180)
    throw UsageError("--origin: bad longitude '" + lon + "'");
  o.origin_lat_deg = la;
  o.origin_lon_deg = lo;
}

int run_replay(const Args& args) {
  if (args.positional().size() != 1) throw UsageError("give one LOG file");
  const long port = args.integer_or("udp", 0);
  if (port <= 0 || port > 65535) throw UsageError("--udp: port must be 1..65535");

  drivers::NavLogOptions lo;
  lo.binary = args.flag("binary");
  lo.lexer.em3000 = lo.binary;
  lo.lexer.kmb = true;
  if (auto day = args.get("day")) {
    // Noon of the day: bare times of day resolve onto that date (within 12 h).
    std::string_view rest;
    const auto t = drivers::parse_logger_stamp(*day + "T12:00:00Z ", rest);
    if (!t || day->size() != 10) throw UsageError("--day: '" + *day + "' is not YYYY-MM-DD");
    lo.time_reference_utc_ns = *t;
  }
  const drivers::NavLog log = drivers::read_nav_log(args.positional()[0], lo);

  drivers::ReplayOptions ro;
  ro.rate = args.flag("fast") ? 0.0 : args.number_or("rate", 1.0);
  if (ro.rate < 0.0) throw UsageError("--rate must be >= 0");
  if (auto origin = args.get("origin")) parse_origin(*origin, ro);
  if (auto start = args.get("start")) {
    if (*start == "now") {
      ro.start_utc_ns = drivers::system_stamp().utc_ns;
    } else {
      std::string_view rest;
      const auto t = drivers::parse_logger_stamp(*start + " ", rest);
      if (!t) throw UsageError("--start: '" + *start + "' is not YYYY-MM-DDThh:mm:ss[.f]Z or now");
      ro.start_utc_ns = *t;
    }
  }
  ro.include_unsupported = !args.flag("decoded-only");
  ro.loop = args.flag("loop");
  ro.include_broken = args.flag("include-broken");

  boost::asio::io_context io;
  drivers::UdpOutput out(io, args.get_or("host", "127.0.0.1"), static_cast<std::uint16_t>(port));
  try {
    drivers::require_replayable(log, ro);
  } catch (const model::ConfigError& e) {
    std::cerr << "replay: " << e.what() << (ro.rate > 0.0 ? " (--fast sends it untimed)" : "") << '\n';
    return 1;
  }
  drivers::NavReplay replay(log, ro);
  const bool quiet = args.flag("quiet");
  if (!quiet)
    std::cerr << "replay: " << log.entries.size() << " frames, "
              << static_cast<double>(replay.duration_ns()) * 1e-9 << " s at rate "
              << ro.rate << (ro.origin_lat_deg ? ", moved to the origin" : "")
              << (ro.start_utc_ns ? ", moved in time" : "") << '\n';

  const auto wall0 = std::chrono::steady_clock::now();
  std::string datagram;
  std::uint64_t sent = 0;
  while (auto item = replay.next()) {
    if (ro.rate > 0.0)
      std::this_thread::sleep_until(wall0 + std::chrono::nanoseconds(item->offset_ns));
    datagram.assign(item->bytes);
    if (item->entry->kind == drivers::FrameKind::nmea || item->entry->kind == drivers::FrameKind::tss1)
      datagram += "\r\n";
    if (out.send(std::span(reinterpret_cast<const std::uint8_t*>(datagram.data()), datagram.size())))
      ++sent;
  }
  if (!quiet) {
    std::cerr << "replay: sent " << sent << " datagrams";
    if (out.counters().errors) std::cerr << ", " << out.counters().errors << " send errors";
    std::cerr << "\nlog counters (type status count):\n";
    for (std::size_t t = 0; t < drivers::kMessageTypeCount; ++t)
      for (std::size_t s = 0; s < drivers::kParseStatusCount; ++s)
        if (const auto n = log.counters.by_type[t][s])
          std::cerr << "  " << drivers::to_string(static_cast<drivers::MessageType>(t)) << ' '
                    << drivers::to_string(static_cast<drivers::ParseStatus>(s)) << ' ' << n << '\n';
  }
  return out.counters().errors == 0 ? 0 : 1;
}

const Registrar kReplay{Command{
    "replay",
    "replay a navigation log to UDP with its original timing (or --rate N, --fast), optionally moved",
    "LOG",
    {
        {"udp", "PORT", "destination UDP port", true},
        {"host", "ADDR", "destination address, default 127.0.0.1"},
        {"rate", "N", "N times the original speed, default 1"},
        {"fast", "", "as fast as possible"},
        {"origin", "LAT,LON", "move the track so that its first position is here (deg)"},
        {"start", "TIME", "move the log in time to start at TIME (YYYY-MM-DDThh:mm:ssZ) or now"},
        {"loop", "", "start again at the end, each lap later in time (until interrupted)"},
        {"binary", "", "the log is a binary stream (EM3000/KMB), not lines"},
        {"day", "YYYY-MM-DD", "date of a log whose sentences carry no date (no ZDA/RMC)"},
        {"decoded-only", "", "send only frames of types mbemu decodes"},
        {"include-broken", "", "also send frames that fail their checksum"},
        {"quiet", "", "no summary"},
    },
    run_replay}};

}  // namespace
}  // namespace mbemu::tools
