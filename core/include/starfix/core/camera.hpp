#pragma once
// The star sensor's camera: a pinhole with optional radial-tangential (Brown-Conrady) distortion, mapping
// directions in the sensor frame s (+z boresight, +x along columns, +y along rows) to pixels in the pixel
// convention of docs/conventions.md (origin at the centre of the top-left pixel).
#include <optional>

#include "starfix/core/rotation.hpp"
#include "starfix/core/sensor_config.hpp"

namespace starfix {

struct Pixel {
  double x = 0.0;  // column coordinate, px
  double y = 0.0;  // row coordinate, px
};

class CameraModel {
 public:
  explicit CameraModel(const CameraConfig& c);
  // The same camera with another focal length (principal point and distortion kept).
  CameraModel with_focal(double focal_px) const {
    CameraModel c = *this;
    c.f_px_ = focal_px;
    return c;
  }

  // Sensor-frame direction -> pixel; empty when the direction is behind the camera (z <= 0).
  std::optional<Pixel> project(const Vec3& u_s) const;
  // Pixel -> unit direction in the sensor frame (undistortion by Newton iteration).
  Vec3 unproject(const Pixel& p) const;
  // d pixel / d u_s at a sensor-frame direction (central differences: the projection is smooth).
  Eigen::Matrix<double, 2, 3> projection_jacobian(const Vec3& u_s) const;

  // Distortion on normalised coordinates (x/z, y/z) and its inverse.
  Eigen::Vector2d distort(const Eigen::Vector2d& m) const;
  Eigen::Vector2d undistort(const Eigen::Vector2d& md) const;

  bool inside(const Pixel& p, double margin_px = 0.0) const;
  double focal_px() const { return f_px_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool has_distortion() const { return k1_ != 0 || k2_ != 0 || p1_ != 0 || p2_ != 0; }
  double fov_x_rad() const;
  double fov_y_rad() const;

 private:
  int width_ = 0, height_ = 0;
  double f_px_ = 0.0, cx_ = 0.0, cy_ = 0.0;
  double k1_ = 0.0, k2_ = 0.0, p1_ = 0.0, p2_ = 0.0;
};

}  // namespace starfix
