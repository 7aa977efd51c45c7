#pragma once
// Subcommands of the `starfix` executable. Each add_*_command registers its options on the parent and returns
// the action to run once parsing succeeded (so parse errors and runtime errors are told apart in main).
#include <CLI/CLI.hpp>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "starfix/apps/run_cli.hpp"

namespace starfix::apps {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
using CommandList = std::vector<Command>;

void add_info_command(CLI::App& parent, CommandList& out);
void add_config_command(CLI::App& parent, CommandList& out);
void add_catalog_commands(CLI::App& parent, CommandList& out);
void add_render_command(CLI::App& parent, CommandList& out);
void add_detect_command(CLI::App& parent, CommandList& out);
void add_tune_command(CLI::App& parent, CommandList& out);
void add_process_command(CLI::App& parent, CommandList& out);
void add_score_command(CLI::App& parent, CommandList& out);
void add_calibrate_command(CLI::App& parent, CommandList& out);
void add_calibrate_camera_command(CLI::App& parent, CommandList& out);
void add_nav_command(CLI::App& parent, CommandList& out);
void add_e2e_command(CLI::App& parent, CommandList& out);
void add_demo_command(CLI::App& parent, CommandList& out);

// The core self-check printed by `starfix info` and the demo: launch site in the inertial frame and C_i_e.
void print_core_selfcheck(std::ostream& os);

}  // namespace starfix::apps
