#pragma once
// The one exception for bad configuration and bad input files at start-up: it names the file,
// the line (0 = not line-based) and the key or field. main() prints what() and exits non-zero.

#include <stdexcept>
#include <string>

namespace mbemu::model {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, const std::string& message)
      : std::runtime_error(format(file, line, key, message)),
        file_(std::move(file)), line_(line), key_(std::move(key)) {}
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& message) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (!key.empty()) s += ": " + key;
    return s + ": " + message;
  }
  std::string file_;
  int line_ = 0;
  std::string key_;
};

}  // namespace mbemu::model
