#pragma once
// Recording off the io thread: the io thread copies each record into a bounded ring of slots
// (preallocated, each slot's vectors keep their capacity, so steady state does not allocate) and
// never waits; a full ring drops the record and counts it. One writer thread owns the open file:
// it encodes through the codec's RecordSink, writes, flushes once a second, rotates and completes
// each file (the codec's finish, then RecordSink::start_rewrite over the file's start: the s7k
// 7200's catalogue pointer from the offsets catalogued while writing, no re-reading).
//
// Rotation (by age, by size, or when the codec's wants_new_file() says so) is decided only at a
// ping boundary: before the first swath of a ping (model::Ping::swath_along_position 0, or a new
// ping counter), or before any other record, or while idle, once the last ping written was
// complete (its last swath). So the swaths of a dual-swath ping stay in one file. Rotation by age
// also happens while nothing is queued (pinging stopped): the writer waits with a timeout and
// checks the clock; the next file opens with the next record. Ages and file names use the time
// a record was queued (the clock on the io thread), so rotation does not depend on how far the
// writer lags.
//
// Thread safety: the push functions, counters() and the test hooks are for one producer thread
// (the io thread); close() from that thread too. The clock's now_utc_ns() is read on both.

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "src/daemon/clock.hpp"
#include "src/daemon/config.hpp"
#include "protocols/codec.hpp"

namespace mbemu::daemon {

struct RecordingWriterCounters {
  std::uint64_t records = 0;             ///< records handed to the codec
  std::uint64_t bytes = 0;               ///< bytes written to files
  std::uint64_t dropped_queue_full = 0;  ///< records not queued: the ring was full
  std::uint64_t write_errors = 0;        ///< codec refusals, short writes, open/close failures
  std::uint64_t files_closed = 0;        ///< files completed and closed
  /// Water columns not queued: all kWaterColumnSlots were waiting (also counted in
  /// dropped_queue_full).
  std::uint64_t dropped_water_column = 0;
};

class RecordingWriter {
 public:
  /// Default ring size (records): about 3 s of a 50 Hz dual-swath sonar with navigation.
  static constexpr std::size_t kDefaultQueueRecords = 256;
  /// Water columns queued at most (each up to some MB: 400 beams x 1500 samples with phase).
  static constexpr std::size_t kWaterColumnSlots = 8;

  /// Starts the writer thread. `queue_records` 0 means kDefaultQueueRecords. Files go to config.directory (which must
  /// exist) as recording_file_name(line, t, ship, codec.extension), line counting up from 0.
  RecordingWriter(const protocols::Codec& codec, RecordingConfig config, std::string ship_name,
                  const Clock& clock, std::string name,
                  std::size_t queue_records = kDefaultQueueRecords);
  ~RecordingWriter();  // close()
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // The io thread's side: each copies the record into the ring, false when it was dropped.
  /// The installation of the next file opened (no file opens before one arrived).
  bool push(const model::Installation& installation);
  /// A ping, after the records that must share its file, each when not null (written just
  /// before it, never with a rotation between): a position (a later swath's own, where the format
  /// needs navigation between swaths) and a surface sound speed (the .s7k 7610 per ping). All are
  /// queued or dropped together in one slot.
  bool push(const model::Ping& ping, const model::PositionSample* position_before = nullptr,
            const model::SurfaceSoundSpeed* speed_before = nullptr);
  bool push(const model::PositionSample& fix);
  bool push(std::span<const model::AttitudeSample> samples);
  /// Recorded, and written again at the start of every later file.
  bool push(const model::SoundVelocityProfile& profile);
  bool push(const model::ClockSample& clock);
  /// A receive fan's water column, after its ping: into the codec's water-column companion file
  /// (Codec::water_column_extension: <same name>.kmwcd / .wcd, opened with the first one and
  /// closed with the recording), or into the recording itself (.s7k). Water columns are big, so
  /// they wait in a pool of their own of kWaterColumnSlots (full: dropped and counted); their
  /// place in the ring keeps their order among the other records. Never a rotation point.
  bool push(const model::WaterColumn& wc);
  /// Completes and closes the current file when the writer reaches this mark (recording paused);
  /// the next record opens a new file (the next line number) with the installation and profile.
  bool end_file();

  /// Drains the ring, completes and closes the file, joins the thread. Idempotent; no pushes
  /// after it (they are dropped).
  void close() noexcept;

