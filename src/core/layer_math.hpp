#pragma once
// Closed forms of a ray inside one constant-gradient layer, written for numerical stability
// (docs/engine.md, "Layer closed forms"). Inputs: Snell parameter p (s/m), the layer's gradient
// g (1/s), depth step dz_m >= 0 between two depths with speeds c1, c2 (m/s) and ray cosines
// cos1, cos2 (cos of the angle from the vertical, >= 0). No division by g or by p: g = 0
// (straight line) and p = 0 (vertical ray) are ordinary inputs. Pure functions, thread safe.

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace mbemu::core::layer {

/// cos(theta) at depth z1 + dz inside a layer from cos1 at z1: cos^2 = cos1^2 - p^2 g dz (c1 + c2)
/// (exact for g = 0, no cancellation of 1 - (p c)^2 for near-horizontal rays); 0 past turning.
[[nodiscard]] inline double cos_theta_from(double p_s_per_m, double g_per_s, double dz_m,
                                           double c1_m_s, double c2_m_s, double cos1) noexcept {
  const double cos2 = cos1 * cos1 - p_s_per_m * p_s_per_m * g_per_s * dz_m * (c1_m_s + c2_m_s);
  return cos2 > 0.0 ? std::sqrt(cos2) : 0.0;
}

/// Horizontal distance (m): dh = p (c1 + c2) dz / (cos1 + cos2), equal to
/// (cos1 - cos2) / (p g) for an arc and dz tan(theta) for a straight line.
[[nodiscard]] inline double dh_m(double p_s_per_m, double dz_m, double c1_m_s, double c2_m_s,
                                 double cos1, double cos2) noexcept {
  const double den = cos1 + cos2;
  return den > 0.0 ? p_s_per_m * (c1_m_s + c2_m_s) * dz_m / den : 0.0;
}

/// log1p(u) / u, continuous at u = 0 (value 1).
[[nodiscard]] inline double log1p_over(double u) noexcept {
  if (std::fabs(u) < 1e-2) {
    // Alternating series to u^8 / 9; the first omitted term u^9 / 10 is below 1e-19.
    return 1.0 +
           u * (-1.0 / 2.0 +
                u * (1.0 / 3.0 +
                     u * (-1.0 / 4.0 +
                          u * (1.0 / 5.0 +
                               u * (-1.0 / 6.0 + u * (1.0 / 7.0 + u * (-1.0 / 8.0 + u / 9.0)))))));
  }
  return std::log1p(u) / u;
}

/// atan2(x, y) / x for y > 0 and small |x / y|, continuous at x = 0 (value 1 / y).
[[nodiscard]] inline double atan2_over(double x, double y) noexcept {
  if (y > 0.0) {
    const double r = x / y;
    if (std::fabs(r) < 1e-2) {
      // Series to r^8 / 9; the first omitted term r^10 / 11 is below 1e-21.
      const double r2 = r * r;
      return (1.0 + r2 * (-1.0 / 3.0 + r2 * (1.0 / 5.0 + r2 * (-1.0 / 7.0 + r2 / 9.0)))) / y;
    }
  }
  return x != 0.0 ? std::atan2(x, y) / x : 1.0 / y;
}

/// One-way travel time (s): |ln(tan(theta2/2) / tan(theta1/2))| / |g| = dz K log1p(u) / u with
/// K = [1 + (c1 + c2) / (c2 cos1 + c1 cos2)] / (c1 (1 + cos2)) and u = g dz K; dz / (c cos)
/// for g = 0.
[[nodiscard]] inline double dt_s(double g_per_s, double dz_m, double c1_m_s, double c2_m_s,
                                 double cos1, double cos2) noexcept {
  if (!(dz_m > 0.0)) return 0.0;
  const double d = c2_m_s * cos1 + c1_m_s * cos2;
  const double k = (1.0 + (c1_m_s + c2_m_s) / d) / (c1_m_s * (1.0 + cos2));
  return dz_m * k * log1p_over(g_per_s * dz_m * k);
}

/// Arc length (m): (theta2 - theta1) / (p g) written as
/// A atan2(x, cos(theta2 - theta1)) / x, A = dz (c1 + c2) / (c2 cos1 + c1 cos2), x = p g A;
/// dz / cos for g = 0.
[[nodiscard]] inline double ds_m(double p_s_per_m, double g_per_s, double dz_m, double c1_m_s,
                                 double c2_m_s, double cos1, double cos2) noexcept {
  if (!(dz_m > 0.0)) return 0.0;
  const double a = dz_m * (c1_m_s + c2_m_s) / (c2_m_s * cos1 + c1_m_s * cos2);
  const double x = p_s_per_m * g_per_s * a;
  const double cos_d = cos1 * cos2 + p_s_per_m * p_s_per_m * c1_m_s * c2_m_s;
  return a * atan2_over(x, cos_d);
}

/// sin(d) / d and (1 - cos d) / d, continuous at d = 0.
inline void arc_factors(double d, double& sin_over, double& one_minus_cos_over) noexcept {
  if (std::fabs(d) < 1e-3) {
    const double d2 = d * d;
    sin_over = 1.0 - d2 / 6.0 * (1.0 - d2 / 20.0);
    one_minus_cos_over = d / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0));
  } else {
    sin_over = std::sin(d) / d;
    one_minus_cos_over = (1.0 - std::cos(d)) / d;
  }
}

