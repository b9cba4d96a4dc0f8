#include "src/daemon/udp_text_port.hpp"

#include <utility>

#include "src/daemon/log.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {

UdpTextPort::UdpTextPort(boost::asio::io_context& io, const Endpoint& listen,
                         const std::string& config_file, const std::string& address_key,
                         const std::string& port_key, std::string prefix, Handler handler,
                         std::uint16_t reply_port)
    : socket_(io), prefix_(std::move(prefix)), handler_(std::move(handler)),
      reply_port_(reply_port) {
  boost::system::error_code ec;
  const auto addr = boost::asio::ip::make_address(listen.address, ec);
  if (ec)
    throw model::ConfigError(config_file, 0, address_key,
                             "'" + listen.address + "' is not an IP address");
  const boost::asio::ip::udp::endpoint ep(addr, listen.port);
  socket_.open(ep.protocol(), ec);
  if (!ec) socket_.bind(ep, ec);
  if (ec)
    throw model::ConfigError(config_file, 0, port_key,
                             "cannot bind " + listen.address + ":" + std::to_string(listen.port) +
                                 ": " + ec.message());
  port_ = socket_.local_endpoint().port();
  reply_.reserve(1024);
  receive();
}

void UdpTextPort::stop() noexcept {
  boost::system::error_code ignored;
  socket_.close(ignored);
}

void UdpTextPort::receive() {
  socket_.async_receive_from(
      boost::asio::buffer(buf_), sender_,
      [this](const boost::system::error_code& ec, std::size_t n) {
        if (ec == boost::asio::error::operation_aborted || !socket_.is_open()) return;
        if (!ec) {
          const std::string source = prefix_ + ":" + sender_.address().to_string() + ":" +
                                     std::to_string(sender_.port());
          reply_.clear();
          handler_(std::string_view(buf_.data(), n), source, reply_);
          if (!reply_.empty()) {
            boost::asio::ip::udp::endpoint to = sender_;
            if (reply_port_ != 0) to.port(reply_port_);
            boost::system::error_code send_ec;
            socket_.send_to(boost::asio::buffer(reply_), to, 0, send_ec);
            if (send_ec) MBEMU_LOG(LogLevel::debug, prefix_ << ": reply not sent: " << send_ec.message());
          }
        }
        receive();
      });
}

}  // namespace mbemu::daemon
