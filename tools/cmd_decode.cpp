// mbemu decode FILE [--json] [--all]: lists the datagrams of a KMALL, .all or s7k recording (the
// format is sniffed with each codec). Default: one line per ping and per bad datagram, then a
// summary of the sensor datagrams; --all: one line per datagram; --json: JSON Lines, one object
// per datagram. Corrupt input is reported (offset, type, reason) and decoding continues.
// Exit 1 when the file cannot be read or is in none of the formats, 0 otherwise.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "protocols/codec.hpp"
#include "src/model/time.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {

namespace {

using protocols::Decoded;

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string json_number(double v, int decimals) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string time_text(model::UtcNs t) { return t == 0 ? std::string("-") : model::to_iso8601(t); }

/// Key numbers of a ping: valid soundings, mean and range of z re the reference point.
struct PingSummary {
  std::size_t soundings = 0;
  std::size_t valid = 0;
  double mean_z_m = NAN;
  double min_z_m = NAN;
  double max_z_m = NAN;
};

PingSummary summarise(const model::Ping& p) {
  PingSummary s;
  s.soundings = p.soundings.size();
  double sum = 0.0;
  for (const model::Sounding& b : p.soundings) {
    if (!b.valid()) continue;
    const double z = static_cast<double>(b.z_m);
    sum += z;
    s.min_z_m = s.valid == 0 ? z : std::min(s.min_z_m, z);
    s.max_z_m = s.valid == 0 ? z : std::max(s.max_z_m, z);
    ++s.valid;
  }
  if (s.valid > 0) s.mean_z_m = sum / static_cast<double>(s.valid);
  return s;
}

// The record-specific fields, as JSON members (each starting with a comma) or as text.
std::string json_fields(const protocols::Record& r) {
  std::string j;
  if (const auto* p = std::get_if<model::Ping>(&r)) {
    const PingSummary s = summarise(*p);
    j += ",\"ping_counter\":" + std::to_string(p->ping_counter);
    j += ",\"soundings\":" + std::to_string(s.soundings);
    j += ",\"valid_soundings\":" + std::to_string(s.valid);
    j += ",\"lat_deg\":" + json_number(p->lat_deg, 9);
    j += ",\"lon_deg\":" + json_number(p->lon_deg, 9);
    j += ",\"heading_deg\":" + json_number(static_cast<double>(p->heading_deg), 3);
    j += ",\"sound_speed_m_s\":" + json_number(static_cast<double>(p->sound_speed_at_tx_m_s), 2);
    j += ",\"tx_sectors\":" + std::to_string(p->tx_sectors.size());
    j += ",\"mean_z_m\":" + json_number(s.mean_z_m, 3);
    j += ",\"min_z_m\":" + json_number(s.min_z_m, 3);
    j += ",\"max_z_m\":" + json_number(s.max_z_m, 3);
    j += ",\"si_samples\":" + std::to_string(p->si_samples_cdb.size());
  } else if (const auto* f = std::get_if<model::PositionSample>(&r)) {
    j += ",\"lat_deg\":" + json_number(f->lat_deg, 9) + ",\"lon_deg\":" + json_number(f->lon_deg, 9);
    j += ",\"raw\":" + json_string(f->raw_sentence);
  } else if (const auto* a = std::get_if<protocols::AttitudeBlock>(&r)) {
    j += ",\"samples\":" + std::to_string(a->size());
    if (!a->empty()) {
      j += ",\"roll_deg\":" + json_number(a->front().roll_deg, 3);
      j += ",\"pitch_deg\":" + json_number(a->front().pitch_deg, 3);
      j += ",\"heading_deg\":" + json_number(a->front().heading_deg, 3);
      j += ",\"heave_up_m\":" + json_number(a->front().heave_up_m, 3);
    }
  } else if (const auto* v = std::get_if<model::SoundVelocityProfile>(&r)) {
    j += ",\"points\":" + std::to_string(v->points.size());
    if (!v->points.empty())
      j += ",\"max_depth_m\":" + json_number(v->points.back().depth_m, 2);
  } else if (const auto* sv = std::get_if<model::SurfaceSoundSpeed>(&r)) {
    j += ",\"sound_speed_m_s\":" + json_number(sv->speed_m_s, 2);
  } else if (const auto* c = std::get_if<model::ClockSample>(&r)) {
    j += ",\"raw\":" + json_string(c->raw_sentence);
  } else if (const auto* in = std::get_if<model::Installation>(&r)) {
    j += ",\"model\":" + json_string(in->model_name) + ",\"serial\":" + std::to_string(in->serial_number);
  } else if (const auto* wc = std::get_if<model::WaterColumn>(&r)) {
    j += ",\"ping_counter\":" + std::to_string(wc->ping_counter);
    j += ",\"rx_fan\":" + std::to_string(wc->rx_fan_index);
    j += ",\"beams\":" + std::to_string(wc->beams.size());
    j += ",\"samples\":" + std::to_string(wc->total_samples());
    j += ",\"sample_rate_hz\":" + json_number(static_cast<double>(wc->sample_rate_hz), 1);
    j += ",\"phase_bits\":" + std::to_string(wc->phase == model::WaterColumnPhase::off ? 0
                                               : wc->phase == model::WaterColumnPhase::bits8 ? 8 : 16);
  }
  return j;
}

std::string text_fields(const protocols::Record& r) {
  std::ostringstream os;
  if (const auto* p = std::get_if<model::Ping>(&r)) {
    const PingSummary s = summarise(*p);
    char buf[200];
    std::snprintf(buf, sizeof buf, "ping %u  %zu/%zu valid  lat %.7f lon %.7f  hdg %.2f  z %.2f m (%.2f..%.2f)",
                  p->ping_counter, s.valid, s.soundings, p->lat_deg, p->lon_deg,
                  static_cast<double>(p->heading_deg), s.mean_z_m, s.min_z_m, s.max_z_m);
    os << buf;
  } else if (const auto* f = std::get_if<model::PositionSample>(&r)) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "lat %.7f lon %.7f", f->lat_deg, f->lon_deg);
    os << buf;
  } else if (const auto* a = std::get_if<protocols::AttitudeBlock>(&r)) {
    os << a->size() << " attitude samples";
  } else if (const auto* v = std::get_if<model::SoundVelocityProfile>(&r)) {
    os << v->points.size() << " points";
  } else if (const auto* sv = std::get_if<model::SurfaceSoundSpeed>(&r)) {
    os << sv->speed_m_s << " m/s";
  } else if (const auto* c = std::get_if<model::ClockSample>(&r)) {
    os << c->raw_sentence;
  } else if (const auto* in = std::get_if<model::Installation>(&r)) {
    os << in->model_name << " serial " << in->serial_number;
  } else if (const auto* wc = std::get_if<model::WaterColumn>(&r)) {
    os << "water column ping " << wc->ping_counter << "  " << wc->beams.size() << " beams  "
       << wc->total_samples() << " samples";
  }
  return os.str();
}

