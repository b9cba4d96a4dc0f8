// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler (inlined
// thread_info access); silenced for this file only (not popped: GCC checks at the inlined site).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include "protocols/s7k/server.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <unordered_map>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include "protocols/s7k/frame.hpp"

namespace mbemu::protocols::s7k {

namespace asio = boost::asio;
using asio::ip::tcp;

namespace {

// Appendix D error codes we answer with.
constexpr std::uint32_t kErrRecordNotAvailable = 0x7002;
constexpr std::uint32_t kErrCommandNotFound = 0x7007;
constexpr std::uint32_t kErrInvalidParameter = 0x7008;
constexpr std::uint32_t kErrInvalidDeviceId = 0x7009;

constexpr std::size_t kReadChunk = 8192;
constexpr std::size_t kMaxCommandBytes = 1U << 20U;  // a 7500 is small; larger is nonsense

model::UtcNs system_utc_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

class Session;

}  // namespace

struct SonarServer::Core {
  Core(asio::io_context& io_context, ServerOptions o, RecordProvider p)
      : io(io_context), acceptor(io_context), accept_timer(io_context), options(std::move(o)),
        provider(std::move(p)) {}

  asio::io_context& io;
  tcp::acceptor acceptor;
  asio::steady_timer accept_timer;  ///< the pause after a failed accept
  bool accept_failing = false;      ///< an accept error episode was reported
  ServerOptions options;
  RecordProvider provider;
  std::vector<std::shared_ptr<Session>> sessions;
  /// Subscribers by record type (the publish index); entries point into `sessions`.
  std::unordered_map<std::uint32_t, std::vector<std::shared_ptr<Session>>> subscribers;
  std::vector<std::shared_ptr<Session>> publish_to;  ///< reused snapshot for one publish()
  Counters counters;
  std::uint16_t next_transmission_id = 1;
  bool running = false;
  std::vector<std::uint32_t> devices;  ///< device ids of the records published so far

  /// True when a 7500 addressed to `device` is for this sonar.
  [[nodiscard]] bool serves(std::uint32_t device) const noexcept {
    return device == options.device_id || device == kSonarSourceDevice || device == 0 ||
           std::find(devices.begin(), devices.end(), device) != devices.end();
  }
  void note_device(std::uint32_t device) {
    if (devices.size() < 16 && std::find(devices.begin(), devices.end(), device) == devices.end()) {
      devices.push_back(device);
    }
  }

  std::uint16_t transmission_id() noexcept {
    const std::uint16_t id = next_transmission_id++;
    if (next_transmission_id == 0) next_transmission_id = 1;
    return id;
  }
  [[nodiscard]] model::UtcNs now_utc_ns() const {
    return options.now_utc_ns ? options.now_utc_ns() : system_utc_ns();
  }
  void warn(const std::string& message) const {
    if (options.on_warning) options.on_warning(message);
  }
  void accept_next(const std::shared_ptr<Core>& self);
  void on_accept_error(const std::shared_ptr<Core>& self, const boost::system::error_code& ec);
  /// Replaces the index entries of `s`: from the types in `old_types` to those in `new_types`.
  void reindex(const std::shared_ptr<Session>& s, std::span<const std::uint32_t> old_types,
               std::span<const std::uint32_t> new_types);
  void remove(const Session* s);
};

namespace {

/// One client connection.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(std::shared_ptr<SonarServer::Core> core, tcp::socket socket)
      : core_(std::move(core)),
        socket_(std::move(socket)),
        idle_timer_(core_->io),
        reassembler_([this](const NetworkFrame& nf, std::span<const std::uint8_t> rec) {
          on_record(nf, rec);
        }, kMaxCommandBytes) {
    pending_.reserve(1U << 16U);
    writing_.reserve(1U << 16U);
    reply_.reserve(256);
  }

  void start() {
    last_activity_ = std::chrono::steady_clock::now();
    arm_idle_timer();
    read_next();
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    boost::system::error_code ignored;
    idle_timer_.cancel();
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
  }

  [[nodiscard]] bool closed() const noexcept { return closed_; }
  [[nodiscard]] const std::vector<std::uint32_t>& subscriptions() const noexcept {
    return subscriptions_;
  }

