// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler (inlined
// thread_info access); silenced for this file only (not popped: GCC checks at the inlined site).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include "protocols/all/udp_sender.hpp"

namespace mbemu::protocols::all {

namespace {
UdpDestination any_ip(UdpDestination d) {
  d.ipv4_only = false;
  return d;
}
}  // namespace

UdpSender::UdpSender(boost::asio::io_context& io, const UdpDestination& destination,
                     const model::Installation& installation)
    : socket_(io), encoder_(Framing::udp, installation) {
  destination_ = open_udp_destination(socket_, any_ip(destination), "all UDP output");
  emit_ = [this](std::span<const std::uint8_t> d) { (void)send_datagram(d); };
}

UdpSender::UdpSender(boost::asio::io_context& io, const std::string& host, std::uint16_t port,
                     const model::Installation& installation)
    : UdpSender(io, UdpDestination{host, port, 1, "", true, false}, installation) {}

bool UdpSender::send_datagram(std::span<const std::uint8_t> d) noexcept {
  boost::system::error_code ec;
  const std::size_t n = socket_.send_to(boost::asio::buffer(d.data(), d.size()), destination_, 0, ec);
  if (ec || n != d.size()) {
    ++stats_.datagrams_dropped;
    return false;
  }
  ++stats_.datagrams_sent;
  stats_.bytes_sent += n;
  return true;
}

void UdpSender::send(const Record& record) { encoder_.encode(record, emit_); }

void UdpSender::finish() { encoder_.finish(emit_); }

}  // namespace mbemu::protocols::all
