#include "src/daemon/scene_control.hpp"

#include <exception>

#include "src/daemon/log.hpp"

namespace mbemu::daemon {

SceneControl::SceneControl(std::shared_ptr<const geo::Terrain> terrain,
                           std::shared_ptr<const core::Tracer> terrain_tracer,
                           std::vector<sim::PlacedObject> objects)
    : terrain_(std::move(terrain)), terrain_tracer_(std::move(terrain_tracer)),
      placed_(std::move(objects)), placed_at_(placed_.size()) {
  for (std::size_t i = 0; i < placed_.size(); ++i) {
    configured_.push_back(placed_[i].spec);
    placed_at_[i].visible = placed_[i].spec.visible;
    if (i < kMaxObjects) last_requested_[i] = placed_at_[i];
  }
  initial_ = sim::make_scene(terrain_tracer_, placed_);
  thread_ = std::thread([this] { run(); });
}

SceneControl::~SceneControl() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void SceneControl::request(const Objects& wanted) noexcept {
  if (wanted == last_requested_) return;
  last_requested_ = wanted;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    wanted_ = wanted;
    pending_ = true;
  }
  wake_.notify_one();
}

std::shared_ptr<const core::Tracer> SceneControl::take_ready() noexcept {
  if (!has_ready_.load(std::memory_order_acquire)) return nullptr;
  const std::lock_guard<std::mutex> lock(mutex_);
  has_ready_.store(false, std::memory_order_relaxed);
  return std::move(ready_);
}

void SceneControl::run() {
  for (;;) {
    Objects wanted;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || pending_; });
      if (stop_) return;
      wanted = wanted_;
      pending_ = false;
    }
    build(wanted);
  }
}

void SceneControl::build(const Objects& wanted) {
  try {
    for (std::size_t i = 0; i < placed_.size() && i < kMaxObjects; ++i) {
      const ObjectControl& w = wanted[i];
      ObjectControl& at = placed_at_[i];
      if (w.north_offset_m != at.north_offset_m || w.east_offset_m != at.east_offset_m) {
        sim::ObjectSpec moved = configured_[i];
        moved.geographic = false;  // the configured place, then the offset, in the grid frame
        const Eigen::Vector2d base = configured_[i].geographic
                                         ? terrain_->to_grid(configured_[i].lat_deg, configured_[i].lon_deg)
                                         : Eigen::Vector2d(configured_[i].x_north_m, configured_[i].y_east_m);
        moved.x_north_m = base.x() + w.north_offset_m;
        moved.y_east_m = base.y() + w.east_offset_m;
        for (auto& p : moved.path) {  // a pipeline: every point moves
          const Eigen::Vector2d q = configured_[i].geographic ? terrain_->to_grid(p[0], p[1])
                                                              : Eigen::Vector2d(p[0], p[1]);
          p = {q.x() + w.north_offset_m, q.y() + w.east_offset_m};
        }
        try {
          placed_[i] = sim::place(std::move(moved), *terrain_);
          at.north_offset_m = w.north_offset_m;
          at.east_offset_m = w.east_offset_m;
        } catch (const std::exception& e) {
          ++refused_;
          MBEMU_LOG(LogLevel::error, "object " << i << " not moved: " << e.what());
        }
      }
      at.visible = w.visible;
      placed_[i].spec.visible = w.visible;
    }
    auto scene = sim::make_scene(terrain_tracer_, placed_);
    ++builds_;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ready_ = std::move(scene);
      has_ready_.store(true, std::memory_order_release);
    }
  } catch (const std::exception& e) {
    MBEMU_LOG(LogLevel::error, "scene not rebuilt: " << e.what());
  }
}

}  // namespace mbemu::daemon
