// The s7k codec: .s7k file writer and recording decoder (see file.hpp), and s7k_codec().

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "protocols/swath_reference.hpp"
#include "protocols/byte_io.hpp"
#include "protocols/codec.hpp"
#include "protocols/s7k/file.hpp"

namespace mbemu::protocols::s7k {

// ---- Writer -------------------------------------------------------------------------------------

FileWriter::FileWriter(std::function<void(std::span<const std::uint8_t>)> out,
                       const model::Installation& installation, FileWriterOptions options)
    : out_(std::move(out)), installation_(installation), options_(options) {
  source_.device_id = device_id_for_model(installation.model_number);
  source_.enumerator = options.enumerator;
  source_.recorded = options.recorded;
  buf_.reserve(1U << 16U);
}

void FileWriter::flush() {
  // buf_ holds whole records written by this class; catalogue each one.
  std::size_t at = 0;
  while (at + kDrfSize <= buf_.size()) {
    ByteReader r(buf_, at);
    CatalogEntry e;
    r.skip(8);
    e.size = r.get<std::uint32_t>();
    r.seek(at + 20);
    Time7k t;
    t.year = r.get<std::uint16_t>();
    t.day = r.get<std::uint16_t>();
    t.seconds = r.get<float>();
    t.hours = r.get<std::uint8_t>();
    t.minutes = r.get<std::uint8_t>();
    e.t_utc_ns = from_time7k(t);
    r.skip(2);
    e.record_type = static_cast<std::uint16_t>(r.get<std::uint32_t>());
    e.device_id = static_cast<std::uint16_t>(r.get<std::uint32_t>());
    r.skip(2);
    e.enumerator = r.get<std::uint16_t>();
    e.offset = offset_ + at;
    if (e.size == 0) break;  // cannot happen for our own records; guards the loop
    catalog_.push_back(e);
    at += e.size;
  }
  out_(buf_);
  offset_ += buf_.size();
  buf_.clear();
}

void FileWriter::start(model::UtcNs t_utc_ns, float frequency_hz) {
  started_ = true;
  FileHeaderInfo info;
  const model::CivilTime c = model::to_civil(t_utc_ns);
  char name[32];
  std::snprintf(name, sizeof name, "%04d%02d%02d_%02d%02d%02d.s7k", c.year, c.month, c.day, c.hour,
                c.minute, c.second);
  info.recording_name = name;
  info.program_version = installation_.software_version;
  info.user_name = installation_.ship_name;
  info.notes = "Written by mbemu (" + installation_.model_name + " emulation)";
  info.file_id = {static_cast<std::uint64_t>(t_utc_ns), installation_.serial_number};
  info.session_id = {static_cast<std::uint64_t>(t_utc_ns), installation_.survey_line};
  info.devices.emplace_back(source_.device_id, source_.enumerator);
  const std::size_t header_at = buf_.size();
  encode_file_header(buf_, info, t_utc_ns, source_);
  header_.assign(buf_.begin() + static_cast<std::ptrdiff_t>(header_at), buf_.end());
  encode_configuration(buf_, installation_, t_utc_ns, source_);
  encode_installation(buf_, installation_, frequency_hz, t_utc_ns, source_);
  flush();
}

void FileWriter::write(const Record& record) {
  if (finished_) return;
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, model::Ping>) {
          // 7k stamps every ping at its own transmit (a later swath of a Kongsberg recording
          // comes at its ping's first pulse, its own delay in the sectors).
          const model::Ping& p = own_transmit_.restate(r, last_t_utc_ns_);
          const float freq = p.tx_sectors.empty() ? 0.0F : p.tx_sectors.front().centre_frequency_hz;
          if (!started_) {
            installation_.waterline_z_m = p.z_water_level_re_ref_m;
            start(p.t_utc_ns, freq);
          } else if (std::fabs(installation_.waterline_z_m - static_cast<double>(p.z_water_level_re_ref_m)) > 1e-4) {
            // The waterline moved: a new 7030, as a sonar does when a parameter changes.
            installation_.waterline_z_m = p.z_water_level_re_ref_m;
            encode_installation(buf_, installation_, freq, p.t_utc_ns, source_);
          }
          encode_sonar_settings(buf_, p, source_);
          encode_beam_geometry(buf_, p, source_);
          encode_raw_detection(buf_, p, source_);
          last_heading_deg_ = p.heading_deg;
          last_t_utc_ns_ = p.t_utc_ns;
        } else if constexpr (std::is_same_v<T, model::PositionSample>) {
          if (!started_) start(r.t_utc_ns, 0.0F);
          encode_position(buf_, r, source_);
          encode_navigation(buf_, r, last_heading_deg_, source_);
          last_t_utc_ns_ = r.t_utc_ns;
        } else if constexpr (std::is_same_v<T, AttitudeBlock>) {
          if (r.empty()) return;
          if (!started_) start(r.front().t_utc_ns, 0.0F);
          std::span<const model::AttitudeSample> rest(r);
          while (!rest.empty()) {
            const std::size_t n = max_attitude_samples(rest);
            encode_attitude(buf_, rest.first(n), source_);
            rest = rest.subspan(n);
          }
          encode_roll_pitch_heave(buf_, r.back(), source_);
          encode_heading(buf_, r.back(), source_);
          last_heading_deg_ = r.back().heading_deg;
          last_t_utc_ns_ = r.back().t_utc_ns;
        } else if constexpr (std::is_same_v<T, model::SoundVelocityProfile>) {
          if (!started_) start(r.t_utc_ns, 0.0F);
          encode_sound_velocity_profile(buf_, r, source_);
        } else if constexpr (std::is_same_v<T, model::SurfaceSoundSpeed>) {
          if (!started_) start(r.t_utc_ns, 0.0F);
          encode_surface_sound_speed(buf_, r, source_);
        } else if constexpr (std::is_same_v<T, model::Installation>) {
          installation_ = r;
          source_.device_id = device_id_for_model(r.model_number);
          if (!started_) {
            start(last_t_utc_ns_, 0.0F);
          } else {
            encode_installation(buf_, installation_, 0.0F, last_t_utc_ns_, source_);
          }
        } else if constexpr (std::is_same_v<T, model::WaterColumn>) {
          if (!started_) start(r.t_utc_ns, r.tx_sectors.empty() ? 0.0F : r.tx_sectors.front().centre_frequency_hz);
          if (options_.water_column == WaterColumnRecord::compressed_7042) {
            encode_compressed_water_column(buf_, r, options_.compressed, source_);
          } else {
            encode_beamformed(buf_, r, source_);
          }
          last_t_utc_ns_ = r.t_utc_ns;
        }
        // ClockSample, monostate: not carried by 7k files.
      },
      record);
  if (!buf_.empty()) flush();
}

