#include "protocols/kmall/format.hpp"

namespace mbemu::protocols::kmall {

bool plausible_type(std::span<const std::uint8_t> four) noexcept {
  if (four.size() < 4 || four[0] != '#') return false;
  for (std::size_t i = 1; i < 4; ++i)
    if (four[i] < 'A' || four[i] > 'Z') return false;
  return true;
}

bool read_header(std::span<const std::uint8_t> bytes, std::size_t at, Header& out) noexcept {
  if (at > bytes.size() || bytes.size() - at < kHeaderBytes) return false;
  ByteReader r(bytes, at);
  out.num_bytes = r.get<std::uint32_t>();
  for (char& c : out.type) c = static_cast<char>(r.get<std::uint8_t>());
  out.version = r.get<std::uint8_t>();
  out.system_id = r.get<std::uint8_t>();
  out.echo_sounder_id = r.get<std::uint16_t>();
  const auto sec = r.get<std::uint32_t>();
  const auto nanosec = r.get<std::uint32_t>();
  out.t_utc_ns = join_time(sec, nanosec);
  return r.ok();
}

void split_time(model::UtcNs t_utc_ns, std::uint32_t& sec, std::uint32_t& nanosec) noexcept {
  if (t_utc_ns < 0) t_utc_ns = 0;
  sec = static_cast<std::uint32_t>(t_utc_ns / model::kNsPerSecond);
  nanosec = static_cast<std::uint32_t>(t_utc_ns % model::kNsPerSecond);
}

model::UtcNs join_time(std::uint32_t sec, std::uint32_t nanosec) noexcept {
  return static_cast<model::UtcNs>(sec) * model::kNsPerSecond + static_cast<model::UtcNs>(nanosec);
}

std::size_t begin_datagram(ByteWriter& w, std::string_view type, std::uint8_t version,
                           std::uint8_t system_id, std::uint16_t echo_sounder_id,
                           model::UtcNs t_utc_ns) {
  const std::size_t start = w.size();
  std::uint32_t sec = 0;
  std::uint32_t nanosec = 0;
  split_time(t_utc_ns, sec, nanosec);
  w.put<std::uint32_t>(0);
  w.fixed_text(type, 4);
  w.put<std::uint8_t>(version);
  w.put<std::uint8_t>(system_id);
  w.put<std::uint16_t>(echo_sounder_id);
  w.put<std::uint32_t>(sec);
  w.put<std::uint32_t>(nanosec);
  return start;
}

std::size_t end_datagram(ByteWriter& w, std::size_t start) {
  w.pad_to(start, 4);
  const auto size = static_cast<std::uint32_t>(w.size() - start + kTrailerBytes);
  w.put<std::uint32_t>(size);
  w.put_at<std::uint32_t>(start, size);
  return size;
}

}  // namespace mbemu::protocols::kmall
