#include "tools/water_column_dump.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

namespace mbemu::tools {
namespace {

constexpr char kMagic[8] = {'M', 'B', 'W', 'C', 'D', 'U', 'M', 'P'};
constexpr std::uint32_t kVersion = 1;

template <typename T>
void put(std::vector<std::uint8_t>& out, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the host is little-endian (x86-64, aarch64)
  for (const std::uint8_t byte : b) out.push_back(byte);
}

/// A bounds-checked cursor over the file's bytes.
struct Cursor {
  const std::vector<std::uint8_t>& bytes;
  std::size_t at = 0;
  bool ok = true;
  template <typename T>
  T get() {
    T v{};
    if (at + sizeof(T) > bytes.size()) {
      ok = false;
      return v;
    }
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
};

}  // namespace

std::vector<std::uint8_t> water_column_dump_header() {
  std::vector<std::uint8_t> out;
  out.reserve(sizeof kMagic + 4);
  for (const char c : kMagic) out.push_back(static_cast<std::uint8_t>(c));
  put(out, kVersion);
  return out;
}

void append_water_column_dump(const model::WaterColumn& w, std::vector<std::uint8_t>& out) {
  const std::size_t length_at = out.size();
  put<std::uint32_t>(out, 0);
  put(out, w.ping_counter);
  put<std::int64_t>(out, w.t_utc_ns);
  put(out, w.rx_fan_index);
  put(out, w.rx_fans_per_ping);
  put(out, static_cast<std::uint8_t>(w.phase));
  put(out, w.tvg_function_x);
  put(out, w.sample_rate_hz);
  put(out, w.sound_speed_at_tx_m_s);
  put(out, w.tvg_offset_db);
  put(out, w.absorption_db_per_km);
  put(out, static_cast<std::uint32_t>(w.beams.size()));
  for (const model::WaterColumnBeam& b : w.beams) {
    put(out, b.beam_angle_re_vertical_deg);
    put(out, b.start_range_samples);
    put(out, b.detected_range_samples);
    put(out, b.num_samples);
  }
  const auto put_samples = [&out](const std::vector<std::int16_t>& v) {
    const std::size_t at = out.size();
    out.resize(at + 2 * v.size());
    if (!v.empty()) std::memcpy(out.data() + at, v.data(), 2 * v.size());
  };
  put_samples(w.amplitude_cdb);
  if (w.phase != model::WaterColumnPhase::off) put_samples(w.phase_cdeg);
  const auto length = static_cast<std::uint32_t>(out.size() - length_at - 4);
  std::memcpy(out.data() + length_at, &length, 4);
}

bool read_water_column_dump(const std::filesystem::path& path,
                            std::vector<model::WaterColumn>& fans, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open " + path.string();
    return false;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (bytes.size() < 12 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    error = path.string() + ": not a water-column dump (no MBWCDUMP header)";
    return false;
  }
  Cursor c{bytes, 8};
  if (c.get<std::uint32_t>() != kVersion) {
    error = path.string() + ": unknown dump version";
    return false;
  }
  while (c.at < bytes.size()) {
    const std::size_t start = c.at;
    const auto length = c.get<std::uint32_t>();
    const std::size_t end = c.at + length;
    model::WaterColumn w;
    w.ping_counter = c.get<std::uint32_t>();
    w.t_utc_ns = c.get<std::int64_t>();
    w.rx_fan_index = c.get<std::uint8_t>();
    w.rx_fans_per_ping = c.get<std::uint8_t>();
    const auto phase = c.get<std::uint8_t>();
    w.phase = phase <= 2 ? static_cast<model::WaterColumnPhase>(phase) : model::WaterColumnPhase::off;
    w.tvg_function_x = c.get<std::uint8_t>();
    w.sample_rate_hz = c.get<float>();
    w.sound_speed_at_tx_m_s = c.get<float>();
    w.tvg_offset_db = c.get<float>();
    w.absorption_db_per_km = c.get<float>();
    const auto beams = c.get<std::uint32_t>();
    std::size_t samples = 0;
    for (std::uint32_t i = 0; c.ok && i < beams && c.at < end; ++i) {
      model::WaterColumnBeam b;
      b.beam_angle_re_vertical_deg = c.get<float>();
      b.start_range_samples = c.get<std::uint32_t>();
      b.detected_range_samples = c.get<std::uint32_t>();
      b.num_samples = c.get<std::uint32_t>();
      b.first_sample = static_cast<std::uint32_t>(samples);
      samples += b.num_samples;
      w.beams.push_back(b);
    }
    const std::size_t value_bytes = samples * 2 * (w.phase != model::WaterColumnPhase::off ? 2 : 1);
    if (!c.ok || w.beams.size() != beams || end > bytes.size() || c.at + value_bytes != end) {
      error = path.string() + ": fan at byte " + std::to_string(start) + " is cut short or malformed";
      return false;
    }
    w.amplitude_cdb.resize(samples);
    std::memcpy(w.amplitude_cdb.data(), bytes.data() + c.at, samples * 2);
    c.at += samples * 2;
    if (w.phase != model::WaterColumnPhase::off) {
      w.phase_cdeg.resize(samples);
      std::memcpy(w.phase_cdeg.data(), bytes.data() + c.at, samples * 2);
      c.at += samples * 2;
    }
    fans.push_back(std::move(w));
  }
  return true;
}

}  // namespace mbemu::tools
