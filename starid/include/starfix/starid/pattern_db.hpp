#pragma once
// The star-pattern database for lost-in-space identification (tetra3's idea): every set of 4 pattern stars that
// fits in the field is keyed by its shape, the 5 ratios of its smaller pairwise angles to the largest, quantised
// into a hash table. Pattern stars are the catalogue's brightest, thinned so that no field-sized circle holds more
// than a few of them (even sky coverage). Built once per catalogue and camera, saved to a file.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "starfix/catalog/catalog.hpp"
#include "starfix/core/rotation.hpp"

namespace starfix::starid {

struct PatternDbOptions {
  double max_edge_deg = 12.0;  // largest angle in a pattern (the field's width)
  double mag_max = 6.5;        // faintest pattern star
  int stars_per_circle = 8;    // thinning: at most this many pattern stars within max_edge/2 of each other
  double bin = 0.01;           // quantisation of the edge ratios
};

// Shape of 4 directions: the stars in canonical order (by angle from their mean direction), the largest pairwise
// angle (rad) and the 5 smaller pairwise angles divided by it, sorted.
struct PatternShape {
  std::array<int, 4> order{};  // indices into the 4 input directions, canonical order
  double largest_rad = 0.0;
  std::array<double, 5> ratios{};
};
PatternShape pattern_shape(const std::array<Vec3, 4>& u);

class PatternDatabase {
 public:
  struct Pattern {
    std::array<std::int32_t, 4> star;  // catalogue rows, canonical order
    float largest_rad;
    std::array<float, 5> ratios;
  };

  static PatternDatabase build(const catalog::Catalog& cat, const PatternDbOptions& o);
  // Binary file with a header describing the catalogue and options it was built from.
  void save(const std::string& path) const;  // atomic
  static PatternDatabase load(const std::string& path);
  // Whether path holds a pattern database of starfix's, of any format version (one that may be rebuilt over).
  static bool is_own_file(const std::string& path);
  // True when this database was built from this catalogue with these options.
  bool built_from(const catalog::Catalog& cat, const PatternDbOptions& o) const;

  // Patterns whose ratios are within ratio_tol of the given ones and whose largest angle is within edge_tol_rad.
  std::vector<std::int32_t> lookup(const PatternShape& shape, double ratio_tol, double edge_tol_rad) const;

  const Pattern& pattern(std::int32_t k) const { return patterns_[static_cast<std::size_t>(k)]; }
  std::size_t size() const { return patterns_.size(); }
  std::size_t pattern_star_count() const { return pattern_stars_.size(); }
  const PatternDbOptions& options() const { return options_; }

 private:
  static std::uint64_t catalogue_fingerprint(const catalog::Catalog& cat);
  std::uint64_t key_of(const std::array<int, 5>& q) const;
  void build_table();

  PatternDbOptions options_;
  std::uint64_t fingerprint_ = 0;
  std::size_t catalogue_size_ = 0;
  std::vector<std::int32_t> pattern_stars_;
  std::vector<Pattern> patterns_;
  std::vector<std::uint32_t> table_;  // pattern index + 1, 0 = empty; open addressing on the shape key
  std::vector<std::uint64_t> table_keys_;
};

}  // namespace starfix::starid
