#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <numbers>

#include "starfix/apps/commands.hpp"
#include "starfix/apps/job.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/earth.hpp"
#include "starfix/core/sky_direction.hpp"
#include "starfix/core/time.hpp"
#include "starfix/core/units.hpp"
#include "starfix/render/rasterizer.hpp"

namespace starfix::apps {

namespace {

// Each backend built, and what it gets here (the GL vendor, renderer and version) or why it cannot start.
void print_rasterizers(std::ostream& os) {
  const std::vector<render::RasterizerProbe> probes = render::probe_rasterizers();
  const auto chosen = std::find_if(probes.begin(), probes.end(), [](const auto& p) { return p.error.empty(); });
  os << "rasterizers (--rasterizer auto takes the first that starts):\n";
  for (const render::RasterizerProbe& p : probes) {
    os << "  " << std::left << std::setw(18) << p.label << " ";
    if (!p.built)
      os << "not built";
    else if (!p.error.empty())
      os << "built, cannot start: " << p.error;
    else
      os << p.description << (chosen != probes.end() && &p == &*chosen ? "   <- auto" : "");
    os << "\n";
  }
}

}  // namespace

void print_core_selfcheck(std::ostream& os) {
  const Epoch t0 = Epoch::parse_utc("2015-01-01T00:00:00Z");
  const Geodetic site{40.0 * kDeg, 116.0 * kDeg, 0.0};
  const Vec3 r_e = ecef_from_geodetic(site);
  const InertialState s = inertial_state_of_fixed_point(r_e, t0);
  const Mat3 C = C_i_e(t0);
  const JulianDate tt = t0.tt();

  os << std::fixed;
  os << "core self-check: launch site 40N 116E, h = 0 m, at " << t0.iso8601_utc(0) << " UTC\n";
  os << std::setprecision(6) << "  JD(UTC) = " << t0.utc().jd() << ", JD(TT) = " << tt.jd()
     << ", TT-UTC = " << std::setprecision(3) << t0.tt_minus_utc_s() << " s\n";
  os << std::setprecision(3) << "  r_e [m] = (" << r_e.x() << ", " << r_e.y() << ", " << r_e.z() << ")\n";
  os << "  r_i [m] = (" << s.r_i.x() << ", " << s.r_i.y() << ", " << s.r_i.z() << ")\n";
  os << "  v_i [m/s] = (" << s.v_i.x() << ", " << s.v_i.y() << ", " << s.v_i.z() << ")\n";
  os << "  C_i_e (Earth-fixed -> inertial, GCRS axes):\n" << std::setprecision(12);
  for (int r = 0; r < 3; ++r) os << "    [" << C(r, 0) << ", " << C(r, 1) << ", " << C(r, 2) << "]\n";
  const Vec3 pole_i = C.col(2);
  os << std::setprecision(4)
     << "  Earth pole of date vs inertial pole: " << std::acos(std::clamp(pole_i.z(), -1.0, 1.0)) / kDeg * 3600.0
     << " arcsec\n";
  os << "  launch site right ascension (J2000 axes): " << std::setprecision(4) << ra_deg_of(s.r_i) << " deg\n";
}

void add_info_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand("info", "Print the core self-check (time scales, Earth orientation)");
  out.push_back({cmd, [] {
                   print_core_selfcheck(std::cout);
                   std::cout << "MPI: " << cluster::mpi_summary();
                   if (const auto* j = job()) std::cout << "; this job: " << j->size() << " ranks";
                   std::cout << "\n";
                   print_rasterizers(std::cout);
                   return 0;
                 }});
}

void add_config_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand("config", "Validate a sensor configuration and print it as loaded");
  auto sensor = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--sensor", *sensor, "Sensor YAML file (default: assets/sensors/default.yaml)");
  cmd->add_option("--set", *sets, "Override a key, e.g. --set detector.read_noise_e=10");
  out.push_back({cmd, [sensor, sets] {
                   const SensorConfig c = load_command_sensor(*sensor, *sets);
                   std::cout << "# loaded from " << (sensor->empty() ? default_sensor_path() : *sensor) << "\n"
                             << config::to_yaml(c);
                   return 0;
                 }});
}

}  // namespace starfix::apps