  [[nodiscard]] RecordingWriterCounters counters() const;
  /// The file being written, empty when none is open.
  [[nodiscard]] std::string current_file() const;

  // ---- Test hooks ----
  /// A paused writer takes nothing from the ring (a stalled disk); pushes fill it and drop.
  void pause(bool paused);
  /// Blocks until the writer has written everything queued and checked rotation by age at the
  /// clock's current time. Not while paused.
  void sync();

 private:
  enum class Kind : std::uint8_t { installation, ping, position, attitude, svp, clock, end_file,
                                   water_column };
  /// One ring entry: a Record per kind, each holding its alternative for good (no reallocation
  /// when consecutive slots carry different kinds).
  struct Slot {
    Kind kind = Kind::ping;
    bool position_before_ping = false;  ///< Kind::ping: write `position` first
    bool speed_before_ping = false;     ///< Kind::ping: then `sss`
    model::UtcNs t_queued_utc_ns = 0;
    protocols::Record ping{model::Ping{}};
    protocols::Record position{model::PositionSample{}};
    protocols::Record attitude{protocols::AttitudeBlock{}};
    protocols::Record svp{model::SoundVelocityProfile{}};
    protocols::Record sss{model::SurfaceSoundSpeed{}};
    protocols::Record clock{model::ClockSample{}};
    model::Installation installation;
    std::size_t water_column = 0;  ///< Kind::water_column: its index in water_columns_
  };

  Slot* claim();
  void commit(Slot& slot, Kind kind);
  template <typename T>
  bool push_as(Kind kind, protocols::Record Slot::*record, const T& value);
  void run();
  void process(Slot& slot);
  void idle(model::UtcNs now_utc_ns);
  [[nodiscard]] bool rotation_due(model::UtcNs t_utc_ns) const;
  void write(const protocols::Record& record, model::UtcNs t_utc_ns);
  bool open_or_keep(model::UtcNs t_utc_ns);
  void maybe_flush(model::UtcNs t_utc_ns);
  void close_file() noexcept;
  void write_water_column(const protocols::Record& record, model::UtcNs t_utc_ns);
  bool open_water_column_file();
  void close_water_column_file() noexcept;

  const protocols::Codec& codec_;
  const RecordingConfig config_;
  const std::string ship_;
  const Clock& clock_;
  const std::string name_;

  // Ring: slots_[head_] .. count_ entries; head_ moves on the writer, tail_ on the producer.
  std::vector<Slot> slots_;
  std::size_t head_ = 0;
  std::size_t tail_ = 0;
  std::size_t count_ = 0;
  bool stop_ = false;
  bool paused_ = false;
  std::uint64_t sync_requested_ = 0;
  std::uint64_t sync_done_ = 0;
  mutable std::mutex mutex_;  ///< guards the ring indices, flags and current_
  std::condition_variable wake_;
  std::condition_variable synced_;
  bool closed_ = false;  ///< producer side: close() ran

  // Counters: written by either side, read by counters().
  std::atomic<std::uint64_t> records_{0};
  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::atomic<std::uint64_t> files_closed_{0};
  std::atomic<std::uint64_t> dropped_water_column_{0};
  std::string current_;  ///< guarded by mutex_
  // Water columns: the pool and its free indices (guarded by mutex_).
  std::vector<protocols::Record> water_columns_;
  std::vector<std::size_t> free_water_columns_;

  // Writer thread state.
  model::Installation installation_;
  bool have_installation_ = false;
  protocols::Record last_svp_{model::SoundVelocityProfile{}};
  bool have_svp_ = false;
  std::unique_ptr<protocols::RecordSink> sink_;
  std::FILE* file_ = nullptr;
  std::string path_;
  int line_ = 0;
  model::UtcNs opened_utc_ns_ = 0;
  model::UtcNs last_flush_utc_ns_ = 0;
  bool unflushed_ = false;
  std::uint64_t file_bytes_ = 0;
  bool last_ping_complete_ = true;  ///< no ping since the file opened, or its last swath written
  std::uint32_t last_ping_counter_ = 0;
  bool open_failed_logged_ = false;
  std::unique_ptr<protocols::RecordSink> wc_sink_;  ///< the companion file's writer
  std::FILE* wc_file_ = nullptr;
  std::string wc_path_;

  std::thread thread_;  ///< last: starts after everything above is built
};

}  // namespace mbemu::daemon
