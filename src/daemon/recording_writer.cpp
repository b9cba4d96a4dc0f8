#include "src/daemon/recording_writer.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "protocols/kmall/file_writer.hpp"
#include "protocols/s7k/file.hpp"
#include "src/daemon/log.hpp"
#include "src/daemon/outputs.hpp"

namespace mbemu::daemon {

namespace {
constexpr model::UtcNs kFlushIntervalNs = model::kNsPerSecond;
constexpr model::UtcNs kMinIdleWaitNs = 1'000'000;  // 1 ms
}  // namespace

RecordingWriter::RecordingWriter(const protocols::Codec& codec, RecordingConfig config,
                                 std::string ship_name, const Clock& clock, std::string name,
                                 std::size_t queue_records)
    : codec_(codec), config_(std::move(config)), ship_(std::move(ship_name)), clock_(clock),
      name_(std::move(name)), slots_(queue_records == 0 ? kDefaultQueueRecords : queue_records),
      water_columns_(kWaterColumnSlots, protocols::Record{model::WaterColumn{}}),
      thread_([this] { run(); }) {
  free_water_columns_.reserve(kWaterColumnSlots);
  for (std::size_t i = 0; i < kWaterColumnSlots; ++i) free_water_columns_.push_back(kWaterColumnSlots - 1 - i);
}

RecordingWriter::~RecordingWriter() { close(); }

// ---- Producer (io thread) -----------------------------------------------------------------------

RecordingWriter::Slot* RecordingWriter::claim() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (stop_ || count_ == slots_.size()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  // slots_[tail_] is invisible to the writer until commit().
  return &slots_[tail_];
}

void RecordingWriter::commit(Slot& slot, Kind kind) {
  slot.kind = kind;
  slot.t_queued_utc_ns = clock_.now_utc_ns();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    tail_ = (tail_ + 1) % slots_.size();
    ++count_;
  }
  wake_.notify_one();
}

bool RecordingWriter::push(const model::Installation& installation) {
  Slot* s = claim();
  if (s == nullptr) return false;
  s->installation = installation;
  commit(*s, Kind::installation);
  return true;
}

template <typename T>
bool RecordingWriter::push_as(Kind kind, protocols::Record Slot::*record, const T& value) {
  Slot* s = claim();
  if (s == nullptr) return false;
  std::get<T>(s->*record) = value;  // vectors keep their capacity
  commit(*s, kind);
  return true;
}

bool RecordingWriter::push(const model::Ping& ping, const model::PositionSample* position_before,
                           const model::SurfaceSoundSpeed* speed_before) {
  Slot* s = claim();
  if (s == nullptr) return false;
  std::get<model::Ping>(s->ping) = ping;  // vectors keep their capacity
  s->position_before_ping = position_before != nullptr;
  if (position_before != nullptr) std::get<model::PositionSample>(s->position) = *position_before;
  s->speed_before_ping = speed_before != nullptr;
  if (speed_before != nullptr) std::get<model::SurfaceSoundSpeed>(s->sss) = *speed_before;
  commit(*s, Kind::ping);
  return true;
}

bool RecordingWriter::push(const model::PositionSample& fix) {
  return push_as(Kind::position, &Slot::position, fix);
}

bool RecordingWriter::push(std::span<const model::AttitudeSample> samples) {
  Slot* s = claim();
  if (s == nullptr) return false;
  std::get<protocols::AttitudeBlock>(s->attitude).assign(samples.begin(), samples.end());
  commit(*s, Kind::attitude);
  return true;
}

bool RecordingWriter::push(const model::SoundVelocityProfile& profile) {
  return push_as(Kind::svp, &Slot::svp, profile);
}

bool RecordingWriter::push(const model::ClockSample& clock) {
  return push_as(Kind::clock, &Slot::clock, clock);
}

