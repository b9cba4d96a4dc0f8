#include "src/daemon/ping_worker.hpp"

namespace mbemu::daemon {

PingWorker::PingWorker(boost::asio::io_context& io, PingEngine& engine, std::size_t slots,
                       Done done, std::function<model::UtcNs()> now)
    : io_(io), engine_(engine), done_(std::move(done)), now_(std::move(now)) {
  if (slots == 0) slots = 1;
  jobs_.reserve(slots);
  free_.reserve(slots);
  queue_.assign(slots, nullptr);
  for (std::size_t i = 0; i < slots; ++i) {
    jobs_.push_back(std::make_unique<PingJob>());
    free_.push_back(jobs_.back().get());
  }
  thread_ = std::thread([this] { run(); });
}

PingWorker::~PingWorker() { stop(); }

PingJob* PingWorker::acquire() noexcept {
  if (free_.empty()) return nullptr;
  PingJob* j = free_.back();
  free_.pop_back();
  ++in_flight_;
  return j;
}

void PingWorker::submit(PingJob* job) noexcept {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    // Never full: at most `slots` jobs exist.
    queue_[(queue_head_ + queue_size_) % queue_.size()] = job;
    ++queue_size_;
  }
  cv_.notify_one();
}

void PingWorker::release(PingJob* job) noexcept {
  free_.push_back(job);  // capacity reserved: no allocation
  --in_flight_;
}

void PingWorker::stop() noexcept {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PingWorker::run() noexcept {
  for (;;) {
    PingJob* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stopping_ || queue_size_ > 0; });
      if (stopping_) return;
      job = queue_[queue_head_];
      queue_head_ = (queue_head_ + 1) % queue_.size();
      --queue_size_;
    }
    engine_.compute(*job);
    job->computed_utc_ns = now_();
    boost::asio::post(io_, [this, job] { done_(*job); });
  }
}

}  // namespace mbemu::daemon
