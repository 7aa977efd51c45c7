#include "starfix/apps/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace starfix::apps {
namespace {

namespace fs = std::filesystem;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return (v && *v) ? std::string(v) : std::string();
}

// The folder of the running executable (/proc/self/exe: Linux, which is what starfix builds for).
fs::path exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

// <exe>/../share/starfix/<what>: installed, and the build tree's mirror of the installed layout.
fs::path share_dir() {
  return exe_dir().parent_path() / "share" / "starfix";
}

// The first folder that holds `relative`, else the first candidate (for the message).
std::string find_in(const std::string& variable, const std::vector<fs::path>& folders, const std::string& relative,
                    bool must_exist) {
  if (const std::string e = env(variable.c_str()); !e.empty()) {
    const fs::path p = fs::path(e) / relative;
    if (must_exist && !fs::exists(p))
      throw std::runtime_error(p.string() + ": not found (" + variable + "=" + e +
                               " names the folder; unset it to use " + folders.front().string() + ")");
    return p.string();
  }
  for (const auto& f : folders)
    if (fs::exists(f / relative)) return (f / relative).string();
  if (!must_exist) return (folders.front() / relative).string();
  std::string looked;
  for (const auto& f : folders) looked += (looked.empty() ? "" : ", ") + f.string();
  throw std::runtime_error(relative + ": not found in " + looked + " (set " + variable +
                           " to the folder that holds it)");
}

}  // namespace

std::string asset_path(const std::string& relative) {
  return find_in("STARFIX_ASSETS", {share_dir() / "assets"}, relative, true);
}
std::string default_sensor_path() {
  return asset_path("sensors/default.yaml");
}
std::string default_scenario_path() {
  return asset_path("scenarios/default.yaml");
}
std::string default_catalog_path() {
  if (const std::string e = env("STARFIX_CATALOG"); !e.empty()) return e;
  // Installed: <prefix>/share/starfix/data; build tree: build/data (where `make catalog` writes it).
  const std::vector<fs::path> folders{share_dir() / "data", exe_dir().parent_path() / "data"};
  for (const auto& f : folders)
    if (fs::exists(f / "catalog_v8.fits")) return (f / "catalog_v8.fits").string();
  return (folders.back() / "catalog_v8.fits").string();
}
std::string resolve_catalog(const std::string& option) {
  if (!option.empty()) return option;
  if (const std::string e = env("STARFIX_CATALOG"); !e.empty()) {
    if (!fs::exists(e)) throw std::runtime_error("catalogue " + e + " not found (named by STARFIX_CATALOG)");
    return e;
  }
  const std::string path = default_catalog_path();
  if (!fs::exists(path))
    throw std::runtime_error("catalogue " + path + " not found (looked in " + (share_dir() / "data").string() +
                             " and " + (exe_dir().parent_path() / "data").string() +
                             "): build it with `make catalog` or `starfix catalog build`, or name one with --catalog "
                             "or STARFIX_CATALOG");
  return path;
}
std::string default_kstars_dat_path() {
  if (const std::string e = env("STARFIX_KSTARS_DAT"); !e.empty()) return e;
  return (exe_dir().parent_path() / "third_party" / "kstars" / "stars.dat").string();
}
std::string script_path(const std::string& name) {
  return find_in("STARFIX_SCRIPTS", {share_dir() / "scripts"}, name, true);
}
std::string search_summary() {
  return "assets and scripts under " + share_dir().string() +
         " (STARFIX_ASSETS, STARFIX_SCRIPTS override); catalogue " + default_catalog_path() +
         " (STARFIX_CATALOG overrides)";
}

}  // namespace starfix::apps