  /// Queues one record (fragmented). False when it was dropped for a full queue.
  bool send_record(std::span<const std::uint8_t> record) {
    if (closed_) return false;
    const std::size_t packets =
        (record.size() + (kMaxPacketBytes - kNetworkFrameSize) - 1) / (kMaxPacketBytes - kNetworkFrameSize);
    const std::size_t bytes = record.size() + std::max<std::size_t>(packets, 1) * kNetworkFrameSize;
    if (pending_.size() + (writing_.size() - written_) + bytes > core_->options.max_queue_bytes) {
      ++core_->counters.records_dropped;
      if (++consecutive_drops_ >= core_->options.max_consecutive_drops) {
        ++core_->counters.clients_dropped_slow;
        leave();
      }
      return false;
    }
    consecutive_drops_ = 0;
    Addressing a;
    // The packets come from the device the record is about (DRF device id).
    std::uint32_t record_device = core_->options.device_id;
    if (record.size() >= kDrfSize) std::memcpy(&record_device, record.data() + 36, sizeof record_device);
    a.source_device = record_device;
    a.source_enumerator = core_->options.enumerator;
    a.destination_device = client_device_;
    a.destination_enumerator = client_enumerator_;
    fragment(record, core_->transmission_id(), a, pending_);
    kick();
    return true;
  }

 private:
  /// Closes the connection and forgets it (index and session list).
  void leave() {
    close();
    core_->reindex(shared_from_this(), subscriptions_, {});
    core_->remove(this);
  }

  void read_next() {
    socket_.async_read_some(asio::buffer(read_buf_),
                            [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
                              self->on_read(ec, n);
                            });
  }

  void on_read(const boost::system::error_code& ec, std::size_t n) {
    if (closed_) return;
    if (ec) {
      // Peer closed (possibly mid-frame) or a socket error: forget the partial data and leave.
      leave();
      return;
    }
    const auto before = reassembler_.counters().bad_frames + reassembler_.counters().sequence_errors +
                        reassembler_.counters().oversize;
    reassembler_.feed_stream(std::span<const std::uint8_t>(read_buf_.data(), n));
    const auto after = reassembler_.counters().bad_frames + reassembler_.counters().sequence_errors +
                       reassembler_.counters().oversize;
    core_->counters.bad_frames += after - before;
    if (!closed_) read_next();
  }

