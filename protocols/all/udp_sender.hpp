#pragma once
// .all over UDP as a SIS 4 processing unit / datagram distribution sends it: one datagram per
// packet, starting at STX (no length field). To one host:port (127.0.0.1 by default) or a
// multicast group with TTL, outgoing interface and loopback (udp_destination.hpp, as for KMALL).
// Sends are non-blocking: a datagram the socket cannot take at once (would block, no buffer,
// ICMP refusal reported by the kernel) is dropped and counted, never queued, so a slow or absent
// listener cannot stall the ping loop. No allocation per send once the encoder buffer has grown.
// Not thread safe: use from the thread that owns the io_context.

#include <cstdint>
#include <span>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include "protocols/all/record_encoder.hpp"
#include "protocols/codec.hpp"
#include "protocols/udp_destination.hpp"

namespace mbemu::protocols::all {

/// The port Sound Speed Manager's SIS 4 listener is documented with (SIS datagram distribution).
constexpr std::uint16_t kDefaultUdpPort = 16103;

struct UdpSenderStats {
  std::uint64_t datagrams_sent = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t datagrams_dropped = 0;  ///< could not be sent at once (see the file comment)
};

class UdpSender {
 public:
  /// destination: a numeric IPv4/IPv6 address (ipv4_only is ignored), multicast settings for a
  /// group. Throws model::ConfigError naming the key for a bad setting (open_udp_destination).
  UdpSender(boost::asio::io_context& io, const UdpDestination& destination,
            const model::Installation& installation = model::Installation{});
  /// Unicast (or a multicast group with TTL 1 and the default interface) to host:port.
  UdpSender(boost::asio::io_context& io, const std::string& host = "127.0.0.1",
            std::uint16_t port = kDefaultUdpPort,
            const model::Installation& installation = model::Installation{});

  /// Sends one datagram given from STX; false (and counted as dropped) when it could not be sent.
  bool send_datagram(std::span<const std::uint8_t> stx_to_end) noexcept;
  /// Encodes a record into its datagrams (see RecordEncoder) and sends each.
  void send(const Record& record);
  /// Sends the stop datagram 'i'.
  void finish();

  [[nodiscard]] const UdpSenderStats& stats() const noexcept { return stats_; }
  [[nodiscard]] boost::asio::ip::udp::endpoint destination() const noexcept { return destination_; }

 private:
  boost::asio::ip::udp::socket socket_;
  boost::asio::ip::udp::endpoint destination_;
  RecordEncoder encoder_;
  RecordEncoder::Emit emit_;
  UdpSenderStats stats_{};
};

}  // namespace mbemu::protocols::all
