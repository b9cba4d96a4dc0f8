#include "protocols/all/decoder.hpp"

#include "protocols/all/water_column.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace mbemu::protocols::all {
namespace {

/// What a datagram type is (for the listing of types mbemu does not translate).
const char* type_description(std::uint8_t type) noexcept {
  switch (type) {
    case '0': return "PU id outputs";
    case '1': return "PU status output";
    case '3': return "extra parameters";
    case 'B': return "BIST result";
    case 'E': return "single beam echo sounder depth";
    case 'F': return "raw range and beam angle (F)";
    case 'J': return "mechanical transducer tilt";
    case 'K': return "central beams echogram";
    case 'O': return "quality factor 79";
    case 'S': return "seabed image";
    case 'T': return "tide";
    case 'W': return "SSP output";
    case 'Y': return "seabed image 89";
    case 'h': return "depth (pressure) or height";
    case 'k': return "water column";
    case 'n': return "network attitude velocity 110";
    case 'r': return "remote information";
    default: return "unknown type";
  }
}

struct Frame {
  std::size_t offset = 0;  ///< of the length field
  std::size_t size = 0;    ///< bytes in the input (length field included)
  DecodeStatus status = DecodeStatus::ok;
  std::span<const std::uint8_t> dg;  ///< STX .. checksum when status is ok
  Header header;
  bool has_header = false;
};

std::uint32_t read_u32(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

/// Splits a recording into datagrams and bad stretches (see decoder.hpp).
std::vector<Frame> walk(std::span<const std::uint8_t> bytes) {
  std::vector<Frame> frames;
  const std::size_t n = bytes.size();
  std::size_t pos = 0;
  while (pos < n) {
    Frame f;
    f.offset = pos;
    DecodeStatus bad = DecodeStatus::truncated;
    if (n - pos >= 4) {
      const std::uint32_t len = read_u32(bytes, pos);
      const bool stx = n - pos > 4 && bytes[pos + 4] == kStx;
      const bool len_ok = len >= kMinDatagramBytes && len <= kMaxDatagramBytes;
      if (stx && len_ok && n - pos - 4 >= len) {
        const auto dg = bytes.subspan(pos + 4, len);
        f.has_header = read_header(dg, f.header);
        const DecodeStatus st = check_datagram(dg);
        const std::size_t next = pos + 4 + len;
        if (st == DecodeStatus::ok || next == n || plausible_file_datagram_at(bytes, next)) {
          f.status = st;
          f.dg = dg;
          f.size = 4 + len;
          frames.push_back(f);
          pos = next;
          continue;
        }
        bad = st;
      } else if (stx && len_ok) {
        bad = DecodeStatus::truncated;
        f.has_header = read_header(bytes.subspan(pos + 4), f.header);
      } else if (n - pos > 4) {
        bad = stx ? DecodeStatus::bad_length : DecodeStatus::bad_sync;
      }
    }
    // Resynchronise: the next offset where a whole valid datagram starts.
    std::size_t q = pos + 1;
    while (q < n && !valid_file_datagram_at(bytes, q)) ++q;
    f.status = bad;
    f.size = q - pos;
    frames.push_back(f);
    pos = q;
  }
  return frames;
}

/// The navigation of a recording, for the pings.
struct NavSeries {
  std::vector<model::PositionSample> positions;  // raw sentences dropped
  std::vector<model::AttitudeSample> attitude;   // full attitude samples only ('A')
};

template <typename T, typename Get>
bool interpolate(const std::vector<T>& v, model::UtcNs t, Get get, double& out) {
  if (v.empty()) return false;
  const auto it = std::lower_bound(v.begin(), v.end(), t,
                                   [](const T& s, model::UtcNs x) { return s.t_utc_ns < x; });
  if (it == v.end()) {
    out = get(v.back());
    return true;
  }
  if (it == v.begin() || it->t_utc_ns == t) {
    out = get(*it);
    return true;
  }
  const T& a = *(it - 1);
  const T& b = *it;
  const double w = model::seconds_between(a.t_utc_ns, t) / model::seconds_between(a.t_utc_ns, b.t_utc_ns);
  out = get(a) + w * (get(b) - get(a));
  return true;
}

void enrich_ping(const NavSeries& nav, model::Ping& p) {
  double v = 0.0;
  const model::UtcNs t = p.t_utc_ns;
  if (interpolate(nav.positions, t, [](const model::PositionSample& s) { return s.lat_deg; }, v)) {
    p.lat_deg = v;
    (void)interpolate(nav.positions, t, [](const model::PositionSample& s) { return s.lon_deg; }, p.lon_deg);
    (void)interpolate(nav.positions, t,
                      [](const model::PositionSample& s) { return s.ellipsoid_height_m; }, v);
    p.ellipsoid_height_m = static_cast<float>(v);
    (void)interpolate(nav.positions, t,
                      [](const model::PositionSample& s) { return static_cast<double>(s.sog_m_s); }, v);
    p.sog_m_s = static_cast<float>(v);
    // Course: nearest fix (angles do not interpolate linearly across north).
    const auto it = std::lower_bound(
        nav.positions.begin(), nav.positions.end(), t,
        [](const model::PositionSample& s, model::UtcNs x) { return s.t_utc_ns < x; });
    p.cog_deg = (it == nav.positions.end() ? nav.positions.back() : *it).cog_deg;
    p.position_status = 0;
  } else {
    p.position_status = 1;
  }
  if (interpolate(nav.attitude, t, [](const model::AttitudeSample& s) { return s.roll_deg; }, v)) {
    p.roll_deg = static_cast<float>(v);
    (void)interpolate(nav.attitude, t, [](const model::AttitudeSample& s) { return s.pitch_deg; }, v);
    p.pitch_deg = static_cast<float>(v);
    (void)interpolate(nav.attitude, t, [](const model::AttitudeSample& s) { return s.heave_up_m; }, v);
    p.heave_up_m = static_cast<float>(v);
    p.attitude_status = 0;
  } else {
    p.attitude_status = 1;
  }
}

bool is_ping_type(std::uint8_t t) noexcept { return t == 'X' || t == 'N' || t == 'D' || t == 'f'; }

/// The other datagram of the same ping ('N' for 'X', 'f' for 'D' and back).
std::uint8_t partner_of(std::uint8_t t) noexcept {
  switch (t) {
    case 'X': return 'N';
    case 'N': return 'X';
    case 'D': return 'f';
    case 'f': return 'D';
    default: return 0;
  }
}

/// When frames[at] is the good 'Y' of the ping with header h (same counter, serial, date, time)
/// and its beams match, adds its seabed image to `ping` and fills `report` with its (record-less)
/// report; false, ping unchanged, otherwise.
bool add_seabed_image(const std::vector<Frame>& frames, std::size_t at, const Header& h,
                      model::Ping& ping, Decoded& report) {
  if (at >= frames.size()) return false;
  const Frame& y = frames[at];
  if (y.status != DecodeStatus::ok || !y.has_header || y.header.type != 'Y' ||
      y.header.counter != h.counter || y.header.serial != h.serial || y.header.date != h.date ||
      y.header.time_ms != h.time_ms) {
    return false;
  }
  const DatagramView v{y.dg, y.header};
  if (decode_seabed_image89(v, ping) != DecodeStatus::ok) return false;
  report.info = DatagramInfo{};
  report.info.offset = y.offset;
  report.info.format = Format::all;
  report.info.size = y.size;
  report.info.type = type_name('Y');
  report.info.t_utc_ns = y.header.t_utc_ns;
  report.info.status = DecodeStatus::ok;
  report.info.detail = "seabed image of ping " + std::to_string(h.counter) + ", " +
                       std::to_string(ping.si_samples_cdb.size()) + " samples, merged into it";
  report.record = std::monostate{};
  return true;
}

/// Re-joins the 'k' datagrams of one ping (same counter, date and time, numbers 1..n in order):
/// each part is reported without a record ("part k/n"), the last one with the whole water column.
/// A part out of sequence drops the pending ping (reported as bad_field).
class WaterColumnJoiner {
 public:
  void add(const Frame& f, Decoded& d) {
    auto& wc = std::get<model::WaterColumn>(d.record);
    ByteReader r(f.dg, kHeaderBytes);
    const auto n = r.get<std::uint16_t>();
    const auto k = r.get<std::uint16_t>();
    if (n == 1) {
      pending_ = false;
      return;  // whole in one datagram
    }
    const bool same = pending_ && k == next_ && n == parts_ && f.header.counter == counter_ &&
                      f.header.date == date_ && f.header.time_ms == time_ms_;
    if (k == 1) {
      whole_ = std::move(wc);
      pending_ = true;
      parts_ = n;
      next_ = 2;
      counter_ = f.header.counter;
      date_ = f.header.date;
      time_ms_ = f.header.time_ms;
    } else if (same) {
      append_water_column(whole_, wc);
      ++next_;
    } else {
      pending_ = false;
      d.record = std::monostate{};
      d.info.status = DecodeStatus::bad_field;
      d.info.detail += " (out of sequence: the ping's water column is dropped)";
      return;
    }
    if (k == n) {
      pending_ = false;
      d.info.detail = water_column_summary(whole_) + ", re-joined from " + std::to_string(n) +
                      " datagrams";
      d.record = std::move(whole_);
      whole_ = model::WaterColumn{};
    } else {
      d.record = std::monostate{};
      d.info.detail += " (part kept)";
    }
  }

 private:
  model::WaterColumn whole_;
  bool pending_ = false;
  std::uint16_t parts_ = 0;
  std::uint16_t next_ = 0;
  std::uint16_t counter_ = 0;
  std::uint32_t date_ = 0;
  std::uint32_t time_ms_ = 0;
};

void set_ping_detail(Decoded& d) {
  const auto* p = std::get_if<model::Ping>(&d.record);
  if (p == nullptr) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "ping %u, %zu beams, %zu valid, %zu sectors", p->ping_counter,
                p->soundings.size(), p->valid_soundings(), p->tx_sectors.size());
  d.info.detail = buf;
}

}  // namespace

