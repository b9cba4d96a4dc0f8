#pragma once
// KMALL over UDP, as a Kongsberg PU / K-Controller sends it: one datagram per UDP payload, M
// datagrams above 64 000 bytes partitioned (partition.hpp), to a unicast address (default
// 127.0.0.1:6020) or a multicast group (K-Controller's usual 225.1.20.40:6020) with TTL, outgoing
// interface and loopback settings.
// The socket is non-blocking: send() never waits; a full socket buffer drops the datagram (all its
// remaining parts) and counts it. Steady state does not allocate (one part buffer, reserved).
// Feeding it from records: kmall_codec().make_writer(out, installation) calls `out` once per whole
// datagram, so `[&](auto bytes) { sender.send(bytes); }` streams a record sequence over UDP.
// Not thread safe: use from the thread that runs the io_context (or one thread only).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include "protocols/kmall/format.hpp"
#include "protocols/udp_destination.hpp"

namespace mbemu::protocols::kmall {

/// Where to send (address, port, multicast TTL/interface/loopback: udp_destination.hpp) and how.
struct UdpSenderConfig : UdpDestination {
  UdpSenderConfig() { port = 6020; }  ///< 127.0.0.1:6020, IPv4 only
  std::size_t max_datagram_bytes = kMaxUdpDatagramBytes;  ///< partition above this (1024..65507)
  int send_buffer_bytes = 1 << 20;     ///< SO_SNDBUF request (the kernel may cap it)
};

/// Counters since construction. A datagram counts once in exactly one of sent/dropped_*.
struct UdpSenderStats {
  std::uint64_t datagrams_sent = 0;
  std::uint64_t packets_sent = 0;       ///< UDP payloads (parts included)
  std::uint64_t bytes_sent = 0;
  std::uint64_t partitioned = 0;        ///< datagrams sent in more than one part
  std::uint64_t dropped_would_block = 0;
  std::uint64_t dropped_error = 0;
  std::uint64_t dropped_oversize = 0;   ///< a non-M datagram too big for UDP, or malformed
};

class UdpSender {
 public:
  /// Opens the socket. Throws model::ConfigError (key "address", "port", "multicast_ttl",
  /// "multicast_interface" or "max_datagram_bytes") on a bad setting.
  UdpSender(boost::asio::io_context& io, const UdpSenderConfig& config);

  /// Sends one framed KMALL datagram; true when all of it (every part) went to the kernel.
  bool send(std::span<const std::uint8_t> datagram) noexcept;

  [[nodiscard]] const UdpSenderStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const boost::asio::ip::udp::endpoint& remote() const noexcept { return remote_; }

 private:
  bool send_payload(std::span<const std::uint8_t> payload) noexcept;

  boost::asio::ip::udp::socket socket_;
  boost::asio::ip::udp::endpoint remote_;
  std::size_t max_bytes_;
  std::vector<std::uint8_t> part_;
  UdpSenderStats stats_;
  bool last_would_block_ = false;
};

}  // namespace mbemu::protocols::kmall
