#pragma once
// Builds a terrain tracer by method name: "hasrm" (the engine's method), "dasrm" (KD-tree
// distance-aided marching on the triangulated seabed) or "bvh" (the fixed-step BVH + AABB
// baseline, 20 m steps). All three follow the same hit/miss conventions (docs/engine.md).
// Construction cost: HASRM builds its pyramid, DASRM a KD-tree, BVH a hierarchy (both over the
// field's triangles). Thread safe (no shared state).

#include <array>
#include <memory>
#include <string_view>

#include "src/core/height_field.hpp"
#include "src/core/tracer.hpp"

namespace mbemu::core {

/// The method names make_tracer accepts, fastest first.
inline constexpr std::array<std::string_view, 3> kTracerMethods = {"hasrm", "dasrm", "bvh"};

/// Throws std::invalid_argument for an unknown method name (naming the valid ones) or a null
/// field.
[[nodiscard]] std::unique_ptr<Tracer> make_tracer(std::string_view method,
                                                  std::shared_ptr<const HeightField> field);

}  // namespace mbemu::core