int run_decode(const Args& args) {
  if (args.positional().size() != 1) throw UsageError("expected one FILE");
  const std::string& path = args.positional()[0];
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    std::cerr << "mbemu decode: cannot read " << path << '\n';
    return 1;
  }
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  const protocols::Codec* codec = protocols::detect_codec(bytes);
  if (codec == nullptr) {
    std::cerr << "mbemu decode: " << path << " is not a KMALL, .all or s7k recording\n";
    return 1;
  }
  const bool json = args.flag("json");
  const bool all = args.flag("all");
  struct TypeCount {
    std::size_t n = 0;
    model::UtcNs first = 0, last = 0;
  };
  std::map<std::string, TypeCount> counts;
  std::size_t bad = 0;
  std::string line;
  codec->decode(bytes, [&](const Decoded& d) {
    const bool ok = d.info.status == protocols::DecodeStatus::ok;
    const std::string status(protocols::status_name(d.info.status));
    TypeCount& tc = counts[d.info.type];
    ++tc.n;
    if (d.info.t_utc_ns != 0) {
      if (tc.first == 0) tc.first = d.info.t_utc_ns;
      tc.last = d.info.t_utc_ns;
    }
    if (!ok && d.info.status != protocols::DecodeStatus::unsupported) ++bad;
    if (json) {
      line = "{\"offset\":" + std::to_string(d.info.offset);
      line += ",\"format\":" + json_string(protocols::format_name(d.info.format));
      line += ",\"type\":" + json_string(d.info.type);
      line += ",\"time_utc\":" + (d.info.t_utc_ns == 0 ? std::string("null") : json_string(model::to_iso8601(d.info.t_utc_ns)));
      line += ",\"size\":" + std::to_string(d.info.size);
      line += ",\"status\":" + json_string(ok ? std::string("ok") : status);
      if (!d.info.detail.empty()) line += ",\"detail\":" + json_string(d.info.detail);
      line += json_fields(d.record) + "}";
      std::cout << line << '\n';
      return;
    }
    const bool is_ping = std::holds_alternative<model::Ping>(d.record);
    const bool is_wc = std::holds_alternative<model::WaterColumn>(d.record);  // beams, samples, version
    if (!(all || is_ping || is_wc || (!ok && d.info.status != protocols::DecodeStatus::unsupported))) return;
    char head[160];
    std::snprintf(head, sizeof head, "%10zu  %-5s %-6s %-27s %7zu  %-12s ", d.info.offset,
                  std::string(protocols::format_name(d.info.format)).c_str(), d.info.type.c_str(),
                  time_text(d.info.t_utc_ns).c_str(), d.info.size, ok ? "ok" : status.c_str());
    std::cout << head << text_fields(d.record);
    if (!ok || is_wc || (all && !d.info.detail.empty())) std::cout << "  " << d.info.detail;
    std::cout << '\n';
  });
  if (!json) {
    std::cout << "\n" << path << ": " << protocols::format_name(codec->format) << ", " << bytes.size()
              << " bytes, " << bad << " bad datagram(s)\n";
    for (const auto& [type, tc] : counts)
      std::cout << "  " << type << std::string(type.size() < 8 ? 8 - type.size() : 1, ' ') << tc.n
                << "  " << time_text(tc.first) << " .. " << time_text(tc.last) << '\n';
  }
  return 0;
}

const Registrar registrar{Command{
    "decode",
    "list the datagrams of a .kmall, .all or .s7k recording",
    "FILE",
    {{"json", "", "JSON Lines: one object per datagram"},
     {"all", "", "one line per datagram (default: pings, water columns, errors and a summary)"}},
    &run_decode}};

}  // namespace
}  // namespace mbemu::tools