void FileWriter::finish() {
  if (finished_) return;
  if (!started_) start(last_t_utc_ns_, 0.0F);
  finished_ = true;
  catalog_offset_ = offset_;
  encode_file_catalog(buf_, catalog_, last_t_utc_ns_, source_);
  catalog_size_ = static_cast<std::uint32_t>(buf_.size());
  out_(buf_);
  offset_ += buf_.size();
  buf_.clear();
  if (!patch_file_header(header_, catalog_size_, catalog_offset_)) header_.clear();
}

std::span<const std::uint8_t> FileWriter::start_rewrite() const noexcept {
  if (!finished_) return {};
  return header_;
}

bool finalize_file(const std::filesystem::path& path) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  if (!f) throw std::runtime_error(path.string() + ": cannot open for update");
  const auto file_size = static_cast<std::uint64_t>(std::filesystem::file_size(path));
  // Walk the records by their DRF sizes to find the last 7300.
  std::uint64_t at = 0;
  std::uint64_t catalog_at = 0;
  std::uint32_t catalog_size = 0;
  std::vector<std::uint8_t> drf(kDrfSize);
  while (at + kDrfSize <= file_size) {
    f.seekg(static_cast<std::streamoff>(at));
    f.read(reinterpret_cast<char*>(drf.data()), static_cast<std::streamsize>(kDrfSize));
    if (!f) throw std::runtime_error(path.string() + ": read error at byte " + std::to_string(at));
    ByteReader r(drf);
    r.skip(4);
    const auto sync = r.get<std::uint32_t>();
    const auto size = r.get<std::uint32_t>();
    r.seek(32);
    const auto type = r.get<std::uint32_t>();
    if (sync != kSyncPattern || size < kDrfSize + kChecksumSize || at + size > file_size) break;
    if (type == kFileCatalog) {
      catalog_at = at;
      catalog_size = size;
    }
    at += size;
  }
  if (catalog_size == 0) return false;
  // Read, patch and rewrite the 7200.
  f.seekg(0);
  f.read(reinterpret_cast<char*>(drf.data()), static_cast<std::streamsize>(kDrfSize));
  ByteReader r(drf);
  r.skip(8);
  const auto header_size = r.get<std::uint32_t>();
  if (!f || header_size > file_size || header_size < kDrfSize + kChecksumSize) return false;
  std::vector<std::uint8_t> header(header_size);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(header.data()), static_cast<std::streamsize>(header_size));
  if (!f) throw std::runtime_error(path.string() + ": cannot read the 7200 file header");
  if (!patch_file_header(header, catalog_size, catalog_at)) return false;
  f.seekp(0);
  f.write(reinterpret_cast<const char*>(header.data()), static_cast<std::streamsize>(header_size));
  if (!f) throw std::runtime_error(path.string() + ": cannot rewrite the 7200 file header");
  return true;
}