bool RecordingWriter::push(const model::WaterColumn& wc) {
  std::size_t index = 0;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (stop_ || count_ == slots_.size() || free_water_columns_.empty()) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      if (!stop_ && count_ != slots_.size())
        dropped_water_column_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    index = free_water_columns_.back();
    free_water_columns_.pop_back();
  }
  // Neither the pool entry nor slots_[tail_] is visible to the writer until commit().
  std::get<model::WaterColumn>(water_columns_[index]) = wc;  // vectors keep their capacity
  Slot& s = slots_[tail_];
  s.water_column = index;
  commit(s, Kind::water_column);
  return true;
}

bool RecordingWriter::end_file() {
  Slot* s = claim();
  if (s == nullptr) return false;
  commit(*s, Kind::end_file);
  return true;
}

void RecordingWriter::close() noexcept {
  if (closed_) return;
  closed_ = true;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    paused_ = false;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
}

RecordingWriterCounters RecordingWriter::counters() const {
  RecordingWriterCounters c;
  c.records = records_.load(std::memory_order_relaxed);
  c.bytes = bytes_.load(std::memory_order_relaxed);
  c.dropped_queue_full = dropped_.load(std::memory_order_relaxed);
  c.write_errors = write_errors_.load(std::memory_order_relaxed);
  c.files_closed = files_closed_.load(std::memory_order_relaxed);
  c.dropped_water_column = dropped_water_column_.load(std::memory_order_relaxed);
  return c;
}

std::string RecordingWriter::current_file() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return current_;
}

void RecordingWriter::pause(bool paused) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    paused_ = paused;
  }
  wake_.notify_one();
}

void RecordingWriter::sync() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (stop_) return;
  const std::uint64_t wanted = ++sync_requested_;
  wake_.notify_one();
  synced_.wait(lock, [&] { return sync_done_ >= wanted || stop_; });
}

// ---- Writer thread ------------------------------------------------------------------------------

void RecordingWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    // Write what is queued.
    if (count_ > 0 && !paused_) {
      Slot& slot = slots_[head_];
      lock.unlock();
      process(slot);
      lock.lock();
      head_ = (head_ + 1) % slots_.size();
      --count_;
      continue;
    }
    if (stop_) break;  // stop_ clears paused_: the ring is drained
    if (paused_) {
      wake_.wait(lock);
      continue;
    }
    // Idle: rotation by age, the once-a-second flush, then answer sync().
    const std::uint64_t requested = sync_requested_;
    lock.unlock();
    const model::UtcNs now = clock_.now_utc_ns();
    idle(now);
    lock.lock();
    if (sync_done_ != requested) {
      sync_done_ = requested;
      synced_.notify_all();
    }
    if (count_ > 0 || stop_ || sync_requested_ != requested) continue;
    // Sleep until a record comes, or at most until the next flush or rotation by age is due.
    model::UtcNs wait_ns = kFlushIntervalNs;
    if (file_ != nullptr && config_.rotate_after_s > 0.0) {
      const auto due = opened_utc_ns_ + static_cast<model::UtcNs>(config_.rotate_after_s * 1e9);
      wait_ns = std::clamp(due - now, kMinIdleWaitNs, kFlushIntervalNs);
    }
    wake_.wait_for(lock, std::chrono::nanoseconds(wait_ns));
  }
  lock.unlock();
  close_file();
  lock.lock();
  sync_done_ = sync_requested_;
  synced_.notify_all();
}

