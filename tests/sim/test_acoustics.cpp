#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "src/sim/acoustics.hpp"
#include "src/sim/frames.hpp"

using namespace mbemu::sim;

namespace {
// Ainslie & McColm (1998), J. Acoust. Soc. Am. 103(3): a simplified absorption formula written
// independently here (f kHz, z km) as the reference for Francois-Garrison.
double ainslie_mccolm_db_per_km(double f, double t, double s, double z_km, double ph) {
  const double f1 = 0.78 * std::sqrt(s / 35.0) * std::exp(t / 26.0);
  const double f2 = 42.0 * std::exp(t / 17.0);
  const double f_2 = f * f;
  return 0.106 * f1 * f_2 / (f1 * f1 + f_2) * std::exp((ph - 8.0) / 0.56) +
         0.52 * (1.0 + t / 43.0) * (s / 35.0) * f2 * f_2 / (f2 * f2 + f_2) * std::exp(-z_km / 6.0) +
         0.00049 * f_2 * std::exp(-(t / 27.0 + z_km / 17.0));
}
}  // namespace

TEST_CASE("Francois-Garrison absorption agrees with an independent formula", "[sim]") {
  const double f_khz = GENERATE(12.0, 30.0, 70.0, 200.0, 300.0, 400.0);
  const double t = GENERATE(4.0, 10.0, 20.0);
  const double fg = francois_garrison_db_per_km(f_khz * 1e3, t, 35.0, 0.0, 8.0);
  const double am = ainslie_mccolm_db_per_km(f_khz, t, 35.0, 0.0, 8.0);
  // The two published fits agree within about 15 % over this range.
  CHECK(fg == Approx(am).epsilon(0.15));
}

TEST_CASE("Absorption rises with frequency and falls with depth", "[sim]") {
  double prev = 0.0;
  for (double f = 1e3; f <= 1e6; f *= 2.0) {
    const double a = francois_garrison_db_per_km(f, 10.0, 35.0, 0.0, 8.0);
    CHECK(a > prev);
    prev = a;
  }
  CHECK(francois_garrison_db_per_km(3e5, 10.0, 35.0, 1000.0, 8.0) <
        francois_garrison_db_per_km(3e5, 10.0, 35.0, 0.0, 8.0));
  CHECK(std::isnan(francois_garrison_db_per_km(0.0, 10.0, 35.0, 0.0, 8.0)));
}

TEST_CASE("Backscatter is Lambertian away from the specular lobe", "[sim]") {
  const double w = deg2rad(10.0);
  CHECK(backscatter_db(deg2rad(60.0), -15.0, -30.0, w) ==
        Approx(-30.0 + 10.0 * std::log10(0.25)).margin(1e-6));
  // At normal incidence both parts add.
  CHECK(backscatter_db(0.0, -15.0, -30.0, w) ==
        Approx(10.0 * std::log10(std::pow(10.0, -1.5) + std::pow(10.0, -3.0))));
  CHECK(transmission_loss_db(100.0, 50.0) == Approx(40.0 + 5.0));
}

TEST_CASE("The ensonified area is beam limited at nadir and pulse limited obliquely", "[sim]") {
  const double w = deg2rad(1.0);
  // Nadir, 100 m: (100 w)^2.
  CHECK(ensonified_area_m2(100.0, 0.0, w, w, 1e-4, 1500.0) == Approx(100.0 * w * 100.0 * w));
  // 60 deg, 200 m: r w c tau / (2 sin).
  CHECK(ensonified_area_m2(200.0, deg2rad(60.0), w, w, 1e-4, 1500.0) ==
        Approx(200.0 * w * 1500.0 * 1e-4 / (2.0 * std::sin(deg2rad(60.0)))));
}

TEST_CASE("Speckle in dB follows 10 log10 of an exponential intensity, zero mean", "[sim]") {
  std::mt19937_64 engine(7);
  constexpr int kN = 200000;
  std::vector<double> v(kN);
  double sum = 0.0, sum2 = 0.0;
  int non_finite = 0;
  for (double& x : v) {
    x = static_cast<double>(speckle_db(engine));
    non_finite += std::isfinite(x) ? 0 : 1;
    sum += x;
    sum2 += x * x;
  }
  REQUIRE(non_finite == 0);
  const double mean = sum / kN;
  const double sd = std::sqrt(sum2 / kN - mean * mean);
  const double sd_exact = 10.0 * M_PI / (std::log(10.0) * std::sqrt(6.0));  // 5.57 dB
  CHECK(std::fabs(mean) < 4.0 * sd_exact / std::sqrt(double(kN)));
  CHECK(sd == Approx(sd_exact).epsilon(0.01));
  // The distribution: P(Y <= y) = 1 - exp(-10^((y + mean_of_db) / 10)), at a few quantiles
  // (binomial standard error below 0.0012).
  std::sort(v.begin(), v.end());
  for (const double y : {-20.0, -5.0, 0.0, 3.0, 8.0}) {
    const double cdf = 1.0 - std::exp(-std::pow(10.0, (y - 2.5066) / 10.0));
    const double frac =
        static_cast<double>(std::upper_bound(v.begin(), v.end(), y) - v.begin()) / kN;
    CHECK(frac == Approx(cdf).margin(0.005));
  }
  CHECK(v.front() >= -69.8);
  CHECK(v.back() <= 14.8);
}

TEST_CASE("The single-precision logarithm agrees with std::log", "[sim]") {
  // Over the speckle's whole range of arguments and beyond: relative error in float roundings.
  double worst = 0.0;
  for (float x = 1e-30f; x < 1e30f; x *= 1.0007f) {
    const double want = std::log(static_cast<double>(x));
    const double got = static_cast<double>(ln_single(x));
    worst = std::max(worst, std::fabs(got - want) / std::max(std::fabs(want), 1.0));
  }
  CHECK(worst < 3e-7);
  // Close to 1, where ln x ~ x - 1: relative to the value itself.
  for (const float x : {1.0f - 0x1.0p-24f, 1.0f + 0x1.0p-23f, 0.999f, 1.001f}) {
    const double want = std::log(static_cast<double>(x));
    CHECK(static_cast<double>(ln_single(x)) == Approx(want).epsilon(1e-6));
  }
  CHECK(ln_single(1.0f) == 0.0f);
}

TEST_CASE("Speckle of many samples is the sequence of single draws", "[sim]") {
  std::mt19937_64 a(3), b(3);
  std::vector<float> many(37);
  speckle_db(a, many);
  for (const float v : many) CHECK(v == speckle_db(b));
}
