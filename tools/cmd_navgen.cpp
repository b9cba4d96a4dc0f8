// mbemu navgen: runs the built-in navigation source (drivers/nav_generator.hpp) and writes what
// an INS would send — NMEA GGA/RMC/VTG/HDT/ZDA and attitude ($PSXN,23, TSS1 or EM3000 binary) —
// to a file (optionally with logger time stamps, readable by `mbemu replay`), to UDP (one
// datagram per epoch) or to a serial port. Network and serial output are paced in real time
// (or --rate N times faster); file output is written at once unless --realtime is given.
// Exit 0 on success, 1 when the output cannot be opened, 2 on bad usage.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "drivers/nav_generator.hpp"
#include "drivers/nav_log.hpp"
#include "drivers/transports.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {
namespace {

std::vector<drivers::Waypoint> parse_waypoints(const std::string& text) {
  std::vector<drivers::Waypoint> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    if (item.empty()) continue;
    const auto comma = item.find(',');
    drivers::Waypoint w;
    char* end = nullptr;
    if (comma == std::string::npos) throw UsageError("--waypoints: '" + item + "' is not LAT,LON");
    const std::string lat = item.substr(0, comma), lon = item.substr(comma + 1);
    w.lat_deg = std::strtod(lat.c_str(), &end);
    if (end != lat.c_str() + lat.size() || lat.empty())
      throw UsageError("--waypoints: '" + lat + "' is not a latitude");
    w.lon_deg = std::strtod(lon.c_str(), &end);
    if (end != lon.c_str() + lon.size() || lon.empty())
      throw UsageError("--waypoints: '" + lon + "' is not a longitude");
    out.push_back(w);
  }
  return out;
}

drivers::AttitudeFormat parse_attitude(const std::string& s) {
  if (s == "psxn23") return drivers::AttitudeFormat::psxn23;
  if (s == "tss1") return drivers::AttitudeFormat::tss1;
  if (s == "em3000") return drivers::AttitudeFormat::em3000;
  if (s == "none") return drivers::AttitudeFormat::none;
  throw UsageError("--attitude: '" + s + "' is not one of psxn23, tss1, em3000, none");
}

