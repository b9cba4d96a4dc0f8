// mbemu plot end to end: Figure 11's error maps each carry a colour scale.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Box {
  double x = 0, y = 0, w = 0, h = 0;
};

/// The unfilled, black-framed rectangles of an SVG written by mbemu plot.
std::vector<Box> frames(const std::string& svg) {
  static const std::regex re(
      "<rect x='([-0-9.e]+)' y='([-0-9.e]+)' width='([-0-9.e]+)' height='([-0-9.e]+)' "
      "fill='none' stroke='black'/>");
  std::vector<Box> out;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]), std::stod((*it)[4])});
  return out;
}

/// How many numeric labels start at x (anchor start).
int labels_at(const std::string& svg, double x) {
  static const std::regex re("<text x='([-0-9.e]+)' y='[-0-9.e]+' [^>]*text-anchor='start'>-?[0-9.e]+</text>");
  int n = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    if (std::abs(std::stod((*it)[1]) - x) < 1e-6) ++n;
  return n;
}

}  // namespace

TEST_CASE("Figure 11 gives each error map its own labelled colour scale", "[tools]") {
  const fs::path dir = fs::temp_directory_path() / ("mbemu_test_plot-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cmd = std::string(MBEMU_TOOL) + " plot --figure 11 --out " + dir.string() +
                          " > /dev/null 2> " + (dir / "err.txt").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(dir / "fig11_error_maps.svg");
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string svg = ss.str();
  std::vector<Box> panels, bars;
  for (const Box& b : frames(svg)) {
    if (b.w > 100 && b.h > 100) panels.push_back(b);
    if (b.w < 20 && b.h > 100) bars.push_back(b);
  }
  // (a) the terrain, (b)-(d) the error maps, left to right.
  REQUIRE(panels.size() == 4);
  for (std::size_t k = 1; k < panels.size(); ++k) {
    const Box& p = panels[k];
    INFO("error map " << k);
    int found = 0;
    for (const Box& b : bars) {
      if (b.x <= p.x + p.w || b.x >= p.x + p.w + 20) continue;  // beside this map
      ++found;
      CHECK(labels_at(svg, b.x + 17) >= 5);  // ends, zero and the halves
    }
    CHECK(found == 1);
  }
  fs::remove_all(dir);
}
