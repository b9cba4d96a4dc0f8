#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <vector>

#include "src/core/ray.hpp"
#include "src/core/svp_layers.hpp"
#include "src/core/synthetic_svp.hpp"

using mbemu::core::Ray;
using mbemu::core::RayPoint;
using mbemu::core::SvpLayers;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg2rad(double deg) { return deg * kPi / 180.0; }

Eigen::Vector3d direction(double theta_rad, double azimuth_rad) {
  return {std::sin(theta_rad) * std::cos(azimuth_rad), std::sin(theta_rad) * std::sin(azimuth_rad),
          std::cos(theta_rad)};
}

double simpson(const std::function<double(double)>& f, double a, double b, int n) {
  const double step = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += f(a + i * step) * (i % 2 == 1 ? 4.0 : 2.0);
  return sum * step / 3.0;
}

/// Distance, time and path from z0 to z by Simpson's rule in depth over each layer of the
/// profile (dh = tan dz, dt = dz / (c cos), ds = dz / cos with sin = p c), independent of the
/// engine's closed forms.
struct Integrals {
  double h = 0.0, t = 0.0, s = 0.0;
};
Integrals integrate(const SvpLayers& svp, double z0, double z1, double p) {
  std::vector<double> cuts{z0};
  for (const double d : svp.depth_m()) {
    if (d > z0 && d < z1) cuts.push_back(d);
  }
  cuts.push_back(z1);
  Integrals out;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const auto cos_of = [&](double z) {
      const double s = p * svp.speed_at(z);
      return std::sqrt(1.0 - s * s);
    };
    out.h += simpson([&](double z) { return p * svp.speed_at(z) / cos_of(z); }, cuts[k],
                     cuts[k + 1], 2000);
    out.t += simpson([&](double z) { return 1.0 / (svp.speed_at(z) * cos_of(z)); }, cuts[k],
                     cuts[k + 1], 2000);
    out.s += simpson([&](double z) { return 1.0 / cos_of(z); }, cuts[k], cuts[k + 1], 2000);
  }
  return out;
}

SvpLayers linear_svp(double c0, double g, double max_depth) {
  const std::vector<double> z{0.0, max_depth};
  const std::vector<double> c{c0, c0 + g * max_depth};
  return SvpLayers(z, c);
}

bool finite(const RayPoint& pt) {
  return std::isfinite(pt.depth_m) && std::isfinite(pt.h_m) && std::isfinite(pt.t_s) &&
         std::isfinite(pt.path_m) && std::isfinite(pt.theta.rad());
}

}  // namespace

TEST_CASE("Constant sound speed gives straight rays", "[core]") {
  const double theta = GENERATE(0.0, 1e-9, deg2rad(15.0), deg2rad(45.0), deg2rad(75.0),
                                deg2rad(89.99));
  const double az = deg2rad(30.0);
  const SvpLayers svp = SvpLayers::constant(1500.0);
  const Eigen::Vector3d p0(100.0, -50.0, 5.0);
  Ray ray;
  REQUIRE(ray.init(svp, p0, direction(theta, az)));
  CHECK(ray.turning_depth_m() == std::numeric_limits<double>::infinity());
  for (const double z : {5.0, 10.0, 100.0, 3000.0}) {
    RayPoint pt;
    REQUIRE(ray.at_depth(z, pt));
    const double dz = z - 5.0;
    CHECK(pt.h_m == Approx(dz * std::tan(theta)).epsilon(1e-12).margin(1e-12));
    CHECK(pt.path_m == Approx(dz / std::cos(theta)).epsilon(1e-12).margin(1e-12));
    CHECK(pt.t_s == Approx(dz / (1500.0 * std::cos(theta))).epsilon(1e-12).margin(1e-15));
    CHECK(pt.theta.rad() == Approx(theta).margin(1e-12));
    // On the straight line p0 + path * dir.
    const Eigen::Vector3d expect = p0 + pt.path_m * direction(theta, az);
    CHECK((ray.position(pt) - expect).norm() < 1e-9 * (1.0 + pt.path_m));
  }
}

