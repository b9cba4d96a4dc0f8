#pragma once
// A regular grid of seabed depths in a local metric frame, bilinearly interpolated.
// Node (i, j) lies at x = x0_m + i * cell_m (north), y = y0_m + j * cell_m (east); its depth is
// in metres below the water surface (down). NaN marks a no-data node: any cell touching it is a
// hole. Immutable after construction: thread safe to share.

#include <cstddef>
#include <limits>
#include <vector>

namespace mbemu::core {

class HeightField {
 public:
  HeightField() = default;
  /// depth_m holds rows_north * cols_east values, row-major (index i * cols_east + j).
  HeightField(std::size_t rows_north, std::size_t cols_east, double x0_m, double y0_m,
              double cell_m, std::vector<float> depth_m);

  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
  [[nodiscard]] std::size_t cols() const noexcept { return cols_; }
  [[nodiscard]] double x0_m() const noexcept { return x0_m_; }
  [[nodiscard]] double y0_m() const noexcept { return y0_m_; }
  [[nodiscard]] double cell_m() const noexcept { return cell_m_; }
  [[nodiscard]] float node(std::size_t i, std::size_t j) const noexcept {
    return depth_m_[i * cols_ + j];
  }
  [[nodiscard]] const std::vector<float>& nodes() const noexcept { return depth_m_; }
  /// True where (x, y) lies inside the grid's extent.
  [[nodiscard]] bool contains(double x_m, double y_m) const noexcept;
  /// Bilinear depth at (x, y); NaN outside the grid or in a hole.
  [[nodiscard]] double depth_at(double x_m, double y_m) const noexcept;

 private:
  std::size_t rows_ = 0;
  std::size_t cols_ = 0;
  double x0_m_ = 0.0;
  double y0_m_ = 0.0;
  double cell_m_ = 1.0;
  std::vector<float> depth_m_;
};

}  // namespace mbemu::core