void RecordingWriter::process(Slot& slot) {
  const model::UtcNs t = slot.t_queued_utc_ns;
  switch (slot.kind) {
    case Kind::installation:
      installation_ = slot.installation;
      have_installation_ = true;
      return;
    case Kind::ping: {
      const auto& p = std::get<model::Ping>(slot.ping);
      // A ping's first swath (or another ping's) is a boundary even when the last ping lost a swath.
      const bool boundary =
          last_ping_complete_ || p.swath_along_position == 0 || p.ping_counter != last_ping_counter_;
      if (boundary && rotation_due(t)) close_file();
      if (slot.position_before_ping) write(slot.position, t);
      if (slot.speed_before_ping) write(slot.sss, t);
      write(slot.ping, t);
      last_ping_counter_ = p.ping_counter;
      last_ping_complete_ = p.swath_along_position + 1 >= p.swaths_per_ping;
      return;
    }
    case Kind::svp:
      std::get<model::SoundVelocityProfile>(last_svp_) =
          std::get<model::SoundVelocityProfile>(slot.svp);
      have_svp_ = true;
      if (last_ping_complete_ && rotation_due(t)) close_file();
      if (file_ == nullptr) {
        (void)open_or_keep(t);  // a new file starts with the profile in use: this one
      } else {
        write(slot.svp, t);
      }
      return;
    case Kind::end_file:
      close_file();
      return;
    case Kind::water_column: {
      write_water_column(water_columns_[slot.water_column], t);
      const std::lock_guard<std::mutex> lock(mutex_);
      free_water_columns_.push_back(slot.water_column);
      return;
    }
    case Kind::position:
    case Kind::attitude:
    case Kind::clock:
      if (last_ping_complete_ && rotation_due(t)) close_file();
      write(slot.kind == Kind::position   ? slot.position
            : slot.kind == Kind::attitude ? slot.attitude
                                          : slot.clock,
            t);
      return;
  }
}

void RecordingWriter::idle(model::UtcNs now_utc_ns) {
  if (file_ == nullptr) return;
  if (last_ping_complete_ && rotation_due(now_utc_ns)) {
    close_file();  // the next record opens the next file
    return;
  }
  maybe_flush(now_utc_ns);
}

bool RecordingWriter::rotation_due(model::UtcNs t_utc_ns) const {
  if (file_ == nullptr) return false;
  const bool by_age = config_.rotate_after_s > 0.0 &&
                      model::seconds_between(opened_utc_ns_, t_utc_ns) >= config_.rotate_after_s;
  const bool by_size = config_.rotate_after_mb > 0.0 &&
                       static_cast<double>(file_bytes_) >= config_.rotate_after_mb * 1e6;
  return by_age || by_size || (sink_ != nullptr && sink_->wants_new_file());
}

void RecordingWriter::write(const protocols::Record& record, model::UtcNs t_utc_ns) {
  if (!open_or_keep(t_utc_ns)) return;
  try {
    sink_->write(record);
    records_.fetch_add(1, std::memory_order_relaxed);
  } catch (const std::exception& e) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    MBEMU_LOG(LogLevel::debug, name_ << ": record not written: " << e.what());
  }
  maybe_flush(t_utc_ns);
}

bool RecordingWriter::open_or_keep(model::UtcNs t_utc_ns) {
  if (file_ != nullptr) return true;
  if (!have_installation_) return false;
  const std::filesystem::path path =
      std::filesystem::path(config_.directory) /
      recording_file_name(line_, t_utc_ns, ship_, codec_.extension);
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    if (!open_failed_logged_) MBEMU_LOG(LogLevel::error, name_ << ": cannot create " << path.string());
    open_failed_logged_ = true;
    return false;
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  ++line_;
  path_ = path.string();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    current_ = path_;
  }
  opened_utc_ns_ = t_utc_ns;
  last_flush_utc_ns_ = t_utc_ns;
  file_bytes_ = 0;
  last_ping_complete_ = true;
  auto out = [this](std::span<const std::uint8_t> b) {
    if (std::fwrite(b.data(), 1, b.size(), file_) != b.size())
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    file_bytes_ += b.size();
    bytes_.fetch_add(b.size(), std::memory_order_relaxed);
    unflushed_ = true;
  };
  // .kmall files are written in the configured KMALL revision (recording.kmall_revision).
  if (codec_.format == protocols::Format::kmall) {
    sink_ = protocols::kmall::make_file_writer(out, installation_, config_.kmall_revision);
  } else if (codec_.format == protocols::Format::s7k &&
             !(config_.s7k_water_column == S7kWaterColumnConfig{})) {
    // 7042 (recording.s7k_water_column); otherwise the codec's writer, which writes 7018.
    protocols::s7k::FileWriterOptions options;
    options.water_column = config_.s7k_water_column.record;
    options.compressed = config_.s7k_water_column.compressed;
    sink_ = std::make_unique<protocols::s7k::FileWriter>(out, installation_, options);
  } else {
    sink_ = codec_.make_writer(out, installation_);
  }
  MBEMU_LOG(LogLevel::info, name_ << ": recording to " << path_);
  if (have_svp_) write(last_svp_, t_utc_ns);  // every file carries the profile in use
  return true;
}

