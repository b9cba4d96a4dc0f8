#include "src/geo/mesh_file.hpp"

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace mbemu::geo {
namespace {

/// File axes to the object frame (forward, starboard, down) and back.
Eigen::Vector3d from_file(const aiVector3D& p, MeshUpAxis up) {
  if (up == MeshUpAxis::y) return {p.x, p.z, -p.y};
  return {p.x, -p.y, -p.z};
}
Eigen::Vector3d to_file(const Eigen::Vector3d& p, MeshUpAxis up) {
  if (up == MeshUpAxis::y) return {p.x(), -p.z(), p.y()};
  return {p.x(), -p.y(), -p.z()};
}

struct PositionHash {
  std::size_t operator()(const std::array<double, 3>& p) const noexcept {
    std::size_t h = 0;
    for (double c : p) h = h * 1'000'003U ^ std::hash<double>{}(c == 0.0 ? 0.0 : c);
    return h;
  }
};

}  // namespace

core::TriangleMesh load_mesh_file(const std::string& path, MeshUpAxis up) {
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (scene == nullptr)
    throw std::runtime_error("mesh file " + path + ": " + importer.GetErrorString());
  std::vector<Eigen::Vector3d> vertices;
  std::vector<core::TriangleIndices> triangles;
  std::unordered_map<std::array<double, 3>, std::uint32_t, PositionHash> welded;
  std::vector<std::uint32_t> remap;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    remap.assign(mesh->mNumVertices, 0);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const Eigen::Vector3d p = from_file(mesh->mVertices[v], up);
      if (!p.allFinite())
        throw std::runtime_error("mesh file " + path + ": vertex " + std::to_string(v) +
                                 " is not finite");
      const auto [it, fresh] =
          welded.try_emplace({p.x(), p.y(), p.z()}, static_cast<std::uint32_t>(vertices.size()));
      if (fresh) vertices.push_back(p);
      remap[v] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      const core::TriangleIndices t = {remap[face.mIndices[0]], remap[face.mIndices[1]],
                                       remap[face.mIndices[2]]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // degenerate after welding
      triangles.push_back(t);
    }
  }
  if (triangles.empty()) throw std::runtime_error("mesh file " + path + ": no triangles");
  return core::TriangleMesh(std::move(vertices), std::move(triangles));
}

void write_ply(const std::string& path, const core::TriangleMesh& mesh, MeshUpAxis up) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "ply\nformat binary_little_endian 1.0\ncomment mbemu object mesh, metres\n"
      << "element vertex " << mesh.vertex_count() << "\nproperty float x\nproperty float y\n"
      << "property float z\nelement face " << mesh.triangle_count()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little endian");
  for (const Eigen::Vector3d& v : mesh.vertices()) {
    const Eigen::Vector3d p = to_file(v, up);
    const float f[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z())};
    out.write(reinterpret_cast<const char*>(f), sizeof f);
  }
  for (const core::TriangleIndices& t : mesh.triangles()) {
    const unsigned char n = 3;
    const std::int32_t i[3] = {static_cast<std::int32_t>(t[0]), static_cast<std::int32_t>(t[1]),
                               static_cast<std::int32_t>(t[2])};
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(i), sizeof i);
  }
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace mbemu::geo
