#pragma once
// Kongsberg K-Controller's text commands ("$KSSIS,<code>,<sounder>[,<argument>...]", one per UDP
// datagram, as its clients send them) and SIS 4's profile request ("$SMR20,EMX=<model>,*hh"), and
// the replies K-Controller sends. Codes and reply layouts: docs/kcontroller.md.
// $KSSIS carries no checksum (its clients send none); a "*hh" tail, when present, is checked.
// Trailing CR/LF in either order is accepted (Sound Speed Manager ends with "\n\r").
//
// Pure, noexcept parsers (no allocation); the reply builders allocate. Thread safe.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "drivers/nav_message.hpp"

namespace mbemu::drivers {

/// K-Controller command codes (the number after "$KSSIS,").
namespace kssis {
inline constexpr int kStartSounder = 13;
inline constexpr int kShutdown = 24;
inline constexpr int kRequestParameters = 261;
inline constexpr int kSetParameters = 262;
inline constexpr int kRequestInstallationRuntime = 454;  ///< #IIP, #IOP (and #SVP) again
inline constexpr int kMulticastReply = 455;              ///< reply to 456
inline constexpr int kRequestMulticast = 456;
inline constexpr int kStopPinging = 457;
inline constexpr int kStartPinging = 458;
inline constexpr int kStopWaterColumn = 460;
inline constexpr int kStartWaterColumn = 461;
inline constexpr int kStopStave = 462;
inline constexpr int kStartStave = 463;
inline constexpr int kRecording = 473;                   ///< argument ON or OFF
inline constexpr int kRecordingPath = 474;
inline constexpr int kExportParameters = 991;
inline constexpr int kImportParameters = 992;
inline constexpr int kRequestDetectedSounders = 997;
inline constexpr int kDetectedSoundersReply = 12;        ///< reply to 997
inline constexpr int kDisconnectSounder = 99992;
}  // namespace kssis

struct KssisCommand {
  static constexpr std::size_t kMaxArgs = 8;
  int code = 0;
  std::string_view sounder;                      ///< "EM2040_1"; empty for 997 and 24
  std::array<std::string_view, kMaxArgs> args{};  ///< after the sounder (more are dropped)
  std::size_t n_args = 0;
};

/// True when `text` (leading blanks skipped) starts with "$KSSIS,".
[[nodiscard]] bool looks_like_kssis(std::string_view text) noexcept;
/// Parses a command. Returns ok, bad_frame (not $KSSIS), bad_checksum (a "*hh" that does not
/// match), too_few_fields (no code) or bad_field (a code that is not a number).
[[nodiscard]] ParseStatus parse_kssis(std::string_view text, KssisCommand& out) noexcept;

/// True when `text` (leading blanks skipped) starts with "$" + two letters + "R20,".
[[nodiscard]] bool looks_like_r20(std::string_view text) noexcept;
/// Parses SIS 4's profile request: the model number after "EMX=" (2040 from "EMX=2040" or
/// "EMX=02040"). Returns ok, bad_frame, missing_checksum, bad_checksum or bad_field.
[[nodiscard]] ParseStatus parse_r20(std::string_view text, int& model_number) noexcept;

/// One sounder in the reply to 997.
struct DetectedSounder {
  std::string name;            ///< "EM2040_1"
  std::string ip;              ///< where its commands go
  std::string type;            ///< "EM2040"
  int system_id = 1;
  bool started = true;
  bool pinging = false;
  std::string data_address;    ///< the KMALL data destination (multicast group or host)
  std::uint16_t data_port = 0;
  std::uint16_t command_port = 0;
  std::string description;
};

/// "$KSSIS,455,<sounder>,<address>,<port>".
[[nodiscard]] std::string kssis_multicast_reply(std::string_view sounder, std::string_view address,
                                                std::uint16_t port);
/// "$KSSIS,12," then per sounder KEY=value fields joined by "~~" (NAME, IP, TYPE, SYSTEM_ID,
/// STARTED, IS_PINGING, DATA_MACST_IP, DATA_MACST_PORT, CMDPORT_PORT, SYSTEM_DESC), each sounder
/// ended by "$$$".
[[nodiscard]] std::string kssis_detected_reply(std::span<const DetectedSounder> sounders);

}  // namespace mbemu::drivers
