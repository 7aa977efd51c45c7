#pragma once
// Option checks the command shares: values CLI11 would otherwise accept silently (a negative seed wraps to
// 2^64 - 1; NaN passes CLI::Range), and the usage error a command raises after parsing (exit code 2).
#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace starfix::apps {

// A usage error found after parsing (options that exclude or need each other): exit code 2, like a parse error.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A seed: 0 to 2^64 - 1, written without a sign.
CLI::Validator seed_check();
// A finite number in [lo, hi] (NaN and infinities refused).
CLI::Validator finite_range(double lo, double hi);
// A usage error when an output (given to option) is one of the inputs, by path or through a link: a command never
// writes over what it reads. Empty outputs are not checked.
void refuse_output_over_input(const std::string& option, const std::string& out,
                              const std::vector<std::string>& inputs);

// --rasterizer: auto, egl, osmesa or cpu (render::make_rasterizer).
CLI::Option* add_rasterizer_option(CLI::App& cmd, std::string& name);

}  // namespace starfix::apps
