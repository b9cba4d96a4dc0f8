#pragma once
// The min-depth pyramid of a height field (hasrm.md, "Terrain"; paper section 2.3).
// Level 0 is the field's bilinear cells: cell (i, j) spans nodes i..i+1, j..j+1 and its bound is
// the shallowest of its 4 corners (computed on the fly, not stored). Level L >= 1 cell (I, J)
// covers level-0 cells [I 2^L, (I+1) 2^L) x [J 2^L, (J+1) 2^L) (clipped at the grid's edge) and
// stores the minimum of its 2 x 2 children, i.e. the shallowest node of its whole footprint
// including the nodes on its far edges. A bilinear cell never rises above its shallowest corner,
// so a level value bounds the surface over the footprint from above (never deeper than it).
// A cell with a no-data corner (a hole cell) is unknown seabed from the hole top down (the
// shallowest valid node of the whole grid, hole_top_depth_m): its bound is that depth, which is
// no deeper than any node, so every level above stays a valid bound; -infinity ("must descend")
// when the grid has no valid node at all. Depths in metres (down). Storage: floats, about 1/3 of the node grid.
// Immutable after construction: thread safe to share.

#include <cstddef>
#include <limits>
#include <vector>

#include "src/core/height_field.hpp"
#include "src/core/hole_map.hpp"

namespace mbemu::core {

class MinPyramid {
 public:
  explicit MinPyramid(const HeightField& field);

  /// Number of levels including level 0; the top level has a single cell.
  [[nodiscard]] std::size_t levels() const noexcept { return rows_.size(); }
  /// Cells along north / east at a level.
  [[nodiscard]] std::size_t rows(std::size_t level) const noexcept { return rows_[level]; }
  [[nodiscard]] std::size_t cols(std::size_t level) const noexcept { return cols_[level]; }
  /// Upper bound (shallowest depth, m) of the surface over cell (i, j) of a level; hole cells
  /// count as seabed at hole_top_m().
  [[nodiscard]] float bound(std::size_t level, std::size_t i, std::size_t j) const noexcept {
    if (level == 0) return cell_min(i, j);
    return values_[offset_[level] + i * cols_[level] + j];
  }
  /// Level-0 bound: the shallowest corner of bilinear cell (i, j), hole_top_m() in a hole.
  [[nodiscard]] float cell_min(std::size_t i, std::size_t j) const noexcept;
  /// True when level-0 cell (i, j) has a no-data corner.
  [[nodiscard]] bool is_hole(std::size_t i, std::size_t j) const noexcept;
  /// Where unknown seabed in a hole cell may start (m, down): the shallowest valid node of the
  /// grid, rounded to float towards the surface; -infinity when no node is valid.
  [[nodiscard]] float hole_top_m() const noexcept { return hole_top_m_; }
  /// Bytes held by the levels above 0 (the terrain itself is the field's).
  [[nodiscard]] std::size_t memory_bytes() const noexcept {
    return values_.capacity() * sizeof(float);
  }
  [[nodiscard]] const HeightField& field() const noexcept { return *field_; }

 private:
  const HeightField* field_;
  float hole_top_m_;
  std::vector<std::size_t> rows_;
  std::vector<std::size_t> cols_;
  std::vector<std::size_t> offset_;  ///< start of each level >= 1 in values_
  std::vector<float> values_;
};

}  // namespace mbemu::core
