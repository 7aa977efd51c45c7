#include "starfix/pipeline/camera_fit.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "starfix/core/linalg.hpp"
#include "starfix/core/rotation.hpp"
#include "starfix/core/units.hpp"

namespace starfix::pipeline {
namespace {

// The numeric-derivative step of each camera parameter (focal relative, the others absolute).
constexpr double kStep[kCameraParameters] = {1e-6, 1e-3, 1e-3, 1e-6, 1e-6, 1e-7, 1e-7};
constexpr double kAttitudeStep = 1e-8;

CameraConfig config_of(const CameraConfig& base, const double* v) {
  CameraConfig c = base;
  c.fov_x_deg = 2.0 * std::atan(0.5 * base.width_px / v[kFocal]) / kDeg;
  c.cx_px = v[kCx];
  c.cy_px = v[kCy];
  c.k1 = v[kK1];
  c.k2 = v[kK2];
  c.p1 = v[kP1];
  c.p2 = v[kP2];
  return c;
}

struct Problem {
  const CameraConfig& base;
  const std::vector<CalibrationImage>& images;
  std::vector<int> free;                // the camera parameters being fitted
  std::vector<Eigen::Matrix2d> whiten;  // per star: L^-1 with cov = L L^T
  int residuals = 0;

  int size() const { return static_cast<int>(free.size()) + 3 * static_cast<int>(images.size()); }

