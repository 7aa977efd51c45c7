#include "starfix/starid/identify.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <optional>

#include "starfix/core/earth.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/linalg.hpp"

namespace starfix::starid {

namespace {

// log P(X >= k) for X ~ Binomial(n, p).
double log_binomial_tail(int n, int k, double p) {
  if (k <= 0) return 0.0;
  if (k > n || p <= 0.0) return -INFINITY;
  if (p >= 1.0) return 0.0;
  double log_sum = -INFINITY;
  for (int j = k; j <= n; ++j) {
    const double lt = std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) + j * std::log(p) +
                      (n - j) * std::log1p(-p);
    log_sum = std::max(log_sum, lt) + std::log1p(std::exp(-std::abs(log_sum - lt)));
  }
  return log_sum;
}

Vec3 direction_of(const CameraModel& cam, const MeasuredStar& s) {
  return cam.unproject({s.x, s.y});
}

// Every 4 of the directions u in order of their faintest member (the brightest stars are tried first) whose largest
// edge is at most max_edge; visit(det, shape) returns true to stop.
template <class Visit>
void for_each_quad(const std::vector<Vec3>& u, double max_edge, Visit&& visit) {
  const int n = static_cast<int>(u.size());
  for (int l = 3; l < n; ++l)
    for (int i = 0; i < l; ++i)
      for (int j = i + 1; j < l; ++j)
        for (int k = j + 1; k < l; ++k) {
          const std::array<int, 4> det{i, j, k, l};
          const PatternShape shape = pattern_shape({u[i], u[j], u[k], u[l]});
          if (shape.largest_rad > max_edge) continue;
          if (visit(det, shape)) return;
        }
}

}  // namespace

const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOk:
      return "ok";
    case SolveStatus::kTooFewStars:
      return "too_few_stars";
    case SolveStatus::kNoMatch:
      return "no_match";
  }
  return "unknown";
}

StarIdentifier::StarIdentifier(const catalog::SkyIndex& index, const PatternDatabase& db, const CameraModel& camera,
                               IdentifyOptions o)
    : index_(index), db_(db), camera_(camera), o_(o), has_companion_(index.size(), 0) {
  const double radius = o_.companion_radius_px / camera_.focal_px();
  for (std::size_t k = 0; k < index_.size(); ++k) {
    const auto row = static_cast<std::int32_t>(k);
    const double v = index_.vmag(row);
    for (const auto& f : index_.cone(index_.motion(row).p0, radius, v + o_.companion_delta_mag)) {
      if (f.index != row) {
        has_companion_[k] = 1;
        break;
      }
    }
  }
}

StarIdentifier::Verified StarIdentifier::verify(const std::vector<MeasuredStar>& stars,
                                                const catalog::ApparentPlace& ap, const Mat3& C_s_i, double radius_px,
                                                bool sigma_gate, int n_prior, const ObserverGeometry* geo,
                                                const CameraModel& cam) const {
  Verified v;
  catalog::FieldOfView fov{quat_from_dcm(C_s_i.transpose()), cam.fov_x_rad(), cam.fov_y_rad(), 0.0};
  const auto predicted = index_.field(fov, o_.verify_mag_max, ap);
  struct Predicted {
    Pixel p;
    Vec3 r_i;
    std::int64_t id;
  };
  std::vector<Predicted> pred;
  pred.reserve(predicted.size());
  for (const auto& f : predicted) {
    if (has_companion_[static_cast<std::size_t>(f.index)]) continue;
    if (geo && grazes(*geo, f.u_i)) continue;
    const auto p = cam.project(C_s_i * f.u_i);
    if (p && cam.inside(*p)) pred.push_back({*p, f.u_i, f.id});
  }
  const int n_det = o_.verify_stars > 0 ? std::min<int>(static_cast<int>(stars.size()), o_.verify_stars)
                                        : static_cast<int>(stars.size());
  std::vector<int> taken(pred.size(), -1);
  std::vector<double> taken_d2(pred.size(), INFINITY);
  for (int d = 0; d < n_det; ++d) {
    const double gate =
        sigma_gate ? std::max(o_.min_gate_px, o_.final_gate_sigma * std::sqrt(stars[d].cov.trace())) : radius_px;
    int best = -1;
    double best_d2 = gate * gate;
    for (std::size_t k = 0; k < pred.size(); ++k) {
      const double dx = stars[d].x - pred[k].p.x, dy = stars[d].y - pred[k].p.y;
      const double d2 = dx * dx + dy * dy;
      if (d2 < best_d2) best_d2 = d2, best = static_cast<int>(k);
    }
    if (best < 0) continue;
    if (taken[best] >= 0 && taken_d2[best] <= best_d2) continue;  // a closer detection has it
    taken[best] = d;
    taken_d2[best] = best_d2;
  }
  for (std::size_t k = 0; k < pred.size(); ++k) {
    if (taken[k] < 0) continue;
    const MeasuredStar& s = stars[taken[k]];
    v.matches.push_back({{s.x, s.y}, s.cov, pred[k].r_i, pred[k].id});
    v.detection_index.push_back(taken[k]);
  }
  v.matched = static_cast<int>(v.matches.size());
  // Chance that a detection falls within the radius of some predicted star at random.
  const double p_single =
      std::min(1.0, static_cast<double>(pred.size()) * M_PI * radius_px * radius_px / (cam.width() * cam.height()));
  v.false_probability = std::exp(log_binomial_tail(n_det - n_prior, v.matched - n_prior, p_single));
  return v;
}