  // ---- idle timeout ----
  void arm_idle_timer() {
    if (core_->options.idle_timeout_s <= 0.0 || closed_) return;
    idle_timer_.expires_at(last_activity_ + seconds(core_->options.idle_timeout_s));
    idle_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (!ec) self->on_idle_timer();
    });
  }

  void on_idle_timer() {
    if (closed_) return;
    const auto now = std::chrono::steady_clock::now();
    const bool idle = now - last_activity_ >= seconds(core_->options.idle_timeout_s);
    const bool stalled = writing_active_ || !pending_.empty();  // data waits, none taken
    if (idle && (subscriptions_.empty() || stalled)) {
      ++core_->counters.clients_timed_out;
      leave();
      return;
    }
    // A subscribed client with nothing waiting is fine however quiet it is: look again later.
    if (idle) last_activity_ = now;
    arm_idle_timer();
  }

  void reply(const RemoteControl& rc, bool ack, std::uint32_t error_code) {
    reply_.clear();
    RemoteReply r;
    r.ack = ack;
    r.ticket = rc.ticket;
    r.tracking = rc.tracking;
    r.error_code = error_code;
    Source src{core_->options.device_id, core_->options.enumerator, false};
    encode_remote_reply(reply_, r, core_->now_utc_ns(), src);
    if (ack) ++core_->counters.commands_acked; else ++core_->counters.commands_naked;
    send_record(reply_);
  }

  /// The distinct types of a 1051 into `requested_` (sorted); false when there are too many.
  bool collect_subscriptions(const std::vector<std::uint32_t>& types) {
    requested_.clear();
    for (const std::uint32_t t : types) {
      const auto it = std::lower_bound(requested_.begin(), requested_.end(), t);
      if (it != requested_.end() && *it == t) continue;  // a duplicate counts once
      if (requested_.size() >= core_->options.max_subscriptions) return false;
      requested_.insert(it, t);
    }
    return true;
  }

  void on_record(const NetworkFrame& nf, std::span<const std::uint8_t> bytes) {
    RecordView v;
    RemoteControl rc;
    if (parse_record(bytes, 0, v, RthAt::after_drf) != DecodeStatus::ok ||
        v.frame.record_type != kRemoteControl || v.record.size() != bytes.size()) {
      ++core_->counters.bad_records;
      return;
    }
    last_activity_ = std::chrono::steady_clock::now();
    client_device_ = nf.source_device;
    client_enumerator_ = nf.source_enumerator;
    const DecodeStatus s = decode_remote_control(v, rc);
    if (s == DecodeStatus::bad_length) {  // not even a remote-control header: nothing to answer
      ++core_->counters.bad_records;
      return;
    }
    // The DRF must address this sonar: its configured id, the id of any record it publishes,
    // the generic 7k sonar source id, or 0.
    if (!core_->serves(v.frame.device_id)) {
      reply(rc, false, kErrInvalidDeviceId);
      return;
    }
    if (s != DecodeStatus::ok) {
      reply(rc, false, kErrInvalidParameter);
      return;
    }
    switch (rc.command_id) {
      case kRcSingleRecord: {
        record_.clear();
        if (core_->provider && core_->provider(rc.record_types.front(), record_) && !record_.empty()) {
          reply(rc, true, 0);
          send_record(record_);
        } else {
          reply(rc, false, kErrRecordNotAvailable);
        }
        break;
      }
      case kRcSubscribe:
        if (!collect_subscriptions(rc.record_types)) {
          ++core_->counters.subscriptions_refused;
          reply(rc, false, kErrInvalidParameter);
          break;
        }
        core_->reindex(shared_from_this(), subscriptions_, requested_);
        subscriptions_.swap(requested_);
        reply(rc, true, 0);
        break;
      case kRcUnsubscribeAll:
        core_->reindex(shared_from_this(), subscriptions_, {});
        subscriptions_.clear();
        reply(rc, true, 0);
        break;
      default:
        reply(rc, false, kErrCommandNotFound);
        break;
    }
  }

  void kick() {
    if (writing_active_ || pending_.empty() || closed_) return;
    writing_.swap(pending_);
    pending_.clear();
    written_ = 0;
    write_next();
  }

  void write_next() {
    writing_active_ = true;
    socket_.async_write_some(asio::buffer(writing_.data() + written_, writing_.size() - written_),
                             [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
                               self->on_written(ec, n);
                             });
  }

  void on_written(const boost::system::error_code& ec, std::size_t n) {
    writing_active_ = false;
    if (closed_) return;
    if (ec) {
      leave();
      return;
    }
    core_->counters.bytes_sent += n;
    if (n > 0) last_activity_ = std::chrono::steady_clock::now();  // the client reads
    written_ += n;
    if (written_ < writing_.size()) {
      write_next();
      return;
    }
    writing_.clear();
    written_ = 0;
    kick();
  }

  std::shared_ptr<SonarServer::Core> core_;
  tcp::socket socket_;
  asio::steady_timer idle_timer_;
  std::chrono::steady_clock::time_point last_activity_{};
  Reassembler reassembler_;
  std::array<std::uint8_t, kReadChunk> read_buf_{};
  std::vector<std::uint8_t> pending_;   // packets queued while a write is in flight
  std::vector<std::uint8_t> writing_;   // packets being written
  std::size_t written_ = 0;             // bytes of writing_ already sent
  std::vector<std::uint8_t> reply_;
  std::vector<std::uint8_t> record_;
  std::vector<std::uint32_t> subscriptions_;  // sorted, distinct
  std::vector<std::uint32_t> requested_;      // a 1051's set being checked
  std::uint32_t client_device_ = 0;
  std::uint16_t client_enumerator_ = 0;
  std::size_t consecutive_drops_ = 0;
  bool writing_active_ = false;
  bool closed_ = false;
};

}  // namespace

void SonarServer::Core::accept_next(const std::shared_ptr<Core>& self) {
  acceptor.async_accept([self](const boost::system::error_code& ec, tcp::socket socket) {
    if (!self->running) return;
    if (ec) {
      self->on_accept_error(self, ec);
      return;
    }
    if (self->accept_failing) {
      self->accept_failing = false;
      self->warn("7k server: accepting clients again");
    }
    if (self->sessions.size() >= self->options.max_clients) {
      ++self->counters.clients_rejected;
      boost::system::error_code ignored;
      socket.close(ignored);
    } else {
      boost::system::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);  // DFD section 3: no Nagle
      auto s = std::make_shared<Session>(self, std::move(socket));
      self->sessions.push_back(s);
      ++self->counters.clients_accepted;
      s->start();
    }
    if (self->running) self->accept_next(self);
  });
}

void SonarServer::Core::on_accept_error(const std::shared_ptr<Core>& self,
                                        const boost::system::error_code& ec) {
  // EMFILE and friends persist until a descriptor is freed: retrying at once would spin.
  ++counters.accept_errors;
  if (!accept_failing) {
    accept_failing = true;
    warn("7k server: accept failed (" + ec.message() + "); retrying every " +
         std::to_string(options.accept_retry_s) + " s");
  }
  accept_timer.expires_after(seconds(options.accept_retry_s));
  accept_timer.async_wait([self](const boost::system::error_code& timer_ec) {
    if (!timer_ec && self->running) self->accept_next(self);
  });
}