// ---- Decoder ------------------------------------------------------------------------------------

bool sniff(std::span<const std::uint8_t> head) noexcept {
  if (head.size() < 8) return false;
  ByteReader r(head);
  const auto version = r.get<std::uint16_t>();
  r.skip(2);
  return version >= 1 && version <= kProtocolVersion && r.get<std::uint32_t>() == kSyncPattern;
}

namespace {

constexpr model::UtcNs kSameTimeNs = 1'000'000;  // records within 1 ms describe the same instant

std::string hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%x", v);
  return buf;
}

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

/// State carried between records of one recording.
class RecordingDecoder {
 public:
  RecordingDecoder(std::span<const std::uint8_t> bytes,
                   const std::function<void(const Decoded&)>& on_datagram)
      : bytes_(bytes), on_(on_datagram) {}

  void run() {
    std::size_t at = 0;
    while (at < bytes_.size()) {
      RecordView v;
      const DecodeStatus s = parse_record(bytes_, at, v);
      if (s != DecodeStatus::ok) {
        // Report the bad stretch up to the next plausible record and continue there.
        const std::size_t next = find_next_record(bytes_, at);
        Decoded d;
        d.info.offset = at;
        d.info.format = Format::s7k;
        d.info.size = next - at;
        d.info.status = s;
        if (s != DecodeStatus::bad_sync && bytes_.size() - at >= 36) {
          ByteReader r(bytes_, at + 32);
          d.info.type = std::to_string(r.get<std::uint32_t>());
        }
        d.info.detail = "record size field " + std::to_string(v.frame.size) + ", resync at byte " +
                        std::to_string(next);
        on_(d);
        at = next;
        continue;
      }
      handle(at, v);
      at += v.frame.size;
    }
  }

 private:
  bool next_is(std::size_t after, std::uint32_t type, model::UtcNs t, RecordView& next) const noexcept {
    if (parse_record(bytes_, after, next) != DecodeStatus::ok) return false;
    return next.frame.record_type == type && std::llabs(next.frame.t_utc_ns - t) < kSameTimeNs;
  }

