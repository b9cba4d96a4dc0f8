#include "tools/cli.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <sstream>

namespace mbemu::tools {
namespace {

std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}

}  // namespace

void register_command(Command command) { registry().push_back(std::move(command)); }

const std::vector<Command>& commands() {
  std::vector<Command>& r = registry();
  std::sort(r.begin(), r.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  return r;
}

std::string usage_of(const Command& c) {
  std::ostringstream os;
  os << "usage: mbemu " << c.name;
  for (const OptionSpec& o : c.options) {
    os << ' ' << (o.required ? "" : "[") << "--" << o.name;
    if (!o.value.empty()) os << ' ' << o.value;
    os << (o.required ? "" : "]");
  }
  if (!c.positional.empty()) os << ' ' << c.positional;
  os << "\n\n" << c.summary << "\n\noptions:\n";
  for (const OptionSpec& o : c.options) {
    std::string left = "  --" + std::string(o.name);
    if (!o.value.empty()) left += " " + std::string(o.value);
    os << left << std::string(left.size() < 26 ? 26 - left.size() : 1, ' ') << o.help << '\n';
  }
  os << "  --help                  this text\n";
  return os.str();
}

Args::Args(std::string_view command, const std::vector<OptionSpec>& specs,
           const std::vector<std::string>& argv)
    : command_(command) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string name = a.substr(2);
      std::string inline_value;
      bool has_inline = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        inline_value = name.substr(eq + 1);
        name.resize(eq);
        has_inline = true;
      }
      auto it = std::find_if(specs.begin(), specs.end(),
                             [&](const OptionSpec& s) { return s.name == name; });
      if (it == specs.end()) throw UsageError("unknown option --" + name);
      if (it->value.empty()) {
        if (has_inline) throw UsageError("option --" + name + " takes no value");
        flags_.push_back(name);
      } else if (has_inline) {
        values_.emplace_back(name, inline_value);
      } else {
        if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
        values_.emplace_back(name, argv[++i]);
      }
    } else {
      positional_.push_back(a);
    }
  }
  for (const OptionSpec& s : specs) {
    if (s.required && !get(s.name)) throw UsageError("missing required option --" + std::string(s.name));
  }
}

bool Args::flag(std::string_view name) const {
  return std::find(flags_.begin(), flags_.end(), name) != flags_.end();
}

std::optional<std::string> Args::get(std::string_view name) const {
  for (auto it = values_.rbegin(); it != values_.rend(); ++it)
    if (it->first == name) return it->second;
  return std::nullopt;
}

std::string Args::get_or(std::string_view name, std::string fallback) const {
  auto v = get(name);
  return v ? *v : std::move(fallback);
}

double Args::number_or(std::string_view name, double fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (v->empty() || end != v->c_str() + v->size())
    throw UsageError("option --" + std::string(name) + ": '" + *v + "' is not a number");
  return d;
}

long Args::integer_or(std::string_view name, long fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  long out = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || p != v->data() + v->size())
    throw UsageError("option --" + std::string(name) + ": '" + *v + "' is not a whole number");
  return out;
}

}  // namespace mbemu::tools
