#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "src/core/svp_layers.hpp"
#include "src/core/synthetic_svp.hpp"

using mbemu::core::SvpLayers;

TEST_CASE("A profile gives one constant gradient per layer", "[core]") {
  const std::vector<double> z{0.0, 10.0, 50.0};
  const std::vector<double> c{1500.0, 1510.0, 1490.0};
  const SvpLayers svp(z, c);
  REQUIRE(svp.gradient_per_s().size() == 2);
  CHECK(svp.gradient_per_s()[0] == Approx(1.0));
  CHECK(svp.gradient_per_s()[1] == Approx(-0.5));
  CHECK(svp.speed_at(5.0) == Approx(1505.0));
  CHECK(svp.speed_at(30.0) == Approx(1500.0));
  // Constant above the first and below the last point.
  CHECK(svp.speed_at(-3.0) == 1500.0);
  CHECK(svp.speed_at(1000.0) == 1490.0);
  CHECK(svp.layer_of(-1.0) == 0);
  CHECK(svp.layer_of(0.0) == 0);
  CHECK(svp.layer_of(10.0) == 1);
  CHECK(svp.layer_of(49.0) == 1);
  CHECK(svp.layer_of(500.0) == 1);
}

TEST_CASE("Bad profiles are rejected when the layers are built", "[core]") {
  const std::vector<double> one{0.0};
  const std::vector<double> speed1{1500.0};
  CHECK_THROWS_AS(SvpLayers(one, speed1), std::invalid_argument);
  const std::vector<double> flat{0.0, 0.0};
  const std::vector<double> speed2{1500.0, 1501.0};
  CHECK_THROWS_AS(SvpLayers(flat, speed2), std::invalid_argument);
  const std::vector<double> z2{0.0, 1.0};
  const std::vector<double> nan_speed{1500.0, std::numeric_limits<double>::quiet_NaN()};
  CHECK_THROWS_AS(SvpLayers(z2, nan_speed), std::invalid_argument);
  const std::vector<double> three{1500.0, 1500.0, 1500.0};
  CHECK_THROWS_AS(SvpLayers(z2, three), std::invalid_argument);
}

TEST_CASE("The synthetic profiles are realistic casts", "[core]") {
  const SvpLayers munk = mbemu::core::munk_svp();
  CHECK(munk.depth_m().size() == 51);
  // Munk's minimum of 1500 m/s lies on the channel axis at 1300 m.
  CHECK(munk.speed_at(1300.0) == Approx(1500.0).margin(0.5));
  CHECK(munk.speed_at(0.0) > 1540.0);
  const SvpLayers dense = mbemu::core::dense_munk_svp(1.0, 1000.0);
  CHECK(dense.depth_m().size() == 1001);
  const SvpLayers thermo = mbemu::core::thermocline_svp();
  CHECK(thermo.depth_m().size() == 40);
  CHECK(thermo.speed_at(10.0) - thermo.speed_at(100.0) > 40.0);
  for (const SvpLayers* svp : {&munk, &dense, &thermo}) {
    for (const double c : svp->speed_m_s()) {
      CHECK(c > 1450.0);
      CHECK(c < 1600.0);
    }
  }
}
