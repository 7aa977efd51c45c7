#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "starfix/apps/commands.hpp"

namespace starfix::apps {

void add_demo_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand("demo", "Run the most complete pipeline available (what `make demo` runs)");
  auto dir = std::make_shared<std::string>("demo");
  cmd->add_option("--out", *dir, "Output folder")->capture_default_str();
  out.push_back({cmd, [dir] {
                   std::filesystem::create_directories(*dir);
                   std::ostringstream report;
                   print_core_selfcheck(report);
                   std::cout << report.str();
                   const std::filesystem::path file = std::filesystem::path(*dir) / "selfcheck.txt";
                   const std::filesystem::path tmp = file.string() + ".tmp";
                   std::ofstream(tmp) << report.str();
                   std::filesystem::rename(tmp, file);
                   std::cout << "demo outputs: " << std::filesystem::absolute(*dir).string() << "/\n";
                   return 0;
                 }});
}

}  // namespace starfix::apps
