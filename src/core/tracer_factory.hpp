#pragma once
// Builds a terrain tracer by method name: "hasrm" (the engine's method), "dasrm" (KD-tree
// distance-aided marching on the triangulated seabed), "bvh" (the fixed-step BVH + AABB
// baseline, 20 m steps) or "embree" (20 m chords in 16-ray packets over Embree 3's BVH, when
// built with Embree). All follow the same hit/miss conventions (docs/engine.md).
// Construction cost: HASRM builds its pyramid, DASRM a KD-tree, BVH and Embree a hierarchy
// (over the field's triangles). Thread safe (no shared state).

#include <array>
#include <memory>
#include <string>
#include <string_view>

#include "src/core/height_field.hpp"
#include "src/core/tracer.hpp"

namespace mbemu::core {

/// The method names make_tracer accepts: the engine's, the paper's baselines and, where Embree
/// was found at build time (MBEMU_HAVE_EMBREE), "embree" (the Embree chord caster).
#if defined(MBEMU_HAVE_EMBREE)
inline constexpr std::array<std::string_view, 4> kTracerMethods = {"hasrm", "dasrm", "bvh",
                                                                   "embree"};
#else
inline constexpr std::array<std::string_view, 3> kTracerMethods = {"hasrm", "dasrm", "bvh"};
#endif
/// The names of kTracerMethods joined by ", " (for messages).
[[nodiscard]] std::string tracer_method_list();

/// Throws std::invalid_argument for an unknown method name (naming the valid ones) or a null
/// field.
[[nodiscard]] std::unique_ptr<Tracer> make_tracer(std::string_view method,
                                                  std::shared_ptr<const HeightField> field);

}  // namespace mbemu::core
