#pragma once
// The whole command line as one call (what main() and the tests run); light, so that they need not parse CLI11.
#include <string>
#include <vector>

namespace starfix::apps {

// Runs the whole command line; returns the process exit code (0 ok, 1 runtime error, 2 usage error).
int run_cli(int argc, char** argv);
// The same from a list of arguments (without the program name): for the demo and the tests.
int run_cli(std::vector<std::string> args);

}  // namespace starfix::apps