  void handle(std::size_t at, const RecordView& v) {
    Decoded d;
    d.info.offset = at;
    d.info.format = Format::s7k;
    d.info.type = std::to_string(v.frame.record_type);
    d.info.t_utc_ns = v.frame.t_utc_ns;
    d.info.size = v.frame.size;
    DecodeStatus s = DecodeStatus::ok;
    const std::size_t after = at + v.frame.size;
    switch (v.frame.record_type) {
      case kSonarSettings: {
        settings_ = model::Ping{};
        s = decode_sonar_settings(v, settings_);
        have_settings_ = s == DecodeStatus::ok;
        if (have_settings_) {
          wc_ping_ = settings_.ping_counter;
          wc_sample_rate_hz_ = settings_.sample_rate_hz;
          wc_sound_speed_m_s_ = settings_.sound_speed_at_tx_m_s;
        }
        d.info.detail = "sonar settings, ping " + std::to_string(settings_.ping_counter) +
                        fmt(", %.0f Hz, sound speed %.1f m/s",
                            settings_.tx_sectors.empty()
                                ? 0.0
                                : static_cast<double>(settings_.tx_sectors.front().centre_frequency_hz),
                            static_cast<double>(settings_.sound_speed_at_tx_m_s));
        break;
      }
      case kBeamformed:
      case kCompressedWaterColumn: {
        model::WaterColumn wc;
        wc.sample_rate_hz = wc_sample_rate_hz_;
        wc.sound_speed_at_tx_m_s = wc_sound_speed_m_s_;
        s = v.frame.record_type == kBeamformed ? decode_beamformed(v, wc)
                                               : decode_compressed_water_column(v, wc);
        if (s == DecodeStatus::ok) {
          if (v.frame.record_type == kBeamformed && wc.ping_counter != wc_ping_)
            wc.sample_rate_hz = 0.0F;  // no 7000 of this ping: the rate is unknown
          if (v.frame.record_type == kCompressedWaterColumn) {
            ByteReader fr(v.body, 24);
            d.info.detail = "flags 0x" + hex(fr.get<std::uint32_t>()) + ", ";
          }
          wc.model_number = static_cast<std::uint16_t>(config_model_ != 0 ? config_model_ : v.frame.device_id);
          d.info.detail += water_column_summary(wc) + ", record version " +
                           std::to_string(v.frame.record_version);
          d.record = std::move(wc);
        }
        break;
      }
      case kBeamGeometry:
        s = decode_beam_geometry(v, geometry_);
        have_geometry_ = s == DecodeStatus::ok;
        d.info.detail = std::to_string(geometry_.along_rad.size()) + " beams";
        break;
      case kRawDetection: {
        model::Ping ping;
        RawHeader h = raw_header(v);
        if (have_settings_ && settings_.ping_counter == h.ping_number) ping = settings_;
        s = decode_raw_detection(v, ping, waterline_z_m_);
        if (s == DecodeStatus::ok) {
          if (v.frame.device_id == kGenericMbesDevice && config_model_ != 0) {
            ping.model_number = static_cast<std::uint16_t>(config_model_);
          }
          if (have_geometry_) {
            for (model::Sounding& snd : ping.soundings) {
              if (snd.beam_index < geometry_.along_rad.size()) {
                snd.along_angle_deg =
                    static_cast<float>(static_cast<double>(geometry_.along_rad[snd.beam_index]) *
                                       (180.0 / std::numbers::pi));
              }
            }
            restore_tx_sectors(geometry_, ping);  // sectors as far as 7004 states them
          }
          d.info.detail = "ping " + std::to_string(ping.ping_counter) + ", " +
                          std::to_string(ping.soundings.size()) + " soundings, " +
                          std::to_string(ping.valid_soundings()) + " valid" +
                          fmt(", lat %.7f lon %.7f", ping.lat_deg, ping.lon_deg);
          d.record = std::move(ping);
        }
        have_settings_ = false;
        break;
      }
      case kInstallation: {
        model::Installation inst;
        float freq = 0.0F;
        s = decode_installation(v, inst, freq);
        if (s == DecodeStatus::ok) {
          inst.serial_number = static_cast<std::uint32_t>(serial_);
          if (v.frame.device_id == kGenericMbesDevice && config_model_ != 0) {
            inst.model_number = static_cast<std::uint16_t>(config_model_);
          }
          waterline_z_m_ = inst.waterline_z_m;
          d.info.detail = inst.model_name + fmt(", waterline z %.3f m", inst.waterline_z_m);
          d.record = std::move(inst);
        }
        break;
      }
      case kConfiguration: {
        std::string description;
        s = decode_configuration(v, serial_, description, config_model_);
        d.info.detail = "configuration: " + description + ", serial " + std::to_string(serial_);
        break;
      }
      case kPosition: {
        model::PositionSample p;
        s = decode_position(v, p);
        if (s == DecodeStatus::ok) {
          RecordView nav;
          if (next_is(after, kNavigation, v.frame.t_utc_ns, nav)) {
            model::PositionSample p2;
            double heading = 0.0;
            if (decode_navigation(nav, p2, heading) == DecodeStatus::ok) {
              p.fix_quality_m = p2.fix_quality_m;
              p.sog_m_s = p2.sog_m_s;
              p.cog_deg = p2.cog_deg;
              merged_at_ = after;
            }
          }
          d.info.detail = fmt("lat %.7f lon %.7f height %.2f m", p.lat_deg, p.lon_deg,
                              p.ellipsoid_height_m);
          d.record = std::move(p);
        }
        break;
      }
      case kNavigation: {
        model::PositionSample p;
        double heading = 0.0;
        s = decode_navigation(v, p, heading);
        if (s == DecodeStatus::ok) {
          d.info.detail = fmt("lat %.7f lon %.7f heading %.2f deg", p.lat_deg, p.lon_deg, heading);
          if (merged_at_ == at) {
            d.info.detail += " (merged into the preceding 1003)";
          } else {
            d.record = std::move(p);
          }
        }
        break;
      }
      case kAttitude: {
        AttitudeBlock block;
        s = decode_attitude(v, block);
        if (s == DecodeStatus::ok) {
          d.info.detail = std::to_string(block.size()) + " attitude samples";
          if (!block.empty()) {
            attitude_first_ = block.front().t_utc_ns;
            attitude_last_ = block.back().t_utc_ns;
          }
          d.record = std::move(block);
        }
        break;
      }
      case kRollPitchHeave: {
        model::AttitudeSample a;
        s = decode_roll_pitch_heave(v, a);
        if (s == DecodeStatus::ok) {
          RecordView hdg;
          double heading = 0.0;
          if (next_is(after, kHeading, v.frame.t_utc_ns, hdg) &&
              decode_heading(hdg, heading) == DecodeStatus::ok) {
            a.heading_deg = heading;
          }
          d.info.detail = fmt("roll %.3f pitch %.3f heave %.3f", a.roll_deg, a.pitch_deg, a.heave_up_m);
          if (a.t_utc_ns >= attitude_first_ - kSameTimeNs && a.t_utc_ns <= attitude_last_ + kSameTimeNs &&
              attitude_last_ != 0) {
            d.info.detail += " (held in the preceding 1016)";
          } else {
            d.record = AttitudeBlock{a};
          }
        }
        break;
      }
      case kHeading: {
        double heading = 0.0;
        s = decode_heading(v, heading);
        d.info.detail = fmt("heading %.3f deg", heading);
        break;
      }
      case kSoundVelocityProfile: {
        model::SoundVelocityProfile svp;
        s = decode_sound_velocity_profile(v, svp);
        if (s == DecodeStatus::ok) {
          d.info.detail = std::to_string(svp.points.size()) + " points";
          d.record = std::move(svp);
        }
        break;
      }
      case kSurfaceSoundVelocity: {
        model::SurfaceSoundSpeed sv;
        s = decode_surface_sound_speed(v, sv);
        if (s == DecodeStatus::ok) {
          d.info.detail = fmt("%.2f m/s", sv.speed_m_s);
          d.record = sv;
        }
        break;
      }
      case kFileHeader: {
        FileHeaderInfo info;
        std::uint32_t cat_size = 0;
        std::uint64_t cat_offset = 0;
        s = decode_file_header(v, info, cat_size, cat_offset);
        d.info.detail = "file header " + info.recording_name + ", catalogue at byte " +
                        std::to_string(cat_offset);
        break;
      }
      case kFileCatalog: {
        std::vector<CatalogEntry> entries;
        s = decode_file_catalog(v, entries);
        d.info.detail = "file catalogue, " + std::to_string(entries.size()) + " records";
        break;
      }
      case kRemoteControl: {
        RemoteControl rc;
        s = decode_remote_control(v, rc);
        d.info.detail = "remote control " + std::to_string(rc.command_id);
        break;
      }
      case kRemoteAck:
      case kRemoteNak: {
        RemoteReply reply;
        s = decode_remote_reply(v, reply);
        d.info.detail = "ticket " + std::to_string(reply.ticket);
        break;
      }
      default:
        s = DecodeStatus::unsupported;
        d.info.detail = "record type not translated";
        break;
    }
    d.info.status = s;
    on_(d);
  }

