#include "starfix/apps/cli_checks.hpp"

#include <cmath>
#include <sstream>

namespace starfix::apps {

CLI::Validator seed_check() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
          return "'" + s + "' is not a seed (an integer from 0 to 18446744073709551615)";
        return "";
      },
      "SEED");
}

CLI::Validator finite_range(double lo, double hi) {
  std::ostringstream desc;
  desc << "[" << lo << " - " << hi << "]";
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0.0;
        std::size_t used = 0;
        try {
          v = std::stod(s, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != s.size() || !std::isfinite(v) || v < lo || v > hi) {
          std::ostringstream msg;
          msg << "'" << s << "' is not a number in [" << lo << ", " << hi << "]";
          return msg.str();
        }
        return "";
      },
      desc.str());
}

CLI::Option* add_rasterizer_option(CLI::App& cmd, std::string& name) {
  return cmd
      .add_option("--rasterizer", name,
                  "Star drawing backend: auto (a GPU through EGL, else OSMesa, else EGL on the CPU, else cpu), egl, "
                  "osmesa or cpu")
      ->check(CLI::IsMember({"auto", "egl", "osmesa", "cpu"}))
      ->capture_default_str();
}

}  // namespace starfix::apps
