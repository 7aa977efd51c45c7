#pragma once
#include <stdexcept>

namespace starfix::config {

// A configuration file or override that cannot be used; the message names the file, line and dotted key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace starfix::config
