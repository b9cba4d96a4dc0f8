#include "src/daemon/kcontroller.hpp"

#include <utility>
#include <vector>

#include "drivers/kctrl_command.hpp"
#include "drivers/kongsberg_svp.hpp"
#include "src/daemon/log.hpp"
#include "src/geo/svp_file.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {
namespace {

using drivers::ParseStatus;
using Reason = KongsbergCommands::Reason;

Reason reason_of(ParseStatus s) noexcept {
  switch (s) {
    case ParseStatus::missing_checksum: return Reason::missing_checksum;
    case ParseStatus::bad_checksum: return Reason::bad_checksum;
    case ParseStatus::too_few_fields: return Reason::too_few_fields;
    case ParseStatus::bad_field: return Reason::bad_field;
    case ParseStatus::unsupported: return Reason::unsupported_format;
    default: return Reason::bad_frame;
  }
}

bool is_code(int code, std::initializer_list<int> codes) noexcept {
  for (int c : codes)
    if (c == code) return true;
  return false;
}

std::string_view first_line(std::string_view text) noexcept {
  return text.substr(0, std::min<std::size_t>(text.find_first_of("\r\n"), 80));
}

}  // namespace

std::string_view KongsbergCommands::reason_name(Reason r) noexcept {
  static constexpr std::array<std::string_view, kReasons> kNames{
      "not_kongsberg", "bad_frame",    "missing_checksum", "bad_checksum",
      "too_few_fields", "bad_field",   "unsupported_format", "bad_profile",
      "unknown_code",  "not_emulated", "other_sounder",    "bad_argument"};
  return kNames[static_cast<std::size_t>(r)];
}

KongsbergCommands::KongsbergCommands(KControllerHooks hooks, SounderIdentity identity)
    : hooks_(std::move(hooks)), identity_(std::move(identity)) {}

bool KongsbergCommands::handle(std::string_view text, const std::string& source,
                               std::string& reply) {
  reply.clear();
  const std::string_view t = drivers::trim_blanks(text);
  if (t.empty() || t.front() != '$') return false;
  if (drivers::looks_like_kssis(text)) command(text, reply);
  else if (drivers::looks_like_kongsberg_svp(text)) profile(text, source);
  else if (drivers::looks_like_r20(text)) profile_request(text);
  else reject(Reason::not_kongsberg, text);
  return true;
}

void KongsbergCommands::handle_only(std::string_view text, const std::string& source,
                                    std::string& reply) {
  if (!handle(text, source, reply)) reject(Reason::not_kongsberg, text);
}

void KongsbergCommands::reject(Reason r, std::string_view text) {
  ++rejected_[static_cast<std::size_t>(r)];
  MBEMU_LOG(LogLevel::debug, "kcontroller: ignored (" << reason_name(r) << "): "
                                                      << first_line(text));
}

void KongsbergCommands::call(const std::function<void(bool)>& hook, bool arg,
                             std::string_view text) {
  if (!hook) {
    reject(Reason::not_emulated, text);
    return;
  }
  hook(arg);
  ++commands_;
}

