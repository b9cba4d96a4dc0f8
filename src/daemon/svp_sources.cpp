#include "src/daemon/svp_sources.hpp"

#include <filesystem>
#include <string_view>

#include "src/daemon/daemon.hpp"
#include "src/daemon/kcontroller.hpp"
#include "src/daemon/log.hpp"
#include "src/geo/svp_file.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {
namespace {

bool stat_file(const std::string& path, long long& mtime, long long& size) noexcept {
  std::error_code ec;
  const auto t = std::filesystem::last_write_time(path, ec);
  if (ec) return false;
  const auto s = std::filesystem::file_size(path, ec);
  if (ec) return false;
  mtime = static_cast<long long>(t.time_since_epoch().count());
  size = static_cast<long long>(s);
  return true;
}

}  // namespace

SvpFileWatch::SvpFileWatch(boost::asio::io_context& io, Clock& clock, std::string path,
                           double interval_s, Daemon& daemon)
    : path_(std::move(path)), interval_ns_(model::seconds_to_ns(interval_s)), clock_(clock),
      daemon_(daemon), timer_(clock.make_timer(io)) {
  // What is there at start is the configured state, not a push.
  if (!stat_file(path_, seen_mtime_, seen_size_)) seen_size_ = -1;
  next_utc_ns_ = clock_.now_utc_ns() + interval_ns_;
  timer_->wait_until(next_utc_ns_, [this] { check(); });
}

void SvpFileWatch::stop() noexcept {
  stopped_ = true;
  timer_->cancel();
}

void SvpFileWatch::check() {
  if (stopped_) return;
  long long mtime = 0;
  long long size = -1;
  if (stat_file(path_, mtime, size) && (mtime != seen_mtime_ || size != seen_size_)) {
    if (mtime == pending_mtime_ && size == pending_size_) {
      // Unchanged for a whole interval: read it.
      seen_mtime_ = mtime;
      seen_size_ = size;
      try {
        daemon_.push_svp(geo::load_svp(path_), ControlSource::svp_file, path_);
      } catch (const model::ConfigError& e) {
        daemon_.count_svp_rejected();
        MBEMU_LOG(LogLevel::error, "sound velocity: " << e.what() << " (the previous profile stays)");
      }
    } else {
      pending_mtime_ = mtime;
      pending_size_ = size;
    }
  }
  next_utc_ns_ += interval_ns_;
  const model::UtcNs now = clock_.now_utc_ns();
  if (next_utc_ns_ <= now) next_utc_ns_ = now + interval_ns_;
  timer_->wait_until(next_utc_ns_, [this] { check(); });
}

SvpUdpListener::SvpUdpListener(boost::asio::io_context& io, const Endpoint& listen,
                               Daemon& daemon, const std::string& config_file,
                               KongsbergCommands* kongsberg)
    : daemon_(daemon), kongsberg_(kongsberg),
      port_(io, listen, config_file, "sound_velocity.udp_listen_address",
            "sound_velocity.udp_listen_port", "udp",
            [this](std::string_view text, const std::string& source, std::string& reply) {
              on_text(text, source, reply);
            }) {}

void SvpUdpListener::on_text(std::string_view text, const std::string& source,
                             std::string& reply) {
  // Kongsberg text is acted on and counted there (nothing on this port replies).
  if (kongsberg_ != nullptr && kongsberg_->handle(text, source, reply)) {
    reply.clear();
    return;
  }
  try {
    daemon_.push_svp(geo::parse_svp(std::string(text), source), ControlSource::svp_udp, source);
  } catch (const std::exception& e) {
    daemon_.count_svp_rejected();
    MBEMU_LOG(LogLevel::debug, "sound velocity: datagram rejected (counted): " << e.what());
  }
}

}  // namespace mbemu::daemon
