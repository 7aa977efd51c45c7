#pragma once
// A dense, seeded, isotropic sky of unit directions (inertial frame): enough refraction stars in every window for
// statistics that the real catalogue's few would leave noisy.
#include <memory>
#include <random>
#include <vector>

#include "starfix/core/rotation.hpp"

namespace starfix::test_support {

inline std::shared_ptr<const std::vector<Vec3>> random_sky(int n, std::uint64_t seed = 5) {
  auto stars = std::make_shared<std::vector<Vec3>>();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  for (int i = 0; i < n; ++i) stars->push_back(Vec3(normal(rng), normal(rng), normal(rng)).normalized());
  return stars;
}

}  // namespace starfix::test_support
