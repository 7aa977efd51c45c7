#include "starfix/nav/imu.hpp"

#include <cmath>
#include <numbers>

#include "starfix/core/units.hpp"

namespace starfix::nav {
namespace {}

double ImuErrorModel::gyro_bias() const {
  return gyro_bias_deg_h * kDeg / 3600.0;
}
double ImuErrorModel::accel_bias() const {
  return accel_bias_ug * 1e-6 * kStandardGravity;
}
double ImuErrorModel::arw() const {
  return arw_deg_rt_h * kDeg / 60.0;
}
double ImuErrorModel::vrw() const {
  return vrw_ug_rt_hz * 1e-6 * kStandardGravity;
}

ImuSimulator::ImuSimulator(const ImuErrorModel& model, double dt, std::uint64_t seed)
    : model_(model), dt_(dt), rng_(seed) {
  auto draw = [&](double sigma) { return Vec3(sigma * normal_(rng_), sigma * normal_(rng_), sigma * normal_(rng_)); };
  errors_.b_g = draw(model.gyro_bias());
  errors_.b_a = draw(model.accel_bias());
  errors_.s_g = draw(model.gyro_scale_ppm * 1e-6);
  errors_.s_a = draw(model.accel_scale_ppm * 1e-6);
  sigma_dtheta_ = model.arw() * std::sqrt(dt);
  sigma_dv_ = model.vrw() * std::sqrt(dt);
}

ImuIncrement ImuSimulator::measure(const ImuIncrement& ideal) {
  ImuIncrement m = ideal;
  for (int i = 0; i < 3; ++i) {
    m.dtheta_b(i) = (1.0 + errors_.s_g(i)) * ideal.dtheta_b(i) + errors_.b_g(i) * dt_ + sigma_dtheta_ * normal_(rng_);
    m.dv_b(i) = (1.0 + errors_.s_a(i)) * ideal.dv_b(i) + errors_.b_a(i) * dt_ + sigma_dv_ * normal_(rng_);
  }
  return m;
}

}  // namespace starfix::nav
