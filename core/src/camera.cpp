#include "starfix/core/camera.hpp"

#include <Eigen/LU>
#include <cmath>
#include <numbers>

namespace starfix {

CameraModel::CameraModel(const CameraConfig& c)
    : width_(c.width_px), height_(c.height_px), k1_(c.k1), k2_(c.k2), p1_(c.p1), p2_(c.p2) {
  // The FOV spans the full width, edge to edge: f = (W/2) / tan(fov/2).
  f_px_ = 0.5 * width_ / std::tan(0.5 * c.fov_x_deg * std::numbers::pi / 180.0);
  cx_ = c.cx_px < 0.0 ? 0.5 * (width_ - 1) : c.cx_px;
  cy_ = c.cy_px < 0.0 ? 0.5 * (height_ - 1) : c.cy_px;
}

double CameraModel::fov_x_rad() const {
  return 2.0 * std::atan(0.5 * width_ / f_px_);
}
double CameraModel::fov_y_rad() const {
  return 2.0 * std::atan(0.5 * height_ / f_px_);
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& m) const {
  const double x = m.x(), y = m.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k1_ * r2 + k2_ * r2 * r2;
  return {x * radial + 2.0 * p1_ * x * y + p2_ * (r2 + 2.0 * x * x),
          y * radial + p1_ * (r2 + 2.0 * y * y) + 2.0 * p2_ * x * y};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& md) const {
  if (!has_distortion()) return md;
  Eigen::Vector2d m = md;
  // Newton on distort(m) = md with a numerical Jacobian; converges in a few steps for realistic lenses.
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d r = distort(m) - md;
    if (r.norm() < 1e-16) break;
    constexpr double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(m + Eigen::Vector2d(h, 0)) - distort(m - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(m + Eigen::Vector2d(0, h)) - distort(m - Eigen::Vector2d(0, h))) / (2 * h);
    m -= J.inverse() * r;
  }
  return m;
}

std::optional<Pixel> CameraModel::project(const Vec3& u_s) const {
  if (u_s.z() <= 0.0) return std::nullopt;
  const Eigen::Vector2d md = distort(Eigen::Vector2d(u_s.x() / u_s.z(), u_s.y() / u_s.z()));
  return Pixel{f_px_ * md.x() + cx_, f_px_ * md.y() + cy_};
}

Vec3 CameraModel::unproject(const Pixel& p) const {
  const Eigen::Vector2d m = undistort(Eigen::Vector2d((p.x - cx_) / f_px_, (p.y - cy_) / f_px_));
  return Vec3(m.x(), m.y(), 1.0).normalized();
}

Eigen::Matrix<double, 2, 3> CameraModel::projection_jacobian(const Vec3& u_s) const {
  Eigen::Matrix<double, 2, 3> J;
  constexpr double h = 1e-7;
  for (int k = 0; k < 3; ++k) {
    Vec3 du = Vec3::Zero();
    du(k) = h;
    const auto pp = project(u_s + du), pm = project(u_s - du);
    J(0, k) = (pp->x - pm->x) / (2 * h);
    J(1, k) = (pp->y - pm->y) / (2 * h);
  }
  return J;
}

bool CameraModel::inside(const Pixel& p, double margin_px) const {
  return p.x >= -0.5 - margin_px && p.x <= width_ - 0.5 + margin_px && p.y >= -0.5 - margin_px &&
         p.y <= height_ - 0.5 + margin_px;
}

}  // namespace starfix
