#pragma once
// Shared by `starfix nav` and `starfix e2e`: the truth of a scenario, the catalogue stars the simulated sensor sees,
// the paper's table, and the writers of summary rows, time series and plots.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "starfix/config/scenario.hpp"
#include "starfix/core/earth_radiance.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/sensor_config.hpp"
#include "starfix/nav/navigator.hpp"

namespace starfix::sim {

// The rows a command runs: --case sins|cns|rcns|all times --constraint on|off|both (the six of the paper's table
// for all x both).
std::vector<std::pair<nav::Case, bool>> table_rows(const std::string& case_name, const std::string& constraint);

struct PaperRow {
  double pos_m, vel_mps, att_arcsec;
};
// The paper's results at 2700 s (models.md section 9).
std::optional<PaperRow> paper_row(nav::Case c, bool constraint);

// Catalogue directions (astrometric place at the launch epoch, ICRS) and magnitudes of the stars with V <= mag_limit.
struct CatalogueDirections {
  std::shared_ptr<const std::vector<Vec3>> u_i;
  std::shared_ptr<const std::vector<double>> vmag;
};
CatalogueDirections catalogue_directions(const std::string& catalog_path, const Epoch& epoch, double mag_limit);

// The simulated star sensor of a scenario, one per trial seed: attitude noise from the scenario, each refraction
// star's centroid sigma from the sensor's photometry and the CRLB (Mortensen) of its dimmed image.
nav::SourceFactory simulated_sensor_factory(const nav::Trajectory& truth, const CatalogueDirections& stars,
                                            const config::Scenario& sc, const SensorConfig& sensor);

// Each refraction star's centroid sigma (rad) on the sensor: its photometry and the Cramer-Rao bound (Mortensen) of
// its image dimmed by `attenuation` (dilution x transmission), over a background of the dark charge and the limb
// glow where its apparent ray passes (the renderer's radiance, in this sensor's electrons).
std::function<double(double vmag, double attenuation, double apparent_height_m)> refraction_centroid_sigma(
    const SensorConfig& sensor, const EarthRadiance& radiance = {});

// The windows' azimuth search, as a mission planner would choose: the apparent-height information the view's
// refraction stars are expected to give, sum over the stars grazing the filter's band of 1 / (f' sigma_R)^2 with
// f' = L + b / R (L the range to the tangent point, b = 6.441 km the fit's slope; docs/nav.md) and sigma_R the
// centroid sigma above. Counting stars instead favours views of many faint stars at 40-45 km, whose heights are
// ~10x less certain than a bright star's at 25-30 km.
nav::ViewScore refraction_information_score(const CatalogueDirections& stars, const config::Scenario& sc,
                                            const SensorConfig& sensor);

// One line: each window's start and the azimuth its search chose (degrees from the ground-track heading).
std::string window_summary(const nav::Trajectory& truth);

// A Monte Carlo row as written to summary.csv.
struct SummaryRow {
  std::string mode;  // "simulated" or "images"
  nav::MonteCarloResult mc;
};
// One summary.csv column of a row: its name and value (the same list writes the CSV and the Python dict).
struct SummaryField {
  std::string name;
  std::variant<std::string, int, double> value;
};
std::vector<SummaryField> summary_fields(const SummaryRow& row);
std::string summary_csv(const std::vector<SummaryRow>& rows);
// The time series of a row (the timeseries_*.csv columns: t_s, RMSE and mean 3 sigma, attitude in arcsec).
struct SeriesColumn {
  std::string name;
  std::vector<double> values;
};
std::vector<SeriesColumn> series_columns(const nav::MonteCarloResult& mc);
// One row per trial at the end time (the final_*.csv columns): trial, the error norms, the filter's sqrt(trace)
// of each block, and the NEES; what a paired comparison of two rows over the same trials needs.
std::vector<SeriesColumn> final_columns(const nav::MonteCarloResult& mc);
// The table printed on the terminal and in report.md, with the paper's values beside.
std::string summary_table(const std::vector<SummaryRow>& rows);
// Time series (RMSE and mean 3 sigma), each trial's end state (final_*.csv), and the first trial's per-axis errors with
// 3 sigma.
void write_series(const std::string& dir, const std::string& stem, const nav::MonteCarloResult& mc);
// The 95 % interval of the mean NEES over `trials` trials of `dof` states.
std::pair<double, double> nees_interval(int dof, int trials);
// Truth at `rate_hz` (CSV: t, r_i, v_i, q_i_b (w, x, y, z), w_ib_b, f_ib_b, powered).
void write_truth_csv(const std::string& path, const nav::Trajectory& truth, double rate_hz);

// Calibration of the initial position and attitude errors against the paper's two inertial-only rows (stand-alone
// SINS without and with the constraint), from the filters' own covariance: their RMSE^2 at the end time is linear
// in the initial variances. The initial velocity error is kept as configured: it excites the same mode as the
// position error (docs/nav.md), and the vehicle starts at rest on the pad.
struct Calibration {
  nav::InitialErrors initial;
  double pos_m = 0.0, vel_mps = 0.0, att_arcsec = 0.0;  // predicted stand-alone RMSE with it
  double constrained_pos_m = 0.0, constrained_vel_mps = 0.0;
};
Calibration calibrate_initial_errors(const nav::Trajectory& truth, const nav::NavConfig& cfg);

}  // namespace starfix::sim
