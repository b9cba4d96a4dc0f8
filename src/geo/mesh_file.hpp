#pragma once
// Triangle meshes from files (OBJ, STL, PLY, glTF/GLB and the other formats assimp reads),
// for objects on the seabed. The file's coordinates are metres in the object's own frame with
// the file's axes: `z` up (Blender, most CAD exports): x forward, y to port, z up; or `y` up
// (glTF's convention): x forward, y up, z to starboard. The result is in the object frame of
// core/mesh_shapes.hpp (x forward, y starboard, z down). Every scene node's transform is
// applied; points and lines are dropped; vertices at the same position are welded (files often
// split them by normal or texture coordinate), so that closedness can be checked by index.
// Thread safety: reentrant (each call its own importer).

#include <string>

#include "src/core/triangle_mesh.hpp"

namespace mbemu::geo {

enum class MeshUpAxis : unsigned char { z, y };

/// Throws std::runtime_error naming the file (unreadable, no triangles, non-finite vertex).
[[nodiscard]] core::TriangleMesh load_mesh_file(const std::string& path,
                                                MeshUpAxis up = MeshUpAxis::z);

/// Writes a mesh as binary little-endian PLY (float vertices, int32 triangle indices) in the
/// file frame of `up` (the inverse of load_mesh_file's axes). Throws std::runtime_error.
void write_ply(const std::string& path, const core::TriangleMesh& mesh,
               MeshUpAxis up = MeshUpAxis::z);

}  // namespace mbemu::geo
