#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "yaml_section.hpp"

namespace starfix::config {

ConfigSection::ConfigSection(YAML::Node node, std::shared_ptr<const std::string> file, std::string prefix,
                             bool required)
    : node_(std::move(node)), file_(std::move(file)), prefix_(std::move(prefix)), required_(required) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) fail("", "expected a mapping of keys");
}

std::string ConfigSection::where(const std::string& key) const {
  std::ostringstream os;
  os << *file_;
  const YAML::Node n = (node_ && node_.IsMap() && !key.empty()) ? YAML::Node(node_[key]) : node_;
  const YAML::Mark mark = n ? n.Mark() : node_.Mark();
  if (mark.line >= 0) os << ':' << mark.line + 1;
  const std::string dotted = key.empty() ? prefix_ : (prefix_.empty() ? key : prefix_ + "." + key);
  if (!dotted.empty()) os << ": key '" << dotted << "'";
  return os.str();
}

void ConfigSection::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(where(key) + ": " + message);
}

bool ConfigSection::has(const std::string& key) const {
  return node_ && node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YAML::Node ConfigSection::lookup(const std::string& key) {
  used_.insert(key);
  if (!has(key)) {
    if (required_) throw ConfigError(*file_ + ": missing key '" + (prefix_.empty() ? key : prefix_ + "." + key) + "'");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  const YAML::Node& self = node_;
  YAML::Node n = self[key];
  if (!n.IsScalar() && !n.IsSequence()) fail(key, "expected a value, got a mapping");
  return n;
}

void ConfigSection::read(const std::string& key, double& out, double min, double max) {
  const YAML::Node n = lookup(key);
  if (!n) return;
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    fail(key, "expected a finite number, got '" + (n.IsScalar() ? n.Scalar() : std::string("a list")) + "'");
  }
  if (v < min || v > max) {
    std::ostringstream os;
    os << "value " << v << " is out of range [" << min << ", " << max << "]";
    fail(key, os.str());
  }
  out = v;
}

void ConfigSection::read(const std::string& key, int& out, int min, int max) {
  const YAML::Node n = lookup(key);
  if (!n) return;
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
    fail(key, "expected an integer, got '" + (n.IsScalar() ? n.Scalar() : std::string("a list")) + "'");
  }
  if (v < min || v > max) {
    fail(key,
         "value " + std::to_string(v) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  out = v;
}

void ConfigSection::read(const std::string& key, std::uint64_t& out) {
  const YAML::Node n = lookup(key);
  if (!n) return;
  std::uint64_t v = 0;
  if (!n.IsScalar() || (!n.Scalar().empty() && n.Scalar()[0] == '-') || !YAML::convert<std::uint64_t>::decode(n, v)) {
    fail(key, "expected a non-negative integer, got '" + (n.IsScalar() ? n.Scalar() : std::string("a list")) + "'");
  }
  out = v;
}

void ConfigSection::read(const std::string& key, bool& out) {
  const YAML::Node n = lookup(key);
  if (!n) return;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
    fail(key, "expected true or false, got '" + n.Scalar() + "'");
  out = v;
}

void ConfigSection::read(const std::string& key, std::string& out, const std::vector<std::string>& allowed) {
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (!n.IsScalar()) fail(key, "expected a string");
  const std::string v = n.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == v;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) fail(key, "value '" + v + "' is not one of: " + list);
  }
  out = v;
}

void ConfigSection::read(const std::string& key, std::vector<double>& out, std::size_t size) {
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (!n.IsSequence() || n.size() != size) fail(key, "expected a list of " + std::to_string(size) + " numbers");
  std::vector<double> v(size);
  for (std::size_t k = 0; k < size; ++k) {
    if (!YAML::convert<double>::decode(n[k], v[k]) || !std::isfinite(v[k]))
      fail(key, "element " + std::to_string(k) + " is not a finite number");
  }
  out = v;
}

