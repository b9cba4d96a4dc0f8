// The KMALL Codec (protocols/codec.hpp): sniff, decode and a .kmall file writer.

#include <utility>
#include <vector>

#include "protocols/codec.hpp"
#include "protocols/swath_reference.hpp"
#include "protocols/kmall/decoder.hpp"
#include "protocols/kmall/encoder.hpp"
#include "protocols/kmall/file_writer.hpp"
#include "protocols/kmall/format.hpp"
#include "protocols/kmall/skm_batcher.hpp"
#include "protocols/kmall/water_column.hpp"

namespace mbemu::protocols {
namespace {

using model::UtcNs;

/// Writes a .kmall recording: #IIP first (the installation given, or the first Installation
/// record when it comes before anything else), #IOP before the first ping (from its settings),
/// then one datagram per record. Attitude is grouped into #SKM datagrams of about one second (at
/// most 148 samples) stamped with their first sample's time, as a PU writes them, and never
/// split around a ping (kmall::SkmBatcher): a reader ordering by header time has the samples on
/// both sides of every ping. M datagrams are never partitioned in files. The later swaths of a
/// multi-swath ping are written re its first swath (SwathReferencer). A WaterColumn record becomes one
/// #MWC, written after its ping's #MRZ as SIS orders them.
class KmallFileWriter final : public RecordSink {
 public:
  KmallFileWriter(std::function<void(std::span<const std::uint8_t>)> out,
                  model::Installation installation, kmall::Revision revision)
      : out_(std::move(out)), installation_(std::move(installation)),
        id_(kmall::identity_of(installation_)), revision_(revision),
        skm_([this](std::span<const model::AttitudeSample> batch) {
          kmall::encode_skm(batch, id_, buf_);
          emit();
        }) {
    buf_.reserve(1U << 16U);
  }

  void write(const Record& record) override {
    if (const auto* inst = std::get_if<model::Installation>(&record)) {
      installation_ = *inst;
      id_ = kmall::identity_of(installation_);
      // The first record: it replaces the constructor's installation. Later: a new #IIP.
      if (started_) emit_iip(last_t_);
      return;
    }
    const UtcNs t = time_of(record);
    if (!started_) emit_iip(t);
    if (t != 0) last_t_ = t;
    if (const auto* ping = std::get_if<model::Ping>(&record)) {
      if (!iop_written_) {
        kmall::encode_iop(*ping, ping->t_utc_ns, buf_);
        emit();
        iop_written_ = true;
      }
      const model::Ping& referred = swaths_.refer(*ping);
      kmall::encode_mrz(referred, buf_, revision_);
      emit();
      skm_.ping(referred.t_utc_ns);  // may write the #SKM batch that ended before it
      return;
    } else if (const auto* fix = std::get_if<model::PositionSample>(&record)) {
      kmall::encode_spo(*fix, id_, buf_);
    } else if (const auto* block = std::get_if<AttitudeBlock>(&record)) {
      for (const model::AttitudeSample& a : *block) skm_.attitude(a);
      return;
    } else if (const auto* svp = std::get_if<model::SoundVelocityProfile>(&record)) {
      kmall::encode_svp(*svp, id_, buf_);
    } else if (const auto* sv = std::get_if<model::SurfaceSoundSpeed>(&record)) {
      kmall::encode_svt(*sv, id_, buf_);
    } else if (const auto* clock = std::get_if<model::ClockSample>(&record)) {
      kmall::encode_scl(*clock, id_, buf_);
    } else if (const auto* wc = std::get_if<model::WaterColumn>(&record)) {
      kmall::encode_mwc(*wc, buf_, revision_);
    }
    emit();
  }

  void finish() override {
    if (finished_) return;
    if (!started_) emit_iip(0);
    skm_.finish();
    finished_ = true;
  }

 private:
  static UtcNs time_of(const Record& record) {
    struct Visitor {
      UtcNs operator()(const std::monostate&) const { return 0; }
      UtcNs operator()(const AttitudeBlock& b) const { return b.empty() ? 0 : b.front().t_utc_ns; }
      UtcNs operator()(const model::Installation&) const { return 0; }
      UtcNs operator()(const model::PositionSample& p) const { return p.t_utc_ns; }
      UtcNs operator()(const model::Ping& p) const { return p.t_utc_ns; }
      UtcNs operator()(const model::SoundVelocityProfile& s) const { return s.t_utc_ns; }
      UtcNs operator()(const model::SurfaceSoundSpeed& s) const { return s.t_utc_ns; }
      UtcNs operator()(const model::ClockSample& c) const { return c.t_utc_ns; }
      UtcNs operator()(const model::WaterColumn& w) const { return w.t_utc_ns; }
    };
    return std::visit(Visitor{}, record);
  }

  void emit_iip(UtcNs t) {
    kmall::encode_iip(installation_, t, buf_, revision_);
    emit();
    started_ = true;
  }

  void emit() {
    if (!buf_.empty()) out_(buf_);
    buf_.clear();
  }

  std::function<void(std::span<const std::uint8_t>)> out_;
  model::Installation installation_;
  kmall::Identity id_;
  kmall::Revision revision_;
  SwathReferencer swaths_;  // later swaths of a ping re its first (as a PU writes them)
  std::vector<std::uint8_t> buf_;
  kmall::SkmBatcher skm_;
  UtcNs last_t_ = 0;
  bool started_ = false;
  bool iop_written_ = false;
  bool finished_ = false;
};

bool sniff_kmall(std::span<const std::uint8_t> head) noexcept { return kmall::sniff(head); }

void decode_kmall(std::span<const std::uint8_t> bytes,
                  const std::function<void(const Decoded&)>& on_datagram) {
  kmall::decode_stream(bytes, on_datagram);
}

std::unique_ptr<RecordSink> make_kmall_writer(std::function<void(std::span<const std::uint8_t>)> out,
                                              const model::Installation& installation) {
  return std::make_unique<KmallFileWriter>(std::move(out), installation, kmall::kDefaultRevision);
}

}  // namespace

std::unique_ptr<RecordSink> kmall::make_file_writer(
    std::function<void(std::span<const std::uint8_t>)> out, const model::Installation& installation,
    Revision revision) {
  return std::make_unique<KmallFileWriter>(std::move(out), installation, revision);
}

const Codec& kmall_codec() {
  static const Codec codec{Format::kmall, ".kmall", &sniff_kmall, &decode_kmall, &make_kmall_writer,
                           nullptr, ".kmwcd"};
  return codec;
}

}  // namespace mbemu::protocols
