#pragma once
// A UDP port for text commands and profiles: each datagram's text goes to a handler with the
// sender's name ("<prefix>:127.0.0.1:5000"); what the handler puts in `reply` is sent back to the
// sender (to reply_port instead of the sender's port when nonzero). Used by the profile port
// (SvpUdpListener) and the K-Controller port. Thread safety: io thread only.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "src/daemon/asio.hpp"
#include "src/daemon/config.hpp"

namespace mbemu::daemon {

class UdpTextPort {
 public:
  using Handler =
      std::function<void(std::string_view text, const std::string& source, std::string& reply)>;
  /// Binds `listen`; throws model::ConfigError naming `address_key` for a bad address and
  /// `port_key` when the bind fails.
  UdpTextPort(boost::asio::io_context& io, const Endpoint& listen, const std::string& config_file,
              const std::string& address_key, const std::string& port_key, std::string prefix,
              Handler handler, std::uint16_t reply_port = 0);
  void stop() noexcept;
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }

 private:
  void receive();
  boost::asio::ip::udp::socket socket_;
  boost::asio::ip::udp::endpoint sender_;
  std::array<char, 65536> buf_{};
  std::string reply_;
  std::string prefix_;
  Handler handler_;
  std::uint16_t reply_port_ = 0;
  std::uint16_t port_ = 0;
};

}  // namespace mbemu::daemon