void decode_datagram(std::span<const std::uint8_t> dg, std::size_t offset, DecodeContext& ctx,
                     Decoded& out) {
  out.info = DatagramInfo{};
  out.info.offset = offset;
  out.info.format = Format::all;
  out.info.size = dg.size();
  out.record = std::monostate{};
  DatagramView v{dg, {}};
  if (!read_header(dg, v.header)) {
    out.info.status = DecodeStatus::truncated;
    out.info.type = dg.size() >= 2 ? type_name(dg[1]) : std::string{};
    return;
  }
  out.info.type = type_name(v.header.type);
  out.info.t_utc_ns = v.header.t_utc_ns;
  out.info.status = check_datagram(dg);
  if (out.info.status != DecodeStatus::ok) return;
  DecodeStatus st = DecodeStatus::ok;
  switch (v.header.type) {
    case 'I':
    case 'i': {
      model::Installation inst;
      st = decode_installation(v, inst, out.info.detail);
      if (st == DecodeStatus::ok) {
        ctx.waterline_z_m = inst.waterline_z_m;
        ctx.rx_roll_deg = inst.rx.roll_deg;
        out.record = std::move(inst);
      }
      break;
    }
    case 'R': st = decode_runtime(v, out.info.detail); break;
    case 'U': {
      model::SoundVelocityProfile svp;
      st = decode_svp(v, svp);
      if (st == DecodeStatus::ok) {
        out.info.detail = std::to_string(svp.points.size()) + " points, taken " +
                          model::to_iso8601(svp.t_utc_ns);
        out.record = std::move(svp);
      }
      break;
    }
    case 'P': {
      model::PositionSample pos;
      double heading_deg = 0.0;
      st = decode_position(v, pos, heading_deg);
      if (st == DecodeStatus::ok) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "lat %.7f lon %.7f", pos.lat_deg, pos.lon_deg);
        out.info.detail = buf;
        out.record = std::move(pos);
      }
      break;
    }
    case 'A':
    case 'H': {
      AttitudeBlock block;
      st = v.header.type == 'A' ? decode_attitude(v, block) : decode_heading(v, block);
      if (st == DecodeStatus::ok) {
        out.info.detail = std::to_string(block.size()) + " samples";
        out.record = std::move(block);
      }
      break;
    }
    case 'C': {
      model::ClockSample c;
      st = decode_clock(v, c);
      if (st == DecodeStatus::ok) {
        out.info.detail = "external " + model::to_iso8601(c.t_utc_ns) + (c.pps_in_use ? ", 1PPS" : "");
        out.record = std::move(c);
      }
      break;
    }
    case 'G': {
      model::SurfaceSoundSpeed ss;
      st = decode_surface_sound_speed(v, ss);
      if (st == DecodeStatus::ok) {
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.1f m/s", ss.speed_m_s);
        out.info.detail = buf;
        out.record = ss;
      }
      break;
    }
    case 'X':
    case 'N':
    case 'D':
    case 'f': {
      model::Ping p;
      switch (v.header.type) {
        case 'X': st = decode_xyz88(v, ctx, p); break;
        case 'N': st = decode_raw_range_angle78(v, p); break;
        case 'D': st = decode_depth(v, ctx, p); break;
        default: st = decode_raw_range_angle_f(v, p); break;
      }
      if (st == DecodeStatus::ok) {
        out.record = std::move(p);
        set_ping_detail(out);
      }
      break;
    }
    case 'Y': {
      // Alone it has no record of its own: decode_recording adds it to the ping it belongs to.
      model::Ping p;
      st = decode_seabed_image89(v, p);
      if (st == DecodeStatus::ok) {
        out.info.detail = "seabed image, " + std::to_string(p.soundings.size()) + " beams, " +
                          std::to_string(p.si_samples_cdb.size()) + " samples";
      }
      break;
    }
    case 'k': {
      // One datagram of a ping's water column; decode_recording re-joins the parts.
      model::WaterColumn wc;
      WaterColumnPart part;
      st = decode_water_column(v, wc, part);
      if (st == DecodeStatus::ok) {
        out.info.detail = water_column_summary(wc) + ", datagram " +
                          std::to_string(part.datagram_number) + "/" + std::to_string(part.datagrams);
        out.record = std::move(wc);
      }
      break;
    }
    default:
      st = DecodeStatus::unsupported;
      out.info.detail = type_description(v.header.type);
      break;
  }
  out.info.status = st;
  if (st != DecodeStatus::ok) out.record = std::monostate{};
}

