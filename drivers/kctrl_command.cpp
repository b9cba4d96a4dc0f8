#include "drivers/kctrl_command.hpp"

#include "drivers/kongsberg_svp.hpp"
#include "drivers/nmea.hpp"

namespace mbemu::drivers {
namespace {

bool letter(char c) noexcept { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

}  // namespace

bool looks_like_kssis(std::string_view text) noexcept {
  return trim_blanks(text).substr(0, 7) == "$KSSIS,";
}

ParseStatus parse_kssis(std::string_view text, KssisCommand& out) noexcept {
  out = KssisCommand{};
  text = trim_blanks(text);
  if (!looks_like_kssis(text)) return ParseStatus::bad_frame;
  std::string_view body = text.substr(1);
  if (text.find('*') != std::string_view::npos) {
    if (const ParseStatus s = check_kongsberg_sentence(text, body); s != ParseStatus::ok) return s;
  }
  body.remove_prefix(6);  // "KSSIS,"
  std::size_t field = 0;
  while (true) {
    const std::size_t comma = body.find(',');
    const std::string_view f = trim_blanks(body.substr(0, comma));
    if (field == 0) {
      if (f.empty()) return ParseStatus::too_few_fields;
      const auto code = nmea::parse_int(f);
      if (!code || *code < 0 || *code > 999'999) return ParseStatus::bad_field;
      out.code = static_cast<int>(*code);
    } else if (field == 1) {
      out.sounder = f;
    } else if (out.n_args < KssisCommand::kMaxArgs) {
      out.args[out.n_args++] = f;
    }
    ++field;
    if (comma == std::string_view::npos) break;
    body.remove_prefix(comma + 1);
  }
  return ParseStatus::ok;
}

bool looks_like_r20(std::string_view text) noexcept {
  text = trim_blanks(text);
  return text.size() >= 7 && text[0] == '$' && letter(text[1]) && letter(text[2]) &&
         text.substr(3, 4) == "R20,";
}

ParseStatus parse_r20(std::string_view text, int& model_number) noexcept {
  model_number = 0;
  if (!looks_like_r20(text)) return ParseStatus::bad_frame;
  std::string_view body;
  if (const ParseStatus s = check_kongsberg_sentence(text, body); s != ParseStatus::ok) return s;
  const std::size_t at = body.find("EMX=");
  if (at == std::string_view::npos) return ParseStatus::bad_field;
  std::string_view v = body.substr(at + 4);
  v = v.substr(0, v.find(','));
  const auto n = nmea::parse_int(trim_blanks(v));
  if (!n || *n <= 0 || *n > 99'999) return ParseStatus::bad_field;
  model_number = static_cast<int>(*n);
  return ParseStatus::ok;
}

std::string kssis_multicast_reply(std::string_view sounder, std::string_view address,
                                  std::uint16_t port) {
  std::string r = "$KSSIS," + std::to_string(kssis::kMulticastReply) + ",";
  r.append(sounder);
  r += ",";
  r.append(address);
  r += "," + std::to_string(port);
  return r;
}

std::string kssis_detected_reply(std::span<const DetectedSounder> sounders) {
  std::string r = "$KSSIS," + std::to_string(kssis::kDetectedSoundersReply) + ",";
  for (const DetectedSounder& s : sounders) {
    r += "NAME=" + s.name + "~~IP=" + s.ip + "~~TYPE=" + s.type +
         "~~SYSTEM_ID=" + std::to_string(s.system_id) + "~~STARTED=" + (s.started ? "1" : "0") +
         "~~IS_PINGING=" + (s.pinging ? "1" : "0") + "~~DATA_MACST_IP=" + s.data_address +
         "~~DATA_MACST_PORT=" + std::to_string(s.data_port) +
         "~~CMDPORT_PORT=" + std::to_string(s.command_port) + "~~SYSTEM_DESC=" + s.description +
         "$$$";
  }
  return r;
}

}  // namespace mbemu::drivers