namespace {

// The attitude and focal length that fit the matches best, and their joint covariance: Gauss-Newton on the
// whitened pixel residuals p - project(exp(-[phi x]) C u; f) over (phi, f), central-difference Jacobian.
struct ScaledAttitude {
  Mat3 C_s_i;
  double focal_px = 0.0;
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();  // (phi_x, phi_y, phi_z [rad], f [px])
};
ScaledAttitude fit_attitude_and_focal(const std::vector<StarMatch>& m, const CameraModel& cam, const Mat3& C0,
                                      double f0) {
  std::vector<Eigen::Matrix2d> whiten;
  for (const auto& s : m) whiten.push_back(Eigen::Matrix2d(cholesky_lower(s.cov_px)).inverse());
  const int rows = 2 * static_cast<int>(m.size());
  auto residuals = [&](const Eigen::Vector4d& x) {
    const Mat3 C = dcm_from_rotvec(-x.head<3>()) * C0;
    const CameraModel c = cam.with_focal(x(3));
    Eigen::VectorXd r(rows);
    for (std::size_t k = 0; k < m.size(); ++k) {
      const auto p = c.project(C * m[k].r_i);
      const Eigen::Vector2d e = p ? Eigen::Vector2d(m[k].p.x - p->x, m[k].p.y - p->y) : Eigen::Vector2d(1e3, 1e3);
      r.segment<2>(2 * static_cast<int>(k)) = whiten[k] * e;
    }
    return r;
  };
  Eigen::Vector4d x(0.0, 0.0, 0.0, f0);
  Eigen::MatrixXd J(rows, 4);
  const double h[4] = {1e-8, 1e-8, 1e-8, 1e-4};
  for (int it = 0; it < 6; ++it) {
    const Eigen::VectorXd r = residuals(x);
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector4d xp = x, xm = x;
      xp(c) += h[c];
      xm(c) -= h[c];
      J.col(c) = (residuals(xp) - residuals(xm)) / (2.0 * h[c]);
    }
    const Eigen::Vector4d dx = solve_symmetric(J.transpose() * J, -J.transpose() * r);
    x += dx;
    if (std::abs(dx(3)) < 1e-6 * x(3) && dx.head<3>().norm() < 1e-10) break;
  }
  ScaledAttitude out;
  out.C_s_i = dcm_from_rotvec(-x.head<3>()) * C0;
  out.focal_px = x(3);
  out.covariance = inverse_symmetric(J.transpose() * J);
  return out;
}

}  // namespace

