#pragma once
// The mbemu tool's small command framework: each subcommand (cmd_<name>.cpp) declares its
// options and registers itself with a static Registrar; mbemu.cpp dispatches. Not thread safe
// (used from main only).

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mbemu::tools {

/// Bad command-line usage: main prints the message and the command's usage, exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string_view name;      ///< without the leading "--"
  std::string_view value;     ///< placeholder of its value ("FILE"); empty for a flag
  std::string_view help;
  bool required = false;
};

/// Parsed arguments of one subcommand, checked against its option list.
class Args {
 public:
  Args(std::string_view command, const std::vector<OptionSpec>& specs,
       const std::vector<std::string>& argv);
  [[nodiscard]] bool flag(std::string_view name) const;
  [[nodiscard]] std::optional<std::string> get(std::string_view name) const;
  [[nodiscard]] std::string get_or(std::string_view name, std::string fallback) const;
  /// A numeric option; throws UsageError naming the option when the value is not a number.
  [[nodiscard]] double number_or(std::string_view name, double fallback) const;
  [[nodiscard]] long integer_or(std::string_view name, long fallback) const;
  [[nodiscard]] const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::string command_;
  std::vector<std::pair<std::string, std::string>> values_;
  std::vector<std::string> flags_;
  std::vector<std::string> positional_;
};

struct Command {
  std::string_view name;
  std::string_view summary;       ///< one line for `mbemu --help`
  std::string_view positional;    ///< e.g. "FILE" or "IN OUT"; empty when none
  std::vector<OptionSpec> options;
  int (*run)(const Args& args) = nullptr;  ///< returns the exit status
};

void register_command(Command command);
[[nodiscard]] const std::vector<Command>& commands();
[[nodiscard]] std::string usage_of(const Command& command);

struct Registrar {
  explicit Registrar(Command command) { register_command(std::move(command)); }
};

}  // namespace mbemu::tools
