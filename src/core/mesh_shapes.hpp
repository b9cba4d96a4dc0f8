#pragma once
// Closed triangle meshes of simple shapes in an object's own frame, the rigid transform that
// places a mesh in the grid frame, and the closedness check every object mesh must pass.
// Object frame: body forward-right-down (x along the object's length, y to starboard, z down),
// metres. Every mesh here is closed (each edge shared by exactly two triangles) with outward
// winding (counter-clockwise seen from outside in a right-handed x-y-z frame).
// Pure functions; thread safe.

#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

/// A box length_m (x) by width_m (y) by height_m, origin at the centre of its bottom face: the
/// bottom at z = 0, the top at z = -height_m. Throws std::invalid_argument for sizes <= 0.
[[nodiscard]] TriangleMesh box_mesh(double length_m, double width_m, double height_m);

/// A sphere of radius_m centred on the origin: an icosahedron subdivided `subdivisions` times
/// (0..6; 20 * 4^n triangles), vertices on the sphere. Throws std::invalid_argument for a
/// radius <= 0 or subdivisions outside 0..6.
[[nodiscard]] TriangleMesh sphere_mesh(double radius_m, int subdivisions = 3);

/// A closed tube of radius_m around a polyline axis (grid frame, >= 2 points, consecutive points
/// apart horizontally), with flat end caps. Each cross-section is a `sides`-gon in the vertical
/// plane across the axis's horizontal direction there (the mean of its two segments), vertex 0
/// on top (radius_m above the axis point). Throws std::invalid_argument for bad sizes or
/// coincident points.
[[nodiscard]] TriangleMesh tube_mesh(std::span<const Eigen::Vector3d> axis_ned, double radius_m,
                                     int sides = 16);

/// The mesh with every vertex p replaced by R * p + t (R a rotation; scale it first if needed).
[[nodiscard]] TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Matrix3d& R,
                                       const Eigen::Vector3d& t);

/// Edges (undirected vertex pairs) not shared by exactly two triangles: 0 for a closed mesh.
/// Vertices are compared by index: weld duplicates before asking (mesh_file.hpp does).
[[nodiscard]] std::size_t open_edge_count(const TriangleMesh& mesh);

}  // namespace mbemu::core
