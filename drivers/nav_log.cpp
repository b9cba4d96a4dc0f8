#include "drivers/nav_log.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>

#include <zlib.h>

#include "drivers/nav_format.hpp"
#include "drivers/nmea.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::drivers {
namespace {

bool digits_at(std::string_view s, std::size_t at, std::size_t n) noexcept {
  if (at + n > s.size()) return false;
  for (std::size_t i = at; i < at + n; ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

int number_at(std::string_view s, std::size_t at, std::size_t n) noexcept {
  int v = 0;
  for (std::size_t i = at; i < at + n; ++i) v = v * 10 + (s[i] - '0');
  return v;
}

/// Calls fn(line_without_cr, line_number) for every line of `content`.
template <typename Fn>
void for_each_line(std::string_view content, Fn&& fn) {
  std::size_t line_no = 0;
  while (!content.empty()) {
    const std::size_t nl = content.find('\n');
    std::string_view line = content.substr(0, nl);
    content.remove_prefix(nl == std::string_view::npos ? content.size() : nl + 1);
    while (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!fn(line, ++line_no)) return;
  }
}

constexpr std::int64_t kNsPerSecondI = model::kNsPerSecond;

bool is_comment(std::string_view line) noexcept {
  if (line.find_first_not_of(" \t") == std::string_view::npos) return true;
  return line.front() == '#' && line.substr(0, 4) != "#KMB";
}

std::span<const std::uint8_t> as_bytes(std::string_view s) noexcept {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

std::optional<model::UtcNs> parse_logger_stamp(std::string_view s, std::string_view& rest) noexcept {
  // YYYY-MM-DDThh:mm:ss[.f]Z
  if (s.size() < 20 || !digits_at(s, 0, 4) || s[4] != '-' || !digits_at(s, 5, 2) || s[7] != '-' ||
      !digits_at(s, 8, 2) || s[10] != 'T' || !digits_at(s, 11, 2) || s[13] != ':' ||
      !digits_at(s, 14, 2) || s[16] != ':' || !digits_at(s, 17, 2))
    return std::nullopt;
  const int year = number_at(s, 0, 4), month = number_at(s, 5, 2), day = number_at(s, 8, 2);
  const int hh = number_at(s, 11, 2), mm = number_at(s, 14, 2), ss = number_at(s, 17, 2);
  if (month < 1 || month > 12 || day < 1 || day > 31 || hh > 23 || mm > 59 || ss > 60)
    return std::nullopt;
  std::size_t i = 19;
  std::int64_t frac_ns = 0;
  if (i < s.size() && s[i] == '.') {
    std::int64_t scale = 100'000'000;
    for (++i; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) {
      frac_ns += (s[i] - '0') * scale;
      scale /= 10;
    }
  }
  if (i >= s.size() || s[i] != 'Z') return std::nullopt;
  ++i;
  if (i < s.size() && s[i] == ' ') ++i;
  rest = s.substr(i);
  return model::from_civil(year, month, day, hh, mm, ss, frac_ns);
}

NavLog parse_nav_log(std::string_view content, std::string source, const NavLogOptions& options) {
  NavLog log;
  log.source = std::move(source);

  std::size_t cur_line = 0;
  model::UtcNs cur_stamp = 0;
  model::UtcNs last_t = 0;

  NavHandlers h;
  h.position = [&](const model::PositionSample& p) {
    log.positions.push_back(p);
    if (!options.keep_raw) log.positions.back().raw_sentence.clear();
  };
  h.attitude = [&](const model::AttitudeSample& a) { log.attitudes.push_back(a); };
  h.heading = [&](const HeadingSample& s) { log.headings.push_back(s); };
  h.velocity = [&](const VelocitySample& s) { log.velocities.push_back(s); };
  h.clock = [&](const model::ClockSample& c) { log.clocks.push_back(c); };
  h.position_error = [&](const PositionErrorSample& e) { log.position_errors.push_back(e); };
  h.frame = [&](const Frame& f, const DecodeResult& r) {
    LogEntry e;
    e.t_logged_utc_ns = cur_stamp;
    e.t_utc_ns = cur_stamp != 0 ? cur_stamp : (r.t_utc_ns != 0 ? r.t_utc_ns : last_t);
    if (e.t_utc_ns != 0) last_t = e.t_utc_ns;
    e.frame.assign(f.text());
    e.kind = f.kind;
    e.type = r.type;
    e.status = r.status;
    e.line = cur_line;
    log.entries.push_back(std::move(e));
  };

  NavDecoderOptions dopt;
  dopt.lexer = options.lexer;
  NavDecoder decoder(dopt, std::move(h));

  if (options.time_reference_utc_ns) {
    decoder.set_time_reference(*options.time_reference_utc_ns);
  } else if (!options.binary) {
    // The first full date and time in the log (ZDA, RMC) anchors the times of day before it.
    for_each_line(content, [&](std::string_view line, std::size_t) {
      if (is_comment(line)) return true;
      std::string_view rest = line;
      (void)parse_logger_stamp(line, rest);
      if (rest.empty() || (rest.front() != '$')) return true;
      NavMessage m;
      if (nmea::parse(rest, m) == ParseStatus::ok && m.has(field::kUtc)) {
        decoder.set_time_reference(m.t_utc_ns);
        return false;
      }
      return true;
    });
  }

  if (options.binary) {
    decoder.feed(as_bytes(content), ArrivalStamp{});
    decoder.flush();
  } else {
    for_each_line(content, [&](std::string_view line, std::size_t n) {
      ++log.lines;
      if (is_comment(line)) {
        ++log.comment_lines;
        return true;
      }
      std::string_view rest = line;
      const auto stamp = parse_logger_stamp(line, rest);
      if (stamp) ++log.stamped_lines;
      cur_line = n;
      cur_stamp = stamp.value_or(0);
      decoder.feed(as_bytes(rest), ArrivalStamp{cur_stamp, 0});
      decoder.flush();
      return true;
    });
  }
  log.counters = decoder.counters();
  log.lexer = decoder.lexer_counters();
  return log;
}

namespace {

/// The whole of a gzip file, decompressed (concatenated members too).
std::string read_gzip(const std::filesystem::path& path) {
  gzFile gz = gzopen(path.c_str(), "rb");
  if (gz == nullptr) throw model::ConfigError(path.string(), 0, "", "cannot open navigation log");
  std::string content;
  std::array<char, 1 << 16> chunk{};
  for (;;) {
    const int n = gzread(gz, chunk.data(), static_cast<unsigned>(chunk.size()));
    if (n < 0) {
      int code = 0;
      const std::string why = gzerror(gz, &code);
      gzclose(gz);
      throw model::ConfigError(path.string(), 0, "", "cannot decompress navigation log: " + why);
    }
    if (n == 0) break;
    content.append(chunk.data(), static_cast<std::size_t>(n));
  }
  // A file cut inside a gzip member reads to its end without error; closing says so.
  if (gzclose(gz) != Z_OK)
    throw model::ConfigError(path.string(), 0, "", "cannot decompress navigation log: truncated");
  return content;
}

}  // namespace

NavLog read_nav_log(const std::filesystem::path& path, const NavLogOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw model::ConfigError(path.string(), 0, "", "cannot open navigation log");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw model::ConfigError(path.string(), 0, "", "cannot read navigation log: " + ec.message());
  std::string content(static_cast<std::size_t>(size), '\0');
  in.read(content.data(), static_cast<std::streamsize>(content.size()));
  if (in.gcount() != static_cast<std::streamsize>(content.size()))
    throw model::ConfigError(path.string(), 0, "", "read error");
  constexpr unsigned char kGzipMagic[2] = {0x1f, 0x8b};
  if (content.size() >= 2 && static_cast<unsigned char>(content[0]) == kGzipMagic[0] &&
      static_cast<unsigned char>(content[1]) == kGzipMagic[1])
    content = read_gzip(path);
  return parse_nav_log(content, path.string(), options);
}

NavReplay::NavReplay(const NavLog& log, ReplayOptions options) : log_(log), options_(options) {
  if (!(options_.rate >= 0.0) || !std::isfinite(options_.rate)) options_.rate = 1.0;
  for (const LogEntry& e : log_.entries) {
    if (wanted(e) && e.t_utc_ns != 0) {
      t0_utc_ns_ = e.t_utc_ns;
      break;
    }
  }
  if (options_.start_utc_ns && t0_utc_ns_ != 0) {
    const std::int64_t d = *options_.start_utc_ns - t0_utc_ns_;
    // To 10 ms, the resolution of hhmmss.ss: the moved sentences then state their arrival
    // time to within 5 ms (a whole-second shift would make them up to 0.5 s old or in the future).
    constexpr std::int64_t kStepNs = 10'000'000;
    dt_ns_ = static_cast<std::int64_t>(std::llround(static_cast<double>(d) / kStepNs)) * kStepNs;
  }
  model::UtcNs last = t0_utc_ns_;
  for (const LogEntry& e : log_.entries)
    if (wanted(e) && e.t_utc_ns > last) last = e.t_utc_ns;
  lap_ns_ = ((last - t0_utc_ns_) / kNsPerSecondI + 2) * kNsPerSecondI;  // span + 1 s, rounded up
  anchor_utc_ns_ = t0_utc_ns_;
  if (options_.origin_lat_deg && options_.origin_lon_deg && !log_.positions.empty()) {
    dlat_deg_ = *options_.origin_lat_deg - log_.positions.front().lat_deg;
    dlon_deg_ = *options_.origin_lon_deg - log_.positions.front().lon_deg;
  }
}

void require_replayable(const NavLog& log, const ReplayOptions& options) {
  const NavReplay probe(log, options);
  if (probe.frames_to_send() == 0)
    throw model::ConfigError(log.source, 0, "",
                             "no frame to replay (" + std::to_string(log.entries.size()) +
                                 " frames read, none intact: not a navigation log?)");
  if (!probe.timed() && (options.rate > 0.0 || options.start_utc_ns))
    throw model::ConfigError(log.source, 0, "",
                             "no usable times (no logger stamps, no ZDA/RMC date, no time of day "
                             "with a date): nothing to pace or move the replay by");
}

bool NavReplay::wanted(const LogEntry& e) const noexcept {
  if (!frame_intact(e.status)) return options_.include_broken;
  if (e.status == ParseStatus::unsupported) return options_.include_unsupported;
  return true;
}

void NavReplay::rewind() noexcept {
  next_ = 0;
  last_offset_ns_ = 0;
  anchor_utc_ns_ = t0_utc_ns_;
  anchor_offset_ns_ = 0;
  last_t_utc_ns_ = 0;
  if (laps_ > 0) dt_ns_ -= static_cast<std::int64_t>(laps_) * lap_ns_;
  laps_ = 0;
  lap_offset_ns_ = 0;
}

std::size_t NavReplay::frames_to_send() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(log_.entries.begin(), log_.entries.end(), [this](const LogEntry& e) { return wanted(e); }));
}

std::int64_t NavReplay::duration_ns() const noexcept {
  if (options_.rate <= 0.0) return 0;
  model::UtcNs last = t0_utc_ns_;
  for (const LogEntry& e : log_.entries)
    if (wanted(e) && e.t_utc_ns > last) last = e.t_utc_ns;
  return static_cast<std::int64_t>(static_cast<double>(last - t0_utc_ns_) / options_.rate);
}

std::optional<ReplayItem> NavReplay::next() {
  while (next_ < log_.entries.size() && !wanted(log_.entries[next_])) ++next_;
  if (next_ >= log_.entries.size()) {
    if (!options_.loop || t0_utc_ns_ == 0) return std::nullopt;
    // Next lap: later in log time by lap_ns_, and in replay time by the same (scaled).
    next_ = 0;
    ++laps_;
    dt_ns_ += lap_ns_;
    if (options_.rate > 0.0)
      lap_offset_ns_ += static_cast<std::int64_t>(static_cast<double>(lap_ns_) / options_.rate);
    anchor_utc_ns_ = t0_utc_ns_;
    anchor_offset_ns_ = std::max(lap_offset_ns_, last_offset_ns_);  // a lap never goes back
    last_t_utc_ns_ = 0;
    while (next_ < log_.entries.size() && !wanted(log_.entries[next_])) ++next_;
    if (next_ >= log_.entries.size()) return std::nullopt;
  }
  const LogEntry& e = log_.entries[next_++];
  std::int64_t offset = last_offset_ns_;
  if (options_.rate > 0.0 && e.t_utc_ns != 0) {
    // A jump back in log time (more than the jitter of stated times): a new segment starts
    // here, paced like the rest, instead of everything up to the old time going at once.
    constexpr std::int64_t kBackwardJumpNs = kNsPerSecondI;
    if (last_t_utc_ns_ != 0 && e.t_utc_ns < last_t_utc_ns_ - kBackwardJumpNs) {
      anchor_utc_ns_ = e.t_utc_ns;
      anchor_offset_ns_ = last_offset_ns_;
    }
    last_t_utc_ns_ = e.t_utc_ns;
    const auto scaled =
        static_cast<std::int64_t>(static_cast<double>(e.t_utc_ns - anchor_utc_ns_) / options_.rate) +
        anchor_offset_ns_;
    offset = std::max(offset, scaled);
  }
  last_offset_ns_ = offset;
  ReplayItem item{&e, e.frame, offset, e.t_utc_ns != 0 ? e.t_utc_ns + dt_ns_ : 0};
  const bool shift = dlat_deg_ != 0.0 || dlon_deg_ != 0.0;
  if ((shift || dt_ns_ != 0) && e.kind == FrameKind::nmea && frame_intact(e.status)) {
    scratch_ = shift ? format::translate_sentence(e.frame, dlat_deg_, dlon_deg_) : e.frame;
    if (dt_ns_ != 0) scratch_ = format::retime_sentence(scratch_, dt_ns_);
    item.bytes = scratch_;
  } else if ((shift || dt_ns_ != 0) && e.kind == FrameKind::kmb) {
    scratch_ = e.frame;
    const std::span<std::uint8_t> b(reinterpret_cast<std::uint8_t*>(scratch_.data()), scratch_.size());
    if (shift) format::translate_kmb(b, dlat_deg_, dlon_deg_);
    if (dt_ns_ != 0) format::retime_kmb(b, dt_ns_);
    item.bytes = scratch_;
  }
  return item;
}

}  // namespace mbemu::drivers