  struct RawHeader {
    std::uint32_t ping_number = 0;
  };
  static RawHeader raw_header(const RecordView& v) noexcept {
    ByteReader r(v.body, 8);
    return RawHeader{r.get<std::uint32_t>()};
  }

  std::span<const std::uint8_t> bytes_;
  const std::function<void(const Decoded&)>& on_;
  model::Ping settings_;
  bool have_settings_ = false;
  BeamGeometry geometry_;
  bool have_geometry_ = false;
  double waterline_z_m_ = 0.0;
  std::uint64_t serial_ = 0;
  std::uint32_t config_model_ = 0;  // model number from the 7001 XML (mbemu files)
  std::size_t merged_at_ = static_cast<std::size_t>(-1);
  model::UtcNs attitude_first_ = 0;
  model::UtcNs attitude_last_ = 0;
  std::uint32_t wc_ping_ = 0;           // the last 7000's ping, sample rate and sound speed
  float wc_sample_rate_hz_ = 0.0F;
  float wc_sound_speed_m_s_ = 1500.0F;
};

}  // namespace

void decode_recording(std::span<const std::uint8_t> bytes,
                      const std::function<void(const Decoded&)>& on_datagram) {
  RecordingDecoder(bytes, on_datagram).run();
}

}  // namespace mbemu::protocols::s7k

namespace mbemu::protocols {

namespace {
bool s7k_sniff(std::span<const std::uint8_t> head) noexcept { return s7k::sniff(head); }
void s7k_decode(std::span<const std::uint8_t> bytes,
                const std::function<void(const Decoded&)>& on_datagram) {
  s7k::decode_recording(bytes, on_datagram);
}
std::unique_ptr<RecordSink> s7k_make_writer(std::function<void(std::span<const std::uint8_t>)> out,
                                            const model::Installation& installation) {
  return std::make_unique<s7k::FileWriter>(std::move(out), installation);
}
}  // namespace

const Codec& s7k_codec() {
  static const Codec codec{Format::s7k, ".s7k", &s7k_sniff, &s7k_decode, &s7k_make_writer,
                           &s7k::finalize_file};
  return codec;
}

}  // namespace mbemu::protocols
