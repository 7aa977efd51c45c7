#pragma once
// Private to config/: the one place where YAML becomes configuration structs. A ConfigSection reads the keys of one
// mapping into the fields of a plain struct, validating type and range, and remembers which keys it used so that
// finish() can reject unknown keys. Every error names the file, the line and the dotted key.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "starfix/config/error.hpp"

namespace starfix::config {

class ConfigSection {
 public:
  // required: every key read must be present (a missing key is an error naming it); otherwise an absent key
  // keeps the struct's default. Nested sections inherit it.
  ConfigSection(YAML::Node node, std::shared_ptr<const std::string> file, std::string prefix, bool required = false);

  // Each reader leaves `out` (the struct's default) untouched when the key is absent and not required.
  void read(const std::string& key, double& out, double min, double max);
  void read(const std::string& key, int& out, int min, int max);
  void read(const std::string& key, std::uint64_t& out);
  void read(const std::string& key, bool& out);
  void read(const std::string& key, std::string& out, const std::vector<std::string>& allowed = {});
  void read(const std::string& key, std::vector<double>& out, std::size_t size);

  // Whether the keys read from here on must be present (the optional keys of a required section).
  void set_required(bool required) { required_ = required; }

  // A nested mapping; an absent key gives an empty section (all defaults), or an error when required.
  ConfigSection section(const std::string& key);
  bool has(const std::string& key) const;
  // A sequence of mappings (e.g. a list of windows); elements are named key[i] in messages.
  std::vector<ConfigSection> sections(const std::string& key);

  // Throws ConfigError for the first key of this mapping that no read() or section() asked for.
  void finish() const;

  // "file:line: key 'a.b'" for messages about a value this section holds.
  std::string where(const std::string& key) const;

 private:
  YAML::Node lookup(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string prefix_;
  std::set<std::string> used_;
  bool required_ = false;
};

// Loads a YAML file (or an empty document when path is empty) and applies "--set a.b=value" overrides.
// Errors name the file (and line, for syntax errors) or the override at fault.
YAML::Node load_yaml_with_overrides(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace starfix::config
