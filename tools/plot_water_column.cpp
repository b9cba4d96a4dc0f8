#include "tools/plot_water_column.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "src/model/water_column.hpp"
#include "tools/svg_plot.hpp"
#include "tools/water_column_dump.hpp"

namespace mbemu::tools {
namespace {

namespace fs = std::filesystem;
using svg::Axes;
using svg::Rgb;
using svg::Svg;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// ---------------------------------------------------------------- rasters

/// An RGB raster, row-major from the top-left.
struct Raster {
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgb;
  Raster(int width, int height, Rgb fill) : w(width), h(height), rgb(3U * static_cast<std::size_t>(w * h)) {
    for (int i = 0; i < w * h; ++i) set(i % w, i / w, fill);
  }
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    const auto i = 3U * static_cast<std::size_t>(y * w + x);
    rgb[i] = static_cast<std::uint8_t>(std::clamp(c.r, 0, 255));
    rgb[i + 1] = static_cast<std::uint8_t>(std::clamp(c.g, 0, 255));
    rgb[i + 2] = static_cast<std::uint8_t>(std::clamp(c.b, 0, 255));
  }
};

void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void png_chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t crc_from = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  const uLong crc = crc32(0L, out.data() + crc_from, static_cast<uInt>(out.size() - crc_from));
  put_be32(out, static_cast<std::uint32_t>(crc));
}

/// PNG (8-bit RGB, filter 0 per row, zlib-compressed).
std::vector<std::uint8_t> encode_png(const Raster& r) {
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(r.h) * (1U + 3U * static_cast<std::size_t>(r.w)));
  for (int y = 0; y < r.h; ++y) {
    raw.push_back(0);
    const auto row = r.rgb.begin() + 3L * y * r.w;
    raw.insert(raw.end(), row, row + 3L * r.w);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw std::runtime_error("PNG compression failed");
  packed.resize(packed_size);
  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(r.w));
  put_be32(ihdr, static_cast<std::uint32_t>(r.h));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, filter 0, no interlace
  png_chunk(png, "IHDR", ihdr);
  png_chunk(png, "IDAT", packed);
  png_chunk(png, "IEND", {});
  return png;
}

std::string base64(const std::vector<std::uint8_t>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const std::uint32_t b = (static_cast<std::uint32_t>(in[i]) << 16) |
                            (i + 1 < in.size() ? static_cast<std::uint32_t>(in[i + 1]) << 8 : 0U) |
                            (i + 2 < in.size() ? static_cast<std::uint32_t>(in[i + 2]) : 0U);
    out.push_back(k[(b >> 18) & 63]);
    out.push_back(k[(b >> 12) & 63]);
    out.push_back(i + 1 < in.size() ? k[(b >> 6) & 63] : '=');
    out.push_back(i + 2 < in.size() ? k[b & 63] : '=');
  }
  return out;
}

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

// ---------------------------------------------------------------- the water column

struct DbScale {
  double lo_db = -60.0, hi_db = 0.0;
  [[nodiscard]] Rgb colour(double db) const { return svg::sequential((db - lo_db) / (hi_db - lo_db)); }
};

/// 2nd to 99.8th percentile of the amplitudes (dB) of the fans, from at most 200 000 samples,
/// at most 70 dB deep (the noise floor past the seabed would take the whole scale).
DbScale auto_scale(const std::vector<const model::WaterColumn*>& fans) {
  std::vector<std::int16_t> v;
  std::size_t total = 0;
  for (const auto* f : fans) total += f->amplitude_cdb.size();
  const std::size_t step = std::max<std::size_t>(1, total / 200'000);
  std::size_t k = 0;
  for (const auto* f : fans)
    for (const std::int16_t a : f->amplitude_cdb)
      if (k++ % step == 0) v.push_back(a);
  DbScale s;
  if (v.empty()) return s;
  const auto at = [&](double q) {
    auto it = v.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), it, v.end());
    return 0.01 * *it;
  };
  s.lo_db = std::floor(at(0.02));
  s.hi_db = std::ceil(at(0.998));
  s.lo_db = std::max(s.lo_db, s.hi_db - 70.0);
  if (s.hi_db <= s.lo_db) s.hi_db = s.lo_db + 1.0;
  return s;
}

double metres_per_sample(const model::WaterColumn& w) {
  return 0.5 * static_cast<double>(w.sound_speed_at_tx_m_s) / static_cast<double>(w.sample_rate_hz);
}

/// The fan raster: pixel (x across, z down) -> the nearest beam by angle, the sample by range.
struct FanPicture {
  Raster raster;
  double x0_m, x1_m, z1_m;
};