Solution StarIdentifier::finish(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap, Verified v,
                                const std::string& mode, int tried, const ObserverGeometry* geo, const CameraModel& cam,
                                bool fit_scale) const {
  Solution sol;
  sol.mode = mode;
  sol.candidates_tried = tried;
  sol.false_probability = v.false_probability;
  CameraModel cur = cam;
  // With the scale free, each refinement fits the focal length with the attitude first: the edge stars that a
  // scale error pushes out of the gate come back as it converges.
  auto refit = [&](const std::vector<StarMatch>& m, const Mat3& C0) {
    Mat3 C = C0;
    if (fit_scale && static_cast<int>(m.size()) >= o_.min_matches) {
      const ScaledAttitude sa = fit_attitude_and_focal(m, cur, C0, cur.focal_px());
      cur = camera_.with_focal(sa.focal_px);
      C = sa.C_s_i;
    }
    return refine_attitude(m, cur, C);
  };
  auto quest_of = [&](const std::vector<StarMatch>& m) {
    std::vector<VectorPair> pairs;
    for (const auto& s : m) {
      const double var = 0.5 * s.cov_px.trace() / (cam.focal_px() * cam.focal_px());
      pairs.push_back({cam.unproject(s.p), s.r_i, 1.0 / var});
    }
    return quest(pairs);
  };
  // Robust refinement: drop the single worst star while any normalised residual exceeds chi^2(2 dof) at 1e-4,
  // one at a time (one bright outlier, e.g. a false star on a real one, drags the whole fit and makes every
  // star look bad at once).
  constexpr double kGate = 18.42;
  auto prune = [&](std::vector<StarMatch>& m, std::vector<int>& idx, AttitudeEstimate& e) {
    for (;;) {
      std::size_t worst = 0;
      double worst_z2 = -1.0;
      for (std::size_t k = 0; k < m.size(); ++k) {
        const Eigen::Vector2d& r = e.residuals_px[k];
        const double z2 = r.dot(m[k].cov_px.inverse() * r);
        if (z2 > worst_z2) worst_z2 = z2, worst = k;
      }
      if (worst_z2 <= kGate || static_cast<int>(m.size()) <= o_.min_matches) return worst_z2 <= kGate;
      m.erase(m.begin() + static_cast<std::ptrdiff_t>(worst));
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(worst));
      e = refit(m, e.C_s_i);
    }
  };
  AttitudeEstimate est = refit(v.matches, quest_of(v.matches));
  prune(v.matches, v.detection_index, est);
  bool clean = false;
  for (int pass = 0; pass < 2; ++pass) {
    // Re-match every detection with the tight gate around the refined prediction.
    Verified tight = verify(stars, ap, est.C_s_i, 0.0, true, 0, geo, cur);
    if (tight.matched < o_.min_matches) break;
    est = refit(tight.matches, est.C_s_i);
    clean = prune(tight.matches, tight.detection_index, est);
    v.matches = std::move(tight.matches);
    v.detection_index = std::move(tight.detection_index);
  }
  // The refined attitude must hold up under the tight gate with every residual inside it; a loose-gate match
  // alone is never returned.
  if (!clean || static_cast<int>(v.matches.size()) < o_.min_matches) {
    sol.status = SolveStatus::kNoMatch;
    return sol;
  }
  sol.status = static_cast<int>(v.matches.size()) >= 4 ? SolveStatus::kOk : SolveStatus::kNoMatch;
  sol.C_s_i = est.C_s_i;
  sol.q_i_s = quat_from_dcm(est.C_s_i.transpose());
  sol.P = est.P;
  sol.matches = v.matches;
  sol.detection_index = v.detection_index;
  sol.residuals_px = est.residuals_px;
  sol.focal_px = cur.focal_px();
  scale_by_fit(sol, 3);
  return sol;
}

void StarIdentifier::scale_by_fit(Solution& s, int parameters) const {
  if (!o_.scale_covariance_by_fit) return;
  double chi2 = 0.0;
  for (std::size_t k = 0; k < s.matches.size(); ++k)
    chi2 += s.residuals_px[k].dot(s.matches[k].cov_px.inverse() * s.residuals_px[k]);
  const int dof = 2 * static_cast<int>(s.matches.size()) - parameters;
  if (dof <= 0) return;
  const double factor = std::max(1.0, chi2 / dof);
  s.P *= factor;
  s.focal_sigma_px *= std::sqrt(factor);
}

