#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "src/sim/error_model.hpp"
#include "src/sim/frames.hpp"

using namespace mbemu;

namespace {
constexpr model::UtcNs kDt = 100'000'000;  // 0.1 s
std::vector<double> run(const sim::ErrorSpec& spec, std::uint64_t seed, int n,
                        std::uint64_t channel = 3) {
  sim::ErrorProcess p(spec, seed, channel);
  std::vector<double> v;
  for (int k = 0; k < n; ++k) v.push_back(p.sample(k * kDt));
  return v;
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double covariance(const std::vector<double>& a, const std::vector<double>& b, std::size_t lag = 0) {
  const double ma = mean(a), mb = mean(b);
  double s = 0;
  for (std::size_t i = 0; i + lag < a.size(); ++i) s += (a[i] - ma) * (b[i + lag] - mb);
  return s / static_cast<double>(a.size() - lag);
}
}  // namespace

TEST_CASE("An inactive error process is exactly zero and a bias is constant", "[sim]") {
  for (double x : run({}, 1, 100)) CHECK(x == 0.0);
  sim::ErrorSpec s;
  s.bias = 0.25;
  for (double x : run(s, 1, 100)) CHECK(x == 0.25);
}

TEST_CASE("White noise has its standard deviation; seeds repeat and are independent", "[sim]") {
  sim::ErrorSpec s;
  s.white_sigma = 2.0;
  const auto a = run(s, 5, 20000), b = run(s, 5, 20000), c = run(s, 6, 20000);
  CHECK(a == b);
  CHECK(std::sqrt(covariance(a, a)) == Approx(2.0).epsilon(0.03));
  CHECK(std::fabs(mean(a)) < 4.0 * 2.0 / std::sqrt(20000.0));
  // Different seeds: correlation within 4.5 standard errors of zero (1/sqrt(n) = 0.007).
  CHECK(std::fabs(covariance(a, c) / covariance(a, a)) < 0.032);
  // Different channels of the same seed are independent too.
  const auto d = run(s, 5, 20000, 4);
  CHECK(std::fabs(covariance(a, d) / covariance(a, a)) < 0.032);
}

TEST_CASE("A Gauss-Markov process has its variance and exponential autocorrelation", "[sim]") {
  sim::ErrorSpec s;
  s.gauss_markov_sigma = 0.5;
  s.gauss_markov_tau_s = 1.0;  // 10 samples
  const auto v = run(s, 9, 200000);
  const double var = covariance(v, v);
  CHECK(std::sqrt(var) == Approx(0.5).epsilon(0.05));
  // Lag 0.5 s: exp(-0.5).
  CHECK(covariance(v, v, 5) / var == Approx(std::exp(-0.5)).margin(0.03));
}

TEST_CASE("A random walk's variance grows linearly with time", "[sim]") {
  sim::ErrorSpec s;
  s.random_walk_sigma_per_sqrt_s = 0.1;
  // Over many independent walks of 10 s the end value has variance 0.01 * 10 = 0.1.
  std::vector<double> ends;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) ends.push_back(run(s, seed, 101).back());
  CHECK(covariance(ends, ends) == Approx(0.1).epsilon(0.1));
}

TEST_CASE("A sinusoid error follows its amplitude, period and phase", "[sim]") {
  sim::ErrorSpec s;
  s.sine_amplitude = 0.3;
  s.sine_period_s = 4.0;
  s.sine_phase_deg = 90.0;
  sim::ErrorProcess p(s, 1, 1);
  for (int k = 0; k < 50; ++k) {
    const double t_s = 0.1 * k;
    CHECK(p.sample(k * kDt) == Approx(0.3 * std::cos(2.0 * sim::kPi * t_s / 4.0)).margin(1e-12));
  }
}

TEST_CASE("A sinusoid error keeps its phase across UTC midnight", "[sim]") {
  // A 7 s period does not divide a day (86 400 s = 6 mod 7 s). The reference phase is exact in
  // integers: (t mod 7 s) / 7 s since the Unix epoch.
  sim::ErrorSpec s;
  s.sine_amplitude = 1.0;
  s.sine_period_s = 7.0;
  sim::ErrorProcess p(s, 1, 1);
  const model::UtcNs midnight = model::from_civil(2024, 6, 2, 0, 0, 0);  // day 19 876 since 1970
  REQUIRE(midnight % model::kNsPerDay == 0);
  constexpr model::UtcNs kPeriodNs = 7 * model::kNsPerSecond;
  double worst = 0.0;
  for (int k = -30; k <= 30; ++k) {  // 3 s either side, every 0.1 s
    const model::UtcNs t = midnight + k * kDt;
    const double ref = std::sin(2.0 * sim::kPi * static_cast<double>(t % kPeriodNs) /
                                static_cast<double>(kPeriodNs));
    worst = std::max(worst, std::fabs(p.sample(t) - ref));
  }
  CHECK(worst < 1e-9);
  // Continuous: 1 ns before midnight and at midnight differ by at most 2 pi A (1 ns) / 7 s.
  sim::ErrorProcess q(s, 1, 1);
  const double before = q.sample(midnight - 1);
  const double at = q.sample(midnight);
  CHECK(std::fabs(at - before) < 1e-9);
}

TEST_CASE("Standard normal deviates are platform independent and standard", "[sim]") {
  std::mt19937_64 e(123);
  sim::Normal n;
  double s = 0, s2 = 0, s4 = 0;
  const int count = 100000;
  for (int k = 0; k < count; ++k) {
    const double x = n(e);
    s += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  CHECK(std::fabs(s / count) < 0.015);
  CHECK(s2 / count == Approx(1.0).epsilon(0.02));
  CHECK(s4 / count == Approx(3.0).epsilon(0.05));  // kurtosis of a normal
}
