#include "src/sim/preset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "src/model/config_error.hpp"
#include "src/sim/yaml_reader.hpp"

#ifndef MBEMU_SOURCE_CONFIG_DIR
#define MBEMU_SOURCE_CONFIG_DIR ""
#endif

namespace mbemu::sim {

const char* to_string(BeamSpacing s) noexcept {
  return s == BeamSpacing::equiangular ? "equiangular" : "equidistant";
}

const char* to_string(DetectionMode m) noexcept {
  switch (m) {
    case DetectionMode::automatic: return "auto";
    case DetectionMode::first_arrival: return "first_arrival";
    case DetectionMode::energy_weighted: return "energy_weighted";
    case DetectionMode::centre_ray: return "centre_ray";
  }
  return "auto";
}

const char* to_string(Vendor v) noexcept {
  return v == Vendor::teledyne ? "teledyne" : "kongsberg";
}

std::string source_config_dir() { return MBEMU_SOURCE_CONFIG_DIR; }

std::string installed_config_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path() / ".." / MBEMU_INSTALL_DATADIR / "mbemu" / "config";
  if (!fs::is_directory(dir / "sonars", ec)) return {};
  return fs::weakly_canonical(dir, ec).string();
}

namespace {

DetectionMode parse_detection(const detail::YamlMap& m, const std::string& key,
                              DetectionMode fallback) {
  const std::string s = m.text(key, to_string(fallback));
  if (s == "auto") return DetectionMode::automatic;
  if (s == "first_arrival") return DetectionMode::first_arrival;
  if (s == "energy_weighted") return DetectionMode::energy_weighted;
  if (s == "centre_ray") return DetectionMode::centre_ray;
  m.fail(key, "expected auto, first_arrival, energy_weighted or centre_ray, got '" + s + "'");
}

// Range checks; `fail(key, message)` throws.
template <typename Fail>
void validate(const SonarPreset& p, const Fail& fail) {
  const auto check = [&](bool ok, const char* key, const char* what) {
    if (!ok) fail(key, what);
  };
  check(p.beams_per_swath >= 1 && p.beams_per_swath <= 1024, "beams_per_swath",
        "must be in 1 .. 1024");
  check(p.swaths_per_ping == 1 || p.swaths_per_ping == 2, "swaths_per_ping", "must be 1 or 2");
  check(p.swath_deg > 0.0 && p.swath_deg < 180.0, "swath_deg", "must be in (0, 180)");
  check(p.beam_width_along_deg > 0.0 && p.beam_width_along_deg <= 30.0,
        "beam_width_along_deg", "must be in (0, 30]");
  check(p.beam_width_across_deg > 0.0 && p.beam_width_across_deg <= 30.0,
        "beam_width_across_deg", "must be in (0, 30]");
  check(p.min_frequency_hz > 0.0 && p.min_frequency_hz <= p.max_frequency_hz,
        "min_frequency_hz", "must be positive and not above max_frequency_hz");
  check(p.frequency_hz >= p.min_frequency_hz && p.frequency_hz <= p.max_frequency_hz,
        "frequency_hz", "must lie within min_frequency_hz .. max_frequency_hz");
  check(p.bandwidth_hz > 0.0, "bandwidth_hz", "must be positive");
  check(p.pulse_length_s > 0.0 && p.pulse_length_s < 1.0, "pulse_length_s",
        "must be in (0, 1)");
  check(p.max_ping_rate_hz > 0.0 && p.max_ping_rate_hz <= 200.0, "max_ping_rate_hz",
        "must be in (0, 200]");
  check(p.ping_overhead_s >= 0.0 && p.ping_overhead_s < 10.0, "ping_overhead_s",
        "must be in [0, 10)");
  check(p.max_range_m > 0.0, "max_range_m", "must be positive");
  check(p.min_depth_m >= 0.0 && p.min_depth_m < p.max_depth_m, "min_depth_m",
        "must be non-negative and below max_depth_m");
  check(p.rays_per_beam >= 1 && p.rays_per_beam <= 1024, "rays_per_beam",
        "must be in 1 .. 1024");
  check(p.phase_detection_from_deg >= 0.0 && p.phase_detection_from_deg <= 90.0,
        "phase_detection_from_deg", "must be in [0, 90]");
  check(p.sample_rate_hz > 0.0, "sample_rate_hz", "must be positive");
  check(p.si_sample_rate_hz > 0.0, "si_sample_rate_hz", "must be positive");
  check(p.max_si_samples_per_beam >= 0 && p.max_si_samples_per_beam <= 4096,
        "max_si_samples_per_beam", "must be in 0 .. 4096");
  check(p.specular_width_deg > 0.0 && p.specular_width_deg < 60.0, "specular_width_deg",
        "must be in (0, 60)");
  check(p.tx_sectors.size() <= 64, "tx_sectors", "at most 64 sectors");
  for (std::size_t i = 0; i < p.tx_sectors.size(); ++i) {
    const TxSectorPreset& t = p.tx_sectors[i];
    check(t.across_from_deg < t.across_to_deg, "tx_sectors",
          "each sector's across_from_deg must be below its across_to_deg");
    check(i == 0 || t.across_from_deg == p.tx_sectors[i - 1].across_to_deg, "tx_sectors",
          "sectors must be contiguous, port to starboard (across_from_deg = the previous "
          "sector's across_to_deg)");
    check(t.centre_frequency_hz == 0.0 || (t.centre_frequency_hz >= p.min_frequency_hz &&
                                            t.centre_frequency_hz <= p.max_frequency_hz),
          "tx_sectors", "a sector's centre_frequency_hz must lie within min_frequency_hz .. "
          "max_frequency_hz");
    check(t.bandwidth_hz >= 0.0 && t.signal_length_s >= 0.0 && t.signal_length_s < 1.0,
          "tx_sectors", "bandwidth_hz and signal_length_s must be >= 0 (signal_length_s < 1)");
    check(std::abs(t.tilt_deg) <= 30.0, "tx_sectors", "tilt_deg must be in [-30, 30]");
    check(t.transmit_delay_s >= 0.0 && t.transmit_delay_s < 1.0, "tx_sectors",
          "transmit_delay_s must be in [0, 1)");
  }
  if (!p.tx_sectors.empty()) {
    check(p.tx_sectors.front().across_from_deg <= -p.half_swath_deg() &&
              p.tx_sectors.back().across_to_deg >= p.half_swath_deg(),
          "tx_sectors", "the sectors must cover the swath (-swath_deg/2 .. swath_deg/2)");
    check(p.tx_sectors.front().transmit_delay_s == 0.0 ||
              std::any_of(p.tx_sectors.begin(), p.tx_sectors.end(),
                          [](const TxSectorPreset& t) { return t.transmit_delay_s == 0.0; }),
          "tx_sectors", "one sector must transmit first (transmit_delay_s 0)");
  }
}

TxSectorPreset parse_tx_sector(const detail::YamlMap& m) {
  TxSectorPreset t;
  t.across_from_deg = m.number("across_from_deg", t.across_from_deg);
  t.across_to_deg = m.number("across_to_deg", t.across_to_deg);
  t.centre_frequency_hz = m.number("centre_frequency_hz", t.centre_frequency_hz);
  t.bandwidth_hz = m.number("bandwidth_hz", t.bandwidth_hz);
  t.signal_length_s = m.number("signal_length_s", t.signal_length_s);
  t.tilt_deg = m.number("tilt_deg", t.tilt_deg);
  t.transmit_delay_s = m.number("transmit_delay_s", t.transmit_delay_s);
  m.only({"across_from_deg", "across_to_deg", "centre_frequency_hz", "bandwidth_hz",
          "signal_length_s", "tilt_deg", "transmit_delay_s"});
  return t;
}

}  // namespace

