#include "protocols/codec.hpp"

#include <algorithm>
#include <array>

namespace mbemu::protocols {

std::string_view format_name(Format f) noexcept {
  switch (f) {
    case Format::kmall: return "kmall";
    case Format::all: return "all";
    case Format::s7k: return "s7k";
  }
  return "unknown";
}

std::string_view status_name(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::ok: return "ok";
    case DecodeStatus::truncated: return "truncated";
    case DecodeStatus::bad_length: return "bad_length";
    case DecodeStatus::bad_trailer: return "bad_trailer";
    case DecodeStatus::bad_checksum: return "bad_checksum";
    case DecodeStatus::bad_sync: return "bad_sync";
    case DecodeStatus::bad_partition: return "bad_partition";
    case DecodeStatus::bad_field: return "bad_field";
    case DecodeStatus::unsupported: return "unsupported";
  }
  return "unknown";
}

std::string water_column_summary(const model::WaterColumn& wc) {
  std::size_t max_samples = 0;
  for (const model::WaterColumnBeam& b : wc.beams) max_samples = std::max<std::size_t>(max_samples, b.num_samples);
  return "water column, ping " + std::to_string(wc.ping_counter) + ", fan " +
         std::to_string(wc.rx_fan_index) + ", " + std::to_string(wc.beams.size()) + " beams, " +
         std::to_string(wc.total_samples()) + " samples (up to " + std::to_string(max_samples) +
         " per beam)";
}

namespace {

std::array<const Codec*, 3> all_codecs() { return {&kmall_codec(), &all_codec(), &s7k_codec()}; }

}  // namespace

const Codec* codec_for_name(std::string_view name) {
  for (const Codec* c : all_codecs())
    if (format_name(c->format) == name) return c;
  return nullptr;
}

const Codec* codec_for_path(std::string_view path) {
  // The recording's extension, or its water-column companion's (".kmwcd", ".wcd").
  for (const Codec* c : all_codecs()) {
    if (path.size() > c->extension.size() && path.ends_with(c->extension)) return c;
    const std::string_view wc = c->water_column_extension;
    if (!wc.empty() && path.size() > wc.size() && path.ends_with(wc)) return c;
  }
  return nullptr;
}

const Codec* detect_codec(std::span<const std::uint8_t> bytes) {
  const auto head = bytes.first(std::min<std::size_t>(bytes.size(), 1U << 16U));
  for (const Codec* c : all_codecs())
    if (c->sniff(head)) return c;
  const Codec* best = nullptr;
  std::size_t best_ok = 0;
  for (const Codec* c : all_codecs()) {
    std::size_t ok = 0;
    c->decode(bytes, [&](const Decoded& d) { ok += d.info.status == DecodeStatus::ok ? 1 : 0; });
    if (ok > best_ok) {
      best_ok = ok;
      best = c;
    }
  }
  return best;
}

}  // namespace mbemu::protocols
