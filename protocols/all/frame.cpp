#include "protocols/all/frame.hpp"

#include <cstdio>
#include <cstring>

namespace mbemu::protocols::all {

DateTimeMs to_date_time_ms(model::UtcNs t_utc_ns) noexcept {
  // Round to the millisecond first so that 23:59:59.9996 becomes the next day at 00:00:00.000.
  constexpr model::UtcNs kNsPerMs = 1'000'000;
  model::UtcNs ms = t_utc_ns / kNsPerMs;
  const model::UtcNs rem = t_utc_ns - ms * kNsPerMs;
  if (rem >= kNsPerMs / 2) ++ms;
  if (rem < -kNsPerMs / 2) --ms;
  const model::UtcNs t = ms * kNsPerMs;
  const model::CivilTime c = model::to_civil(t);
  DateTimeMs out;
  if (c.year < 0 || c.year > 9999) return out;
  out.date = static_cast<std::uint32_t>(c.year * 10000 + c.month * 100 + c.day);
  out.time_ms = static_cast<std::uint32_t>(model::ns_since_midnight(t) / kNsPerMs);
  return out;
}

bool from_date_time_ms(std::uint32_t date, std::uint32_t time_ms, model::UtcNs& t_utc_ns) noexcept {
  const int year = static_cast<int>(date / 10000);
  const int month = static_cast<int>(date / 100 % 100);
  const int day = static_cast<int>(date % 100);
  if (year < 1970 || year > 2200 || month < 1 || month > 12 || day < 1 || day > 31) return false;
  if (time_ms >= 86'400'000u) return false;
  // Reject days past the end of the month (e.g. 20140231) by a round trip through civil time.
  const model::UtcNs midnight = model::from_civil(year, month, day, 0, 0, 0);
  const model::CivilTime back = model::to_civil(midnight);
  if (back.month != month || back.day != day) return false;
  t_utc_ns = midnight + static_cast<model::UtcNs>(time_ms) * 1'000'000;
  return true;
}

std::uint16_t checksum16(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t sum = 0;
  for (const std::uint8_t b : bytes) sum += b;
  return static_cast<std::uint16_t>(sum & 0xFFFFu);
}

void DatagramBuilder::begin(std::uint8_t type, std::uint16_t model, model::UtcNs t_utc_ns,
                            std::uint16_t counter, std::uint16_t serial) {
  start_ = out_.size();
  if (framing_ == Framing::file) w_.put<std::uint32_t>(0);  // length, set by end()
  stx_ = out_.size();
  const DateTimeMs dt = to_date_time_ms(t_utc_ns);
  w_.put<std::uint8_t>(kStx);
  w_.put<std::uint8_t>(type);
  w_.put<std::uint16_t>(model);
  w_.put<std::uint32_t>(dt.date);
  w_.put<std::uint32_t>(dt.time_ms);
  w_.put<std::uint16_t>(counter);
  w_.put<std::uint16_t>(serial);
}

std::span<const std::uint8_t> DatagramBuilder::end() {
  // STX .. body + ETX + checksum must be even: a spare zero byte goes before ETX when odd.
  if ((out_.size() - stx_ + 3) % 2 != 0) w_.put<std::uint8_t>(0);
  const std::uint16_t sum = checksum16(
      std::span<const std::uint8_t>(out_.data() + stx_ + 1, out_.size() - stx_ - 1));
  w_.put<std::uint8_t>(kEtx);
  w_.put<std::uint16_t>(sum);
  if (framing_ == Framing::file) {
    w_.put_at<std::uint32_t>(start_, static_cast<std::uint32_t>(out_.size() - stx_));
  }
  return {out_.data() + start_, out_.size() - start_};
}

DecodeStatus check_datagram(std::span<const std::uint8_t> d) noexcept {
  if (d.size() < kMinDatagramBytes) return DecodeStatus::bad_length;
  if (d[0] != kStx) return DecodeStatus::bad_sync;
  const std::size_t etx = d.size() - 3;
  std::uint16_t stated = 0;
  std::memcpy(&stated, d.data() + d.size() - 2, sizeof stated);
  if (checksum16(d.subspan(1, etx - 1)) != stated) return DecodeStatus::bad_checksum;
  if (d[etx] != kEtx) return DecodeStatus::bad_sync;
  return DecodeStatus::ok;
}

bool read_header(std::span<const std::uint8_t> d, Header& h) noexcept {
  ByteReader r(d);
  (void)r.get<std::uint8_t>();  // STX
  h.type = r.get<std::uint8_t>();
  h.model = r.get<std::uint16_t>();
  h.date = r.get<std::uint32_t>();
  h.time_ms = r.get<std::uint32_t>();
  h.counter = r.get<std::uint16_t>();
  h.serial = r.get<std::uint16_t>();
  if (!r.ok()) return false;
  h.t_utc_ns = 0;
  if (!from_date_time_ms(h.date, h.time_ms, h.t_utc_ns)) h.t_utc_ns = 0;
  return true;
}

bool valid_file_datagram_at(std::span<const std::uint8_t> bytes, std::size_t at) noexcept {
  if (at > bytes.size() || bytes.size() - at < 4 + kMinDatagramBytes) return false;
  std::uint32_t len = 0;
  std::memcpy(&len, bytes.data() + at, sizeof len);
  if (len < kMinDatagramBytes || len > kMaxDatagramBytes || bytes.size() - at - 4 < len) {
    return false;
  }
  const auto d = bytes.subspan(at + 4, len);
  // Cheap tests before the checksum: STX, ETX.
  if (d[0] != kStx || d[len - 3] != kEtx) return false;
  return check_datagram(d) == DecodeStatus::ok;
}

bool plausible_file_datagram_at(std::span<const std::uint8_t> bytes, std::size_t at) noexcept {
  if (at > bytes.size() || bytes.size() - at < 4 + kMinDatagramBytes) return false;
  std::uint32_t len = 0;
  std::memcpy(&len, bytes.data() + at, sizeof len);
  if (len < kMinDatagramBytes || len > kMaxDatagramBytes || bytes.size() - at - 4 < len) {
    return false;
  }
  const std::uint8_t type = bytes[at + 5];
  const bool alnum = (type >= '0' && type <= '9') || (type >= 'A' && type <= 'Z') ||
                     (type >= 'a' && type <= 'z');
  return bytes[at + 4] == kStx && alnum;
}

std::string type_name(std::uint8_t type) {
  if (type >= 0x21 && type < 0x7F) return std::string(1, static_cast<char>(type));
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", static_cast<unsigned>(type));
  return buf;
}

}  // namespace mbemu::protocols::all
