#include "src/web/http_guard.hpp"

#include <array>
#include <cstdio>
#include <random>

namespace mbemu::web {
namespace {

bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char ch) {
      return (ch >= 'A' && ch <= 'Z') ? static_cast<char>(ch - 'A' + 'a') : ch;
    };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

bool wildcard(std::string_view address) noexcept {
  return address == "0.0.0.0" || address == "::" || address.empty();
}

}  // namespace

const char* guard_result_name(GuardResult r) noexcept {
  switch (r) {
    case GuardResult::ok: return "ok";
    case GuardResult::bad_host: return "bad_host";
    case GuardResult::bad_origin: return "bad_origin";
    case GuardResult::no_token: return "no_token";
    case GuardResult::count_: break;
  }
  return "?";
}

bool host_allowed(std::string_view host, const GuardConfig& c) noexcept {
  // Split name and port; [v6] keeps its brackets in the name.
  std::string_view name = host;
  std::string_view port;
  const std::size_t colon = host.rfind(':');
  const std::size_t bracket = host.rfind(']');
  if (colon != std::string_view::npos && (bracket == std::string_view::npos || colon > bracket)) {
    name = host.substr(0, colon);
    port = host.substr(colon + 1);
  }
  if (port.empty()) {
    if (c.port != 80) return false;
  } else {
    char want[8];
    std::snprintf(want, sizeof want, "%u", static_cast<unsigned>(c.port));
    if (port != want) return false;
  }
  if (name == "127.0.0.1" || iequals(name, "localhost") || name == "[::1]") return true;
  if (wildcard(c.bind_address)) return false;
  const std::string bracketed = "[" + c.bind_address + "]";
  return iequals(name, c.bind_address) || iequals(name, bracketed);
}

bool origin_allowed(std::string_view origin, const GuardConfig& c) noexcept {
  if (origin.empty()) return true;
  constexpr std::string_view kScheme = "http://";
  if (origin.size() <= kScheme.size() || !iequals(origin.substr(0, kScheme.size()), kScheme))
    return false;
  return host_allowed(origin.substr(kScheme.size()), c);
}

bool bearer_ok(std::string_view authorization, const GuardConfig& c) noexcept {
  constexpr std::string_view kBearer = "Bearer ";
  if (c.token.empty() || authorization.size() != kBearer.size() + c.token.size()) return false;
  if (!iequals(authorization.substr(0, kBearer.size()), kBearer)) return false;
  const std::string_view given = authorization.substr(kBearer.size());
  unsigned diff = 0;
  for (std::size_t i = 0; i < given.size(); ++i)
    diff |= static_cast<unsigned>(static_cast<unsigned char>(given[i]) ^
                                  static_cast<unsigned char>(c.token[i]));
  return diff == 0;
}

GuardResult check_request(std::string_view host, std::string_view origin,
                          std::string_view authorization, bool needs_token,
                          const GuardConfig& c) noexcept {
  if (!host_allowed(host, c)) return GuardResult::bad_host;
  if (!origin_allowed(origin, c)) return GuardResult::bad_origin;
  if (needs_token && !bearer_ok(authorization, c)) return GuardResult::no_token;
  return GuardResult::ok;
}

std::string random_token() {
  std::random_device rd;
  std::string token;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof part, "%08x", static_cast<unsigned>(rd()));
    token += part;
  }
  return token;
}

}  // namespace mbemu::web