  // Whitened residuals (measured minus projected) at camera values v and attitude corrections phi (3 per image:
  // C_s_i = exp(-[phi x]) C_s_i,0).
  Eigen::VectorXd evaluate(const double* v, const Eigen::VectorXd& phi) const {
    const CameraModel cam(config_of(base, v));
    Eigen::VectorXd r(residuals);
    int k = 0, s = 0;
    for (std::size_t j = 0; j < images.size(); ++j) {
      const Mat3 C = dcm_from_rotvec(-phi.segment<3>(3 * static_cast<int>(j))) * images[j].C_s_i;
      for (const auto& m : images[j].matches) {
        const auto p = cam.project(C * m.r_i);
        // A star projected behind the camera cannot happen near the solution; a large residual keeps it out.
        const Eigen::Vector2d e = p ? Eigen::Vector2d(m.p.x - p->x, m.p.y - p->y) : Eigen::Vector2d(1e3, 1e3);
        r.segment<2>(k) = whiten[static_cast<std::size_t>(s++)] * e;
        k += 2;
      }
    }
    return r;
  }
};

struct Solved {
  double v[kCameraParameters];
  Eigen::VectorXd phi;
  Eigen::MatrixXd covariance;  // of the free parameters then the attitudes, scaled by chi2 / dof
  double chi2 = 0.0;
};

Solved solve(const Problem& pb, const double* v0, const Eigen::VectorXd& phi0, int iterations) {
  Solved s;
  std::copy(v0, v0 + kCameraParameters, s.v);
  s.phi = phi0;
  const int n = pb.size(), nf = static_cast<int>(pb.free.size());
  Eigen::VectorXd r = pb.evaluate(s.v, s.phi);
  double chi2 = r.squaredNorm(), lambda = 1e-3;
  Eigen::MatrixXd J(pb.residuals, n);
  auto jacobian = [&] {
    for (int c = 0; c < n; ++c) {
      double vp[kCameraParameters], vm[kCameraParameters];
      std::copy(s.v, s.v + kCameraParameters, vp);
      std::copy(s.v, s.v + kCameraParameters, vm);
      Eigen::VectorXd pp = s.phi, pm = s.phi;
      double h;
      if (c < nf) {
        const int p = pb.free[static_cast<std::size_t>(c)];
        h = p == kFocal ? kStep[p] * s.v[p] : kStep[p];
        vp[p] += h;
        vm[p] -= h;
      } else {
        h = kAttitudeStep;
        pp(c - nf) += h;
        pm(c - nf) -= h;
      }
      J.col(c) = (pb.evaluate(vp, pp) - pb.evaluate(vm, pm)) / (2.0 * h);
    }
  };
  jacobian();
  for (int it = 0; it < iterations; ++it) {
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd Ad = A;
      Ad.diagonal() *= 1.0 + lambda;
      // r = measured - projected, J = d r / d x: the Gauss-Newton step solves (J^T J) dx = -J^T r.
      const Eigen::VectorXd dx = solve_symmetric(Ad, -g);
      double v[kCameraParameters];
      std::copy(s.v, s.v + kCameraParameters, v);
      for (int c = 0; c < nf; ++c) v[pb.free[static_cast<std::size_t>(c)]] += dx(c);
      const Eigen::VectorXd phi = s.phi + dx.tail(n - nf);
      const Eigen::VectorXd rn = pb.evaluate(v, phi);
      if (rn.squaredNorm() < chi2) {
        const double gain = chi2 - rn.squaredNorm();
        std::copy(v, v + kCameraParameters, s.v);
        s.phi = phi;
        r = rn;
        chi2 = rn.squaredNorm();
        lambda = std::max(1e-9, lambda / 10.0);
        improved = true;
        if (gain < 1e-10 * chi2) it = iterations;  // converged
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
    jacobian();
  }
  s.chi2 = chi2;
  const int dof = std::max(1, pb.residuals - n);
  s.covariance = inverse_symmetric(J.transpose() * J) * (chi2 / dof);
  return s;
}

CameraFit fit_camera_once(const CameraConfig& initial, const std::vector<CalibrationImage>& images,
                          const CameraFitOptions& o);

}  // namespace

const char* camera_parameter_name(int p) {
  static const char* names[kCameraParameters] = {"focal_px", "cx_px", "cy_px", "k1", "k2", "p1", "p2"};
  return p >= 0 && p < kCameraParameters ? names[p] : "?";
}

CameraFit fit_camera(const CameraConfig& initial, const std::vector<CalibrationImage>& images_in,
                     const CameraFitOptions& o) {
  // Outliers out: fit, drop the stars beyond the chi-square gate under the fitted camera, fit again.
  std::vector<CalibrationImage> images = images_in;
  int outliers = 0;
  for (int round = 0; round < 5; ++round) {
    const CameraFit fit = fit_camera_once(initial, images, o);
    const CameraModel cam(fit.camera);
    int dropped = 0;
    for (std::size_t j = 0; j < images.size(); ++j) {
      auto& ms = images[j].matches;
      const auto end = std::remove_if(ms.begin(), ms.end(), [&](const starid::StarMatch& m) {
        const auto p = cam.project(fit.C_s_i[j] * m.r_i);
        if (!p) return true;
        const Eigen::Vector2d e(m.p.x - p->x, m.p.y - p->y);
        return e.dot(m.cov_px.inverse() * e) > o.outlier_chi2;
      });
      dropped += static_cast<int>(ms.end() - end);
      ms.erase(end, ms.end());
    }
    if (dropped == 0 || round == 4) {
      CameraFit out = fit;
      out.outliers = outliers;
      return out;
    }
    outliers += dropped;
  }
  return {};
}

namespace {

// One least-squares fit with the fixing of undetermined and insignificant parameters.
CameraFit fit_camera_once(const CameraConfig& initial, const std::vector<CalibrationImage>& images,
                          const CameraFitOptions& o) {
  if (images.size() < 2) throw std::invalid_argument("camera fit: at least 2 solved images are needed");
  const CameraModel cam0(initial);
  double v0[kCameraParameters] = {cam0.focal_px(), cam0.cx(),  cam0.cy(), initial.k1,
                                  initial.k2,      initial.p1, initial.p2};
  Problem pb{initial, images, {}, {}, 0};
  for (const auto& im : images)
    for (const auto& m : im.matches) {
      const Eigen::Matrix2d L = cholesky_lower(m.cov_px);
      pb.whiten.push_back(L.inverse());
      pb.residuals += 2;
    }
  CameraFit out;
  for (int p = 0; p < kCameraParameters; ++p) {
    const bool tangential = p == kP1 || p == kP2;
    if (tangential && !o.tangential) {
      out.fixed[p] = true;
      out.why_fixed[p] = "not fitted";
    } else {
      pb.free.push_back(p);
    }
  }
  Solved s;
  for (int round = 0; round < 4; ++round) {
    if (pb.residuals <= pb.size())
      throw std::invalid_argument("camera fit: " + std::to_string(pb.residuals / 2) + " stars are too few for " +
                                  std::to_string(pb.size()) + " parameters");
    s = solve(pb, v0, Eigen::VectorXd::Zero(3 * static_cast<int>(images.size())), o.iterations);
    // Fix what the data do not determine (sigma above its limit) and tangential terms that are not significant.
    std::vector<int> keep;
    bool changed = false;
    for (std::size_t c = 0; c < pb.free.size(); ++c) {
      const int p = pb.free[c];
      const double sigma = std::sqrt(std::max(0.0, s.covariance(static_cast<int>(c), static_cast<int>(c))));
      std::ostringstream why;
      if (sigma > o.max_sigma[p]) {
        why << "not determined by the data (sigma " << sigma << " > " << o.max_sigma[p] << ")";
      } else if ((p == kP1 || p == kP2) && std::abs(s.v[p] - v0[p]) < 3.0 * sigma) {
        why << "not significant (|" << s.v[p] - v0[p] << "| < 3 sigma = " << 3.0 * sigma << ")";
      }
      if (why.str().empty()) {
        keep.push_back(p);
      } else {
        out.fixed[p] = true;
        out.why_fixed[p] = why.str();
        changed = true;
      }
    }
    if (!changed) break;
    pb.free = keep;
  }
  for (int p = 0; p < kCameraParameters; ++p) out.value[p] = out.fixed[p] ? v0[p] : s.v[p];
  for (std::size_t c = 0; c < pb.free.size(); ++c)
    out.sigma[pb.free[c]] = std::sqrt(std::max(0.0, s.covariance(static_cast<int>(c), static_cast<int>(c))));
  out.camera = config_of(initial, out.value);
  // fov = 2 atan(W / 2f): d fov / d f = -W / (f^2 + W^2 / 4).
  const double W = initial.width_px, f = out.value[kFocal];
  out.fov_x_sigma_deg = out.sigma[kFocal] * W / (f * f + 0.25 * W * W) / kDeg;
  out.images = static_cast<int>(images.size());
  out.stars = pb.residuals / 2;
  const int dof = std::max(1, pb.residuals - pb.size());
  out.chi2_per_dof = s.chi2 / dof;
  // RMS in pixels (unwhitened).
  const CameraModel cam(out.camera);
  double sum2 = 0.0;
  for (std::size_t j = 0; j < images.size(); ++j) {
    const Mat3 C = dcm_from_rotvec(-s.phi.segment<3>(3 * static_cast<int>(j))) * images[j].C_s_i;
    out.C_s_i.push_back(C);
    for (const auto& m : images[j].matches)
      if (const auto p = cam.project(C * m.r_i)) sum2 += std::pow(m.p.x - p->x, 2) + std::pow(m.p.y - p->y, 2);
  }
  out.rms_px = std::sqrt(sum2 / std::max(1, pb.residuals));
  return out;
}

}  // namespace

}  // namespace starfix::pipeline
