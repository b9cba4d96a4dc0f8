#include "src/core/embree_tracer.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>
#include <embree3/rtcore.h>

#include "src/core/arc_march.hpp"

namespace mbemu::core {

namespace {

constexpr std::size_t kLanes = RayBundle::kMaxRays;
static_assert(kLanes == 16, "one bundle is one rtcIntersect16 packet");
/// Each chord is cast from this fraction of its length behind its start to its end, so that a
/// surface exactly at a shared end point is found by the next chord if Embree's float rounding
/// misses it at this one's end (2 mm on a 20 m chord, well above that rounding).
constexpr double kOverlap = 1e-4;

TriangleMesh mesh_of(const std::shared_ptr<const HeightField>& field) {
  if (!field) throw std::invalid_argument("EmbreeTracer: null height field");
  return TriangleMesh::from_height_field(*field);
}

double checked_chord(double chord_m) {
  if (!(chord_m > 0.0)) throw std::invalid_argument("EmbreeTracer: chord_m must be > 0");
  return chord_m;
}

/// Embree's memory monitor: the net bytes the device allocated (its BVH, build scratch).
bool count_bytes(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<std::atomic<std::int64_t>*>(user)->fetch_add(bytes, std::memory_order_relaxed);
  return true;
}

}  // namespace

struct EmbreeTracer::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::atomic<std::int64_t> allocated_bytes{0};
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

/// One bundle's march state, lane by lane, and the packet Embree fills.
class EmbreeScratch final : public BundledScratch {
 public:
  struct Lane {
    bool active = false;
    MarchLimits limits;
    double s_m = 0.0;   ///< arc length at the chord's start
    double sb_m = 0.0;  ///< and at its end
    bool turns = false; ///< the ray turns within this chord
    RayPoint pa, pb;
    Eigen::Vector3d wa, wb;
  };
  std::array<Lane, kLanes> lanes;
  alignas(64) RTCRayHit16 packet;
  alignas(64) std::array<int, kLanes> valid{};
  EmbreeStats stats;
};

}  // namespace

EmbreeTracer::EmbreeTracer(std::shared_ptr<const HeightField> field, double chord_m)
    : field_(std::move(field)), mesh_(mesh_of(field_)), chord_m_(checked_chord(chord_m)),
      embree_(std::make_unique<Embree>()) {
  holes_ = HoleMap(*field_);
  origin_ned_ = mesh_.empty() ? Eigen::Vector3d::Zero()
                              : Eigen::Vector3d(0.5 * (mesh_.bounds_lo() + mesh_.bounds_hi()));
  Embree& e = *embree_;
  e.device = rtcNewDevice(nullptr);
  if (!e.device) throw std::runtime_error("EmbreeTracer: rtcNewDevice failed");
  rtcSetDeviceMemoryMonitorFunction(e.device, count_bytes, &e.allocated_bytes);
  e.scene = rtcNewScene(e.device);
  if (!e.scene) throw std::runtime_error("EmbreeTracer: rtcNewScene failed");
  rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(e.scene, RTC_SCENE_FLAG_ROBUST);
  if (!mesh_.empty()) {
    RTCGeometry geom = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const auto vertices = mesh_.vertices();
    const auto triangles = mesh_.triangles();
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
    auto* ib = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(std::uint32_t), triangles.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      throw std::runtime_error("EmbreeTracer: cannot allocate the geometry buffers");
    }
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      const Eigen::Vector3d p = vertices[v] - origin_ned_;
      vb[3 * v + 0] = static_cast<float>(p.x());
      vb[3 * v + 1] = static_cast<float>(p.y());
      vb[3 * v + 2] = static_cast<float>(p.z());
    }
    for (std::size_t t = 0; t < triangles.size(); ++t)
      for (std::size_t k = 0; k < 3; ++k) ib[3 * t + k] = triangles[t][k];
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(e.scene, geom);
    rtcReleaseGeometry(geom);
  }
  // The buffers are counted by the monitor too: what is left after the build is BVH + buffers.
  const std::int64_t before = e.allocated_bytes.load();
  rtcCommitScene(e.scene);
  if (rtcGetDeviceError(e.device) != RTC_ERROR_NONE)
    throw std::runtime_error("EmbreeTracer: the scene build failed");
  buffer_bytes_ = static_cast<std::size_t>(std::max<std::int64_t>(0, before));
  bvh_bytes_ = static_cast<std::size_t>(std::max<std::int64_t>(0, e.allocated_bytes.load() - before));
}

EmbreeTracer::~EmbreeTracer() = default;

EmbreeStats EmbreeTracer::stats(const TraceScratch& scratch) noexcept {
  return static_cast<const EmbreeScratch&>(scratch).stats;
}

std::unique_ptr<TraceScratch> EmbreeTracer::make_scratch() const {
  return std::make_unique<EmbreeScratch>();
}

Hit EmbreeTracer::march(const Ray& ray, BundledScratch& scratch) const noexcept {
  // Not reached through trace()/trace_many() (march_bundle is overridden); kept for the
  // interface: the ray is traced as a bundle of one in lane 0.
  scratch.rays[0] = ray;
  Hit hit;
  march_bundle(1, &hit, scratch);
  return hit;
}

