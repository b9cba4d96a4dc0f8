#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "src/sim/beam_fan.hpp"
#include "src/sim/frames.hpp"

using namespace mbemu::sim;

TEST_CASE("C_b^n follows the sign conventions of roll, pitch and heading", "[sim]") {
  const double a = deg2rad(10.0);
  // Roll positive starboard down: the starboard axis gains a downward component.
  CHECK((body_to_ned(a, 0, 0) * Eigen::Vector3d::UnitY()).z() == Approx(std::sin(a)));
  // Pitch positive bow up: the forward axis points up (negative down).
  CHECK((body_to_ned(0, a, 0) * Eigen::Vector3d::UnitX()).z() == Approx(-std::sin(a)));
  // Heading clockwise from north: forward turns east.
  CHECK((body_to_ned(0, 0, a) * Eigen::Vector3d::UnitX()).y() == Approx(std::sin(a)));
  // Z-Y-X composition, against Eigen's angle-axis rotations.
  const double r = 0.1, p = -0.2, h = 2.5;
  const Eigen::Matrix3d ref = (Eigen::AngleAxisd(h, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  CHECK((body_to_ned(r, p, h) - ref).norm() < 1e-12);
}

TEST_CASE("Surface and NED frames convert both ways", "[sim]") {
  const Eigen::Vector3d v(3.0, -4.0, 5.0);
  const double h = deg2rad(123.0);
  CHECK((surface_to_ned(ned_to_surface(v, h), h) - v).norm() < 1e-12);
  // Heading east: forward is east.
  const Eigen::Vector3d east(0.0, 1.0, 0.0);
  CHECK(ned_to_surface(east, deg2rad(90.0)).x() == Approx(1.0));
}

TEST_CASE("Angles wrap into their ranges", "[sim]") {
  CHECK(wrap_360_deg(-1.0) == Approx(359.0));
  CHECK(wrap_360_deg(720.5) == Approx(0.5));
  CHECK(wrap_180_deg(190.0) == Approx(-170.0));
  CHECK(wrap_180_deg(-180.0) == Approx(-180.0));
}

TEST_CASE("A transmit plane and a receive cone meet along the steered direction", "[sim]") {
  const double along = GENERATE(0.0, 0.05, -0.1);
  const double across = GENERATE(0.0, 0.4, -1.1);
  Eigen::Vector3d u;
  REQUIRE(PlaneCone(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY())
              .direction(std::sin(along), std::sin(across), u));
  CHECK((u - steered_direction(along, across)).norm() < 1e-12);
  // With rotated, non-orthogonal axes the conditions still hold.
  const Eigen::Matrix3d c = body_to_ned(0.1, 0.05, 1.0);
  const Eigen::Vector3d a = c * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d b = (c * Eigen::Vector3d(0.05, 1.0, 0.0)).normalized();
  REQUIRE(PlaneCone(a, b).direction(std::sin(along), std::sin(across), u));
  CHECK(u.norm() == Approx(1.0));
  CHECK(u.dot(a) == Approx(std::sin(along)).margin(1e-12));
  CHECK(u.dot(b) == Approx(std::sin(across)).margin(1e-12));
  CHECK(u.z() > 0.0);
  // Parallel axes have no solution, nor has a cone that misses the plane.
  CHECK_FALSE(PlaneCone(a, a).direction(0.0, 0.0, u));
  CHECK_FALSE(PlaneCone(a, b).direction(0.9, 0.9, u));
}

TEST_CASE("Equidistant beams are evenly spaced on a flat seabed, equiangular in angle", "[sim]") {
  const auto ed = beam_angles_rad(11, deg2rad(60.0), BeamSpacing::equidistant);
  const auto ea = beam_angles_rad(11, deg2rad(60.0), BeamSpacing::equiangular);
  REQUIRE(ed.size() == 11);
  CHECK(ed.front() == Approx(-deg2rad(60.0)));
  CHECK(ed.back() == Approx(deg2rad(60.0)));
  const double step = std::tan(ed[1]) - std::tan(ed[0]);
  for (std::size_t i = 1; i < ed.size(); ++i) {
    CHECK(std::tan(ed[i]) - std::tan(ed[i - 1]) == Approx(step));
    CHECK(ea[i] - ea[i - 1] == Approx(deg2rad(12.0)));
  }
}

TEST_CASE("Rays cover the beam's cone with the axis first", "[sim]") {
  const int n = GENERATE(1, 2, 4, 25, 400);
  const auto rays = ray_offsets(n, 0.01, 0.02);
  // n = 1: the axis alone; else the axis (share 0, for phase detection) and n fan rays.
  REQUIRE(rays.size() == static_cast<std::size_t>(n == 1 ? 1 : n + 1));
  CHECK(rays[0].along_rad == 0.0);
  CHECK(rays[0].across_rad == 0.0);
  CHECK(rays[0].weight == 1.0);
  CHECK(rays[0].share == (n == 1 ? 1.0 : 0.0));
  double shares = 0.0;
  for (const RayOffset& r : rays) {
    const double e = std::pow(r.along_rad / 0.01, 2) + std::pow(r.across_rad / 0.02, 2);
    CHECK(e <= 1.0 + 1e-12);
    CHECK(r.weight == Approx(std::exp(-2.0 * std::log(2.0) * e)));
    shares += r.share;
  }
  CHECK(std::fabs(shares - 1.0) < 1e-12);
}

TEST_CASE("For every ray count 1 to 400 the fan's mean direction and second moment are the "
          "cone's",
          "[sim]") {
  // The cone: the uniform disc in units of the half widths. Mean (0, 0); second moment 1/4 along
  // and across, no cross term (mean squared radius 1/2). One ray cannot have a spread (n = 1:
  // the axis), two can only have the disc's mean squared radius; from three on, all of it.
  const double ha = 0.01, hc = 0.02;
  int mismatches = 0;
  for (int n = 1; n <= 400; ++n) {
    const auto rays = ray_offsets(n, ha, hc);
    double m_a = 0, m_c = 0, m_aa = 0, m_cc = 0, m_ac = 0;
    for (const RayOffset& r : rays) {
      const double a = r.along_rad / ha, c = r.across_rad / hc;
      m_a += r.share * a;
      m_c += r.share * c;
      m_aa += r.share * a * a;
      m_cc += r.share * c * c;
      m_ac += r.share * a * c;
    }
    bool ok = std::fabs(m_a) < 1e-12 && std::fabs(m_c) < 1e-12;
    if (n >= 2) ok = ok && std::fabs(m_aa + m_cc - 0.5) < 1e-12;
    if (n >= 3) ok = ok && std::fabs(m_aa - 0.25) < 1e-12 && std::fabs(m_cc - 0.25) < 1e-12 &&
                     std::fabs(m_ac) < 1e-12;
    if (!ok) {
      ++mismatches;
      INFO("n = " << n << ": mean (" << m_a << ", " << m_c << "), second moment (" << m_aa << ", "
                  << m_cc << ", " << m_ac << ")");
      CHECK(ok);
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("Fan rings hold every ray, at least three a ring from three rays on", "[sim]") {
  for (std::size_t n = 1; n <= 400; ++n) {
    const auto rings = fan_rings(n);
    std::size_t sum = 0, smallest = n;
    for (const std::size_t m : rings) {
      sum += m;
      smallest = std::min(smallest, m);
    }
    INFO("n = " << n);
    CHECK(sum == n);
    if (n >= 3) CHECK(smallest >= 3);
  }
}
