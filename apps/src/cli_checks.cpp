#include "starfix/apps/cli_checks.hpp"

#include <cmath>
#include <filesystem>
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

void refuse_output_over_input(const std::string& option, const std::string& out,
                              const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (out.empty()) return;
  std::error_code ec;
  const fs::path o = fs::weakly_canonical(out, ec);
  for (const std::string& in : inputs) {
    std::error_code e1, e2;
    const bool same = fs::equivalent(out, in, e1) || (!ec && fs::weakly_canonical(in, e2) == o && !e2);
    if (same) throw UsageError(option + " " + out + " is one of the inputs: give another file (nothing was written)");
  }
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
