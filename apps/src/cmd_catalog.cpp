#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/catalog/io.hpp"
#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/sky_direction.hpp"
#include "starfix/core/units.hpp"

namespace starfix::apps {

namespace {

Vec3 parse_vec3(const std::string& text, const std::string& option) {
  std::stringstream ss(text);
  Vec3 v;
  char c1 = 0, c2 = 0;
  if (!(ss >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || !ss.eof() || !v.allFinite()) {
    throw std::invalid_argument(option + ": expected three comma-separated numbers, got '" + text + "'");
  }
  return v;
}

int run_build(const std::string& source, const std::string& input_in, double mag_max, const std::string& out_in) {
  catalog::Catalog full;
  std::string input = input_in;
  if (source == "kstars") {
    if (input.empty()) input = default_kstars_dat_path();
    full = catalog::read_kstars_dat(input);
  } else if (source == "csv") {
    if (input.empty()) throw std::invalid_argument("--source csv needs --input FILE");
    full = catalog::read_catalog_csv(input);
  } else {
    throw std::invalid_argument("--source " + source +
                                ": not supported (kstars and csv are; see docs/catalog.md for why stellarium is not)");
  }
  const catalog::Catalog cat = catalog::filter_by_magnitude(full, mag_max);
  const std::string out = out_in.empty() ? default_catalog_path() : out_in;
  catalog::write_catalog_fits(cat, out);
  std::cout << "catalog: " << cat.stars.size() << " of " << full.stars.size() << " stars with V <= " << mag_max
            << " from " << input << " -> " << out << "\n";
  return 0;
}

int run_info(const std::string& file_in) {
  const std::string file = file_in.empty() ? default_catalog_path() : file_in;
  const catalog::Catalog c = catalog::read_catalog_fits(file);
  std::cout << "file:       " << file << "\n"
            << "source:     " << c.source << "\n"
            << "epoch:      J" << std::fixed << std::setprecision(2) << c.epoch_jyear << "\n"
            << "mag limit:  V <= " << c.mag_limit << "\n"
            << "stars:      " << c.stars.size() << "\n"
            << "by V magnitude:\n";
  std::map<int, int> by_mag;
  for (const auto& s : c.stars) ++by_mag[static_cast<int>(std::floor(s.vmag))];
  for (const auto& [m, n] : by_mag)
    std::cout << "  [" << std::setw(3) << m << ", " << std::setw(3) << m + 1 << "): " << n << "\n";
  return 0;
}

struct ConeOptions {
  std::string file;
  double ra_deg = 0, dec_deg = 0, radius_deg = 1, mag_max = 99;
  double epoch_year = std::nan("");
  std::string velocity;
  std::string format = "csv";
};

int run_cone(const ConeOptions& o) {
  const std::string file = o.file.empty() ? default_catalog_path() : o.file;
  const catalog::Catalog c = catalog::read_catalog_fits(file);
  const catalog::SkyIndex index(c);
  const Vec3 centre = direction_from_radec(o.ra_deg * kDeg, o.dec_deg * kDeg);
  std::vector<catalog::FoundStar> found;
  if (std::isnan(o.epoch_year)) {
    if (!o.velocity.empty()) throw std::invalid_argument("--observer-velocity needs --epoch");
    found = index.cone(centre, o.radius_deg * kDeg, o.mag_max);
  } else {
    const Vec3 v = o.velocity.empty() ? Vec3::Zero() : parse_vec3(o.velocity, "--observer-velocity");
    // A Julian year (TT) becomes an epoch: J2000.0 + (year - 2000) * 365.25 d.
    const Epoch t = Epoch::from_tt({kJ2000Jd, (o.epoch_year - 2000.0) * kDaysPerJulianYear});
    found = index.cone(centre, o.radius_deg * kDeg, o.mag_max, catalog::ApparentPlace(t, v));
  }
  const bool json = o.format == "json";
  std::cout << std::fixed;
  if (json)
    std::cout << "[\n";
  else
    std::cout << "id,ra_deg,dec_deg,vmag,sep_deg\n";
  for (std::size_t k = 0; k < found.size(); ++k) {
    const auto& f = found[k];
    const double ra = ra_deg_of(f.u_i);
    const double dec = dec_deg_of(f.u_i);
    const double sep = std::acos(std::clamp(f.u_i.dot(centre), -1.0, 1.0)) / kDeg;
    if (json) {
      std::cout << "  {\"id\": " << f.id << ", \"ra_deg\": " << std::setprecision(8) << ra << ", \"dec_deg\": " << dec
                << ", \"vmag\": " << std::setprecision(2) << f.vmag << ", \"sep_deg\": " << std::setprecision(6) << sep
                << "}" << (k + 1 < found.size() ? "," : "") << "\n";
    } else {
      std::cout << f.id << "," << std::setprecision(8) << ra << "," << dec << "," << std::setprecision(2) << f.vmag
                << "," << std::setprecision(6) << sep << "\n";
    }
  }
  if (json) std::cout << "]\n";
  return 0;
}

}  // namespace

void add_catalog_commands(CLI::App& parent, CommandList& out) {
  CLI::App* cat = parent.add_subcommand("catalog", "Build, inspect and query the star catalogue");
  cat->require_subcommand(1);

  CLI::App* build = cat->add_subcommand("build", "Import a catalogue source into the project's FITS catalogue");
  struct BuildOpts {
    std::string source = "kstars", input, out;
    double mag_max = 8.0;
  };
  auto b = std::make_shared<BuildOpts>();
  build->add_option("--source", b->source, "Source format")
      ->check(CLI::IsMember({"kstars", "stellarium", "csv"}))
      ->capture_default_str();
  build->add_option("--input", b->input, "Source file (kstars: stars.dat, default: the one `make` imported)");
  build->add_option("--mag-max", b->mag_max, "Keep stars with V <= this")
      ->capture_default_str()
      ->check(CLI::Range(-2.0, 20.0));
  build->add_option("--out", b->out, "Output FITS file (default: " + default_catalog_path() + ")");
  out.push_back({build, [b] { return run_build(b->source, b->input, b->mag_max, b->out); }});

  CLI::App* info = cat->add_subcommand("info", "Counts by magnitude, source and epoch of a catalogue file");
  auto file = std::make_shared<std::string>();
  info->add_option("file", *file, "Catalogue FITS file (default: the built one)");
  out.push_back({info, [file] { return run_info(*file); }});

  CLI::App* cone = cat->add_subcommand("cone", "Stars within a cone, brightest first");
  auto o = std::make_shared<ConeOptions>();
  cone->add_option("--catalog", o->file, "Catalogue FITS file (default: the built one)");
  cone->add_option("--ra", o->ra_deg, "Centre right ascension, deg")->required()->check(CLI::Range(0.0, 360.0));
  cone->add_option("--dec", o->dec_deg, "Centre declination, deg")->required()->check(CLI::Range(-90.0, 90.0));
  cone->add_option("--radius", o->radius_deg, "Radius, deg")->required()->check(CLI::Range(0.0, 180.0));
  cone->add_option("--mag-max", o->mag_max, "Faintest V magnitude")->check(finite_range(-2.0, 30.0));
  cone->add_option("--epoch", o->epoch_year, "Julian year (TT) of the apparent places, e.g. 2015.0");
  cone->add_option("--observer-velocity", o->velocity, "Observer velocity vx,vy,vz (m/s, inertial, geocentric)");
  cone->add_option("--format", o->format, "Output format")
      ->check(CLI::IsMember({"csv", "json"}))
      ->capture_default_str();
  out.push_back({cone, [o] { return run_cone(*o); }});
}

}  // namespace starfix::apps