std::vector<TxSectorPreset> SonarPreset::resolved_tx_sectors() const {
  std::vector<TxSectorPreset> out = tx_sectors;
  if (out.empty()) {
    TxSectorPreset one;
    one.across_from_deg = -half_swath_deg();
    one.across_to_deg = half_swath_deg();
    out.push_back(one);
  }
  for (TxSectorPreset& t : out) {
    if (t.centre_frequency_hz == 0.0) t.centre_frequency_hz = frequency_hz;
    if (t.bandwidth_hz == 0.0) t.bandwidth_hz = bandwidth_hz;
    if (t.signal_length_s == 0.0) t.signal_length_s = pulse_length_s;
  }
  return out;
}

std::size_t SonarPreset::tx_sector_of(double beam_angle_deg) const noexcept {
  std::size_t k = 0;
  while (k + 1 < tx_sectors.size() && beam_angle_deg >= tx_sectors[k].across_to_deg) ++k;
  return k;
}

void validate_preset(const SonarPreset& p, const std::string& name) {
  validate(p, [&](const std::string& key, const std::string& what) {
    throw model::ConfigError(name, 0, key, what);
  });
}

SonarPreset parse_preset(const std::string& text, const std::string& name) {
  const YAML::Node doc = detail::parse_document(text, name);
  const detail::YamlMap m(doc, name, "");
  SonarPreset p;
  p.source = name;
  p.key = std::filesystem::path(name).stem().string();
  p.model_name = m.text("model_name", p.model_name);
  p.model_number = static_cast<std::uint16_t>(m.integer("model_number", p.model_number, 0, 65535));
  const std::string vendor = m.text("vendor", to_string(p.vendor));
  if (vendor == "kongsberg") p.vendor = Vendor::kongsberg;
  else if (vendor == "teledyne") p.vendor = Vendor::teledyne;
  else m.fail("vendor", "expected kongsberg or teledyne, got '" + vendor + "'");
  p.beams_per_swath = static_cast<int>(m.integer("beams_per_swath", p.beams_per_swath, 1, 1024));
  p.swaths_per_ping = static_cast<int>(m.integer("swaths_per_ping", p.swaths_per_ping, 1, 2));
  p.swath_deg = m.number("swath_deg", p.swath_deg);
  p.beam_width_along_deg = m.number("beam_width_along_deg", p.beam_width_along_deg);
  p.beam_width_across_deg = m.number("beam_width_across_deg", p.beam_width_across_deg);
  const std::string spacing = m.text("spacing", to_string(p.spacing));
  if (spacing == "equiangular") p.spacing = BeamSpacing::equiangular;
  else if (spacing == "equidistant") p.spacing = BeamSpacing::equidistant;
  else m.fail("spacing", "expected equiangular or equidistant, got '" + spacing + "'");
  p.frequency_hz = m.number("frequency_hz", p.frequency_hz);
  p.min_frequency_hz = m.number("min_frequency_hz", p.frequency_hz);
  p.max_frequency_hz = m.number("max_frequency_hz", p.frequency_hz);
  p.bandwidth_hz = m.number("bandwidth_hz", p.bandwidth_hz);
  p.pulse_length_s = m.number("pulse_length_s", p.pulse_length_s);
  p.source_level_db = m.number("source_level_db", p.source_level_db);
  p.noise_level_db = m.number("noise_level_db", p.noise_level_db);
  p.detection_threshold_db = m.number("detection_threshold_db", p.detection_threshold_db);
  p.max_ping_rate_hz = m.number("max_ping_rate_hz", p.max_ping_rate_hz);
  p.ping_overhead_s = m.number("ping_overhead_s", p.ping_overhead_s);
  p.max_range_m = m.number("max_range_m", p.max_range_m);
  p.min_depth_m = m.number("min_depth_m", p.min_depth_m);
  p.max_depth_m = m.number("max_depth_m", p.max_depth_m);
  p.rays_per_beam = static_cast<int>(m.integer("rays_per_beam", p.rays_per_beam, 1, 1024));
  p.detection = parse_detection(m, "detection", p.detection);
  p.phase_detection_from_deg = m.number("phase_detection_from_deg", p.phase_detection_from_deg);
  p.sample_rate_hz = m.number("sample_rate_hz", p.sample_rate_hz);
  p.si_sample_rate_hz = m.number("si_sample_rate_hz", p.si_sample_rate_hz);
  p.max_si_samples_per_beam =
      static_cast<int>(m.integer("max_si_samples_per_beam", p.max_si_samples_per_beam, 0, 4096));
  p.bs_normal_db = m.number("bs_normal_db", p.bs_normal_db);
  p.bs_oblique_db = m.number("bs_oblique_db", p.bs_oblique_db);
  p.specular_width_deg = m.number("specular_width_deg", p.specular_width_deg);
  if (m.has("tx_sectors")) {
    const YAML::Node list = doc["tx_sectors"];
    if (!list.IsSequence() || list.size() == 0)
      m.fail("tx_sectors", "expected a list of sector maps (across_from_deg, across_to_deg, ...)");
    for (std::size_t i = 0; i < list.size(); ++i)
      p.tx_sectors.push_back(parse_tx_sector(
          detail::YamlMap(list[i], name, "tx_sectors[" + std::to_string(i) + "]")));
  }
  m.only({"model_name", "model_number", "vendor", "beams_per_swath", "swaths_per_ping", "swath_deg",
          "beam_width_along_deg", "beam_width_across_deg", "spacing", "frequency_hz",
          "min_frequency_hz", "max_frequency_hz", "bandwidth_hz", "pulse_length_s",
          "source_level_db", "noise_level_db", "detection_threshold_db", "max_ping_rate_hz",
          "ping_overhead_s", "max_range_m", "min_depth_m", "max_depth_m", "rays_per_beam",
          "detection", "phase_detection_from_deg", "sample_rate_hz", "si_sample_rate_hz",
          "max_si_samples_per_beam", "bs_normal_db", "bs_oblique_db", "specular_width_deg",
          "tx_sectors", "description"});
  validate(p, [&](const std::string& key, const std::string& what) { m.fail(key, what); });
  return p;
}

