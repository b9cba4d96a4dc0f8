#pragma once
// The K-Controller-style control port and the Kongsberg text every profile port takes
// (docs/kcontroller.md):
//  - KongsbergCommands: what one datagram of Kongsberg text does. $KSSIS commands (458/457 start
//    and stop pinging, 454 installation/runtime/profile again, 456 multicast address, 473
//    recording, 460/461 water column, 997 detected sounders), Kongsberg profile sentences
//    (S00/S01/S10/S12: the profile is checked like a profile file and used from the next ping,
//    then sent back by the outputs) and SIS 4's $SMR20 profile request. It acts only through
//    KControllerHooks, so whatever owns the controls (today the Daemon, wired in mbemud.cpp) can
//    be put behind it. Wire input never throws: each datagram is counted as accepted or under
//    one rejection reason.
//  - KControllerServer: a UDP socket (default 127.0.0.1:14002) feeding KongsbergCommands and
//    sending its replies to the sender (or to reply_port).
// Thread safety: io thread only.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "src/daemon/asio.hpp"
#include "src/daemon/config.hpp"
#include "src/daemon/ports.hpp"
#include "src/daemon/udp_text_port.hpp"
#include "src/model/svp.hpp"

namespace mbemu::daemon {

/// What the K-Controller port may do. An empty function makes its commands "not_emulated".
struct KControllerHooks {
  std::function<void(bool on)> set_pinging;
  std::function<bool()> pinging;  ///< for 997's IS_PINGING
  /// A checked profile; `source` names it in the log.
  std::function<void(model::SoundVelocityProfile profile, const std::string& source)> push_svp;
  std::function<void()> svp_rejected;  ///< a profile sentence that was refused
  std::function<void()> resend_installation_and_svp;
  std::function<void(bool on)> set_recording;
  std::function<void(bool on)> set_water_column;
  Endpoint data_destination;  ///< where KMALL goes (456's reply, 997's DATA_MACST_*)
  std::uint16_t command_port = 0;  ///< 997's CMDPORT_PORT
};

/// Who we are on the K-Controller port.
struct SounderIdentity {
  std::string name;       ///< "EM2040_1": what $KSSIS commands must name
  std::string type;       ///< "EM2040"
  int model_number = 0;   ///< 2040: what $SMR20's EMX= must name
  int system_id = 1;
  std::string description;
};

class KongsbergCommands {
 public:
  /// Why a datagram was not acted on (stable names: reason_name()).
  enum class Reason : std::uint8_t {
    not_kongsberg,      ///< not one of our sentences at all
    bad_frame,
    missing_checksum,
    bad_checksum,
    too_few_fields,
    bad_field,
    unsupported_format, ///< S02/S22 or another Snn
    bad_profile,        ///< parsed, but not a usable profile (depth order, speed range)
    unknown_code,       ///< a $KSSIS code K-Controller does not have
    not_emulated,       ///< a real code this emulator does not act on (stave, parameters ...)
    other_sounder,      ///< addressed to another sounder name / model
    bad_argument,       ///< 473 without ON/OFF
    count_
  };
  static constexpr std::size_t kReasons = static_cast<std::size_t>(Reason::count_);
  [[nodiscard]] static std::string_view reason_name(Reason r) noexcept;

  KongsbergCommands(KControllerHooks hooks, SounderIdentity identity);

  /// Handles one datagram's text from `source` ("udp:127.0.0.1:5000"). Returns false, counting
  /// nothing, when the text does not start with '$' (the caller may try file formats); else acts,
  /// counts and sets `reply` to what to send back ("" = nothing).
  bool handle(std::string_view text, const std::string& source, std::string& reply);
  /// As handle(), but text that is not Kongsberg is counted as not_kongsberg.
  void handle_only(std::string_view text, const std::string& source, std::string& reply);

  [[nodiscard]] std::uint64_t commands() const noexcept { return commands_; }
  [[nodiscard]] std::uint64_t profiles() const noexcept { return profiles_; }
  [[nodiscard]] std::uint64_t requests() const noexcept { return requests_; }
  [[nodiscard]] std::uint64_t rejected(Reason r) const noexcept {
    return rejected_[static_cast<std::size_t>(r)];
  }
  /// accepted = commands + profiles + requests; rejected with the nonzero reasons.
  [[nodiscard]] InputCounters counters() const;
  [[nodiscard]] const SounderIdentity& identity() const noexcept { return identity_; }
  /// 997's CMDPORT_PORT, once the server is bound.
  void set_command_port(std::uint16_t port) noexcept { hooks_.command_port = port; }

 private:
  void command(std::string_view text, std::string& reply);
  void profile(std::string_view text, const std::string& source);
  void profile_request(std::string_view text);
  void reject(Reason r, std::string_view text);
  /// Runs `hook(arg)` if set, else counts not_emulated.
  void call(const std::function<void(bool)>& hook, bool arg, std::string_view text);

  KControllerHooks hooks_;
  SounderIdentity identity_;
  std::uint64_t commands_ = 0;
  std::uint64_t profiles_ = 0;
  std::uint64_t requests_ = 0;
  std::array<std::uint64_t, kReasons> rejected_{};
};

class KControllerServer {
 public:
  /// Throws model::ConfigError (kcontroller.bind_address / kcontroller.port) when it cannot bind.
  KControllerServer(boost::asio::io_context& io, const KControllerConfig& config,
                    KongsbergCommands& commands, const std::string& config_file);
  void stop() noexcept { port_.stop(); }
  [[nodiscard]] std::uint16_t port() const noexcept { return port_.port(); }

 private:
  UdpTextPort port_;
};

}  // namespace mbemu::daemon
