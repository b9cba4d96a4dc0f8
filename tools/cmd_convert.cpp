// mbemu convert IN OUT: translates a recording between KMALL, .all and s7k through the
// format-neutral records (protocols/codec.hpp); the output format follows OUT's extension.
// What the output carries in separate datagrams but the input lacks is synthesised from the
// pings: a position fix (with a GGA sentence built from it), an attitude sample, a clock message
// (at most one a second) and, before the first ping, a sound speed profile that is constant at the
// ping's surface sound speed (the only profile a ping implies).
// Exit 0 on success, 1 when IN cannot be read or is in no known format, or OUT cannot be written.

#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "drivers/nav_format.hpp"
#include "protocols/codec.hpp"
#include "protocols/synthesis.hpp"
#include "src/model/time.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {

namespace {

using protocols::Decoded;
using protocols::Record;

// A sentence as a raw_sentence field holds it: without the CR LF the formatters end it with.
std::string without_crlf(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

model::PositionSample position_from(const model::Ping& p) {
  model::PositionSample f = protocols::position_of(p);
  std::string gga;
  drivers::format::append_gga(gga, "GP", f);
  f.raw_sentence = without_crlf(std::move(gga));
  return f;
}

protocols::AttitudeBlock attitude_from(const model::Ping& p) {
  return {protocols::attitude_of(p)};
}

model::ClockSample clock_from(const model::Ping& p) {
  model::ClockSample c;
  c.t_utc_ns = p.t_utc_ns;
  c.t_received_utc_ns = p.t_utc_ns;
  std::string zda;
  drivers::format::append_zda(zda, "GP", p.t_utc_ns);
  c.raw_sentence = without_crlf(std::move(zda));
  return c;
}

model::SoundVelocityProfile svp_from(const model::Ping& p) {
  model::SoundVelocityProfile s;
  s.t_utc_ns = p.t_utc_ns;
  s.lat_deg = p.lat_deg;
  s.lon_deg = p.lon_deg;
  const double c = static_cast<double>(p.sound_speed_at_tx_m_s);
  s.points = {{0.0, c, 0.0, 0.0}, {12'000.0, c, 0.0, 0.0}};
  return s;
}

int run_convert(const Args& args) {
  if (args.positional().size() != 2) throw UsageError("expected IN and OUT");
  const std::string& in_path = args.positional()[0];
  const std::string& out_path = args.positional()[1];
  const protocols::Codec* out_codec = protocols::codec_for_path(out_path);
  if (out_codec == nullptr) throw UsageError("OUT must end in .kmall, .all or .s7k: " + out_path);

  std::ifstream in(in_path, std::ios::binary);
  if (!in) {
    std::cerr << "mbemu convert: cannot read " << in_path << '\n';
    return 1;
  }
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const protocols::Codec* in_codec = protocols::detect_codec(bytes);
  if (in_codec == nullptr) {
    std::cerr << "mbemu convert: " << in_path << " is not a KMALL, .all or s7k recording\n";
    return 1;
  }

  // Pass 1: the records, and which kinds the input has.
  std::vector<Record> records;
  std::size_t bad = 0;
  bool has_position = false, has_attitude = false, has_svp = false, has_clock = false;
  const model::Installation* installation = nullptr;
  in_codec->decode(bytes, [&](const Decoded& d) {
    if (d.info.status != protocols::DecodeStatus::ok) {
      if (d.info.status != protocols::DecodeStatus::unsupported) {
        ++bad;
        std::cerr << "mbemu convert: skipped " << d.info.type << " at offset " << d.info.offset << ": "
                  << protocols::status_name(d.info.status) << ' ' << d.info.detail << '\n';
      }
      return;
    }
    if (std::holds_alternative<std::monostate>(d.record)) return;
    has_position = has_position || std::holds_alternative<model::PositionSample>(d.record);
    has_attitude = has_attitude || std::holds_alternative<protocols::AttitudeBlock>(d.record);
    has_svp = has_svp || std::holds_alternative<model::SoundVelocityProfile>(d.record);
    has_clock = has_clock || std::holds_alternative<model::ClockSample>(d.record);
    records.push_back(d.record);
  });
  model::Installation inst;
  for (const Record& r : records) {
    if (installation == nullptr)
      if (const auto* i = std::get_if<model::Installation>(&r)) installation = i;
  }
  if (installation != nullptr) {
    inst = *installation;
  } else {
    for (const Record& r : records)
      if (const auto* p = std::get_if<model::Ping>(&r)) {
        inst.model_number = p->model_number;
        inst.model_name = "EM" + std::to_string(p->model_number);
        inst.system_id = p->system_id;
        inst.serial_number = p->serial_number;
        break;
      }
  }

  // Pass 2: write, synthesising what the output needs and the input lacks.
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  if (!out) {
    std::cerr << "mbemu convert: cannot write " << out_path << '\n';
    return 1;
  }
  auto sink = out_codec->make_writer(
      [&](std::span<const std::uint8_t> b) {
        out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
      },
      inst);
  std::size_t pings = 0, written = 0, synthesised = 0;
  bool svp_done = has_svp;
  model::UtcNs last_clock = 0;
  for (const Record& r : records) {
    // The installation went to the writer; repeats (the .all stop datagram 'i', a second 7030)
    // would only add copies.
    if (std::holds_alternative<model::Installation>(r)) continue;
    if (const auto* p = std::get_if<model::Ping>(&r)) {
      if (!svp_done) {
        sink->write(Record{svp_from(*p)});
        svp_done = true;
        ++synthesised;
      }
      if (!has_clock && (last_clock == 0 || p->t_utc_ns - last_clock >= model::kNsPerSecond)) {
        sink->write(Record{clock_from(*p)});
        last_clock = p->t_utc_ns;
        ++synthesised;
      }
      if (!has_position) {
        sink->write(Record{position_from(*p)});
        ++synthesised;
      }
      if (!has_attitude) {
        sink->write(Record{attitude_from(*p)});
        ++synthesised;
      }
      ++pings;
    }
    sink->write(r);
    ++written;
  }
  sink->finish();
  out.close();
  if (!out || (out_codec->finalize_file != nullptr && !out_codec->finalize_file(out_path))) {
    std::cerr << "mbemu convert: writing " << out_path << " failed\n";
    return 1;
  }
  std::cout << in_path << " (" << protocols::format_name(in_codec->format) << ") -> " << out_path << " ("
            << protocols::format_name(out_codec->format) << "): " << pings << " pings, " << written
            << " records, " << synthesised << " synthesised, " << bad << " bad datagrams skipped\n";
  return 0;
}

const Registrar registrar{Command{
    "convert",
    "translate a recording between .kmall, .all and .s7k (by OUT's extension)",
    "IN OUT",
    {},
    &run_convert}};

}  // namespace
}  // namespace mbemu::tools