SonarPreset load_preset(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw model::ConfigError(path, 0, "", "cannot open the sonar preset file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_preset(ss.str(), path);
}

std::string find_preset(const std::string& name_or_path, const std::vector<std::string>& config_dirs,
                        const std::string& referrer) {
  namespace fs = std::filesystem;
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       fs::path(name_or_path).extension() == ".yaml";
  if (is_path) {
    if (fs::exists(name_or_path)) return name_or_path;
    for (const std::string& d : config_dirs) {
      const fs::path p = fs::path(d) / name_or_path;
      if (fs::exists(p)) return p.string();
    }
    throw model::ConfigError(referrer, 0, "sonar", "no preset file '" + name_or_path + "'");
  }
  std::vector<std::string> dirs = config_dirs;
  if (const std::string installed = installed_config_dir(); !installed.empty())
    dirs.push_back(installed);
  if (!source_config_dir().empty()) dirs.push_back(source_config_dir());
  std::string tried;
  for (const std::string& d : dirs) {
    const fs::path p = fs::path(d) / "sonars" / (name_or_path + ".yaml");
    if (fs::exists(p)) return p.string();
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  throw model::ConfigError(referrer, 0, "sonar",
                           "no preset named '" + name_or_path + "' (looked for " + tried + ")");
}

}  // namespace mbemu::sim