Solution StarIdentifier::lost_in_space(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap,
                                       const ObserverGeometry* geo) const {
  if (o_.scale_tolerance > 0.0) return lost_in_space_unknown_scale(stars, ap, geo);
  Solution fail;
  fail.mode = "lis";
  const int n = std::min<int>(static_cast<int>(stars.size()), o_.pattern_stars);
  if (n < 4) {
    fail.status = SolveStatus::kTooFewStars;
    return fail;
  }
  std::vector<Vec3> u(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) u[k] = direction_of(camera_, stars[k]);
  const double edge_tol = o_.edge_tolerance_px / camera_.focal_px();
  const double max_edge = db_.options().max_edge_deg * M_PI / 180.0 + edge_tol;
  int tried = 0;
  // Combinations in order of their faintest member, so the brightest stars are tried first.
  std::optional<Solution> found;
  for_each_quad(u, max_edge, [&](const std::array<int, 4>& det, const PatternShape& shape) {
    for (const std::int32_t pk : db_.lookup(shape, o_.ratio_tolerance, edge_tol)) {
      if (++tried > o_.max_candidates) {
        fail.candidates_tried = tried - 1;
        found = fail;
        return true;
      }
      const auto& pat = db_.pattern(pk);
      std::vector<VectorPair> pairs;
      for (int m = 0; m < 4; ++m) {
        pairs.push_back({u[det[shape.order[m]]], ap.apparent(index_.motion(pat.star[m])), 1.0});
      }
      const Mat3 C = svd_attitude(pairs);
      // The 4 pattern stars must agree with this attitude before anything else is checked.
      bool consistent = true;
      for (const auto& pr : pairs) consistent = consistent && (C * pr.r_i - pr.b_s).norm() < 3.0 * edge_tol;
      if (!consistent) continue;
      Verified v = verify(stars, ap, C, o_.match_radius_px, false, 4, geo, camera_);
      if (v.matched >= o_.min_matches && v.false_probability < o_.false_probability) {
        Solution s = finish(stars, ap, std::move(v), "lis", tried, geo, camera_);
        if (s.status == SolveStatus::kOk) {
          found = std::move(s);
          return true;
        }
      }
    }
    return false;
  });
  if (found) return *found;
  fail.candidates_tried = tried;
  return fail;
}

namespace {
// Brightest detections whose matches give the first focal length (unknown scale).
constexpr int kScaleFitStars = 40;
}  // namespace

void StarIdentifier::fit_focal(Solution& s, const CameraModel& cam) const {
  // The final joint fit: the attitude covariance holds the focal length's uncertainty.
  const ScaledAttitude last = fit_attitude_and_focal(s.matches, cam, s.C_s_i, cam.focal_px());
  const CameraModel final_cam = camera_.with_focal(last.focal_px);
  s.C_s_i = last.C_s_i;
  s.q_i_s = quat_from_dcm(last.C_s_i.transpose());
  s.P = last.covariance.topLeftCorner<3, 3>();
  s.focal_px = last.focal_px;
  s.focal_sigma_px = std::sqrt(last.covariance(3, 3));
  for (std::size_t q = 0; q < s.matches.size(); ++q)
    if (const auto p = final_cam.project(last.C_s_i * s.matches[q].r_i))
      s.residuals_px[q] = Eigen::Vector2d(s.matches[q].p.x - p->x, s.matches[q].p.y - p->y);
  scale_by_fit(s, 4);
}