TEST_CASE("One constant-gradient layer gives circular arcs", "[core]") {
  const double g = GENERATE(0.05, 0.017, -0.03);
  const double theta0 = GENERATE(deg2rad(1.0), deg2rad(40.0), deg2rad(70.0));
  const SvpLayers svp = linear_svp(1480.0, g, 6000.0);
  const double z0 = 20.0;
  Ray ray;
  REQUIRE(ray.init(svp, Eigen::Vector3d(0.0, 0.0, z0), direction(theta0, 0.0)));
  const double p = ray.snell_p_s_per_m();
  const double c0 = svp.speed_at(z0);
  CHECK(p == Approx(std::sin(theta0) / c0).epsilon(1e-14));
  // Signed radius 1 / (p g); the centre lies where c = 0, perpendicular to the launch.
  const double radius = 1.0 / (p * g);
  const double hc = radius * std::cos(theta0);
  const double zc = z0 - radius * std::sin(theta0);
  CHECK(zc == Approx(-1480.0 / g).epsilon(1e-12));
  const double z_end = std::min(ray.turning_depth_m(), 6000.0);
  for (int k = 1; k <= 20; ++k) {
    const double z = z0 + (z_end - z0) * k / 20.0;
    RayPoint pt;
    REQUIRE(ray.at_depth(z, pt));
    REQUIRE(finite(pt));
    CHECK(std::hypot(pt.h_m - hc, pt.depth_m - zc) == Approx(std::fabs(radius)).epsilon(1e-11));
    // Snell's law and the arc length of a circle.
    CHECK(std::sin(pt.theta.rad()) == Approx(p * svp.speed_at(z)).epsilon(1e-11));
    CHECK(pt.path_m == Approx(radius * (pt.theta.rad() - theta0)).epsilon(1e-9));
  }
}

TEST_CASE("Travel time, distance and path agree with numerical integration", "[core]") {
  const int which = GENERATE(0, 1);
  const SvpLayers svp = which == 0 ? mbemu::core::munk_svp() : mbemu::core::thermocline_svp();
  const double theta0 = GENERATE(0.0, deg2rad(10.0), deg2rad(30.0), deg2rad(50.0),
                                 deg2rad(65.0));
  const double z0 = 7.5;
  Ray ray;
  REQUIRE(ray.init(svp, Eigen::Vector3d(0.0, 0.0, z0), direction(theta0, 1.0)));
  for (const double z : {8.0, 55.0, 333.3, 1000.0, 2500.0}) {
    if (z >= ray.turning_depth_m()) continue;
    RayPoint pt;
    REQUIRE(ray.at_depth(z, pt));
    const Integrals ref = integrate(svp, z0, z, ray.snell_p_s_per_m());
    CHECK(pt.h_m == Approx(ref.h).epsilon(1e-9).margin(1e-9));
    CHECK(pt.t_s == Approx(ref.t).epsilon(1e-9));
    CHECK(pt.path_m == Approx(ref.s).epsilon(1e-9));
  }
}

