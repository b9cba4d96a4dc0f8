// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler (inlined
// into this file); the warning stays on everywhere else.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include "protocols/kmall/udp_sender.hpp"

#include <boost/asio/socket_base.hpp>

#include "protocols/kmall/partition.hpp"
#include "protocols/udp_destination.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::protocols::kmall {
namespace {

constexpr const char* kWhere = "kmall udp output";

}  // namespace

UdpSender::UdpSender(boost::asio::io_context& io, const UdpSenderConfig& config)
    : socket_(io), max_bytes_(config.max_datagram_bytes) {
  if (max_bytes_ < 1024 || max_bytes_ > 65507)
    throw model::ConfigError(kWhere, 0, "max_datagram_bytes", "must be within 1024..65507");
  remote_ = open_udp_destination(socket_, config, kWhere);
  boost::system::error_code ec;
  socket_.set_option(boost::asio::socket_base::send_buffer_size(config.send_buffer_bytes), ec);
  part_.reserve(max_bytes_);
}

bool UdpSender::send_payload(std::span<const std::uint8_t> payload) noexcept {
  boost::system::error_code ec;
  const std::size_t n =
      socket_.send_to(boost::asio::buffer(payload.data(), payload.size()), remote_, 0, ec);
  last_would_block_ = ec == boost::asio::error::would_block || ec == boost::asio::error::try_again ||
                      ec == boost::asio::error::no_buffer_space;
  if (ec || n != payload.size()) return false;
  ++stats_.packets_sent;
  stats_.bytes_sent += n;
  return true;
}

bool UdpSender::send(std::span<const std::uint8_t> datagram) noexcept {
  const PartPlan plan = plan_parts(datagram, max_bytes_);
  if (plan.parts == 0) {
    ++stats_.dropped_oversize;
    return false;
  }
  bool ok = true;
  if (plan.parts == 1) {
    ok = send_payload(datagram);
  } else {
    for (std::uint16_t k = 1; k <= plan.parts && ok; ++k) {
      build_part(datagram, plan, k, part_);  // within the reserved capacity: no allocation
      ok = send_payload(part_);
    }
    if (ok) ++stats_.partitioned;
  }
  if (ok) {
    ++stats_.datagrams_sent;
  } else if (last_would_block_) {
    ++stats_.dropped_would_block;
  } else {
    ++stats_.dropped_error;
  }
  return ok;
}

}  // namespace mbemu::protocols::kmall
