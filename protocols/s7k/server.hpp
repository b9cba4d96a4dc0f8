#pragma once
// The 7k sonar TCP server (DFD sections 2.6-2.10, 10.62-10.64, 11.37-11.39): clients connect to
// port 7000 (configurable), send 7500 remote-control records inside network frames and get 7501
// (ACK, echoing ticket and tracking number) or 7502 (NAK with an Appendix D error code).
//   1050 single record request -> 7501, then the current record of that type from the provider
//                                 (7502 RECORD_NOT_AVAILABLE when the provider has none);
//   1051 subscription          -> 7501; the client's subscription list becomes the given types;
//   1052 end all subscriptions -> 7501; the list is cleared;
//   anything else              -> 7502 REMOTE_COMMAND_NOT_FOUND.
// A 7500's record type header is read right after its 64-byte DRF, whether the DRF offset field
// says 60 (the DFD) or 64 (MB-System's r7kc, as mbtrnpp, stream7k and frames7k send it), as a
// Teledyne sonar source does; other offsets are bad records.
// A 7500 must address this sonar in its DRF: the sonar's device id (set_source()), the device id
// of any record published so far, 7000 ("7k sonar source") or 0; otherwise 7502
// INVALID_DEVICE_ID. The DRF enumerator is not checked (single-head sonars answer on any).
// 7501/7502 carry the sonar's device id and enumerator and the sonar clock's time.
// A client's subscriptions are a set of at most `max_subscriptions` record types (duplicates in a
// 1051 count once; a 1051 naming more distinct types is answered 7502 INVALID_PARAMETER and
// leaves the previous set). publish() finds the subscribers of a record type through an index
// (no scan of every client's list) and sends the record to each, in ONE network packet when it
// fits 60 000 bytes (what mbtrnpp requires: packet_size = total_size + 36); only larger records
// (water column) are fragmented. Network frames carry the published record's device id as their
// source device.
// Idle clients: a client is closed when, for `idle_timeout_s`, it has neither sent a command
// nor had queued data written while it is not subscribed, or while data waits for it and none
// of it is taken (it does not read). A subscribed client that reads is never timed out.
// Accept errors (EMFILE, ENFILE, ...) are counted, reported once per episode through
// `on_warning`, and accepting resumes after `accept_retry_s` (no busy loop).
//
// Threading: runs on an io_context owned by the caller and run by ONE thread (the daemon's I/O
// thread); it starts no threads. Every member function must be called from that thread.
// Robustness: each client has a bounded send queue; a record that does not fit is dropped and
// counted, and a client that keeps the queue full for `max_consecutive_drops` records is
// disconnected, so a slow or dead client never blocks publish(). Nonsense input (bad frames,
// records that are not valid 7500s) is counted and dropped; the connection stays up. Steady
// state publishing does not allocate: per-client buffers keep their capacity.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "protocols/s7k/records.hpp"

namespace mbemu::protocols::s7k {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 7000;                        ///< 0 = an ephemeral port (tests)
  std::uint32_t device_id = kGenericMbesDevice;     ///< our DRF/NF source device id
  std::uint16_t enumerator = 0;
  std::size_t max_clients = 16;                     ///< further connections are closed at once
  std::size_t max_queue_bytes = 8U << 20U;          ///< per-client send queue limit (bytes)
  std::size_t max_consecutive_drops = 64;           ///< then the client is disconnected
  std::size_t max_subscriptions = 64;               ///< distinct record types per client
  double idle_timeout_s = 30.0;                     ///< see the file comment; 0 = never
  double accept_retry_s = 1.0;                      ///< pause after a failed accept (s)
  /// The sonar clock (UTC ns) for the 7501/7502 times; the system clock when empty.
  std::function<model::UtcNs()> now_utc_ns;
  /// Called (on the I/O thread) with a one-line message for rare events worth a log line.
  std::function<void(const std::string&)> on_warning;
};

/// Appends the current complete record (DRF .. checksum) of `record_type` to `out`; false when
/// there is none. Called on the I/O thread for 1050 requests.
using RecordProvider = std::function<bool(std::uint32_t record_type, std::vector<std::uint8_t>& out)>;

/// The latest record of each type, kept for answering 1050 single record requests. Copies reuse
/// their buffers, so keeping a record of a size seen before does not allocate. Not thread safe.
class LatestRecords {
 public:
  /// Keeps a copy of `record` (one complete 7k record); its type is read from its DRF.
  void keep(std::span<const std::uint8_t> record);
  /// Appends the latest record of `record_type` to `out`; false when none was kept.
  bool get(std::uint32_t record_type, std::vector<std::uint8_t>& out) const;
  /// A provider for SonarServer reading from this object (which must outlive the server).
  [[nodiscard]] RecordProvider provider() const;

 private:
  std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> records_;
};

class SonarServer {
 public:
  SonarServer(boost::asio::io_context& io, ServerOptions options, RecordProvider provider);
  ~SonarServer();
  SonarServer(const SonarServer&) = delete;
  SonarServer& operator=(const SonarServer&) = delete;

  /// Binds and starts accepting. Throws std::runtime_error naming address and port on failure.
  void start();
  /// Closes the acceptor and every client connection.
  void stop();
  /// The port actually bound (useful with port 0).
  [[nodiscard]] std::uint16_t port() const noexcept;
  /// The sonar's device id and enumerator (7501/7502 DRF, accepted 7500 addresses).
  void set_source(std::uint32_t device_id, std::uint16_t enumerator) noexcept;

  /// Sends `record` (one complete 7k record) to the clients subscribed to `record_type`.
  /// Returns the number of clients it was queued for.
  std::size_t publish(std::uint32_t record_type, std::span<const std::uint8_t> record);
  /// The same, with the record type read from the record's DRF (0 clients for a short record).
  std::size_t publish(std::span<const std::uint8_t> record);

  struct Counters {
    std::uint64_t clients_accepted = 0;
    std::uint64_t clients_rejected = 0;      ///< over max_clients
    std::uint64_t clients_disconnected = 0;  ///< closed by the peer or by us
    std::uint64_t clients_dropped_slow = 0;  ///< disconnected for a full queue
    std::uint64_t commands_acked = 0;
    std::uint64_t commands_naked = 0;
    std::uint64_t bad_frames = 0;            ///< network frames that made no sense
    std::uint64_t bad_records = 0;           ///< reassembled records that are not valid 7500s
    std::uint64_t records_published = 0;     ///< record copies queued to clients
    std::uint64_t records_dropped = 0;       ///< copies dropped for a full queue
    std::uint64_t bytes_sent = 0;
    std::uint64_t clients_timed_out = 0;     ///< closed by the idle timeout
    std::uint64_t subscriptions_refused = 0; ///< 1051s naming more than max_subscriptions types
    std::uint64_t accept_errors = 0;         ///< failed accepts (each followed by a pause)
  };
  [[nodiscard]] Counters counters() const noexcept;
  [[nodiscard]] std::size_t client_count() const noexcept;

  struct Core;  // shared with the connections (outlives pending handlers)

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace mbemu::protocols::s7k
