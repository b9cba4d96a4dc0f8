#pragma once
// Who may talk to the web console: pure checks of a request's Host, Origin and Authorization
// headers (no sockets, unit-tested alone).
//   Host: only names of this machine's loopback or the bound address, with the bound port — a
//   page from a DNS-rebound name (evil.example resolving to 127.0.0.1) is refused.
//   Origin: absent (curl, scripts) or exactly http://<an allowed host> — a page from another
//   site cannot post controls or open the WebSocket.
//   Authorization: "Bearer <token>", compared in constant time.
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <string_view>

namespace mbemu::web {

/// Why a request was refused (counted per reason); ok = allowed.
enum class GuardResult : std::uint8_t { ok, bad_host, bad_origin, no_token, count_ };
inline constexpr std::size_t kGuardResults = static_cast<std::size_t>(GuardResult::count_);
[[nodiscard]] const char* guard_result_name(GuardResult r) noexcept;

/// The console's own address: the bound address and port.
struct GuardConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8080;
  std::string token;
};

/// True when `host` (the Host header) names this console: 127.0.0.1, localhost, [::1] or the
/// bind address (when not a wildcard), with the bound port (or none for port 80).
[[nodiscard]] bool host_allowed(std::string_view host, const GuardConfig& c) noexcept;
/// True when `origin` is empty (no Origin header) or http://<an allowed host>.
[[nodiscard]] bool origin_allowed(std::string_view origin, const GuardConfig& c) noexcept;
/// True when `authorization` is "Bearer <c.token>" (constant-time comparison of the token).
[[nodiscard]] bool bearer_ok(std::string_view authorization, const GuardConfig& c) noexcept;

/// The checks in order: Host (403), Origin (403), then the token when `needs_token` (401).
[[nodiscard]] GuardResult check_request(std::string_view host, std::string_view origin,
                                        std::string_view authorization, bool needs_token,
                                        const GuardConfig& c) noexcept;

/// A random token: 32 hex digits from the system's random source.
[[nodiscard]] std::string random_token();

}  // namespace mbemu::web