TEST_CASE("Turning rays are reported at the turning depth and never give NaN", "[core]") {
  // c = 1500 + 0.1 z: a ray at 80 degrees becomes horizontal where p c = 1.
  const SvpLayers svp = linear_svp(1500.0, 0.1, 2000.0);
  const double theta0 = deg2rad(80.0);
  Ray ray;
  REQUIRE(ray.init(svp, Eigen::Vector3d::Zero(), direction(theta0, 0.0)));
  const double p = std::sin(theta0) / 1500.0;
  const double z_turn = (1.0 / p - 1500.0) / 0.1;
  CHECK(ray.turning_depth_m() == Approx(z_turn).epsilon(1e-12));
  RayPoint pt;
  REQUIRE(ray.at_depth(ray.turning_depth_m(), pt));
  CHECK(finite(pt));
  CHECK(pt.theta.rad() == Approx(kPi / 2.0).margin(1e-6));
  // The arc's half chord: h = R cos(theta0) at the turning point.
  CHECK(pt.h_m == Approx(std::cos(theta0) / (p * 0.1)).epsilon(1e-9));
  CHECK_FALSE(ray.at_depth(z_turn + 1e-3, pt));
  CHECK_FALSE(ray.at_depth(1500.0, pt));
  RayPoint turn;
  REQUIRE(ray.at_depth(ray.turning_depth_m(), turn));
  CHECK_FALSE(ray.at_path_length(turn.path_m + 1.0, pt));
  CHECK_FALSE(ray.at_time(turn.t_s + 1e-3, pt));
  REQUIRE(ray.at_path_length(turn.path_m, pt));
  CHECK(pt.depth_m == Approx(z_turn).epsilon(1e-9));
  for (int k = 0; k <= 1000; ++k) {
    REQUIRE(ray.at_depth(ray.turning_depth_m() * k / 1000.0, pt));
    REQUIRE(finite(pt));
  }
  // Grazing launches in the thermocline profile's mixed layer (speed increasing) turn at once.
  const SvpLayers thermo = mbemu::core::thermocline_svp();
  for (const double deg : {89.0, 89.9, 89.9999}) {
    Ray r;
    REQUIRE(r.init(thermo, Eigen::Vector3d(0.0, 0.0, 1.0), direction(deg2rad(deg), 0.0)));
    REQUIRE(std::isfinite(r.turning_depth_m()));
    REQUIRE(r.at_depth(r.turning_depth_m(), pt));
    CHECK(finite(pt));
    CHECK_FALSE(r.at_depth(r.turning_depth_m() + 0.01, pt));
  }
}

TEST_CASE("Rays at and near the vertical are exact", "[core]") {
  const SvpLayers svp = mbemu::core::munk_svp();
  Ray vertical;
  REQUIRE(vertical.init(svp, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()));
  CHECK(vertical.snell_p_s_per_m() == 0.0);
  // Vertical time: sum of ln(c2 / c1) / g over the layers.
  double t_expect = 0.0;
  const auto z = svp.depth_m();
  const auto c = svp.speed_m_s();
  std::size_t k = 0;
  for (; z[k + 1] <= 1000.0; ++k) t_expect += std::log(c[k + 1] / c[k]) / svp.gradient_per_s()[k];
  const double c_end = svp.speed_at(1000.0);
  t_expect += std::log(c_end / c[k]) / svp.gradient_per_s()[k];
  RayPoint pt;
  REQUIRE(vertical.at_depth(1000.0, pt));
  CHECK(pt.h_m == 0.0);
  CHECK(pt.path_m == Approx(1000.0).epsilon(1e-14));
  CHECK(pt.t_s == Approx(t_expect).epsilon(1e-12));
  CHECK(pt.theta.rad() == 0.0);
  // A tiny angle: tan(theta(z)) ~ theta c(z) / c0, so h ~ theta / c0 * integral of c dz.
  const double tiny = 1e-10;
  Ray near;
  REQUIRE(near.init(svp, Eigen::Vector3d::Zero(), direction(tiny, 0.0)));
  RayPoint q;
  REQUIRE(near.at_depth(1000.0, q));
  REQUIRE(finite(q));
  const double int_c = simpson([&](double d) { return svp.speed_at(d); }, 0.0, 1000.0, 20000);
  CHECK(q.h_m == Approx(tiny / svp.speed_at(0.0) * int_c).epsilon(1e-6));
  CHECK(q.t_s == Approx(t_expect).epsilon(1e-12));
}

TEST_CASE("Near-horizontal rays stay finite and exact", "[core]") {
  const double theta = deg2rad(89.9999);
  const SvpLayers water = SvpLayers::constant(1500.0);
  Ray iso;
  REQUIRE(iso.init(water, Eigen::Vector3d::Zero(), direction(theta, 0.0)));
  RayPoint pt;
  REQUIRE(iso.at_depth(10.0, pt));
  CHECK(pt.h_m == Approx(10.0 * std::tan(theta)).epsilon(1e-9));
  // Speed decreasing with depth (Munk above the axis) bends the ray down: no turning.
  const SvpLayers svp = mbemu::core::munk_svp();
  Ray munk;
  REQUIRE(munk.init(svp, Eigen::Vector3d(0.0, 0.0, 200.0), direction(theta, 0.0)));
  REQUIRE(munk.at_depth(1000.0, pt));
  CHECK(finite(pt));
  CHECK(pt.theta.rad() < theta);
  CHECK_FALSE(munk.init(svp, Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, 0.0)));
  CHECK_FALSE(munk.init(svp, Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, -0.1)));
}