FanPicture draw_fan(const model::WaterColumn& w, const DbScale& scale, int width_px) {
  const double dr = metres_per_sample(w);
  double r_max = 1.0, a_min = 0.0, a_max = 0.0;
  for (const auto& b : w.beams) {
    r_max = std::max(r_max, dr * static_cast<double>(b.start_range_samples + b.num_samples));
    a_min = std::min(a_min, static_cast<double>(b.beam_angle_re_vertical_deg));
    a_max = std::max(a_max, static_cast<double>(b.beam_angle_re_vertical_deg));
  }
  const double x0 = r_max * std::sin(std::max(a_min, -89.0) * kDegToRad);
  const double x1 = r_max * std::sin(std::min(a_max, 89.0) * kDegToRad);
  const double span_x = std::max(x1 - x0, 1.0);
  const int height_px = std::clamp(static_cast<int>(width_px * r_max / span_x), 100, 2 * width_px);
  FanPicture pic{Raster(width_px, height_px, {235, 235, 235}), x0, x0 + span_x, r_max};
  std::vector<double> angles;
  for (const auto& b : w.beams) angles.push_back(static_cast<double>(b.beam_angle_re_vertical_deg));
  const double half_spacing =
      angles.size() > 1 ? 0.5 * (angles.back() - angles.front()) / static_cast<double>(angles.size() - 1) : 1.0;
  for (int py = 0; py < height_px; ++py) {
    const double z = (py + 0.5) / height_px * r_max;
    for (int px = 0; px < width_px; ++px) {
      const double x = x0 + (px + 0.5) / width_px * span_x;
      const double a = std::atan2(x, z) / kDegToRad;
      if (angles.empty() || a < angles.front() - half_spacing || a > angles.back() + half_spacing) continue;
      const auto it = std::lower_bound(angles.begin(), angles.end(), a);
      std::size_t bi = static_cast<std::size_t>(it - angles.begin());
      if (bi == angles.size() || (bi > 0 && a - angles[bi - 1] < *it - a)) bi = bi == 0 ? 0 : bi - 1;
      const model::WaterColumnBeam& b = w.beams[bi];
      const double s = std::hypot(x, z) / dr - static_cast<double>(b.start_range_samples);
      if (s < 0.0 || s >= static_cast<double>(b.num_samples)) continue;
      const std::int16_t v = w.amplitude_cdb[b.first_sample + static_cast<std::size_t>(s)];
      pic.raster.set(px, py, scale.colour(0.01 * v));
    }
  }
  return pic;
}

/// The echogram: one column per fan, the beam nearest the vertical, range down.
Raster draw_echogram(const std::vector<model::WaterColumn>& fans, const DbScale& scale,
                     double r_max, int height_px, std::vector<double>& bottom_m) {
  const int width_px = std::max<int>(1, static_cast<int>(fans.size()));
  Raster r(width_px, height_px, {235, 235, 235});
  bottom_m.assign(fans.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < fans.size(); ++i) {
    const model::WaterColumn& w = fans[i];
    if (w.beams.empty()) continue;
    std::size_t nadir = 0;
    for (std::size_t b = 1; b < w.beams.size(); ++b)
      if (std::fabs(w.beams[b].beam_angle_re_vertical_deg) < std::fabs(w.beams[nadir].beam_angle_re_vertical_deg))
        nadir = b;
    const model::WaterColumnBeam& b = w.beams[nadir];
    const double dr = metres_per_sample(w);
    if (b.detected_range_samples > 0) bottom_m[i] = dr * b.detected_range_samples;
    for (int py = 0; py < height_px; ++py) {
      const double s = (py + 0.5) / height_px * r_max / dr - static_cast<double>(b.start_range_samples);
      if (s < 0.0 || s >= static_cast<double>(b.num_samples)) continue;
      r.set(static_cast<int>(i), py, scale.colour(0.01 * w.amplitude_cdb[b.first_sample + static_cast<std::size_t>(s)]));
    }
  }
  return r;
}

void raster_colour_bar(Raster& r, const DbScale& s) {
  // A bar down the right edge (PNG output has no text: the SVG carries the labels).
  const int x0 = r.w - 14;
  for (int y = 10; y < r.h - 10; ++y) {
    const double f = 1.0 - static_cast<double>(y - 10) / std::max(1, r.h - 21);
    for (int x = x0; x < x0 + 8; ++x) r.set(x, y, s.colour(s.lo_db + f * (s.hi_db - s.lo_db)));
  }
}

std::string fan_title(const model::WaterColumn& w, std::size_t index) {
  std::ostringstream t;
  t << "water column, fan " << index << " (ping " << w.ping_counter << ", swath "
    << static_cast<int>(w.rx_fan_index) << "): " << w.beams.size() << " beams, "
    << w.sample_rate_hz << " Hz, TVG " << static_cast<int>(w.tvg_function_x) << " log R";
  return t.str();
}

}  // namespace

