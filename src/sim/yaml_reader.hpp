#pragma once
// Internal to mbemu::sim (yaml-cpp is a private dependency: include only from .cpp files).
// Typed access to YAML maps that throws model::ConfigError with file, line and key path, and
// rejects unknown keys so typos do not pass silently.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "src/model/config_error.hpp"

namespace mbemu::sim::detail {

class YamlMap {
 public:
  /// `node` must be a map (or null/absent = empty map); `path` is its key path ("errors.roll_deg").
  YamlMap(const YAML::Node& node, std::string file, std::string path);
  [[nodiscard]] bool has(const std::string& key) const;
  [[nodiscard]] double number(const std::string& key, double fallback) const;
  [[nodiscard]] long integer(const std::string& key, long fallback, long lo, long hi) const;
  [[nodiscard]] bool boolean(const std::string& key, bool fallback) const;
  [[nodiscard]] std::string text(const std::string& key, const std::string& fallback) const;
  [[nodiscard]] YamlMap map(const std::string& key) const;
  /// Throws for any key not in `allowed` (call after reading).
  void only(const std::vector<std::string>& allowed) const;
  [[nodiscard]] int line_of(const std::string& key) const;
  [[nodiscard]] std::string key_path(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }

 private:
  [[nodiscard]] YAML::Node get(const std::string& key) const;
  YAML::Node node_;
  std::string file_;
  std::string path_;
  int line_ = 0;
};

/// Parses text into a document whose top level is a map; a syntax error becomes a
/// model::ConfigError with yaml-cpp's line.
[[nodiscard]] YAML::Node parse_document(const std::string& text, const std::string& file);

}  // namespace mbemu::sim::detail