void EmbreeTracer::march_bundle(std::size_t count, Hit* hits,
                                BundledScratch& scratch) const noexcept {
  auto& sc = static_cast<EmbreeScratch&>(scratch);
  sc.stats = EmbreeStats{};
  const double z_bottom_m = mesh_.bounds_hi().z();
  // The first chord generated holds the point chord_m above the shallowest vertex: the
  // fixed-step caster's D_limit rule would test no chord above it.
  const double z_first_m = mesh_.bounds_lo().z() - chord_m_;
  std::size_t active = 0;
  for (std::size_t k = 0; k < count; ++k) {
    EmbreeScratch::Lane& lane = sc.lanes[k];
    const Ray& ray = sc.rays[k];
    hits[k] = Hit{};  // out_of_grid, NaN fields
    lane.active = false;
    if (!ray.valid() || !begin_march(mesh_, field_.get(), holes_, ray, lane.limits, hits[k]))
      continue;
    lane.s_m = 0.0;
    RayPoint first;
    // Closed form: the arc length at z_first_m, rounded down to the chord grid (the same
    // chords as the fixed-step caster). A ray that turns above it is marched from its start.
    if (ray.start_depth_m() < z_first_m && ray.at_depth(z_first_m, first))
      lane.s_m = std::floor(first.path_m / chord_m_) * chord_m_;
    if (!ray.at_path_length(lane.s_m, lane.pa)) {
      hits[k].status = HitStatus::turned;
      continue;
    }
    if (!lane.limits.inside(lane.pa.h_m)) {  // left the grid or over a hole above the terrain
      hits[k].status = lane.limits.status_at(lane.pa.h_m);
      continue;
    }
    lane.wa = ray.position(lane.pa);
    lane.active = true;
    ++active;
  }

  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RTCRayHit16& packet = sc.packet;
  while (active > 0) {
    // Next chord of every undecided ray.
    for (std::size_t k = 0; k < kLanes; ++k) {
      sc.valid[k] = 0;
      if (k >= count || !sc.lanes[k].active) continue;
      EmbreeScratch::Lane& lane = sc.lanes[k];
      if (!next_chord_end(sc.rays[k], lane.s_m, chord_m_, lane.sb_m, lane.pb, lane.turns)) {
        hits[k].status = HitStatus::turned;
        lane.active = false;
        --active;
        continue;
      }
      lane.wb = sc.rays[k].position(lane.pb);
      const Eigen::Vector3d chord = lane.wb - lane.wa;
      const Eigen::Vector3d o = lane.wa - kOverlap * chord - origin_ned_;
      const Eigen::Vector3d d = (1.0 + kOverlap) * chord;
      packet.ray.org_x[k] = static_cast<float>(o.x());
      packet.ray.org_y[k] = static_cast<float>(o.y());
      packet.ray.org_z[k] = static_cast<float>(o.z());
      packet.ray.dir_x[k] = static_cast<float>(d.x());
      packet.ray.dir_y[k] = static_cast<float>(d.y());
      packet.ray.dir_z[k] = static_cast<float>(d.z());
      packet.ray.tnear[k] = 0.0F;
      packet.ray.tfar[k] = 1.0F;
      packet.ray.time[k] = 0.0F;
      packet.ray.mask[k] = 0xFFFFFFFFU;
      packet.ray.id[k] = static_cast<unsigned>(k);
      packet.ray.flags[k] = 0;
      packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      sc.valid[k] = -1;
      ++sc.stats.chords;
    }
    if (active == 0) break;
    ++sc.stats.packets;
    rtcIntersect16(sc.valid.data(), embree_->scene, &context, &packet);

    // Decide each ray from its chord: a hit (refined on the arc), a miss status, or on.
    for (std::size_t k = 0; k < count; ++k) {
      if (sc.valid[k] == 0) continue;
      EmbreeScratch::Lane& lane = sc.lanes[k];
      const Ray& ray = sc.rays[k];
      Hit& hit = hits[k];
      if (packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) {
        lane.active = false;
        --active;
        const double f = std::clamp(
            static_cast<double>(packet.ray.tfar[k]) * (1.0 + kOverlap) - kOverlap, 0.0, 1.0);
        const std::uint32_t tri = packet.hit.primID[k];
        const Eigen::Vector3d chord = lane.wb - lane.wa;
        const Eigen::Vector3d& v0 = mesh_.vertex(tri, 0);
        const Eigen::Vector3d normal = (mesh_.vertex(tri, 1) - v0).cross(mesh_.vertex(tri, 2) - v0);
        if (field_ && chord.dot(normal) < 0.0) {  // under the seabed through a hole
          const Eigen::Vector3d p = lane.wa + f * chord;
          hit.status = status_beneath_terrain(field_.get(), p.x(), p.y());
          continue;
        }
        RayPoint ph;
        refine_on_arc(ray, v0, normal, lane.s_m, lane.wa, lane.sb_m, lane.wb, lane.pb, f, ph);
        if (!lane.limits.inside(ph.h_m)) {  // past the grid's edge or over a hole first
          hit.status = lane.limits.status_at(ph.h_m);
          continue;
        }
        hit.status = HitStatus::hit;
        hit.p_ned = ray.position(ph);
        hit.t_oneway_s = ph.t_s;
        hit.path_m = ph.path_m;
        hit.theta = ph.theta;
        continue;
      }
      HitStatus miss = HitStatus::hit;  // "none yet"
      if (lane.turns)
        miss = HitStatus::turned;
      else if (!lane.limits.inside(lane.pb.h_m))
        miss = lane.limits.status_at(lane.pb.h_m);
      else if (lane.pb.depth_m > z_bottom_m)
        miss = status_beneath_terrain(field_.get(), lane.wb.x(), lane.wb.y());
      if (miss != HitStatus::hit) {
        hit.status = miss;
        lane.active = false;
        --active;
        continue;
      }
      lane.s_m = lane.sb_m;
      lane.pa = lane.pb;
      lane.wa = lane.wb;
    }
  }
}

}  // namespace mbemu::core