/// Depth step (m) after a travel time t_s >= 0 from depth 1 inside one layer, from
/// tan(theta2/2) = tan(theta1/2) exp(g t):
/// dz = c1 (expm1(g t) / g) (1 - q1 q2) / (1 + q2^2), q = tan(theta/2) = p c / (1 + cos).
/// cos2 receives cos(theta2) = (1 - q2^2) / (1 + q2^2) (negative past the turning point).
[[nodiscard]] inline double dz_after_time(double p_s_per_m, double g_per_s, double t_s,
                                          double c1_m_s, double cos1, double& cos2) noexcept {
  const double q1 = p_s_per_m * c1_m_s / (1.0 + cos1);
  double e = 0.0;
  double e_over_g = t_s;
  if (g_per_s != 0.0) {
    e = std::expm1(g_per_s * t_s);
    e_over_g = e / g_per_s;
  }
  const double q2 = q1 + q1 * e;
  const double q22 = q2 * q2;
  cos2 = (1.0 - q22) / (1.0 + q22);
  return c1_m_s * e_over_g * (1.0 - q1 * q2) / (1.0 + q22);
}

/// One layer step by the branch-free series forms: log1p(u)/u and atan(r)/r by their
/// series (exact to 1e-19 for |u|, |r| < 1e-2), one division for the four denominators. `range`
/// = max(|u|, |r|): where it reaches 1e-2 the caller must use step() instead. p2 = p^2. Written
/// so that loops over layers or over rays vectorise.
struct SeriesStep {
  double dh_m, dt_s, ds_m, range;
};
[[nodiscard]] inline SeriesStep series_step(double p_s_per_m, double p2, double g_per_s,
                                            double dz_m, double c1, double c2, double cos1,
                                            double cos2) noexcept {
  const double sum_c = c1 + c2;
  const double d = c2 * cos1 + c1 * cos2;
  const double e = cos1 + cos2;
  const double f = c1 * (1.0 + cos2);
  const double cos_d = cos1 * cos2 + p2 * c1 * c2;
  const double de = d * e;
  const double def = de * f;
  const double inv_all = 1.0 / (def * cos_d);
  const double inv_cos_d = inv_all * def;
  const double inv_def = inv_all * cos_d;
  const double inv_f = inv_def * de;
  const double inv_de = inv_def * f;
  const double inv_e = inv_de * d;
  const double inv_d = inv_de * e;
  SeriesStep out{};
  out.dh_m = p_s_per_m * sum_c * dz_m * inv_e;
  const double k = (1.0 + sum_c * inv_d) * inv_f;
  const double u = g_per_s * dz_m * k;
  const double lu =
      1.0 +
      u * (-1.0 / 2.0 +
           u * (1.0 / 3.0 +
                u * (-1.0 / 4.0 +
                     u * (1.0 / 5.0 +
                          u * (-1.0 / 6.0 + u * (1.0 / 7.0 + u * (-1.0 / 8.0 + u / 9.0)))))));
  out.dt_s = dz_m * k * lu;
  const double a = dz_m * sum_c * inv_d;
  const double r = p_s_per_m * g_per_s * a * inv_cos_d;
  const double r2 = r * r;
  out.ds_m =
      a * (1.0 + r2 * (-1.0 / 3.0 + r2 * (1.0 / 5.0 + r2 * (-1.0 / 7.0 + r2 / 9.0)))) * inv_cos_d;
  out.range = std::max(std::fabs(u), std::fabs(r));
  return out;
}

