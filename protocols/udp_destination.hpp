#pragma once
// The sending side of a UDP output, shared by the KMALL and .all senders: a numeric destination
// (unicast host or multicast group) and, for a group, the TTL, outgoing interface and loopback a
// processing unit is configured with. The socket is opened non-blocking.
// Not thread safe: the socket belongs to the thread that runs its io_context.

#include <cstdint>
#include <string>

#include <boost/asio/ip/udp.hpp>

namespace mbemu::protocols {

struct UdpDestination {
  std::string address = "127.0.0.1";  ///< numeric unicast host or multicast group
  std::uint16_t port = 0;             ///< 1..65535
  int multicast_ttl = 1;              ///< hops, 0..255 (multicast only)
  std::string multicast_interface;    ///< IPv4 address of the outgoing interface; empty = default
  bool multicast_loopback = true;     ///< deliver to listeners on this host too (multicast only)
  bool ipv4_only = true;              ///< refuse an IPv6 address
};

/// Opens `socket` (non-blocking) for sending to `d` and applies the multicast settings when the
/// address is a group; returns the destination endpoint. Throws model::ConfigError naming `where`
/// and the key ("address", "port", "multicast_ttl" or "multicast_interface") on a bad setting.
boost::asio::ip::udp::endpoint open_udp_destination(boost::asio::ip::udp::socket& socket,
                                                    const UdpDestination& d,
                                                    const std::string& where);

}  // namespace mbemu::protocols
