#pragma once
// Star identification and attitude: lost-in-space by 4-star pattern hashing with a false-match probability test
// against every catalogue star predicted in the field, and tracking from a prior attitude. Both end in the same
// verification and refinement, so a solution always carries its matches, residuals and covariance.
#include <cstdint>
#include <string>
#include <vector>

#include "starfix/catalog/apparent.hpp"
#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/camera.hpp"
#include "starfix/starid/attitude.hpp"
#include "starfix/starid/extract.hpp"
#include "starfix/starid/pattern_db.hpp"

namespace starfix::starid {

// Where the observer is, for frames that may see the Earth: catalogue stars whose rays graze the atmosphere or
// hit the Earth are not used for attitude.
struct ObserverGeometry {
  Vec3 r_i = Vec3::Zero();
  Mat3 C_e_i = Mat3::Identity();
};

struct IdentifyOptions {
  int pattern_stars = 16;          // brightest detections that form patterns (false stars crowd the brightest)
  double ratio_tolerance = 0.006;  // on the edge ratios
  double edge_tolerance_px = 4.0;  // on the largest edge
  double match_radius_px = 5.0;    // verification after the 4-star attitude
  double final_gate_sigma = 5.0;   // after refinement: matches within this many sigma (at least min_gate_px)
  double min_gate_px = 1.5;
  double verify_mag_max = 7.0;      // catalogue stars predicted in the field
  int verify_stars = 0;             // brightest detections used in verification (0: all of them)
  double false_probability = 1e-9;  // accept when random matches this good are less likely than this
  int min_matches = 6;
  int max_candidates = 2000;  // patterns verified before giving up (bounds the worst-case time)
  double track_sigma_floor_rad = 1e-5;
  // Catalogue stars with a neighbour closer than this (px) and less than companion_delta_mag fainter are not
  // used: an unresolved or partly resolved pair biases the centroid far beyond its covariance.
  double companion_radius_px = 5.0;
  double companion_delta_mag = 3.0;
  double exclude_grazing_below_m = 100e3;  // with an observer geometry: tangent heights below this are excluded
  // The focal length known only within +- this fraction (0: known). Lost-in-space then takes each candidate
  // pattern's scale from its largest edge, verifies with that camera, and fits the focal length with the attitude;
  // the attitude covariance is the attitude block of the joint (attitude, focal length) covariance.
  double scale_tolerance = 0.0;
  // The centroid covariances hold an unknown scale (a camera of unknown gain: geometry-only sensors): the
  // attitude covariance is multiplied by the fit's chi-square per degree of freedom when that exceeds 1.
  bool scale_covariance_by_fit = false;
};

enum class SolveStatus { kOk, kTooFewStars, kNoMatch };
const char* to_string(SolveStatus s);

struct Solution {
  SolveStatus status = SolveStatus::kNoMatch;
  std::string mode;  // "lis" or "track"
  Mat3 C_s_i = Mat3::Identity();
  Quat q_i_s = Quat::Identity();
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();  // rad^2, sensor frame (x, y cross-boresight; z roll)
  std::vector<StarMatch> matches;
  std::vector<int> detection_index;  // per match: index into the detections
  std::vector<Eigen::Vector2d> residuals_px;
  double false_probability = 1.0;
  int candidates_tried = 0;
  // The focal length the solution holds for: the camera's, or the fitted one with its 1 sigma (scale_tolerance).
  double focal_px = 0.0;
  double focal_sigma_px = 0.0;
};

class StarIdentifier {
 public:
  StarIdentifier(const catalog::SkyIndex& index, const PatternDatabase& db, const CameraModel& camera,
                 IdentifyOptions o = {});

  // stars: brightest first (as extract_stars returns them).
  Solution lost_in_space(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap,
                         const ObserverGeometry* geo = nullptr) const;
  // focal_px: with scale_tolerance, the focal length the prior solution fitted (0: the camera's); the focal
  // length is fitted again with the attitude.
  Solution track(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap, const Quat& q_i_s_prior,
                 double sigma_prior_rad, const ObserverGeometry* geo = nullptr, double focal_px = 0.0) const;
  const IdentifyOptions& options() const { return o_; }
  // The faintest catalogue stars verification predicts, per frame (a sensor that knows no photometry sets it from
  // each image's detections). Companions are flagged down to the catalogue's depth, so any value is valid.
  void set_verify_mag_max(double vmag) { o_.verify_mag_max = vmag; }

 private:
  struct Verified {
    int matched = 0;
    double false_probability = 1.0;
    std::vector<StarMatch> matches;
    std::vector<int> detection_index;
  };
  // Matches detections to the catalogue stars predicted for C_s_i within radius_px (or the per-star gate).
  Verified verify(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap, const Mat3& C_s_i,
                  double radius_px, bool sigma_gate, int n_prior, const ObserverGeometry* geo,
                  const CameraModel& cam) const;
  // Refine, re-match with the tight gate, refine again; fit_scale: the focal length is fitted in each refinement.
  Solution finish(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap, Verified v,
                  const std::string& mode, int tried, const ObserverGeometry* geo, const CameraModel& cam,
                  bool fit_scale = false) const;
  Solution lost_in_space_unknown_scale(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap,
                                       const ObserverGeometry* geo) const;
  // The attitude and focal length fitted jointly to a solution's matches (cam: the camera it was found with).
  void fit_focal(Solution& s, const CameraModel& cam) const;
  // scale_covariance_by_fit: P (and the focal sigma) times max(1, chi^2 / dof) of the residuals.
  void scale_by_fit(Solution& s, int parameters) const;

  bool grazes(const ObserverGeometry& geo, const Vec3& u_i) const;

  const catalog::SkyIndex& index_;
  const PatternDatabase& db_;
  CameraModel camera_;
  IdentifyOptions o_;
  std::vector<std::uint8_t> has_companion_;  // by catalogue row
};

}  // namespace starfix::starid