void decode_recording(std::span<const std::uint8_t> bytes,
                      const std::function<void(const Decoded&)>& on_datagram) {
  const std::vector<Frame> frames = walk(bytes);
  // First pass over the good datagrams: the navigation the pings are completed from.
  NavSeries nav;
  {
    DecodeContext scratch;
    Decoded d;
    for (const Frame& f : frames) {
      if (f.status != DecodeStatus::ok || !f.has_header) continue;
      if (f.header.type != 'P' && f.header.type != 'A') continue;
      decode_datagram(f.dg, f.offset, scratch, d);
      if (auto* pos = std::get_if<model::PositionSample>(&d.record)) {
        pos->raw_sentence.clear();
        nav.positions.push_back(std::move(*pos));
      } else if (auto* att = std::get_if<AttitudeBlock>(&d.record)) {
        nav.attitude.insert(nav.attitude.end(), att->begin(), att->end());
      }
    }
    auto by_time = [](const auto& a, const auto& b) { return a.t_utc_ns < b.t_utc_ns; };
    std::stable_sort(nav.positions.begin(), nav.positions.end(), by_time);
    std::stable_sort(nav.attitude.begin(), nav.attitude.end(), by_time);
  }

  DecodeContext ctx;
  Decoded d;
  Decoded partner;
  Decoded seabed;
  WaterColumnJoiner water_column;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    if (f.status != DecodeStatus::ok) {
      d.info = DatagramInfo{};
      d.info.offset = f.offset;
      d.info.format = Format::all;
      d.info.size = f.size;
      d.info.status = f.status;
      if (f.has_header) {
        d.info.type = type_name(f.header.type);
        d.info.t_utc_ns = f.header.t_utc_ns;
      }
      d.info.detail = std::string(status_name(f.status)) + " at offset " + std::to_string(f.offset) +
                      ", " + std::to_string(f.size) + " bytes skipped";
      d.record = std::monostate{};
      on_datagram(d);
      continue;
    }
    decode_datagram(f.dg, f.offset, ctx, d);
    d.info.size = f.size;
    if (f.header.type == 'k' && std::holds_alternative<model::WaterColumn>(d.record)) {
      water_column.add(f, d);
      on_datagram(d);
      continue;
    }
    auto* ping = std::get_if<model::Ping>(&d.record);
    if (ping != nullptr && is_ping_type(f.header.type)) {
      // The other datagram of the same ping, when it follows at once.
      const std::uint8_t want = partner_of(f.header.type);
      if (i + 1 < frames.size() && frames[i + 1].status == DecodeStatus::ok &&
          frames[i + 1].has_header && frames[i + 1].header.type == want &&
          frames[i + 1].header.counter == f.header.counter &&
          frames[i + 1].header.date == f.header.date &&
          frames[i + 1].header.time_ms == f.header.time_ms) {
        decode_datagram(frames[i + 1].dg, frames[i + 1].offset, ctx, partner);
        partner.info.size = frames[i + 1].size;
        auto* other = std::get_if<model::Ping>(&partner.record);
        const bool xyz_first = f.header.type == 'X' || f.header.type == 'D';
        if (other != nullptr) {
          model::Ping& xyz = xyz_first ? *ping : *other;
          const model::Ping& ra = xyz_first ? *other : *ping;
          if (merge_range_angle(xyz, ra, ctx)) {
            model::Ping merged = std::move(xyz);
            enrich_ping(nav, merged);
            const bool with_image = add_seabed_image(frames, i + 2, f.header, merged, seabed);
            d.record = std::monostate{};
            d.info.detail = "merged into the ping of the following " + partner.info.type;
            on_datagram(d);
            partner.record = std::move(merged);
            set_ping_detail(partner);
            on_datagram(partner);
            ++i;
            if (with_image) {
              on_datagram(seabed);
              ++i;
            }
            continue;
          }
        }
      }
      enrich_ping(nav, *ping);
      if (add_seabed_image(frames, i + 1, f.header, *ping, seabed)) {
        set_ping_detail(d);
        on_datagram(d);
        on_datagram(seabed);
        ++i;
        continue;
      }
    }
    on_datagram(d);
  }
}

bool sniff_recording(std::span<const std::uint8_t> head) noexcept {
  if (head.size() < 4 + kHeaderBytes) return false;
  const std::uint32_t len = read_u32(head, 0);
  if (len < kMinDatagramBytes || len > kMaxDatagramBytes || head[4] != kStx) return false;
  Header h;
  if (!read_header(head.subspan(4), h)) return false;
  const bool letter = (h.type >= 'A' && h.type <= 'Z') || (h.type >= 'a' && h.type <= 'z') ||
                      (h.type >= '0' && h.type <= '9');
  return letter && h.t_utc_ns != 0;
}

}  // namespace mbemu::protocols::all