Solution StarIdentifier::lost_in_space_unknown_scale(const std::vector<MeasuredStar>& stars,
                                                     const catalog::ApparentPlace& ap,
                                                     const ObserverGeometry* geo) const {
  Solution fail;
  fail.mode = "lis";
  const int n = std::min<int>(static_cast<int>(stars.size()), o_.pattern_stars);
  if (n < 4) {
    fail.status = SolveStatus::kTooFewStars;
    return fail;
  }
  const double F = o_.scale_tolerance, f0 = camera_.focal_px();
  std::vector<Vec3> u(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) u[k] = direction_of(camera_, stars[k]);
  const double edge_tol = o_.edge_tolerance_px / f0;
  const double max_edge = db_.options().max_edge_deg * M_PI / 180.0 * (1.0 + F) + edge_tol;
  int tried = 0;
  std::optional<Solution> found;
  for_each_quad(u, max_edge, [&](const std::array<int, 4>& det, const PatternShape& shape) {
    // The edge ratios do not depend on the scale; the largest edge does, within +- F.
    for (const std::int32_t pk : db_.lookup(shape, o_.ratio_tolerance, edge_tol + F * shape.largest_rad)) {
      if (++tried > o_.max_candidates) {
        fail.candidates_tried = tried - 1;
        found = fail;
        return true;
      }
      const auto& pat = db_.pattern(pk);
      // The pattern's scale: the catalogue's largest edge over the measured one (small-angle; refined below).
      const CameraModel cam = camera_.with_focal(f0 * shape.largest_rad / pat.largest_rad);
      std::vector<VectorPair> pairs;
      for (int m = 0; m < 4; ++m)
        pairs.push_back({direction_of(cam, stars[det[shape.order[m]]]), ap.apparent(index_.motion(pat.star[m])), 1.0});
      const Mat3 C = svd_attitude(pairs);
      const double tol = o_.edge_tolerance_px / cam.focal_px();
      bool consistent = true;
      for (const auto& pr : pairs) consistent = consistent && (C * pr.r_i - pr.b_s).norm() < 3.0 * tol;
      if (!consistent) continue;
      Verified v = verify(stars, ap, C, o_.match_radius_px, false, 4, geo, cam);
      if (v.matched < o_.min_matches || v.false_probability >= o_.false_probability) continue;
      // Focal length and attitude from the verified stars among the brightest detections, then the usual
      // refinement with that camera. The loose gate over every faint detection also takes chance neighbours, and
      // one at the edge pulls the focal length off by more than the gate (then only central stars survive).
      std::vector<StarMatch> bright;
      for (std::size_t k = 0; k < v.matches.size(); ++k)
        if (v.detection_index[k] < kScaleFitStars) bright.push_back(v.matches[k]);
      const ScaledAttitude first = fit_attitude_and_focal(
          static_cast<int>(bright.size()) >= o_.min_matches ? bright : v.matches, cam, C, cam.focal_px());
      const CameraModel fitted = camera_.with_focal(first.focal_px);
      Verified v2 = verify(stars, ap, first.C_s_i, o_.match_radius_px, false, 4, geo, fitted);
      if (v2.matched < o_.min_matches) continue;
      Solution s = finish(stars, ap, std::move(v2), "lis", tried, geo, fitted, /*fit_scale=*/true);
      if (s.status != SolveStatus::kOk) continue;
      fit_focal(s, camera_.with_focal(s.focal_px));
      found = std::move(s);
      return true;
    }
    return false;
  });
  if (found) return *found;
  fail.candidates_tried = tried;
  return fail;
}

Solution StarIdentifier::track(const std::vector<MeasuredStar>& stars, const catalog::ApparentPlace& ap,
                               const Quat& q_i_s_prior, double sigma_prior_rad, const ObserverGeometry* geo,
                               double focal_px) const {
  Solution fail;
  fail.mode = "track";
  const bool scaled = o_.scale_tolerance > 0.0;
  const CameraModel cam = scaled && focal_px > 0.0 ? camera_.with_focal(focal_px) : camera_;
  if (stars.size() < 4) {
    fail.status = SolveStatus::kTooFewStars;
    return fail;
  }
  Mat3 C = q_i_s_prior.normalized().toRotationMatrix().transpose();
  // Shrinking gates: match each detection to its nearest prediction within the prior's 3-sigma radius, solve,
  // and repeat with a quarter of the radius until the verification radius is reached (the nearest neighbours are
  // mostly right as long as the prior error is small against the spacing of the stars).
  double radius = o_.match_radius_px + 3.0 * std::max(sigma_prior_rad, o_.track_sigma_floor_rad) * cam.focal_px();
  int stages = 0;
  while (radius > o_.match_radius_px * 1.01 && stages++ < 6) {
    const Verified coarse = verify(stars, ap, C, radius, false, 0, geo, cam);
    if (coarse.matched < 4) return fail;
    std::vector<VectorPair> pairs;
    for (const auto& m : coarse.matches) pairs.push_back({cam.unproject(m.p), m.r_i, 1.0});
    C = quest(pairs);
    radius = std::max(o_.match_radius_px, radius / 4.0);
  }
  Verified v = verify(stars, ap, C, o_.match_radius_px, false, 0, geo, cam);
  if (v.matched < o_.min_matches || v.false_probability >= o_.false_probability) return fail;
  Solution s = finish(stars, ap, std::move(v), "track", 1, geo, cam, scaled);
  if (scaled && s.status == SolveStatus::kOk) fit_focal(s, camera_.with_focal(s.focal_px));
  return s;
}

bool StarIdentifier::grazes(const ObserverGeometry& geo, const Vec3& u_i) const {
  // Quick sphere test first: most stars are nowhere near the Earth.
  const double s0 = -geo.r_i.dot(u_i);
  if (s0 <= 0.0 || (geo.r_i + s0 * u_i).norm() > wgs84::kA + o_.exclude_grazing_below_m + 30e3) return false;
  const TangentPoint tp = tangent_point(geo.r_i, u_i, geo.C_e_i);
  return tp.ahead && tp.height_m < o_.exclude_grazing_below_m;
}

}  // namespace starfix::starid
