// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler (inlined
// into this file); the warning stays on everywhere else.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include "protocols/udp_destination.hpp"

#include <boost/asio/ip/multicast.hpp>
#include <boost/asio/socket_base.hpp>

#include "src/model/config_error.hpp"

namespace mbemu::protocols {

namespace ip = boost::asio::ip;

ip::udp::endpoint open_udp_destination(ip::udp::socket& socket, const UdpDestination& d,
                                       const std::string& where) {
  boost::system::error_code ec;
  const ip::address addr = ip::make_address(d.address, ec);
  if (ec || (d.ipv4_only && !addr.is_v4()))
    throw model::ConfigError(where, 0, "address",
                             "'" + d.address + "' is not a numeric IP" +
                                 (d.ipv4_only ? "v4" : "") + " address");
  if (d.port == 0) throw model::ConfigError(where, 0, "port", "port 0 is not a destination");
  const ip::udp::endpoint remote(addr, d.port);
  socket.open(remote.protocol(), ec);
  if (ec) throw model::ConfigError(where, 0, "address", "cannot open a UDP socket: " + ec.message());
  if (addr.is_multicast()) {
    if (d.multicast_ttl < 0 || d.multicast_ttl > 255)
      throw model::ConfigError(where, 0, "multicast_ttl", "must be within 0..255");
    socket.set_option(ip::multicast::hops(d.multicast_ttl), ec);
    socket.set_option(ip::multicast::enable_loopback(d.multicast_loopback), ec);
    if (!d.multicast_interface.empty()) {
      const ip::address itf = ip::make_address(d.multicast_interface, ec);
      if (ec || !itf.is_v4() || !addr.is_v4())
        throw model::ConfigError(where, 0, "multicast_interface",
                                 "'" + d.multicast_interface +
                                     "' is not an IPv4 address (for an IPv4 group)");
      socket.set_option(ip::multicast::outbound_interface(itf.to_v4()), ec);
      if (ec)
        throw model::ConfigError(where, 0, "multicast_interface",
                                 "cannot send from " + d.multicast_interface + ": " + ec.message());
    }
  }
  socket.non_blocking(true, ec);
  return remote;
}

}  // namespace mbemu::protocols