void RecordingWriter::maybe_flush(model::UtcNs t_utc_ns) {
  if (file_ == nullptr || !unflushed_ || t_utc_ns - last_flush_utc_ns_ < kFlushIntervalNs) return;
  if (std::fflush(file_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
  if (wc_file_ != nullptr && std::fflush(wc_file_) != 0)
    write_errors_.fetch_add(1, std::memory_order_relaxed);
  last_flush_utc_ns_ = t_utc_ns;
  unflushed_ = false;
}

void RecordingWriter::write_water_column(const protocols::Record& record, model::UtcNs t_utc_ns) {
  if (codec_.water_column_extension.empty()) {
    write(record, t_utc_ns);  // in the recording itself
    return;
  }
  if (!open_or_keep(t_utc_ns) || !open_water_column_file()) return;
  try {
    wc_sink_->write(record);
    records_.fetch_add(1, std::memory_order_relaxed);
  } catch (const std::exception& e) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    MBEMU_LOG(LogLevel::debug, name_ << ": water column not written: " << e.what());
  }
}

bool RecordingWriter::open_water_column_file() {
  if (wc_file_ != nullptr) return true;
  // The recording's name with the water-column extension, e.g. 0000_..._MBEMU.kmwcd.
  wc_path_ = std::filesystem::path(path_).replace_extension(codec_.water_column_extension).string();
  wc_file_ = std::fopen(wc_path_.c_str(), "wb");
  if (wc_file_ == nullptr) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    if (!open_failed_logged_) MBEMU_LOG(LogLevel::error, name_ << ": cannot create " << wc_path_);
    open_failed_logged_ = true;
    return false;
  }
  std::setvbuf(wc_file_, nullptr, _IOFBF, 1 << 20);
  auto out = [this](std::span<const std::uint8_t> b) {
    if (std::fwrite(b.data(), 1, b.size(), wc_file_) != b.size())
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    bytes_.fetch_add(b.size(), std::memory_order_relaxed);
  };
  wc_sink_ = codec_.format == protocols::Format::kmall
                 ? protocols::kmall::make_file_writer(out, installation_, config_.kmall_revision)
                 : codec_.make_writer(out, installation_);
  MBEMU_LOG(LogLevel::info, name_ << ": water column to " << wc_path_);
  return true;
}

void RecordingWriter::close_water_column_file() noexcept {
  if (wc_file_ == nullptr) return;
  try {
    wc_sink_->finish();
  } catch (...) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
  }
  wc_sink_.reset();
  if (std::fclose(wc_file_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
  wc_file_ = nullptr;
  files_closed_.fetch_add(1, std::memory_order_relaxed);
  MBEMU_LOG(LogLevel::info, name_ << ": closed " << wc_path_);
}

void RecordingWriter::close_file() noexcept {
  close_water_column_file();
  if (file_ == nullptr) return;
  try {
    sink_->finish();
    // Formats whose header points forward (s7k 7200 -> 7300) rewrite the file's start.
    const std::span<const std::uint8_t> head = sink_->start_rewrite();
    if (!head.empty() &&
        (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0 ||
         std::fwrite(head.data(), 1, head.size(), file_) != head.size()))
      write_errors_.fetch_add(1, std::memory_order_relaxed);
  } catch (...) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
  }
  sink_.reset();
  if (std::fclose(file_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
  file_ = nullptr;
  unflushed_ = false;
  files_closed_.fetch_add(1, std::memory_order_relaxed);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    current_.clear();
  }
  MBEMU_LOG(LogLevel::info, name_ << ": closed " << path_ << " (" << file_bytes_ << " bytes)");
}

}  // namespace mbemu::daemon
