#pragma once
// A spatial index over the celestial sphere for cone and field-of-view queries, built once per catalogue.
// Declination bands split into right-ascension cells of near-equal area; stars in each cell are sorted by
// magnitude so a magnitude-limited query stops early. Queries return stars brightest first.
#include <cstdint>
#include <vector>

#include "starfix/catalog/apparent.hpp"
#include "starfix/catalog/catalog.hpp"

namespace starfix::catalog {

struct FoundStar {
  std::int32_t index = 0;  // row in the catalogue the index was built from
  std::int64_t id = 0;     // the star's stable id
  double vmag = 0.0;
  Vec3 u_i = Vec3::UnitX();  // direction (catalogue place, or apparent place when asked)
};

// A rectangular field: the sensor frame s has +z along the boresight; a star is in the field when its
// gnomonic coordinates satisfy |x/z| <= tan(fov_x/2), |y/z| <= tan(fov_y/2).
struct FieldOfView {
  Quat q_i_s = Quat::Identity();
  double fov_x_rad = 0.0;
  double fov_y_rad = 0.0;
  double margin_rad = 0.0;  // widen the field by this angle (e.g. for stars partly inside the image)
};

class SkyIndex {
 public:
  explicit SkyIndex(const Catalog& catalog, double band_deg = 2.0);

  // Stars with catalogue place within radius of centre, vmag <= mag_max, brightest first.
  std::vector<FoundStar> cone(const Vec3& centre_i, double radius_rad, double mag_max) const;
  // Same, tested on apparent places (which are returned in u_i).
  std::vector<FoundStar> cone(const Vec3& centre_i, double radius_rad, double mag_max, const ApparentPlace& ap) const;
  // Stars whose apparent place falls in the field, brightest first.
  std::vector<FoundStar> field(const FieldOfView& fov, double mag_max, const ApparentPlace& ap) const;

  std::size_t size() const { return entries_.size(); }
  const StarMotion& motion(std::int32_t index) const { return motions_[index]; }
  double vmag(std::int32_t index) const { return vmags_[index]; }

 private:
  struct Entry {
    Vec3 p0;  // catalogue unit vector (at the reference epoch)
    float vmag;
    std::int32_t index;  // catalogue row
  };
  struct Band {
    double dec_lo = 0.0, dec_hi = 0.0;
    int n_cells = 1;
    std::int32_t first_cell = 0;
  };
  // Visits candidate entries of every cell that may hold stars within radius of centre.
  template <class Visit>
  void for_each_candidate(const Vec3& centre, double radius_rad, double mag_max, Visit&& visit) const;
  void sort_brightest_first(std::vector<FoundStar>& found) const;

  std::vector<Entry> entries_;            // grouped by cell, each cell sorted by magnitude
  std::vector<std::int32_t> cell_start_;  // entries_[cell_start_[c] .. cell_start_[c+1])
  std::vector<Band> bands_;
  std::vector<StarMotion> motions_;  // by catalogue row
  std::vector<std::int64_t> ids_;    // by catalogue row
  std::vector<float> vmags_;         // by catalogue row
  double band_rad_ = 0.0;
  double max_pm_rad_yr_ = 0.0;
  double max_parallax_rad_ = 0.0;
  double min_epoch_ = 2000.0, max_epoch_ = 2000.0;
};

}  // namespace starfix::catalog