/// Horizontal distance, time and arc length of one layer step at once (the same closed forms
/// as dh_m, dt_s and ds_m): the series forms where they hold, the exact functions elsewhere.
struct Step {
  double dh_m, dt_s, ds_m;
};
[[nodiscard]] inline Step step(double p_s_per_m, double g_per_s, double dz_m, double c1_m_s,
                               double c2_m_s, double cos1, double cos2) noexcept {
  if (!(dz_m > 0.0)) return {0.0, 0.0, 0.0};
  const SeriesStep st = series_step(p_s_per_m, p_s_per_m * p_s_per_m, g_per_s, dz_m, c1_m_s,
                                    c2_m_s, cos1, cos2);
  if (st.range < 1e-2) return {st.dh_m, st.dt_s, st.ds_m};
  return {st.dh_m, dt_s(g_per_s, dz_m, c1_m_s, c2_m_s, cos1, cos2),
          ds_m(p_s_per_m, g_per_s, dz_m, c1_m_s, c2_m_s, cos1, cos2)};
}

/// The same closed forms as step() for a run of layers at once, written without branches so
/// that the compiler vectorises the loop: series_step() for every layer, and layers where |u| or
/// |r| reaches 1e-2 are recomputed by step() afterwards.
/// Arrays hold m + 1 boundaries (index 0 = the top of the first layer); g[i] is the gradient
/// below boundary i; dz > 0 and cos[i] + cos[i+1] > 0 for every layer. range is scratch (m).
inline void steps(std::size_t m, double p_s_per_m, const double* z_m, const double* c_m_s,
                  const double* cos, const double* g_per_s, double* dh_m, double* dt_s,
                  double* ds_m, double* range) noexcept {
  const double p2 = p_s_per_m * p_s_per_m;
  for (std::size_t i = 0; i < m; ++i) {
    const SeriesStep st = series_step(p_s_per_m, p2, g_per_s[i], z_m[i + 1] - z_m[i], c_m_s[i],
                                      c_m_s[i + 1], cos[i], cos[i + 1]);
    dh_m[i] = st.dh_m;
    dt_s[i] = st.dt_s;
    ds_m[i] = st.ds_m;
    range[i] = st.range;
  }
  // Layers outside the series' range (strong gradients, long layers): the exact functions.
  for (std::size_t i = 0; i < m; ++i) {
    if (range[i] >= 1e-2) {
      const Step st = step(p_s_per_m, g_per_s[i], z_m[i + 1] - z_m[i], c_m_s[i], c_m_s[i + 1],
                           cos[i], cos[i + 1]);
      dh_m[i] = st.dh_m;
      dt_s[i] = st.dt_s;
      ds_m[i] = st.ds_m;
    }
  }
}

}  // namespace mbemu::core::layer
