// mbemud: the multibeam echo sounder emulator daemon (docs/daemon.md).
// Exit status: 0 after a clean stop, 1 for a configuration or start-up error, 2 for bad usage.

#include "src/daemon/asio.hpp"  // first: see its comment

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>

#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/mbemud.hpp"
#include "src/model/config_error.hpp"
#include "src/web/console.hpp"

namespace {

constexpr std::string_view kUsage =
    "usage: mbemud --config FILE [--check-config] [--duration-s N] [--timing-report]\n"
    "              [--log-level debug|info|warning|error]\n"
    "\n"
    "The multibeam echo sounder emulator daemon: pings over real terrain, driven by live or\n"
    "built-in navigation, sent as KMALL/.all over UDP and 7k over TCP, recorded to files.\n"
    "\n"
    "  --config FILE      the YAML configuration (schema: config/schema.md)\n"
    "  --check-config     read the configuration and every file it names, then exit\n"
    "  --duration-s N     stop cleanly after N seconds (tests, demos, benchmarks)\n"
    "  --timing-report    print ping-time jitter and send latency percentiles at exit\n"
    "  --log-level L      overrides status.log_level\n"
    "  --help             this text\n"
    "\n"
    "Signals: SIGINT/SIGTERM stop cleanly (recordings completed), SIGHUP reloads what can\n"
    "change at run time (ping rate and interval, swath, faults, stale settings, status, the\n"
    "profile file).\n";

int usage_error(const std::string& why) {
  std::cerr << "mbemud: " << why << "\n\n" << kUsage;
  return 2;
}

void print_timing(const mbemu::daemon::Daemon& d) {
  const auto& t = d.timing();
  const auto& c = d.counters();
  std::printf("timing: %llu deadlines, %llu pings out, %llu missed, %llu overruns\n",
              static_cast<unsigned long long>(c.deadlines),
              static_cast<unsigned long long>(c.pings_out),
              static_cast<unsigned long long>(c.missed),
              static_cast<unsigned long long>(c.overruns));
  const auto line = [](const char* what, const mbemu::daemon::LatencyRing& r) {
    std::printf("  %-34s p50 %8.3f ms  p99 %8.3f ms  p99.9 %8.3f ms  max %8.3f ms  (n=%zu)\n", what,
                r.quantile_ms(0.5), r.quantile_ms(0.99), r.quantile_ms(0.999), r.max_ms(),
                r.count());
  };
  line("wake-up jitter (wake - deadline)", t.wake_jitter);
  line("computed (done - deadline)", t.compute);
  line("send after computation", t.send_after_compute);
  line("sent (out - deadline)", t.send_after_deadline);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mbemu::daemon;
  std::string config_path;
  bool check_only = false;
  bool timing_report = false;
  double duration_s = 0.0;
  std::string log_level;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--config") {
      if (!value(config_path)) return usage_error("--config needs a file");
    } else if (a == "--check-config") {
      check_only = true;
    } else if (a == "--timing-report") {
      timing_report = true;
    } else if (a == "--duration-s") {
      std::string v;
      if (!value(v)) return usage_error("--duration-s needs a number of seconds");
      char* end = nullptr;
      duration_s = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(duration_s > 0.0))
        return usage_error("--duration-s: '" + v + "' is not a positive number");
    } else if (a == "--log-level") {
      if (!value(log_level)) return usage_error("--log-level needs a level");
    } else {
      return usage_error("unknown argument '" + std::string(a) + "'");
    }
  }
  if (config_path.empty()) return usage_error("--config FILE is required");

  try {
    const DaemonConfig config = load_config(config_path);
    LogLevel level = LogLevel::info;
    const std::string& wanted = log_level.empty() ? config.status.log_level : log_level;
    if (!parse_log_level(wanted, level)) return usage_error("--log-level: unknown level '" + wanted + "'");
    set_log_level(level);
    // Under systemd (stderr is the journal): priority prefixes, no time stamps of our own.
    if (is_journal_stream(STDERR_FILENO, std::getenv("JOURNAL_STREAM")))
      set_log_format(LogFormat::journal);
    if (check_only) {
      const Environment env = load_environment(config);
      std::cout << config_path << ": configuration OK\n  sonar: " << env.sonar.preset.model_name
                << " (" << env.sonar_source << ")\n  terrain: " << env.terrain->description()
                << "\n  sound velocity: " << env.svp.points.size() << " points\n  inputs: "
                << config.navigation.inputs.size() << "\n";
      return 0;
    }

    boost::asio::io_context io;
    RealClock clock;
    Mbemud mbemud(io, clock, config);
    // The web console (docs/web.md): before the daemon starts, gone before the daemon is.
    std::unique_ptr<mbemu::web::WebConsole> console;
    if (config.web.enabled) {
      console = std::make_unique<mbemu::web::WebConsole>(
          io, mbemud.daemon(), mbemud.environment().terrain,
          mbemu::web::server_config(config.web), config.file);
      MBEMU_LOG(LogLevel::info, "web console: " << console->url());
    }
    bool stopping = false;
    const auto stop = [&](const char* why) {
      if (stopping) return;
      stopping = true;
      MBEMU_LOG(LogLevel::info, "mbemud: " << why);
      if (console) console->stop();
      mbemud.shutdown([&io] { io.stop(); });
    };
    boost::asio::signal_set signals(io, SIGINT, SIGTERM, SIGHUP);
    std::function<void(const boost::system::error_code&, int)> on_signal =
        [&](const boost::system::error_code& ec, int sig) {
          if (ec) return;
          if (sig == SIGHUP) {
            try {
              mbemud.daemon().reload(load_config(config_path));
            } catch (const mbemu::model::ConfigError& e) {
              MBEMU_LOG(LogLevel::error, "reload refused: " << e.what());
            }
          } else {
            stop(sig == SIGINT ? "SIGINT: stopping" : "SIGTERM: stopping");
          }
          signals.async_wait(on_signal);
        };
    signals.async_wait(on_signal);
    boost::asio::steady_timer limit(io);
    if (duration_s > 0.0) {
      limit.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(duration_s)));
      limit.async_wait([&](const boost::system::error_code& ec) {
        if (!ec) stop("duration reached: stopping");
      });
    }
    mbemud.start();
    io.run();
    if (timing_report) print_timing(mbemud.daemon());
    return 0;
  } catch (const mbemu::model::ConfigError& e) {
    std::cerr << "mbemud: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "mbemud: error: " << e.what() << '\n';
    return 1;
  }
}
