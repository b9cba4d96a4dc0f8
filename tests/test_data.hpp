#pragma once
// Where tests find real data: the repository's data/ (always present in a clone), or
// ../shared/data (present only on the developers' machines). Tests that need a file that is in
// neither skip with a message naming it.

#include <filesystem>
#include <optional>
#include <string>

#include "tests/skip.hpp"

namespace mbemu::test {

/// The path of a data file relative to data/ (e.g. "vendor/em2040_MRZ_versionH.kmall"), looked up
/// in the repository first and in ../shared/data second; nullopt where it is in neither.
inline std::optional<std::filesystem::path> find_data(const std::string& relative) {
  for (const char* root : {MBEMU_REPO_DATA_DIR, MBEMU_SHARED_DATA_DIR}) {
    std::filesystem::path p = std::filesystem::path(root) / relative;
    if (std::filesystem::exists(p)) return p;
  }
  return std::nullopt;
}

}  // namespace mbemu::test

/// Declares `var` as the path of data file `rel`, or skips the test case (CTest: SKIPPED) where
/// the file is absent.
#define MBEMU_REQUIRE_DATA(var, rel)                                                  \
  const auto var##_opt = ::mbemu::test::find_data(rel);                               \
  if (!var##_opt) {                                                                   \
    MBEMU_SKIP("data file " << (rel) << " is in neither data/ nor ../shared/data");   \
  }                                                                                   \
  const std::filesystem::path var = *var##_opt
