#pragma once
// The console's pages (src/web/assets/), compiled into the binary by cmake/embed_files.cmake so
// an installed mbemud serves them offline. Thread safety: immutable data.

#include <cstddef>
#include <span>
#include <string_view>

namespace mbemu::web {

struct Asset {
  std::string_view path;          ///< URL path, e.g. "/console.js"
  std::string_view content_type;
  std::span<const unsigned char> bytes;
};

/// The asset served at `path` ("/" is "/index.html"), or nullptr.
[[nodiscard]] const Asset* find_asset(std::string_view path) noexcept;

}  // namespace mbemu::web
