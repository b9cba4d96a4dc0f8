#pragma once
// A small SVG writer for mbemu plot's figures: shapes, text, an embedded raster image, plot axes
// with ticks, colour maps (sequential, diverging) and a colour bar. Values in page units (px).
// Not thread safe (one figure per object).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "src/model/config_error.hpp"

namespace mbemu::tools::svg {

struct Rgb {
  int r, g, b;
};

inline std::string hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", std::clamp(c.r, 0, 255), std::clamp(c.g, 0, 255),
                std::clamp(c.b, 0, 255));
  return buf;
}

inline Rgb lerp(Rgb a, Rgb b, double f) {
  return {static_cast<int>(a.r + f * (b.r - a.r)), static_cast<int>(a.g + f * (b.g - a.g)),
          static_cast<int>(a.b + f * (b.b - a.b))};
}

/// Sequential map (dark blue - teal - yellow) for depth, f in [0, 1].
inline Rgb sequential(double f) {
  static const Rgb stops[] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  f = std::clamp(f, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(f));
  return lerp(stops[i], stops[i + 1], f - i);
}

/// Diverging map (blue - white - red) for signed errors, f in [-1, 1].
inline Rgb diverging(double f) {
  f = std::clamp(f, -1.0, 1.0);
  return f < 0 ? lerp({255, 255, 255}, {33, 102, 172}, -f) : lerp({255, 255, 255}, {178, 24, 43}, f);
}

class Svg {
 public:
  Svg(double w, double h) : w_(w), h_(h) {}
  void line(double x1, double y1, double x2, double y2, const std::string& colour, double width,
            const std::string& dash = "") {
    os_ << "<line x1='" << x1 << "' y1='" << y1 << "' x2='" << x2 << "' y2='" << y2
        << "' stroke='" << colour << "' stroke-width='" << width << "'"
        << (dash.empty() ? "" : " stroke-dasharray='" + dash + "'") << "/>\n";
  }
  void polyline(const std::vector<std::pair<double, double>>& pts, const std::string& colour,
                double width, const std::string& dash = "") {
    os_ << "<polyline fill='none' stroke='" << colour << "' stroke-width='" << width << "'"
        << (dash.empty() ? "" : " stroke-dasharray='" + dash + "'") << " points='";
    for (const auto& [x, y] : pts) os_ << x << ',' << y << ' ';
    os_ << "'/>\n";
  }
  void circle(double x, double y, double r, const std::string& fill) {
    os_ << "<circle cx='" << x << "' cy='" << y << "' r='" << r << "' fill='" << fill << "'/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& fill,
            const std::string& stroke = "none") {
    os_ << "<rect x='" << x << "' y='" << y << "' width='" << w << "' height='" << h
        << "' fill='" << fill << "' stroke='" << stroke << "'/>\n";
  }
  /// A raster (a data: URI, e.g. "data:image/png;base64,...") stretched over the rectangle.
  void image(double x, double y, double w, double h, const std::string& href) {
    os_ << "<image x='" << x << "' y='" << y << "' width='" << w << "' height='" << h
        << "' preserveAspectRatio='none' href='" << href << "'/>\n";
  }
  void text(double x, double y, const std::string& s, double size = 12, const std::string& anchor = "middle",
            double rotate_deg = 0.0) {
    os_ << "<text x='" << x << "' y='" << y << "' font-family='sans-serif' font-size='" << size
        << "' text-anchor='" << anchor << "'";
    if (rotate_deg != 0.0) os_ << " transform='rotate(" << rotate_deg << ' ' << x << ' ' << y << ")'";
    os_ << ">" << s << "</text>\n";
  }
  void save(const std::filesystem::path& p) const {
    std::ofstream f(p);
    f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w_ << "' height='" << h_
      << "' viewBox='0 0 " << w_ << ' ' << h_ << "'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << os_.str() << "</svg>\n";
    if (!f) throw model::ConfigError(p.string(), 0, "", "cannot write the figure");
  }

 private:
  double w_, h_;
  std::ostringstream os_;
};

/// A plot area mapping data coordinates to the page, with axes and ticks.
struct Axes {
  double px, py, pw, ph;      // page rectangle
  double x0, x1, y0, y1;      // data range (y0 at the top)
  [[nodiscard]] double X(double x) const { return px + (x - x0) / (x1 - x0) * pw; }
  [[nodiscard]] double Y(double y) const { return py + (y - y0) / (y1 - y0) * ph; }
  void draw(Svg& s, const std::string& xlabel, const std::string& ylabel, const std::string& title) const {
    s.rect(px, py, pw, ph, "none", "black");
    const auto nice = [](double span) {
      const double raw = span / 5.0, p = std::pow(10.0, std::floor(std::log10(raw)));
      const double m = raw / p;
      return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
    };
    const double dx = nice(std::fabs(x1 - x0)), dy = nice(std::fabs(y1 - y0));
    for (double v = std::ceil(std::min(x0, x1) / dx) * dx; v <= std::max(x0, x1) + 1e-9; v += dx) {
      s.line(X(v), py + ph, X(v), py + ph + 4, "black", 1);
      std::ostringstream t;
      t << (std::fabs(v) < 1e-9 ? 0.0 : v);
      s.text(X(v), py + ph + 16, t.str(), 10);
    }
    for (double v = std::ceil(std::min(y0, y1) / dy) * dy; v <= std::max(y0, y1) + 1e-9; v += dy) {
      s.line(px - 4, Y(v), px, Y(v), "black", 1);
      std::ostringstream t;
      t << (std::fabs(v) < 1e-9 ? 0.0 : v);
      s.text(px - 6, Y(v) + 3, t.str(), 10, "end");
    }
    s.text(px + pw / 2, py + ph + 32, xlabel, 12);
    s.text(px - 42, py + ph / 2, ylabel, 12, "middle", -90);
    s.text(px + pw / 2, py - 8, title, 13);
  }
};

/// A colour bar of height h at (x, y): hi at the top, lo at the bottom, `ticks` labelled values
/// (ends included, at least 2), the unit above.
inline void colour_bar(Svg& s, double x, double y, double h, double lo, double hi, bool signed_map,
                       const std::string& label, int ticks = 2) {
  const int n = 50;
  for (int k = 0; k < n; ++k) {
    const double f = 1.0 - (k + 0.5) / n;
    const Rgb c = signed_map ? diverging(2.0 * f - 1.0) : sequential(f);
    s.rect(x, y + h * k / n, 12, h / n + 0.5, hex(c));
  }
  s.rect(x, y, 12, h, "none", "black");
  ticks = std::max(ticks, 2);
  for (int k = 0; k < ticks; ++k) {
    const double f = static_cast<double>(k) / (ticks - 1);  // 0 at the top
    const double v = hi + f * (lo - hi);
    const double yy = y + f * h;
    s.line(x + 12, yy, x + 15, yy, "black", 1);
    std::ostringstream t;
    t << (std::fabs(v) < 1e-12 ? 0.0 : v);
    s.text(x + 17, yy + 3.5, t.str(), 10, "start");
  }
  s.text(x + 6, y - 6, label, 10);
}

}  // namespace mbemu::tools::svg
