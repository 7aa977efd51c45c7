#include <filesystem>
#include <iostream>
#include <sstream>

#include "starfix/apps/commands.hpp"
#include "starfix/core/text_file.hpp"

namespace starfix::apps {

namespace {

namespace fs = std::filesystem;

// Runs a step and stops the demo when it fails.
void step(const std::string& title, const std::vector<std::string>& args) {
  std::cout << "\n== " << title << "\n$ starfix";
  for (const auto& a : args) std::cout << " " << a;
  std::cout << std::endl;
  if (run_cli(args) != 0) throw std::runtime_error("demo step failed: " + title);
}

}  // namespace

void add_demo_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "demo",
      "What `make demo` runs: images in the loop of the navigator on the default scenario (one trial of every case), "
      "then the image pipeline alone (render, identify, score; limb frames and refraction)");
  auto dir = std::make_shared<std::string>("demo");
  cmd->add_option("--out", *dir, "Output folder")->capture_default_str();
  out.push_back({cmd, [dir] {
                   const fs::path d = fs::absolute(*dir);
                   fs::create_directories(d);
                   std::ostringstream report;
                   print_core_selfcheck(report);
                   std::cout << report.str();
                   write_text_atomic((d / "selfcheck.txt").string(), report.str());
                   const std::string sky = (d / "sky").string(), limb = (d / "limb").string();
                   step(
                       "end to end: render and process every star-sensor frame of the paper's flight (126 limb "
                       "frames), navigate with them, beside simulated measurements of the same trial",
                       {"e2e", "--trials", "1", "--seed", "1", "--out", (d / "e2e").string()});
                   step("render 50 frames at random attitudes, 10 false stars each",
                        {"render", "--random", "50", "--seed", "1", "--false-stars", "10", "--out", sky, "--png"});
                   step("lost-in-space identification and attitude",
                        {"process", sky, "--out", (d / "sky.csv").string(), "--mode", "lis"});
                   step("score against the truth in the frames",
                        {"score", "--results", (d / "sky.csv").string(), "--frames", sky});
                   step("render 30 limb frames from 1000 km (refraction, occultation, the Earth's disk)",
                        {"render", "--random", "30", "--limb", "--seed", "2", "--out", limb, "--png"});
                   step("attitude and refraction measurements",
                        {"process", limb, "--out", (d / "limb.csv").string(), "--mode", "lis", "--refraction-out",
                         (d / "refraction.csv").string()});
                   step("score attitude and refraction", {"score", "--results", (d / "limb.csv").string(), "--frames",
                                                          limb, "--refraction", (d / "refraction.csv").string()});
                   std::cout << "\ndemo outputs: " << d.string() << "/ (e2e/: the navigation table, report.md, plots "
                             << "and annotated frames; frames and PNG previews in sky/ and limb/; sky.csv, limb.csv, "
                             << "refraction.csv)\n";
                   return 0;
                 }});
}

}  // namespace starfix::apps
