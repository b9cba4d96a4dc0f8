#include "src/web/chart.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "src/core/height_field.hpp"
#include "src/web/json_views.hpp"

namespace mbemu::web {
namespace {

constexpr double kVerticalExaggeration = 3.0;

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

void put_chunk(std::vector<std::uint8_t>& out, const char (&type)[5],
               const std::vector<std::uint8_t>& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  const uLong crc = crc32(0L, out.data() + start, static_cast<uInt>(out.size() - start));
  put_u32(out, static_cast<std::uint32_t>(crc));
}

// Shallow water light, deep water dark (RGB at the two ends of the depth range).
std::array<double, 3> depth_tint(double t) noexcept {
  constexpr std::array<double, 3> kShallow{168.0, 220.0, 214.0};
  constexpr std::array<double, 3> kDeep{22.0, 58.0, 120.0};
  std::array<double, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = kShallow[k] + (kDeep[k] - kShallow[k]) * t;
  return c;
}

}  // namespace

std::vector<std::uint8_t> encode_png_rgba(const std::vector<std::uint8_t>& rgba,
                                          std::uint32_t width_px, std::uint32_t height_px) {
  // Scanlines with filter type 0, deflated by zlib.
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(height_px) * (width_px * 4 + 1));
  for (std::uint32_t r = 0; r < height_px; ++r) {
    raw.push_back(0);
    const auto* row = rgba.data() + static_cast<std::size_t>(r) * width_px * 4;
    raw.insert(raw.end(), row, row + static_cast<std::size_t>(width_px) * 4);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    return {};
  packed.resize(packed_size);

  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_u32(ihdr, width_px);
  put_u32(ihdr, height_px);
  ihdr.insert(ihdr.end(), {8, 6, 0, 0, 0});  // 8 bit, RGBA, deflate, adaptive, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", packed);
  put_chunk(png, "IEND", {});
  return png;
}

Hillshade make_hillshade(const core::HeightField& f, std::uint32_t max_side_px) {
  Hillshade h;
  if (f.rows() < 2 || f.cols() < 2 || max_side_px < 2) return h;
  const std::size_t longest = std::max(f.rows(), f.cols());
  const std::size_t stride = std::max<std::size_t>(1, (longest + max_side_px - 1) / max_side_px);
  const std::size_t w = f.cols() / stride;
  const std::size_t ht = f.rows() / stride;
  if (w < 2 || ht < 2) return h;
  h.width_px = static_cast<std::uint32_t>(w);
  h.height_px = static_cast<std::uint32_t>(ht);
  const double cell_m = f.cell_m() * static_cast<double>(stride);
  h.north_min_m = f.x0_m();
  h.north_max_m = f.x0_m() + static_cast<double>((ht - 1) * stride) * f.cell_m();
  h.east_min_m = f.y0_m();
  h.east_max_m = f.y0_m() + static_cast<double>((w - 1) * stride) * f.cell_m();

  // Depth range over the decimated nodes.
  double dmin = std::numeric_limits<double>::infinity();
  double dmax = -dmin;
  const auto depth = [&](std::size_t r, std::size_t c) {
    return static_cast<double>(f.node((ht - 1 - r) * stride, c * stride));
  };
  for (std::size_t r = 0; r < ht; ++r)
    for (std::size_t c = 0; c < w; ++c)
      if (const double d = depth(r, c); std::isfinite(d)) {
        dmin = std::min(dmin, d);
        dmax = std::max(dmax, d);
      }
  if (!std::isfinite(dmin)) return h;
  h.depth_min_m = dmin;
  h.depth_max_m = dmax;
  const double span_m = std::max(dmax - dmin, 1e-3);

  // Light from the north-west, 45 degrees up; the surface is the elevation (-depth).
  const double alt = 45.0 * M_PI / 180.0;
  const double light_east = -std::cos(alt) * std::sqrt(0.5);
  const double light_north = std::cos(alt) * std::sqrt(0.5);
  const double light_up = std::sin(alt);
  std::vector<std::uint8_t> rgba(w * ht * 4, 0);
  for (std::size_t r = 0; r < ht; ++r) {
    for (std::size_t c = 0; c < w; ++c) {
      const double d = depth(r, c);
      if (!std::isfinite(d)) continue;  // hole: transparent
      const auto at = [&](std::size_t rr, std::size_t cc) {
        const double v = depth(rr, cc);
        return std::isfinite(v) ? v : d;
      };
      // Check the neighbours (clamped at the edges): gradient of the elevation.
      const std::size_t rn = r > 0 ? r - 1 : r, rs = r + 1 < ht ? r + 1 : r;
      const std::size_t cw = c > 0 ? c - 1 : c, ce = c + 1 < w ? c + 1 : c;
      const double de_east = -(at(r, ce) - at(r, cw)) / (static_cast<double>(ce - cw) * cell_m);
      const double de_north = -(at(rn, c) - at(rs, c)) / (static_cast<double>(rs - rn) * cell_m);
      const double nx = -de_east * kVerticalExaggeration;
      const double ny = -de_north * kVerticalExaggeration;
      const double norm = std::sqrt(nx * nx + ny * ny + 1.0);
      const double shade =
          std::max(0.0, (nx * light_east + ny * light_north + light_up) / norm);
      const std::array<double, 3> tint = depth_tint((d - dmin) / span_m);
      std::uint8_t* px = &rgba[(r * w + c) * 4];
      for (int k = 0; k < 3; ++k)
        px[k] = static_cast<std::uint8_t>(std::clamp(tint[k] * (0.35 + 0.75 * shade), 0.0, 255.0));
      px[3] = 255;
    }
  }
  h.png = encode_png_rgba(rgba, h.width_px, h.height_px);
  return h;
}

nlohmann::json chart_json(const Hillshade& h) {
  return {{"available", !h.png.empty()},
          {"image", "/api/hillshade.png"},
          {"width_px", h.width_px},
          {"height_px", h.height_px},
          {"north_min_m", h.north_min_m},
          {"north_max_m", h.north_max_m},
          {"east_min_m", h.east_min_m},
          {"east_max_m", h.east_max_m},
          {"depth_min_m", round2(h.depth_min_m)},
          {"depth_max_m", round2(h.depth_max_m)}};
}

nlohmann::json ping_json(const PingSample& p, const geo::Terrain* terrain, TrackPoint* track) {
  // The grid frame near the ship, linearised once per ping (a step of 1e-3 degrees).
  double n0 = 0.0, e0 = 0.0, dn_dlat = 0.0, dn_dlon = 0.0, de_dlat = 0.0, de_dlon = 0.0;
  bool placed = false;
  if (terrain != nullptr) {
    constexpr double kStepDeg = 1e-3;
    const Eigen::Vector2d g0 = terrain->to_grid(p.lat_deg, p.lon_deg);
    const Eigen::Vector2d g1 = terrain->to_grid(p.lat_deg + kStepDeg, p.lon_deg);
    const Eigen::Vector2d g2 = terrain->to_grid(p.lat_deg, p.lon_deg + kStepDeg);
    placed = g0.allFinite() && g1.allFinite() && g2.allFinite();
    n0 = g0.x();
    e0 = g0.y();
    dn_dlat = (g1.x() - g0.x()) / kStepDeg;
    de_dlat = (g1.y() - g0.y()) / kStepDeg;
    dn_dlon = (g2.x() - g0.x()) / kStepDeg;
    de_dlon = (g2.y() - g0.y()) / kStepDeg;
  }
  nlohmann::json across = nlohmann::json::array(), depth = nlohmann::json::array(),
                 truth = nlohmann::json::array(), quality = nlohmann::json::array(),
                 cls = nlohmann::json::array();
  TrackPoint t;
  t.north_m = n0;
  t.east_m = e0;
  bool first_valid = true;
  for (const BeamSample& b : p.beams) {
    across.push_back(round2(b.across_m));
    depth.push_back(round2(b.depth_m));
    quality.push_back(round2(b.quality));
    cls.push_back(static_cast<int>(b.beam_class));
    const double dlat = b.delta_lat_deg, dlon = b.delta_lon_deg;
    const double bn = n0 + dn_dlat * dlat + dn_dlon * dlon;
    const double be = e0 + de_dlat * dlat + de_dlon * dlon;
    const double d = placed ? terrain->height_field().depth_at(bn, be) : std::nan("");
    truth.push_back(std::isfinite(d) ? nlohmann::json(round2(d)) : nlohmann::json());
    if (placed && b.beam_class != BeamClass::invalid) {
      if (first_valid) {
        t.port_north_m = bn;
        t.port_east_m = be;
        first_valid = false;
      }
      t.stbd_north_m = bn;
      t.stbd_east_m = be;
      t.has_swath = true;
    }
  }
  nlohmann::json j = {{"sequence", p.sequence},
                      {"ping_counter", p.ping_counter},
                      {"t_utc_ns", p.t_utc_ns},
                      {"lat_deg", p.lat_deg},
                      {"lon_deg", p.lon_deg},
                      {"heading_deg", round2(p.heading_deg)},
                      {"across_m", std::move(across)},
                      {"depth_m", std::move(depth)},
                      {"true_depth_m", std::move(truth)},
                      {"quality", std::move(quality)},
                      {"class", std::move(cls)}};
  if (placed) {
    j["north_m"] = round2(n0);
    j["east_m"] = round2(e0);
  }
  if (track != nullptr && placed) *track = t;
  return j;
}

nlohmann::json track_point_json(const TrackPoint& t) {
  nlohmann::json a = {round2(t.north_m), round2(t.east_m)};
  if (t.has_swath)
    for (double v : {t.port_north_m, t.port_east_m, t.stbd_north_m, t.stbd_east_m})
      a.push_back(round2(v));
  return a;
}

}  // namespace mbemu::web