int run_navgen(const Args& args) {
  drivers::NavGeneratorConfig gc;
  gc.waypoints = parse_waypoints(args.get_or("waypoints", "43.0,5.5;43.02,5.5;43.02,5.503;43.0,5.503"));
  gc.speed_m_s = args.number_or("speed-m-s", 2.5);
  gc.seed = static_cast<std::uint64_t>(args.integer_or("seed", 1));
  gc.loop = !args.flag("no-loop");
  const std::string start = args.get_or("start", "now");
  if (start == "now") {
    gc.start_utc_ns = drivers::system_stamp().utc_ns;
  } else {
    std::string_view rest;
    const auto t = drivers::parse_logger_stamp(start + " ", rest);
    if (!t) throw UsageError("--start: '" + start + "' is not YYYY-MM-DDThh:mm:ss[.f]Z or now");
    gc.start_utc_ns = *t;
  }
  const double scale = args.number_or("motion-scale", 1.0);
  for (drivers::MotionChannel* c : {&gc.motion.roll_deg, &gc.motion.pitch_deg, &gc.motion.heave_m,
                                    &gc.motion.yaw_deg})
    c->amplitude *= scale;

  drivers::NavStreamConfig sc;
  sc.position_rate_hz = args.number_or("position-hz", 1.0);
  sc.attitude_rate_hz = args.number_or("attitude-hz", 20.0);
  sc.attitude = parse_attitude(args.get_or("attitude", "psxn23"));
  sc.talker = args.get_or("talker", "GP");
  if (sc.talker.size() != 2) throw UsageError("--talker must be two characters");
  const double duration_s = args.number_or("duration-s", 60.0);
  if (!(duration_s > 0.0)) throw UsageError("--duration-s must be > 0");

  const auto out_file = args.get("out");
  const auto udp_port = args.get("udp");
  const auto serial = args.get("serial");
  if (static_cast<int>(out_file.has_value()) + static_cast<int>(udp_port.has_value()) +
          static_cast<int>(serial.has_value()) != 1)
    throw UsageError("give exactly one of --out, --udp, --serial");
  const bool stamped = args.flag("stamped");
  if (stamped && !out_file) throw UsageError("--stamped applies to --out only");
  if (stamped && sc.attitude == drivers::AttitudeFormat::em3000)
    throw UsageError("--stamped writes text lines; EM3000 is binary");
  const double rate = args.number_or("rate", 1.0);
  if (!(rate > 0.0)) throw UsageError("--rate must be > 0");
  const bool paced = !out_file || args.flag("realtime");

  const drivers::NavGenerator gen(gc);
  drivers::NavStream stream(gen, sc);
  boost::asio::io_context io;
  std::optional<drivers::UdpOutput> udp;
  std::optional<drivers::SerialOutput> tty;
  std::ofstream file;
  if (out_file) {
    file.open(*out_file, std::ios::binary);
    if (!file) throw std::runtime_error(*out_file + ": cannot open for writing");
  } else if (udp_port) {
    const long port = args.integer_or("udp", 0);
    if (port <= 0 || port > 65535) throw UsageError("--udp: port must be 1..65535");
    udp.emplace(io, args.get_or("host", "127.0.0.1"), static_cast<std::uint16_t>(port));
  } else {
    drivers::SerialOptions so;
    so.device = *serial;
    so.baud = static_cast<unsigned>(args.integer_or("baud", 115200));
    tty.emplace(io, so);
  }

  const auto wall0 = std::chrono::steady_clock::now();
  const model::UtcNs t_end = gc.start_utc_ns + model::seconds_to_ns(duration_s);
  std::uint64_t chunks = 0, bytes = 0;
  std::string line;
  for (;;) {
    const drivers::NavChunk& c = stream.next();
    if (c.t_utc_ns >= t_end || c.bytes.empty()) break;
    if (paced) {
      const double offset_s = model::seconds_between(gc.start_utc_ns, c.t_utc_ns) / rate;
      std::this_thread::sleep_until(wall0 + std::chrono::nanoseconds(model::seconds_to_ns(offset_s)));
    }
    const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(c.bytes.data()),
                                          c.bytes.size());
    if (file.is_open()) {
      if (stamped) {
        // One "time sentence" line per sentence of the chunk.
        const std::string stamp = model::to_iso8601(c.t_utc_ns);
        std::string_view rest = c.bytes;
        while (!rest.empty()) {
          const auto nl = rest.find('\n');
          std::string_view s = rest.substr(0, nl == std::string_view::npos ? rest.size() : nl + 1);
          rest.remove_prefix(s.size());
          line.assign(stamp).append(" ").append(s);
          if (line.back() != '\n') line += "\r\n";
          file << line;
        }
      } else {
        file.write(c.bytes.data(), static_cast<std::streamsize>(c.bytes.size()));
      }
    } else if (udp) {
      (void)udp->send(b);
    } else {
      (void)tty->send(b);
    }
    ++chunks;
    bytes += c.bytes.size();
  }
  if (file.is_open()) {
    file.flush();
    if (!file) throw std::runtime_error(*out_file + ": write failed");
  }
  std::cerr << "navgen: " << chunks << " epochs, " << bytes << " bytes, "
            << gen.path_length_m() << " m of line\n";
  if (udp && udp->counters().errors > 0) std::cerr << "navgen: " << udp->counters().errors << " UDP send errors\n";
  return 0;
}

const Registrar kNavgen{Command{
    "navgen",
    "generate survey-line navigation and attitude (NMEA, PSXN, TSS1, EM3000) to a file, UDP or a serial port",
    "",
    {
        {"waypoints", "LAT,LON;LAT,LON...", "survey line waypoints (deg); default 2.2 km lines 250 m apart off 43N 5.5E"},
        {"speed-m-s", "V", "speed over ground (m/s), default 2.5"},
        {"duration-s", "S", "length of the output (s of navigation time), default 60"},
        {"start", "TIME", "UTC start YYYY-MM-DDThh:mm:ssZ, or now (default)"},
        {"seed", "N", "motion seed, default 1"},
        {"motion-scale", "K", "multiplies roll/pitch/heave/yaw amplitudes, default 1"},
        {"no-loop", "", "stop at the last waypoint instead of running the lines back and forth"},
        {"position-hz", "HZ", "GGA/RMC/VTG/HDT rate, default 1"},
        {"attitude-hz", "HZ", "attitude rate, default 20"},
        {"attitude", "FMT", "psxn23 (default), tss1, em3000 or none"},
        {"talker", "XX", "NMEA talker, default GP"},
        {"out", "FILE", "write to FILE"},
        {"stamped", "", "with --out: prefix each line with its UTC time (readable by mbemu replay)"},
        {"realtime", "", "with --out: pace the writing in real time"},
        {"udp", "PORT", "send one datagram per epoch to HOST:PORT"},
        {"host", "ADDR", "UDP destination address, default 127.0.0.1"},
        {"serial", "DEV", "write to a serial device"},
        {"baud", "N", "serial baud rate, default 115200"},
        {"rate", "N", "pace N times faster than real time, default 1"},
    },
    run_navgen}};

}  // namespace
}  // namespace mbemu::tools
