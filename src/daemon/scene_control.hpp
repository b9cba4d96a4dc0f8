#pragma once
// The scene the sonar traces, switched at run time: objects shown, hidden or moved
// (ControlState::objects) get a new scene built on this class's own thread, off the ping path;
// the ping worker picks it up between pings (take_ready) and swaps a shared_ptr. A moved object
// is placed again (its tracer rebuilt) at its configured position plus the offset; shown and
// hidden objects reuse their tracers. A move that cannot be placed (off the terrain) is logged
// and counted, and that object stays where it was.
// Thread safety: request() and take_ready() from one thread (the ping worker); the builder
// thread is internal. Construction and destruction on any thread.

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "src/core/tracer.hpp"
#include "src/daemon/control.hpp"
#include "src/geo/terrain.hpp"
#include "src/sim/scene_objects.hpp"

namespace mbemu::daemon {

class SceneControl {
 public:
  using Objects = std::array<ObjectControl, kMaxObjects>;

  /// `objects` placed at their configured positions (sim::place_all). Throws what
  /// sim::make_scene throws.
  SceneControl(std::shared_ptr<const geo::Terrain> terrain,
               std::shared_ptr<const core::Tracer> terrain_tracer,
               std::vector<sim::PlacedObject> objects);
  ~SceneControl();
  SceneControl(const SceneControl&) = delete;
  SceneControl& operator=(const SceneControl&) = delete;

  /// The scene of the configured visibility.
  [[nodiscard]] std::shared_ptr<const core::Tracer> initial() const noexcept { return initial_; }
  /// Asks for the scene of `wanted` (the first object_count entries) when it differs from the
  /// last request. Never blocks on a build, never allocates; the newest request wins.
  void request(const Objects& wanted) noexcept;
  /// The newest scene built since the last call, or null.
  [[nodiscard]] std::shared_ptr<const core::Tracer> take_ready() noexcept;

  /// Scenes built, and object moves refused (off the terrain), since start.
  [[nodiscard]] std::uint64_t builds() const noexcept { return builds_.load(); }
  [[nodiscard]] std::uint64_t moves_refused() const noexcept { return refused_.load(); }

 private:
  void run();
  void build(const Objects& wanted);

  std::shared_ptr<const geo::Terrain> terrain_;
  std::shared_ptr<const core::Tracer> terrain_tracer_;
  std::vector<sim::ObjectSpec> configured_;     // as configured (builder thread reads only)
  std::vector<sim::PlacedObject> placed_;       // builder thread only
  std::vector<ObjectControl> placed_at_;        // the offsets placed_ holds (builder thread)
  std::shared_ptr<const core::Tracer> initial_;
  Objects last_requested_{};                    // worker thread only

  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool pending_ = false;
  Objects wanted_{};
  std::shared_ptr<const core::Tracer> ready_;
  std::atomic<bool> has_ready_{false};
  std::atomic<std::uint64_t> builds_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::thread thread_;
};

}  // namespace mbemu::daemon
