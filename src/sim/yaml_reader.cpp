#include "src/sim/yaml_reader.hpp"

#include <algorithm>
#include <cmath>

namespace mbemu::sim::detail {

namespace {
int mark_line(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}
}  // namespace

YAML::Node parse_document(const std::string& text, const std::string& file) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw model::ConfigError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                             "YAML syntax: " + e.msg);
  }
  if (!doc.IsMap()) throw model::ConfigError(file, 1, "", "the document must be a YAML map");
  return doc;
}

YamlMap::YamlMap(const YAML::Node& node, std::string file, std::string path)
    : node_(node.IsDefined() ? node : YAML::Node()), file_(std::move(file)), path_(std::move(path)) {
  // An absent key gives an invalid node (its Type() throws): keep a valid null node instead.
  if (!node_.IsNull()) {
    line_ = mark_line(node_);
    if (!node_.IsMap()) fail("", "expected a map of keys");
  }
}

std::string YamlMap::key_path(const std::string& key) const {
  if (path_.empty()) return key;
  if (key.empty()) return path_;
  return path_ + "." + key;
}

void YamlMap::fail(const std::string& key, const std::string& message) const {
  throw model::ConfigError(file_, key.empty() ? line_ : line_of(key), key_path(key), message);
}

YAML::Node YamlMap::get(const std::string& key) const {
  if (!node_.IsMap()) return YAML::Node();
  return node_[key];
}

bool YamlMap::has(const std::string& key) const {
  const YAML::Node n = get(key);
  return n.IsDefined() && !n.IsNull();
}

int YamlMap::line_of(const std::string& key) const {
  if (!node_.IsMap()) return line_;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.Scalar() == key) return mark_line(it->second.IsNull() ? it->first : it->second);
  }
  return line_;
}

double YamlMap::number(const std::string& key, double fallback) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsScalar()) fail(key, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(key, "expected a finite number");
  return v;
}

long YamlMap::integer(const std::string& key, long fallback, long lo, long hi) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  long v = 0;
  try {
    v = n.as<long>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer, got '" + (n.IsScalar() ? n.Scalar() : std::string("?")) + "'");
  }
  if (v < lo || v > hi)
    fail(key, "must be in " + std::to_string(lo) + " .. " + std::to_string(hi));
  return v;
}

bool YamlMap::boolean(const std::string& key, bool fallback) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false");
  }
}

std::string YamlMap::text(const std::string& key, const std::string& fallback) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsScalar()) fail(key, "expected a string");
  return n.Scalar();
}

YamlMap YamlMap::map(const std::string& key) const {
  const YAML::Node n = get(key);
  if (n.IsDefined() && !n.IsNull() && !n.IsMap()) fail(key, "expected a map of keys");
  return YamlMap(n, file_, key_path(key));
}

void YamlMap::only(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      throw model::ConfigError(file_, mark_line(it->first), key_path(k), "unknown key");
  }
}

}  // namespace mbemu::sim::detail