TEST_CASE("Time to point inverts depth to time", "[core]") {
  const int which = GENERATE(0, 1);
  const SvpLayers svp = which == 0 ? mbemu::core::munk_svp() : mbemu::core::thermocline_svp();
  const double theta0 = GENERATE(0.0, 1e-7, deg2rad(20.0), deg2rad(45.0), deg2rad(60.0),
                                 deg2rad(75.0));
  const double z0 = 6.0;
  Ray ray;
  REQUIRE(ray.init(svp, Eigen::Vector3d(0.0, 0.0, z0), direction(theta0, 0.0)));
  for (const double z : {6.5, 20.0, 47.3, 70.0, 500.0, 1234.5, 4000.0, 6000.0}) {
    if (z >= ray.turning_depth_m()) continue;
    RayPoint at_z;
    REQUIRE(ray.at_depth(z, at_z));
    RayPoint at_t;
    REQUIRE(mbemu::core::point_at_time(svp, z0, theta0, at_z.t_s, at_t));
    CHECK(at_t.depth_m == Approx(z).epsilon(1e-9));
    CHECK(at_t.h_m == Approx(at_z.h_m).epsilon(1e-9).margin(1e-9));
    CHECK(at_t.path_m == Approx(at_z.path_m).epsilon(1e-9));
    RayPoint back;
    REQUIRE(ray.at_depth(at_t.depth_m, back));
    CHECK(back.t_s == Approx(at_z.t_s).epsilon(1e-9));
    // Arc length marching lands on the same point.
    RayPoint at_s;
    REQUIRE(ray.at_path_length(at_z.path_m, at_s));
    CHECK(at_s.depth_m == Approx(z).epsilon(1e-9));
    CHECK(at_s.h_m == Approx(at_z.h_m).epsilon(1e-9).margin(1e-9));
    CHECK(at_s.t_s == Approx(at_z.t_s).epsilon(1e-9));
    // The three agree on the arrival angle, held as sine and cosine of unit norm.
    for (const RayPoint* q : {&at_t, &at_s}) {
      CHECK(q->theta.sin == Approx(at_z.theta.sin).epsilon(1e-8).margin(1e-9));
      CHECK(q->theta.cos == Approx(at_z.theta.cos).epsilon(1e-8).margin(1e-9));
      CHECK(std::hypot(q->theta.sin, q->theta.cos) == Approx(1.0).epsilon(1e-12));
    }
    CHECK(at_z.theta.sin == Approx(ray.snell_p_s_per_m() * svp.speed_at(z)).epsilon(1e-12));
  }
}

TEST_CASE("A direction's length does not matter, from tiny to huge", "[core]") {
  const SvpLayers svp = mbemu::core::thermocline_svp();
  const Eigen::Vector3d u = direction(deg2rad(52.0), deg2rad(-33.0));
  Ray unit;
  REQUIRE(unit.init(svp, Eigen::Vector3d(1.0, 2.0, 3.0), u));
  RayPoint want;
  REQUIRE(unit.at_depth(60.0, want));
  for (const double scale : {1e-300, 1e-120, 0.37, 8.0, 1e150, 1e300}) {
    Ray ray;
    REQUIRE(ray.init(svp, Eigen::Vector3d(1.0, 2.0, 3.0), scale * u));
    CHECK(ray.snell_p_s_per_m() == Approx(unit.snell_p_s_per_m()).epsilon(1e-14));
    CHECK(ray.cos_azimuth() == Approx(unit.cos_azimuth()).epsilon(1e-14));
    CHECK(ray.sin_azimuth() == Approx(unit.sin_azimuth()).epsilon(1e-14));
    RayPoint got;
    REQUIRE(ray.at_depth(60.0, got));
    CHECK(got.h_m == Approx(want.h_m).epsilon(1e-13));
    CHECK(got.t_s == Approx(want.t_s).epsilon(1e-13));
  }
  Ray vertical;
  REQUIRE(vertical.init(svp, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 1e-310)));
  CHECK(vertical.snell_p_s_per_m() == 0.0);
}
