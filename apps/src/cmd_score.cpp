// `starfix score`: process results against the truth in the rendered frames.
#include <algorithm>
#include <iomanip>
#include <iostream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/core/text_file.hpp"
#include "starfix/sim/score.hpp"

namespace starfix::apps {
namespace {

struct ScoreCliOptions {
  std::string results, frames, out, refraction, sensor;
  double false_threshold_arcsec = 60.0;
};

void print_refraction(const sim::RefractionScore& r) {
  const auto& sb = r.sigma_bright_arcsec;
  const auto within_1arcsec = std::count_if(sb.begin(), sb.end(), [](double s) { return s <= 1.0; });
  std::cout << std::fixed << std::setprecision(3) << "refraction stars measured:    " << r.measured << "\n"
            << "  normalised error mean / RMS: " << r.mean_normalised << " / " << r.rms_normalised << "\n"
            << "  recall (20-50 km, SNR >= 10): " << r.recalled << " of " << r.eligible << " ("
            << 100.0 * r.recalled / std::max(1, r.eligible) << " %; SNR from the dark sky alone: " << r.recalled_dark
            << " of " << r.eligible_dark << ", " << 100.0 * r.recalled_dark / std::max(1, r.eligible_dark) << " %)\n"
            << "  recall without unresolved pairs (another star within 2 px): " << r.recalled_resolved << " of "
            << r.eligible_resolved << " (" << 100.0 * r.recalled_resolved / std::max(1, r.eligible_resolved) << " %)\n"
            << "  unrefracted stars flagged:   " << r.unrefracted << "\n"
            << "  largest sigma for V <= 5:    " << r.max_sigma_bright_arcsec << " arcsec (" << r.bright << " stars)\n"
            << "  V <= 5: median sigma " << sim::median(sb) << " arcsec, median Cramer-Rao bound of the centroid "
            << sim::median(r.crlb_bright_arcsec)
            << " arcsec (dimmed flux on the local background; sigma also holds the attitude)"
            << "; h_g >= 40 km: median sigma " << sim::median(r.sigma_bright_high_arcsec) << " arcsec ("
            << r.sigma_bright_high_arcsec.size() << " stars)\n"
            << "  V <= 5: sigma <= 1 arcsec for " << within_1arcsec << " of " << sb.size() << " ("
            << 100.0 * static_cast<double>(within_1arcsec) / static_cast<double>(std::max<std::size_t>(1, sb.size()))
            << " %)\n";
}

int run_score(const ScoreCliOptions& o) {
  refuse_output_over_input("--out", o.out, {o.results, o.refraction, o.sensor});
  const sim::AttitudeScore a = sim::score_attitudes(o.results, o.frames, o.false_threshold_arcsec);
  if (!o.out.empty()) write_text_atomic(o.out, a.per_frame_csv);
  if (!o.refraction.empty())
    print_refraction(sim::score_refraction(o.refraction, o.frames, a.correct_frames, load_command_sensor(o.sensor)));
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "frames:                 " << a.frames << "\n"
            << "correct:                " << a.correct << " (" << 100.0 * a.correct / std::max(1, a.frames) << " %)\n"
            << "false (> " << o.false_threshold_arcsec << "\"):          " << a.wrong << "\n"
            << "unsolved:               " << a.unsolved << "\n"
            << "cross-boresight RMS:    " << a.cross_rms_arcsec << " arcsec per axis (predicted "
            << a.predicted_cross_rms_arcsec << ", ratio " << a.cross_rms_arcsec / a.predicted_cross_rms_arcsec << ")\n"
            << "roll RMS:               " << a.roll_rms_arcsec << " arcsec\n"
            << "NEES mean (3 dof):      " << a.nees_mean << "\n"
            << "solve time median/p99:  " << a.solve_ms_median << " / " << a.solve_ms_p99 << " ms\n";
  for (const std::string& bad : a.bad_rows) std::cerr << "score: " << bad << " (not scored)\n";
  if (!a.bad_rows.empty()) std::cerr << "score: " << a.bad_rows.size() << " of " << a.frames << " rows not scored\n";
  return a.wrong || !a.bad_rows.empty() ? 1 : 0;
}

}  // namespace

void add_score_command(CLI::App& parent, CommandList& out) {
  CLI::App* score = parent.add_subcommand("score", "Score process results against the frames' truth");
  auto so = std::make_shared<ScoreCliOptions>();
  score->add_option("--results", so->results, "CSV written by starfix process")->required();
  score->add_option("--frames", so->frames, "Folder of the FITS frames (truth in their headers)")->required();
  score->add_option("--out", so->out, "Per-frame CSV: frame,status,error_cross_arcsec,error_roll_arcsec,nees");
  score->add_option("--refraction", so->refraction, "Refraction CSV from process --refraction-out, scored too");
  score->add_option("--sensor", so->sensor, "Sensor YAML of the frames, for the refraction stars' Cramer-Rao bound");
  score
      ->add_option("--false-threshold", so->false_threshold_arcsec,
                   "Attitude error that makes a solution false, arcsec")
      ->capture_default_str();
  out.push_back({score, [so] { return run_score(*so); }});
}

}  // namespace starfix::apps
