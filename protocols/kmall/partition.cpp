#include "protocols/kmall/partition.hpp"

#include <algorithm>
#include <cstring>

#include "protocols/byte_io.hpp"
#include "protocols/kmall/format.hpp"

namespace mbemu::protocols::kmall {
namespace {

constexpr std::size_t kPartOverhead = kMBodyOffset + kTrailerBytes;  // 28 bytes per part

// A frame whose size field equals its span and whose trailer repeats it.
bool framed(std::span<const std::uint8_t> d, Header& h) noexcept {
  if (!read_header(d, 0, h) || h.num_bytes != d.size() || d.size() < kMinDatagramBytes) return false;
  ByteReader r(d);
  return r.peek_at<std::uint32_t>(d.size() - kTrailerBytes) == h.num_bytes &&
         plausible_type(d.subspan(4, 4));
}

// Body offset (from byte 24) where the #MRZ soundings start, their size and count; false when the
// datagram's own fields are inconsistent.
bool mrz_sounding_layout(std::span<const std::uint8_t> d, std::size_t& first_body,
                         std::size_t& per_sounding, std::size_t& count) noexcept {
  ByteReader r(d);
  const std::size_t info_at = kMBodyOffset + r.peek_at<std::uint16_t>(kMBodyOffset);
  const std::size_t n_tx = r.peek_at<std::uint16_t>(info_at + 92);
  const std::size_t tx_bytes = r.peek_at<std::uint16_t>(info_at + 94);
  const std::size_t rx_at = info_at + r.peek_at<std::uint16_t>(info_at) + n_tx * tx_bytes;
  const std::size_t rx_bytes = r.peek_at<std::uint16_t>(rx_at);
  const std::size_t n_main = r.peek_at<std::uint16_t>(rx_at + 2);
  per_sounding = r.peek_at<std::uint16_t>(rx_at + 6);
  const std::size_t n_extra = r.peek_at<std::uint16_t>(rx_at + 26);
  const std::size_t n_class = r.peek_at<std::uint16_t>(rx_at + 28);
  const std::size_t class_bytes = r.peek_at<std::uint16_t>(rx_at + 30);
  if (!r.ok() || per_sounding == 0) return false;
  const std::size_t soundings_at = rx_at + rx_bytes + n_class * class_bytes;
  count = n_main + n_extra;
  if (soundings_at + count * per_sounding + kTrailerBytes > d.size()) return false;
  first_body = soundings_at - kMBodyOffset;
  return true;
}

}  // namespace

PartPlan plan_parts(std::span<const std::uint8_t> d, std::size_t max_part_bytes) noexcept {
  PartPlan plan;
  Header h;
  if (!framed(d, h) || max_part_bytes < 1024) {
    plan.parts = 0;
    return plan;
  }
  if (d.size() <= max_part_bytes) return plan;  // one part: the datagram itself
  if (!h.is_m_datagram() || d.size() < kPartOverhead) {
    plan.parts = 0;  // only M datagrams may be partitioned
    return plan;
  }
  plan.body_bytes = d.size() - kPartOverhead;
  const std::size_t cap = max_part_bytes - kPartOverhead;
  plan.first_slice_bytes = cap;
  plan.slice_bytes = cap;
  std::size_t first_body = 0, per = 0, count = 0;
  if (h.type_name() == "#MRZ" && mrz_sounding_layout(d, first_body, per, count) &&
      first_body < cap) {
    // Part 1: everything before the soundings and as many whole soundings as fit.
    const std::size_t whole = std::min(count, (cap - first_body) / per);
    if (whole > 0) plan.first_slice_bytes = first_body + whole * per;
  }
  const std::size_t rest = plan.body_bytes - plan.first_slice_bytes;
  const std::size_t parts = 1 + (rest + cap - 1) / cap;
  plan.parts = parts > kMaxPartitions ? 0 : static_cast<std::uint16_t>(parts);
  return plan;
}

void build_part(std::span<const std::uint8_t> d, const PartPlan& plan, std::uint16_t k,
                std::vector<std::uint8_t>& out) {
  out.clear();
  if (plan.parts <= 1) {
    out.insert(out.end(), d.begin(), d.end());
    return;
  }
  const std::size_t from = k == 1 ? 0 : plan.first_slice_bytes + (k - 2U) * plan.slice_bytes;
  const std::size_t len = std::min(k == 1 ? plan.first_slice_bytes : plan.slice_bytes,
                                   plan.body_bytes - std::min(from, plan.body_bytes));
  const auto size = static_cast<std::uint32_t>(kPartOverhead + len);
  // One resize and plain copies (GCC 12 warns falsely on vector::insert of a fresh vector).
  out.resize(size);
  std::memcpy(out.data(), d.data(), kHeaderBytes);
  std::memcpy(out.data() + kMBodyOffset, d.data() + kMBodyOffset + from, len);
  ByteWriter w(out);
  w.put_at<std::uint32_t>(0, size);
  w.put_at<std::uint16_t>(kPartitionOffset, plan.parts);
  w.put_at<std::uint16_t>(kPartitionOffset + 2, k);
  w.put_at<std::uint32_t>(size - kTrailerBytes, size);
}

Reassembler::Result Reassembler::add(std::span<const std::uint8_t> part) {
  out_ = {};
  Header h;
  if (!framed(part, h)) {
    drop_pending();
    ++rejected_;
    return Result::rejected;
  }
  if (!h.is_m_datagram() || part.size() < kMBodyOffset + kTrailerBytes) {
    out_ = part;
    return Result::whole;
  }
  ByteReader r(part);
  const std::uint16_t n_parts = r.peek_at<std::uint16_t>(kPartitionOffset);
  const std::uint16_t k = r.peek_at<std::uint16_t>(kPartitionOffset + 2);
  std::uint32_t type = 0;
  std::memcpy(&type, h.type.data(), sizeof type);
  if (n_parts == 1 && k == 1) {
    if (drop_pending()) ++rejected_;  // the pending datagram lost its later parts
    out_ = part;
    return Result::whole;
  }
  const bool impossible = n_parts == 0 || k == 0 || k > n_parts || n_parts > kMaxPartitions;
  if (impossible) {
    drop_pending();
    ++rejected_;
    return Result::rejected;
  }
  if (k == 1) {
    if (drop_pending()) ++rejected_;
    buffer_.assign(part.begin(), part.end() - static_cast<std::ptrdiff_t>(kTrailerBytes));
    total_parts_ = n_parts;
    expected_next_ = 2;
    type_ = type;
    t_utc_ns_ = h.t_utc_ns;
    return Result::part_stored;
  }
  if (expected_next_ == 0 || k != expected_next_ || n_parts != total_parts_ || type != type_ ||
      h.t_utc_ns != t_utc_ns_ ||
      buffer_.size() + part.size() > kMaxDatagramBytes) {
    drop_pending();
    ++rejected_;
    return Result::rejected;
  }
  buffer_.insert(buffer_.end(), part.begin() + static_cast<std::ptrdiff_t>(kMBodyOffset),
                 part.end() - static_cast<std::ptrdiff_t>(kTrailerBytes));
  if (k < total_parts_) {
    ++expected_next_;
    return Result::part_stored;
  }
  // Complete: trailer, total length, partition 1 of 1.
  ByteWriter w(buffer_);
  const auto size = static_cast<std::uint32_t>(buffer_.size() + kTrailerBytes);
  w.put<std::uint32_t>(size);
  w.put_at<std::uint32_t>(0, size);
  w.put_at<std::uint16_t>(kPartitionOffset, 1);
  w.put_at<std::uint16_t>(kPartitionOffset + 2, 1);
  expected_next_ = 0;
  total_parts_ = 0;
  out_ = buffer_;
  return Result::complete;
}

bool Reassembler::drop_pending() noexcept {
  const bool was = expected_next_ != 0;
  expected_next_ = 0;
  total_parts_ = 0;
  return was;
}

}  // namespace mbemu::protocols::kmall
