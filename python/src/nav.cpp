// starfix.nav: Scenario and monte_carlo, the `starfix nav` study without files.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <variant>

#include "convert.hpp"
#include "objects.hpp"
#include "starfix/config/scenario.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/parallel.hpp"
#include "starfix/sim/monte_carlo.hpp"
#include "starfix/sim/runs.hpp"

namespace starfix::python {

namespace {

struct Scenario {
  config::Scenario sc;
};

struct MonteCarlo {
  py::dict summary;
  py::dict series;
  py::array_t<double> nees;
  py::dict final;
  py::dict consistency;
};

Scenario load_scenario(const std::string& path, const py::handle& overrides) {
  require_file(path, "scenario file");
  Scenario s{config::load_scenario(path, override_list(overrides))};
  if (s.sc.sensor_file.empty()) s.sc.sensor_file = default_path("default_sensor_path");
  return s;
}

}  // namespace

void bind_nav(py::module_& nav) {
  py::class_<Scenario> scenario(nav, "Scenario", R"doc(A navigation scenario: trajectory, IMU, filter and star sensor.

Scenario() is the default scenario (assets/scenarios/default.yaml, the paper's); Scenario.from_yaml(path,
overrides) reads another, with overrides as `--set` on the command line.)doc");
  scenario.def(py::init([] { return load_scenario(default_path("default_scenario_path"), py::none()); }),
               "The default scenario (assets/scenarios/default.yaml).");
  scenario.def_static(
      "from_yaml", [](const std::string& path, const py::object& overrides) { return load_scenario(path, overrides); },
      py::arg("path"), py::arg("overrides") = py::none(),
      "Reads a scenario YAML file; overrides: {\"filter.step_s\": 0.05, ...}. Raises FileNotFoundError for a "
      "missing file and ValueError for an unknown key or a value out of range.");
  scenario.def_property_readonly(
      "path", [](const Scenario& s) { return s.sc.path; }, "The file the scenario was read from.");
  scenario.def_property_readonly(
      "sensor_file", [](const Scenario& s) { return s.sc.sensor_file; }, "The star sensor's description.");
  scenario.def_property_readonly(
      "launch_utc", [](const Scenario& s) { return s.sc.trajectory.launch_utc; }, "Lift-off (UTC).");
  scenario.def_property_readonly(
      "end_s", [](const Scenario& s) { return s.sc.trajectory.end_s; }, "End of the run (s after lift-off).");
  scenario.def_property_readonly(
      "step_s", [](const Scenario& s) { return s.sc.nav.filter.step_s; }, "The filter's prediction step (s).");
  scenario.def_property_readonly(
      "star_rate_hz", [](const Scenario& s) { return s.sc.nav.star_rate_hz; }, "Star-sensor frame rate (Hz).");
  scenario.def("__repr__", [](const Scenario& s) { return "Scenario(" + s.sc.path + ")"; });

  py::class_<MonteCarlo>(nav, "MonteCarloResult", "One row of the `starfix nav` table and its time series.")
      .def_readonly("summary", &MonteCarlo::summary,
                    "The summary.csv row as a dict (mode, case, constraint, trials, pos_rmse_m, vel_rmse_mps, "
                    "att_rmse_arcsec, ..., the paper's values, seconds).")
      .def_readonly("series", &MonteCarlo::series,
                    "The time series as numpy arrays (the timeseries CSV columns): t_s, pos_rmse_m, pos_3sigma_m, "
                    "vel_rmse_mps, vel_3sigma_mps, att_rmse_arcsec, att_3sigma_arcsec.")
      .def_readonly("nees", &MonteCarlo::nees, "Each trial's NEES at the end (15 states).")
      .def_readonly("final", &MonteCarlo::final,
                    "Each trial at the end time as numpy arrays (the final CSV columns): trial, pos_err_m, "
                    "vel_err_mps, att_err_arcsec, the filter's pos_sigma_m, vel_sigma_mps, att_sigma_arcsec "
                    "(sqrt of the block's trace), nees_final.")
      .def_readonly("consistency", &MonteCarlo::consistency,
                    "Per state component (drx ... baz): the trials in which it left 3 sigma at a window end.")
      .def("__repr__", [](const MonteCarlo& r) {
        return "MonteCarloResult(" + py::str(r.summary["case"]).cast<std::string>() + ", constraint " +
               py::str(r.summary["constraint"]).cast<std::string>() + ", " +
               py::str(r.summary["trials"]).cast<std::string>() + " trials)";
      });

  nav.def(
      "monte_carlo",
      [](const py::object& scenario, const std::string& case_name, bool constraint, int trials, std::uint64_t seed,
         int threads, const py::object& catalog) {
        if (case_name != "sins" && case_name != "cns" && case_name != "rcns")
          raise_value_error("case '" + case_name + "': expected sins, cns or rcns");
        if (trials < 1) raise_value_error("trials: " + std::to_string(trials) + " (expected >= 1)");
        if (threads < 0) raise_value_error("threads: " + std::to_string(threads) + " (expected >= 0; 0: all cores)");
        const Scenario s = scenario.is_none() ? load_scenario(default_path("default_scenario_path"), py::none())
                                              : scenario.cast<Scenario>();
        const std::string catalog_path =
            catalog.is_none() ? default_path("default_catalog_path") : catalog.cast<std::string>();
        require_file(catalog_path, "catalogue");
        require_file(s.sc.sensor_file, "sensor file");
        sim::SummaryRow row;
        {
          py::gil_scoped_release release;
          const SensorConfig sensor = config::load_sensor_config(s.sc.sensor_file);
          const sim::StudySetup setup = sim::prepare_study(s.sc, sensor, catalog_path);
          const nav::SourceFactory factory =
              sim::simulated_sensor_factory(setup.truth, setup.stars, setup.scenario, setup.sensor);
          const auto [c, con] = sim::table_rows(case_name, constraint ? "on" : "off").front();
          row = {"simulated", nav::run_monte_carlo(setup.truth, setup.scenario.nav, c, con, trials, seed, factory,
                                                   worker_count(threads, trials))};
        }
        MonteCarlo out;
        for (const sim::SummaryField& f : sim::summary_fields(row))
          out.summary[py::str(f.name)] = std::visit([](const auto& v) { return py::object(py::cast(v)); }, f.value);
        for (sim::SeriesColumn& col : sim::series_columns(row.mc))
          out.series[py::str(col.name)] = to_numpy(std::move(col.values));
        out.nees = to_numpy(std::vector<double>(row.mc.nees_final));
        for (sim::SeriesColumn& col : sim::final_columns(row.mc))
          out.final[py::str(col.name)] = to_numpy(std::move(col.values));
        static const char* blocks[] = {"dr", "dv", "th", "bg", "ba"};
        for (int j = 0; j < nav::kNavStates; ++j)
          out.consistency[py::str(std::string(blocks[j / 3]) + "xyz"[j % 3])] = row.mc.trials_outside_by_component[j];
        return out;
      },
      py::arg("scenario") = py::none(), py::arg("case") = "rcns", py::arg("constraint") = true, py::arg("trials") = 10,
      py::arg("seed") = 1, py::arg("threads") = 0, py::arg("catalog") = py::none(),
      R"doc(Runs one row of the `starfix nav` Monte Carlo (simulated star-sensor measurements); returns a
MonteCarloResult (.summary dict, .series numpy arrays, .nees, .final, .consistency).

scenario: a Scenario (None: the default). case: sins, cns or rcns. constraint: the weightlessness constraint.
trials, seed: as `starfix nav --trials --seed` (the same seed gives the same numbers). threads: workers (0: all
cores). catalog: the catalogue file (None: the default). Releases the GIL.)doc");
}

}  // namespace starfix::python
