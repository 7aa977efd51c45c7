#include <iostream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"

namespace starfix::apps {

int run_cli(int argc, char** argv) {
  CLI::App app{"starfix: star-sensor image pipeline and constrained SINS navigator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "starfix 0.1.0");
  CommandList commands;
  add_info_command(app, commands);
  add_config_command(app, commands);
  add_catalog_commands(app, commands);
  add_render_command(app, commands);
  add_detect_command(app, commands);
  add_tune_command(app, commands);
  add_process_command(app, commands);
  add_score_command(app, commands);
  add_calibrate_command(app, commands);
  add_calibrate_camera_command(app, commands);
  add_nav_command(app, commands);
  add_e2e_command(app, commands);
  add_demo_command(app, commands);

  // An unknown command is named (CLI11 alone would say only that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const auto* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "starfix: unknown command '" << argv[1] << "' (commands: " << names << "; see --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "starfix: " << e.what() << " (see --help)\n";
    return 2;
  }
  // The deepest parsed subcommand is the one to run (e.g. `catalog cone`, not `catalog`).
  const Command* chosen = nullptr;
  for (const auto& c : commands) {
    if (c.app->parsed() && (!chosen || c.app->get_parent() == chosen->app)) chosen = &c;
  }
  if (!chosen) {
    std::cerr << "starfix: no command given (see --help)\n";
    return 2;
  }
  try {
    return chosen->run();
  } catch (const UsageError& e) {
    std::cerr << "starfix " << chosen->app->get_name() << ": " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "starfix " << chosen->app->get_name() << ": error: " << e.what() << "\n";
    return 1;
  }
}

int run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "starfix");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return run_cli(static_cast<int>(argv.size()), argv.data());
}

}  // namespace starfix::apps