void SonarServer::Core::reindex(const std::shared_ptr<Session>& s,
                                std::span<const std::uint32_t> old_types,
                                std::span<const std::uint32_t> new_types) {
  for (const std::uint32_t t : old_types) {
    const auto it = subscribers.find(t);
    if (it == subscribers.end()) continue;
    auto& list = it->second;
    list.erase(std::remove(list.begin(), list.end(), s), list.end());
    if (list.empty()) subscribers.erase(it);
  }
  for (const std::uint32_t t : new_types) subscribers[t].push_back(s);
}

void SonarServer::Core::remove(const Session* s) {
  const auto it = std::find_if(sessions.begin(), sessions.end(),
                               [s](const std::shared_ptr<Session>& p) { return p.get() == s; });
  if (it != sessions.end()) {
    ++counters.clients_disconnected;
    sessions.erase(it);
  }
}

SonarServer::SonarServer(asio::io_context& io, ServerOptions options, RecordProvider provider)
    : core_(std::make_shared<Core>(io, std::move(options), std::move(provider))) {}

SonarServer::~SonarServer() { stop(); }

void SonarServer::start() {
  Core& c = *core_;
  try {
    const tcp::endpoint ep(asio::ip::make_address(c.options.bind_address), c.options.port);
    c.acceptor.open(ep.protocol());
    c.acceptor.set_option(tcp::acceptor::reuse_address(true));
    c.acceptor.bind(ep);
    c.acceptor.listen();
  } catch (const std::exception& e) {
    boost::system::error_code ignored;
    c.acceptor.close(ignored);
    throw std::runtime_error("7k server: cannot listen on " + c.options.bind_address + ":" +
                             std::to_string(c.options.port) + ": " + e.what());
  }
  c.running = true;
  c.accept_next(core_);
}

void SonarServer::stop() {
  Core& c = *core_;
  c.running = false;
  boost::system::error_code ignored;
  c.acceptor.close(ignored);
  c.accept_timer.cancel();
  c.subscribers.clear();
  // Close every connection; pending handlers finish with errors and find the core still alive.
  std::vector<std::shared_ptr<Session>> sessions;
  sessions.swap(c.sessions);
  for (const auto& s : sessions) s->close();
  c.counters.clients_disconnected += sessions.size();
}

std::uint16_t SonarServer::port() const noexcept {
  boost::system::error_code ec;
  const auto ep = core_->acceptor.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

std::size_t SonarServer::publish(std::uint32_t record_type, std::span<const std::uint8_t> record) {
  Core& c = *core_;
  std::size_t n = 0;
  if (record.size() >= kDrfSize) {
    std::uint32_t device = 0;
    std::memcpy(&device, record.data() + 36, sizeof device);
    c.note_device(device);
  }
  const auto it = c.subscribers.find(record_type);
  if (it == c.subscribers.end()) return 0;
  // Send from a snapshot: a send may disconnect (and unindex) a slow client.
  c.publish_to.assign(it->second.begin(), it->second.end());
  for (const std::shared_ptr<Session>& s : c.publish_to) {
    if (!s->closed() && s->send_record(record)) {
      ++n;
      ++c.counters.records_published;
    }
  }
  c.publish_to.clear();
  return n;
}

void SonarServer::set_source(std::uint32_t device_id, std::uint16_t enumerator) noexcept {
  core_->options.device_id = device_id;
  core_->options.enumerator = enumerator;
}

std::size_t SonarServer::publish(std::span<const std::uint8_t> record) {
  if (record.size() < kDrfSize) return 0;
  std::uint32_t type = 0;
  std::memcpy(&type, record.data() + 32, sizeof type);
  return publish(type, record);
}

void LatestRecords::keep(std::span<const std::uint8_t> record) {
  if (record.size() < kDrfSize) return;
  std::uint32_t type = 0;
  std::memcpy(&type, record.data() + 32, sizeof type);
  for (auto& [t, bytes] : records_) {
    if (t == type) {
      bytes.assign(record.begin(), record.end());
      return;
    }
  }
  records_.emplace_back(type, std::vector<std::uint8_t>(record.begin(), record.end()));
}

bool LatestRecords::get(std::uint32_t record_type, std::vector<std::uint8_t>& out) const {
  for (const auto& [t, bytes] : records_) {
    if (t == record_type) {
      out.insert(out.end(), bytes.begin(), bytes.end());
      return true;
    }
  }
  return false;
}

RecordProvider LatestRecords::provider() const {
  return [this](std::uint32_t type, std::vector<std::uint8_t>& out) { return get(type, out); };
}

SonarServer::Counters SonarServer::counters() const noexcept { return core_->counters; }
std::size_t SonarServer::client_count() const noexcept { return core_->sessions.size(); }

}  // namespace mbemu::protocols::s7k