ConfigSection ConfigSection::section(const std::string& key) {
  used_.insert(key);
  const std::string dotted = prefix_.empty() ? key : prefix_ + "." + key;
  if (!has(key)) {
    if (required_) throw ConfigError(*file_ + ": missing section '" + dotted + "'");
    return ConfigSection(YAML::Node(YAML::NodeType::Null), file_, dotted);
  }
  const YAML::Node& self = node_;
  return ConfigSection(self[key], file_, dotted, required_);
}

std::vector<ConfigSection> ConfigSection::sections(const std::string& key) {
  used_.insert(key);
  const std::string dotted = prefix_.empty() ? key : prefix_ + "." + key;
  std::vector<ConfigSection> out;
  if (!has(key)) {
    if (required_) throw ConfigError(*file_ + ": missing list '" + dotted + "'");
    return out;
  }
  const YAML::Node& self = node_;
  const YAML::Node list = self[key];
  if (!list.IsSequence()) fail(key, "expected a list of mappings");
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].IsMap()) fail(key, "element " + std::to_string(i) + " is not a mapping");
    out.emplace_back(list[i], file_, dotted + "[" + std::to_string(i) + "]", required_);
  }
  return out;
}

void ConfigSection::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!used_.count(key)) {
      std::ostringstream os;
      os << *file_;
      if (kv.first.Mark().line >= 0) os << ':' << kv.first.Mark().line + 1;
      os << ": unknown key '" << (prefix_.empty() ? key : prefix_ + "." + key) << "'";
      throw ConfigError(os.str());
    }
  }
}

namespace {

void apply_override(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set '" + assignment + "': expected key=value (e.g. detector.read_noise_e=10)");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ConfigError("--set '" + assignment + "': empty component in key '" + key + "'");
    parts.push_back(p);
  }
  // yaml-cpp nodes are handles: walk by reassigning, creating mappings on the way.
  std::vector<YAML::Node> chain{root};
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    YAML::Node next = chain.back()[parts[k]];
    if (next.IsDefined() && !next.IsNull() && !next.IsMap()) {
      throw ConfigError("--set '" + assignment + "': '" + parts[k] + "' is a value, not a section");
    }
    if (!next.IsDefined() || next.IsNull()) {
      chain.back()[parts[k]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[k]];
    }
    chain.push_back(next);
  }
  try {
    chain.back()[parts.back()] = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set '" + assignment + "': cannot parse value: " + e.msg);
  }
}

}  // namespace

namespace {
// yaml-cpp keeps both entries of a key written twice and a lookup finds the first: a mistake that would pass
// silently (which one did the user mean?). Refused, naming both lines.
void refuse_duplicate_keys(const YAML::Node& node, const std::string& path, const std::string& prefix) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      refuse_duplicate_keys(node[i], path, prefix + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> seen;  // key -> its first line
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const int line = kv.first.Mark().line + 1;
    const std::string dotted = prefix.empty() ? key : prefix + "." + key;
    if (const auto [it, fresh] = seen.emplace(key, line); !fresh)
      throw ConfigError(path + ":" + std::to_string(line) + ": key '" + dotted + "' is given twice (first on line " +
                        std::to_string(it->second) + ")");
    refuse_duplicate_keys(kv.second, path, dotted);
  }
}
}  // namespace

YAML::Node load_yaml_with_overrides(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root;
  if (!path.empty()) {
    if (!std::filesystem::exists(path)) throw ConfigError(path + ": no such configuration file");
    try {
      root = YAML::LoadFile(path);
    } catch (const YAML::ParserException& e) {
      throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    } catch (const YAML::Exception& e) {
      throw ConfigError(path + ": cannot read: " + e.msg);
    }
  }
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(path + ": expected a mapping of keys at the top level");
  refuse_duplicate_keys(root, path, "");
  for (const auto& o : overrides) apply_override(root, o);
  return root;
}

}  // namespace starfix::config