int plot_water_column(const Args& args) {
  const fs::path file = *args.get("water-column");
  const fs::path out = *args.get("out");
  const long index = args.integer_or("ping", 0);
  const std::string format = args.get_or("format", "svg");
  if (format != "svg" && format != "png") throw UsageError("--format must be svg or png");
  std::vector<model::WaterColumn> fans;
  std::string error;
  if (!read_water_column_dump(file, fans, error)) {
    std::cerr << "mbemu plot: " << error << '\n';
    if (fans.empty()) return 1;
  }
  if (fans.empty()) {
    std::cerr << "mbemu plot: " << file.string() << " holds no water column\n";
    return 1;
  }
  if (index < 0 || static_cast<std::size_t>(index) >= fans.size())
    throw UsageError("--ping must be in 0 .. " + std::to_string(fans.size() - 1));
  fs::create_directories(out);
  const model::WaterColumn& w = fans[static_cast<std::size_t>(index)];
  std::vector<const model::WaterColumn*> all;
  for (const auto& f : fans) all.push_back(&f);
  DbScale scale = auto_scale(std::vector<const model::WaterColumn*>{&w});
  if (auto range = args.get("db-range")) {
    const auto colon = range->find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      scale.lo_db = std::stod(range->substr(0, colon));
      scale.hi_db = std::stod(range->substr(colon + 1));
    } catch (const std::exception&) {
      throw UsageError("--db-range must be LO:HI in dB");
    }
    if (!(scale.hi_db > scale.lo_db)) throw UsageError("--db-range: HI must exceed LO");
  }

  // The fan.
  FanPicture fan = draw_fan(w, scale, 700);
  // The echogram over every fan, on the same scale, to the longest range of the file.
  double r_max = 1.0;
  for (const auto& f : fans)
    for (const auto& b : f.beams)
      r_max = std::max(r_max, metres_per_sample(f) * (b.start_range_samples + b.num_samples));
  std::vector<double> bottom_m;
  Raster echo = draw_echogram(fans, scale, r_max, 400, bottom_m);
  const std::string stem_fan = "wc_fan_ping" + std::to_string(index);
  if (format == "png") {
    raster_colour_bar(fan.raster, scale);
    raster_colour_bar(echo, scale);
    write_bytes(out / (stem_fan + ".png"), encode_png(fan.raster));
    write_bytes(out / "wc_echogram.png", encode_png(echo));
  } else {
    const double pw = 700.0, ph = pw * fan.raster.h / fan.raster.w;
    Svg s(pw + 160, ph + 90);
    const Axes ax{70, 30, pw, ph, fan.x0_m, fan.x1_m, 0.0, fan.z1_m};
    s.image(ax.px, ax.py, pw, ph, "data:image/png;base64," + base64(encode_png(fan.raster)));
    // Bottom detections (the soundings' ranges), as the acquisition software marks them.
    const double dr = metres_per_sample(w);
    for (const auto& b : w.beams) {
      if (b.detected_range_samples == 0) continue;
      const double r = dr * b.detected_range_samples;
      const double a = static_cast<double>(b.beam_angle_re_vertical_deg) * kDegToRad;
      s.circle(ax.X(r * std::sin(a)), ax.Y(r * std::cos(a)), 1.0, "#000000");
    }
    ax.draw(s, "across track (m, starboard +)", "depth re transducer (m)", fan_title(w, static_cast<std::size_t>(index)));
    svg::colour_bar(s, ax.px + pw + 20, ax.py + 20, std::min(300.0, ph - 40), scale.lo_db, scale.hi_db, false, "dB");
    s.save(out / (stem_fan + ".svg"));

    const double ew = std::clamp(static_cast<double>(echo.w) * 2.0, 300.0, 900.0), eh = 400.0;
    Svg e(ew + 160, eh + 90);
    const Axes ea{70, 30, ew, eh, 0.0, static_cast<double>(fans.size()), 0.0, r_max};
    e.image(ea.px, ea.py, ew, eh, "data:image/png;base64," + base64(encode_png(echo)));
    std::vector<std::pair<double, double>> line;
    for (std::size_t i = 0; i < bottom_m.size(); ++i)
      if (std::isfinite(bottom_m[i])) line.emplace_back(ea.X(static_cast<double>(i) + 0.5), ea.Y(bottom_m[i]));
    if (line.size() > 1) e.polyline(line, "#000000", 0.6, "3,2");
    e.line(ea.X(static_cast<double>(index) + 0.5), ea.py, ea.X(static_cast<double>(index) + 0.5), ea.py + eh, "#d62728", 0.8);
    ea.draw(e, "fan (file order)", "range (m), beam nearest the vertical",
            "water-column echogram: " + std::to_string(fans.size()) + " fans of " + file.filename().string());
    svg::colour_bar(e, ea.px + ew + 20, ea.py + 20, 300, scale.lo_db, scale.hi_db, false, "dB");
    e.save(out / "wc_echogram.svg");
  }
  std::cout << "water column: fan " << index << " of " << fans.size() << " -> "
            << (out / (stem_fan + "." + format)).string() << ", "
            << (out / ("wc_echogram." + format)).string() << " (" << scale.lo_db << " .. "
            << scale.hi_db << " dB)\n";
  return 0;
}

}  // namespace mbemu::tools
