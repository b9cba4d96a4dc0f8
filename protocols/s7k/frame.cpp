#include "protocols/s7k/frame.hpp"

#include <algorithm>
#include <cmath>

#include "protocols/byte_io.hpp"

namespace mbemu::protocols::s7k {

// ---- 7KTIME ------------------------------------------------------------------------------------

Time7k to_time7k(model::UtcNs t_utc_ns) noexcept {
  const model::CivilTime c = model::to_civil(t_utc_ns);
  Time7k t;
  t.year = static_cast<std::uint16_t>(c.year);
  t.day = static_cast<std::uint16_t>(c.day_of_year);
  t.hours = static_cast<std::uint8_t>(c.hour);
  t.minutes = static_cast<std::uint8_t>(c.minute);
  t.seconds = static_cast<float>(static_cast<double>(c.second) +
                                 static_cast<double>(c.nanosecond) * 1e-9);
  // Rounding to f32 can reach 60.0 from 59.999999x; that is inside the documented 0-60 range.
  return t;
}

model::UtcNs from_time7k(const Time7k& t) noexcept {
  if (t.year == 0 && t.day == 0 && t.hours == 0 && t.minutes == 0 && t.seconds == 0.0F) return 0;
  // Fields outside their DFD ranges (or a year outside what UtcNs holds) give 0 = "no time".
  if (t.year < 1900 || t.year > 2200 || t.day < 1 || t.day > 366 || t.hours > 23 || t.minutes > 59 ||
      !(t.seconds >= 0.0F && t.seconds <= 61.0F)) {
    return 0;
  }
  return model::from_year_day(t.year, t.day) +
         (static_cast<model::UtcNs>(t.hours) * 60 + t.minutes) * 60 * model::kNsPerSecond +
         model::seconds_to_ns(static_cast<double>(t.seconds));
}

std::uint32_t byte_sum(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t sum = 0;
  for (const std::uint8_t b : bytes) sum += b;
  return sum;
}

// ---- Data Record Frame -------------------------------------------------------------------------

namespace {

void put_time(ByteWriter& w, const Time7k& t) {
  w.put(t.year);
  w.put(t.day);
  w.put(t.seconds);
  w.put(t.hours);
  w.put(t.minutes);
}

Time7k get_time(ByteReader& r) noexcept {
  Time7k t;
  t.year = r.get<std::uint16_t>();
  t.day = r.get<std::uint16_t>();
  t.seconds = r.get<float>();
  t.hours = r.get<std::uint8_t>();
  t.minutes = r.get<std::uint8_t>();
  return t;
}

// DRF byte offsets (Table 5).
constexpr std::size_t kOffSize = 8;
constexpr std::size_t kOffOptionalOffset = 12;
constexpr std::size_t kOffOptionalId = 16;

}  // namespace

void RecordBuilder::begin(const RecordFrame& frame) {
  start_ = out_.size();
  ByteWriter w(out_);
  w.put(frame.protocol_version);
  w.put(kDrfRthOffset);
  w.put(kSyncPattern);
  w.put(std::uint32_t{0});  // size, set by end()
  w.put(std::uint32_t{0});  // optional data offset, set by mark_optional_data()
  w.put(std::uint32_t{0});  // optional data identifier
  put_time(w, to_time7k(frame.t_utc_ns));
  w.put(frame.record_version);
  w.put(frame.record_type);
  w.put(frame.device_id);
  w.put(std::uint16_t{0});  // reserved
  w.put(frame.enumerator);
  w.put(std::uint32_t{0});  // reserved
  w.put(static_cast<std::uint16_t>(frame.flags | kFlagChecksumValid));
  w.put(std::uint16_t{0});  // reserved
  w.put(std::uint32_t{0});  // reserved
  w.put(std::uint32_t{0});  // total records in fragmented data record set: always 0
  w.put(std::uint32_t{0});  // fragment number: always 0
}

void RecordBuilder::mark_optional_data(std::uint32_t optional_data_id) {
  ByteWriter w(out_);
  w.put_at(start_ + kOffOptionalOffset, static_cast<std::uint32_t>(out_.size() - start_));
  w.put_at(start_ + kOffOptionalId, optional_data_id);
}

std::uint32_t RecordBuilder::end() {
  ByteWriter w(out_);
  const auto size = static_cast<std::uint32_t>(out_.size() - start_ + kChecksumSize);
  w.put_at(start_ + kOffSize, size);
  const std::uint32_t sum =
      byte_sum(std::span<const std::uint8_t>(out_).subspan(start_, out_.size() - start_));
  w.put(sum);
  return size;
}

DecodeStatus parse_record(std::span<const std::uint8_t> bytes, std::size_t at,
                          RecordView& out, RthAt rth_at) noexcept {
  out = RecordView{};
  if (at > bytes.size() || bytes.size() - at < kDrfSize + kChecksumSize) {
    // Enough for the size field? Report it, so the caller can say how long it claims to be.
    if (at <= bytes.size() && bytes.size() - at >= kOffSize + 4) {
      ByteReader r(bytes, at + kOffSize);
      out.frame.size = r.get<std::uint32_t>();
    }
    return DecodeStatus::truncated;
  }
  ByteReader r(bytes, at);
  RecordFrame& f = out.frame;
  f.protocol_version = r.get<std::uint16_t>();
  const auto rth_offset = r.get<std::uint16_t>();
  const auto sync = r.get<std::uint32_t>();
  f.size = r.get<std::uint32_t>();
  f.optional_data_offset = r.get<std::uint32_t>();
  f.optional_data_id = r.get<std::uint32_t>();
  f.t_utc_ns = from_time7k(get_time(r));
  f.record_version = r.get<std::uint16_t>();
  f.record_type = r.get<std::uint32_t>();
  f.device_id = r.get<std::uint32_t>();
  r.skip(2);
  f.enumerator = r.get<std::uint16_t>();
  r.skip(4);
  f.flags = r.get<std::uint16_t>();
  if (sync != kSyncPattern || f.protocol_version < 1 || f.protocol_version > kProtocolVersion) {
    return DecodeStatus::bad_sync;
  }
  const bool offset_known = rth_offset == kDrfRthOffset || rth_offset == kDrfRthOffsetMbSystem;
  if (rth_at == RthAt::after_drf && !offset_known) return DecodeStatus::bad_length;
  const std::size_t rth_start = rth_at == RthAt::after_drf ? kDrfSize : 4U + rth_offset;
  if (f.size < kDrfSize + kChecksumSize || f.size > kMaxRecordBytes || rth_start < kDrfSize ||
      rth_start > f.size - kChecksumSize) {
    return DecodeStatus::bad_length;
  }
  if (f.size > bytes.size() - at) return DecodeStatus::truncated;
  const std::size_t data_end = f.size - kChecksumSize;
  std::size_t body_end = data_end;
  if (f.optional_data_offset != 0) {
    if (f.optional_data_offset < rth_start || f.optional_data_offset > data_end) {
      return DecodeStatus::bad_length;
    }
    body_end = f.optional_data_offset;
  }
  out.record = bytes.subspan(at, f.size);
  if ((f.flags & kFlagChecksumValid) != 0) {
    ByteReader cr(out.record, data_end);
    const auto stored = cr.get<std::uint32_t>();
    if (stored != byte_sum(out.record.first(data_end))) return DecodeStatus::bad_checksum;
    out.checksum_checked = true;
  }
  out.body = out.record.subspan(rth_start, body_end - rth_start);
  if (f.optional_data_offset != 0) {
    out.optional_data = out.record.subspan(f.optional_data_offset, data_end - f.optional_data_offset);
  }
  return DecodeStatus::ok;
}

std::size_t find_next_record(std::span<const std::uint8_t> bytes, std::size_t from) noexcept {
  // A record start: u16 version 1..5, u16 offset, then FF FF 00 00.
  for (std::size_t p = from + 1; p + 8 <= bytes.size(); ++p) {
    if (bytes[p + 4] == 0xFF && bytes[p + 5] == 0xFF && bytes[p + 6] == 0 && bytes[p + 7] == 0 &&
        bytes[p + 1] == 0 && bytes[p] >= 1 && bytes[p] <= kProtocolVersion) {
      return p;
    }
  }
  return bytes.size();
}

// ---- Network frame -----------------------------------------------------------------------------

void write_network_frame(std::vector<std::uint8_t>& out, const NetworkFrame& nf) {
  ByteWriter w(out);
  w.put(nf.protocol_version);
  w.put(nf.offset);
  w.put(nf.total_packets);
  w.put(nf.total_records);
  w.put(nf.transmission_id);
  w.put(nf.packet_size);
  w.put(nf.total_size);
  w.put(nf.sequence_number);
  w.put(nf.destination_device);
  w.put(nf.destination_enumerator);
  w.put(nf.source_enumerator);
  w.put(nf.source_device);
}

DecodeStatus read_network_frame(std::span<const std::uint8_t> packet, NetworkFrame& out) noexcept {
  if (packet.size() < kNetworkFrameSize) return DecodeStatus::truncated;
  ByteReader r(packet);
  out.protocol_version = r.get<std::uint16_t>();
  // The version first: a stream resynchronising calls this at every byte of garbage, which must
  // not cost a whole header read (out is then filled only up to the version).
  if (out.protocol_version < 1 || out.protocol_version > kProtocolVersion) {
    return DecodeStatus::bad_sync;
  }
  out.offset = r.get<std::uint16_t>();
  out.total_packets = r.get<std::uint32_t>();
  out.total_records = r.get<std::uint16_t>();
  out.transmission_id = r.get<std::uint16_t>();
  out.packet_size = r.get<std::uint32_t>();
  out.total_size = r.get<std::uint32_t>();
  out.sequence_number = r.get<std::uint32_t>();
  out.destination_device = r.get<std::uint32_t>();
  out.destination_enumerator = r.get<std::uint16_t>();
  out.source_enumerator = r.get<std::uint16_t>();
  out.source_device = r.get<std::uint32_t>();
  if (out.offset < kNetworkFrameSize || out.packet_size < out.offset ||
      out.packet_size > 65'536 || out.total_packets == 0 ||
      out.sequence_number >= out.total_packets || out.total_size > kMaxRecordBytes) {
    return DecodeStatus::bad_length;
  }
  return DecodeStatus::ok;
}

std::size_t fragment(std::span<const std::uint8_t> record, std::uint16_t transmission_id,
                     const Addressing& addressing, std::vector<std::uint8_t>& out,
                     std::size_t max_packet_bytes) {
  const std::size_t per_packet = std::max<std::size_t>(max_packet_bytes, kNetworkFrameSize + 1) -
                                 kNetworkFrameSize;
  const std::size_t packets = std::max<std::size_t>(1, (record.size() + per_packet - 1) / per_packet);
  NetworkFrame nf;
  nf.total_packets = static_cast<std::uint32_t>(packets);
  nf.transmission_id = transmission_id;
  nf.total_size = static_cast<std::uint32_t>(record.size());
  nf.destination_device = addressing.destination_device;
  nf.destination_enumerator = addressing.destination_enumerator;
  nf.source_device = addressing.source_device;
  nf.source_enumerator = addressing.source_enumerator;
  out.reserve(out.size() + record.size() + packets * kNetworkFrameSize);
  for (std::size_t i = 0; i < packets; ++i) {
    const std::size_t from = i * per_packet;
    const std::size_t n = std::min(per_packet, record.size() - from);
    nf.sequence_number = static_cast<std::uint32_t>(i);
    nf.packet_size = static_cast<std::uint32_t>(kNetworkFrameSize + n);
    write_network_frame(out, nf);
    out.insert(out.end(), record.begin() + static_cast<std::ptrdiff_t>(from),
               record.begin() + static_cast<std::ptrdiff_t>(from + n));
  }
  return packets;
}

// ---- Reassembly --------------------------------------------------------------------------------

void Reassembler::reset() noexcept {
  stream_.clear();
  stream_pos_ = 0;
  record_.clear();
  in_record_ = false;
  resyncing_ = false;
  next_sequence_ = 0;
}

void Reassembler::accept_packet(const NetworkFrame& nf, std::span<const std::uint8_t> data) {
  if (nf.sequence_number == 0) {
    if (in_record_) ++counters_.sequence_errors;  // the previous record never completed
    in_record_ = false;
    record_.clear();
    if (nf.total_size > max_record_bytes_) {
      ++counters_.oversize;
      return;
    }
    first_ = nf;
    in_record_ = true;
    next_sequence_ = 0;
  } else if (!in_record_ || nf.transmission_id != first_.transmission_id ||
             nf.sequence_number != next_sequence_ || nf.total_packets != first_.total_packets ||
             nf.total_size != first_.total_size) {
    ++counters_.sequence_errors;  // a fragment without its start, or of another transmission
    in_record_ = false;
    record_.clear();
    return;
  }
  if (record_.size() + data.size() > first_.total_size) {
    ++counters_.sequence_errors;
    in_record_ = false;
    record_.clear();
    return;
  }
  record_.insert(record_.end(), data.begin(), data.end());
  ++next_sequence_;
  if (next_sequence_ == first_.total_packets) {
    in_record_ = false;
    if (record_.size() == first_.total_size) {
      ++counters_.records;
      on_record_(first_, record_);
    } else {
      ++counters_.sequence_errors;
    }
    record_.clear();
  }
}

void Reassembler::feed_packet(std::span<const std::uint8_t> packet) {
  NetworkFrame nf;
  if (read_network_frame(packet, nf) != DecodeStatus::ok || nf.packet_size != packet.size()) {
    ++counters_.bad_frames;
    return;
  }
  accept_packet(nf, packet.subspan(nf.offset, nf.packet_size - nf.offset));
}

void Reassembler::feed_stream(std::span<const std::uint8_t> bytes) {
  // Compact the buffer when the consumed prefix dominates, then append.
  if (stream_pos_ > 0 && stream_pos_ * 2 >= stream_.size()) {
    stream_.erase(stream_.begin(), stream_.begin() + static_cast<std::ptrdiff_t>(stream_pos_));
    stream_pos_ = 0;
  }
  stream_.insert(stream_.end(), bytes.begin(), bytes.end());
  for (;;) {
    const std::span<const std::uint8_t> avail =
        std::span<const std::uint8_t>(stream_).subspan(stream_pos_);
    if (avail.size() < kNetworkFrameSize) break;
    NetworkFrame nf;
    const DecodeStatus s = read_network_frame(avail, nf);
    if (s != DecodeStatus::ok) {
      // Not a frame here: skip one byte and look again (resynchronisation), counting the
      // episode once.
      if (!resyncing_) ++counters_.bad_frames;
      resyncing_ = true;
      ++counters_.resync_bytes;
      ++stream_pos_;
      continue;
    }
    resyncing_ = false;
    if (avail.size() < nf.packet_size) break;  // wait for the rest of this packet
    accept_packet(nf, avail.subspan(nf.offset, nf.packet_size - nf.offset));
    stream_pos_ += nf.packet_size;
  }
  if (stream_pos_ == stream_.size()) {
    stream_.clear();
    stream_pos_ = 0;
  }
}

}  // namespace mbemu::protocols::s7k