void KongsbergCommands::command(std::string_view text, std::string& reply) {
  drivers::KssisCommand c;
  if (const ParseStatus s = drivers::parse_kssis(text, c); s != ParseStatus::ok) {
    reject(reason_of(s), text);
    return;
  }
  namespace k = drivers::kssis;
  if (c.code == k::kRequestDetectedSounders) {
    drivers::DetectedSounder s;
    s.name = identity_.name;
    s.ip = "127.0.0.1";
    s.type = identity_.type;
    s.system_id = identity_.system_id;
    s.pinging = hooks_.pinging ? hooks_.pinging() : false;
    s.data_address = hooks_.data_destination.address;
    s.data_port = hooks_.data_destination.port;
    s.command_port = hooks_.command_port;
    s.description = identity_.description;
    reply = drivers::kssis_detected_reply(std::span<const drivers::DetectedSounder>(&s, 1));
    ++commands_;
    return;
  }
  const bool known = is_code(c.code, {k::kStartSounder, k::kShutdown, k::kRequestParameters,
                                      k::kSetParameters, k::kRequestInstallationRuntime,
                                      k::kRequestMulticast, k::kStopPinging, k::kStartPinging,
                                      k::kStopWaterColumn, k::kStartWaterColumn, k::kStopStave,
                                      k::kStartStave, k::kRecording, k::kRecordingPath,
                                      k::kExportParameters, k::kImportParameters,
                                      k::kDisconnectSounder});
  if (!known) {
    reject(Reason::unknown_code, text);
    return;
  }
  if (c.code != k::kShutdown && c.sounder != identity_.name) {
    reject(Reason::other_sounder, text);
    return;
  }
  switch (c.code) {
    case k::kStartPinging: call(hooks_.set_pinging, true, text); break;
    case k::kStopPinging: call(hooks_.set_pinging, false, text); break;
    case k::kStartWaterColumn: call(hooks_.set_water_column, true, text); break;
    case k::kStopWaterColumn: call(hooks_.set_water_column, false, text); break;
    case k::kRecording: {
      const std::string_view a = c.n_args > 0 ? c.args[0] : std::string_view{};
      if (a != "ON" && a != "OFF") {
        reject(Reason::bad_argument, text);
        break;
      }
      call(hooks_.set_recording, a == "ON", text);
      break;
    }
    case k::kRequestInstallationRuntime:
      if (!hooks_.resend_installation_and_svp) {
        reject(Reason::not_emulated, text);
        break;
      }
      hooks_.resend_installation_and_svp();
      ++commands_;
      break;
    case k::kRequestMulticast:
      reply = drivers::kssis_multicast_reply(identity_.name, hooks_.data_destination.address,
                                             hooks_.data_destination.port);
      ++commands_;
      break;
    default: reject(Reason::not_emulated, text); break;
  }
}

void KongsbergCommands::profile(std::string_view text, const std::string& source) {
  drivers::KongsbergSvp svp;
  if (const ParseStatus s = drivers::parse_kongsberg_svp(text, svp); s != ParseStatus::ok) {
    reject(reason_of(s), text);
    if (hooks_.svp_rejected) hooks_.svp_rejected();
    return;
  }
  const std::string name = source + " (" + svp.format + ")";
  try {
    geo::validate_svp(svp.profile, name);
  } catch (const model::ConfigError& e) {
    reject(Reason::bad_profile, text);
    if (hooks_.svp_rejected) hooks_.svp_rejected();
    MBEMU_LOG(LogLevel::debug, "sound velocity: datagram rejected (counted): " << e.what());
    return;
  }
  if (!hooks_.push_svp) {
    reject(Reason::not_emulated, text);
    return;
  }
  // S1x asks SIS's operator to apply it; with no operator here it is applied at once.
  hooks_.push_svp(std::move(svp.profile), name);
  ++profiles_;
}

void KongsbergCommands::profile_request(std::string_view text) {
  int model_number = 0;
  if (const ParseStatus s = drivers::parse_r20(text, model_number); s != ParseStatus::ok) {
    reject(reason_of(s), text);
    return;
  }
  if (model_number != identity_.model_number) {
    reject(Reason::other_sounder, text);  // SSM asks every model in turn
    return;
  }
  if (!hooks_.resend_installation_and_svp) {
    reject(Reason::not_emulated, text);
    return;
  }
  hooks_.resend_installation_and_svp();
  ++requests_;
}

InputCounters KongsbergCommands::counters() const {
  InputCounters c;
  c.accepted = commands_ + profiles_ + requests_;
  for (std::size_t i = 0; i < kReasons; ++i) {
    c.rejected += rejected_[i];
    if (rejected_[i] > 0) c.rejected_by_reason.push_back({reason_name(static_cast<Reason>(i)), rejected_[i]});
  }
  return c;
}

KControllerServer::KControllerServer(boost::asio::io_context& io, const KControllerConfig& config,
                                     KongsbergCommands& commands, const std::string& config_file)
    : port_(io, config.bind, config_file, "kcontroller.bind_address", "kcontroller.port",
            "kcontroller",
            [&commands](std::string_view text, const std::string& source, std::string& reply) {
              commands.handle_only(text, source, reply);
            },
            config.reply_port) {}

}  // namespace mbemu::daemon
