#include "starfix/catalog/sky_index.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "starfix/core/sky_direction.hpp"

namespace starfix::catalog {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

double ra_of(const Vec3& u) {
  return ra_rad_of(u);
}
double dec_of(const Vec3& u) {
  return dec_rad_of(u);
}
}  // namespace

SkyIndex::SkyIndex(const Catalog& catalog, double band_deg) {
  if (!(band_deg > 0.1 && band_deg <= 30.0)) throw std::invalid_argument("SkyIndex: band_deg must be in (0.1, 30]");
  band_rad_ = band_deg * kPi / 180.0;
  const int n_bands = static_cast<int>(std::ceil(kPi / band_rad_));
  std::int32_t n_cells_total = 0;
  for (int b = 0; b < n_bands; ++b) {
    Band band;
    band.dec_lo = -kPi / 2 + b * band_rad_;
    band.dec_hi = std::min(kPi / 2, band.dec_lo + band_rad_);
    // Cells of about band_rad_ in RA at the band's widest declination: near-equal areas.
    const double widest = std::min(std::abs(band.dec_lo), std::abs(band.dec_hi));
    const double min_abs = (band.dec_lo < 0.0 && band.dec_hi > 0.0) ? 0.0 : widest;
    band.n_cells = std::max(1, static_cast<int>(std::floor(kTwoPi * std::cos(min_abs) / band_rad_)));
    band.first_cell = n_cells_total;
    n_cells_total += band.n_cells;
    bands_.push_back(band);
  }

  const std::size_t n = catalog.stars.size();
  motions_.reserve(n);
  ids_.reserve(n);
  std::vector<std::int32_t> cell_of(n);
  std::vector<std::int32_t> count(n_cells_total + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const CatalogStar& s = catalog.stars[k];
    motions_.push_back(star_motion(s));
    ids_.push_back(s.id);
    vmags_.push_back(static_cast<float>(s.vmag));
    max_pm_rad_yr_ = std::max(max_pm_rad_yr_, motions_.back().pm_rad_yr.norm());
    max_parallax_rad_ = std::max(max_parallax_rad_, std::abs(motions_.back().parallax_rad));
    min_epoch_ = k == 0 ? s.epoch_jyear : std::min(min_epoch_, s.epoch_jyear);
    max_epoch_ = k == 0 ? s.epoch_jyear : std::max(max_epoch_, s.epoch_jyear);
    const Vec3& p = motions_.back().p0;
    const int b = std::clamp(static_cast<int>((dec_of(p) + kPi / 2) / band_rad_), 0, n_bands - 1);
    const int c = std::clamp(static_cast<int>(ra_of(p) / kTwoPi * bands_[b].n_cells), 0, bands_[b].n_cells - 1);
    cell_of[k] = bands_[b].first_cell + c;
    ++count[cell_of[k] + 1];
  }
  // Counting sort into cells, then each cell by magnitude.
  cell_start_.assign(n_cells_total + 1, 0);
  for (std::int32_t c = 0; c < n_cells_total; ++c) cell_start_[c + 1] = cell_start_[c] + count[c + 1];
  entries_.resize(n);
  std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) {
    entries_[fill[cell_of[k]]++] = {motions_[k].p0, static_cast<float>(catalog.stars[k].vmag),
                                    static_cast<std::int32_t>(k)};
  }
  for (std::int32_t c = 0; c < n_cells_total; ++c) {
    std::sort(
        entries_.begin() + cell_start_[c], entries_.begin() + cell_start_[c + 1],
        [](const Entry& a, const Entry& b) { return a.vmag < b.vmag || (a.vmag == b.vmag && a.index < b.index); });
  }
}

template <class Visit>
void SkyIndex::for_each_candidate(const Vec3& centre_in, double radius_rad, double mag_max, Visit&& visit) const {
  const Vec3 centre = centre_in.normalized();
  const double dec_c = dec_of(centre);
  const double ra_c = ra_of(centre);
  const double r = std::min(radius_rad, kPi);
  const bool covers_pole = std::abs(dec_c) + r >= kPi / 2;
  // Largest RA half-width of a spherical cap not covering a pole.
  const double half_ra = covers_pole ? kPi : std::asin(std::min(1.0, std::sin(r) / std::cos(dec_c)));
  const double dec_lo = dec_c - r, dec_hi = dec_c + r;
  for (const Band& band : bands_) {
    if (band.dec_hi < dec_lo || band.dec_lo > dec_hi) continue;
    const double cell_w = kTwoPi / band.n_cells;
    int c0 = 0, c1 = band.n_cells - 1;
    if (half_ra < kPi && 2.0 * half_ra + 2.0 * cell_w < kTwoPi) {
      c0 = static_cast<int>(std::floor((ra_c - half_ra) / cell_w));
      c1 = static_cast<int>(std::floor((ra_c + half_ra) / cell_w));
    }
    for (int cc = c0; cc <= c1; ++cc) {
      const int cell = band.first_cell + ((cc % band.n_cells) + band.n_cells) % band.n_cells;
      for (std::int32_t e = cell_start_[cell]; e < cell_start_[cell + 1]; ++e) {
        if (entries_[e].vmag > mag_max) break;  // cells are sorted by magnitude
        visit(entries_[e]);
      }
    }
  }
}

void SkyIndex::sort_brightest_first(std::vector<FoundStar>& found) const {
  std::sort(found.begin(), found.end(), [](const FoundStar& a, const FoundStar& b) {
    return a.vmag < b.vmag || (a.vmag == b.vmag && a.index < b.index);
  });
}

std::vector<FoundStar> SkyIndex::cone(const Vec3& centre_i, double radius_rad, double mag_max) const {
  const Vec3 c = centre_i.normalized();
  const double cos_r = std::cos(radius_rad);
  std::vector<FoundStar> found;
  for_each_candidate(c, radius_rad, mag_max, [&](const Entry& e) {
    if (e.p0.dot(c) >= cos_r) found.push_back({e.index, ids_[e.index], e.vmag, e.p0});
  });
  sort_brightest_first(found);
  return found;
}

std::vector<FoundStar> SkyIndex::cone(const Vec3& centre_i, double radius_rad, double mag_max,
                                      const ApparentPlace& ap) const {
  const Vec3 c = centre_i.normalized();
  const double cos_r = std::cos(radius_rad);
  const double dt = std::max(std::abs(ap.julian_year() - min_epoch_), std::abs(ap.julian_year() - max_epoch_));
  const double pad = ap.max_shift_rad(max_pm_rad_yr_, dt, max_parallax_rad_);
  std::vector<FoundStar> found;
  for_each_candidate(c, radius_rad + pad, mag_max, [&](const Entry& e) {
    const Vec3 u = ap.apparent(motions_[e.index]);
    if (u.dot(c) >= cos_r) found.push_back({e.index, ids_[e.index], e.vmag, u});
  });
  sort_brightest_first(found);
  return found;
}

std::vector<FoundStar> SkyIndex::field(const FieldOfView& fov, double mag_max, const ApparentPlace& ap) const {
  const Mat3 C_s_i = fov.q_i_s.normalized().toRotationMatrix().transpose();
  const Vec3 boresight_i = C_s_i.row(2).transpose();
  const double tx = std::tan(0.5 * fov.fov_x_rad + fov.margin_rad);
  const double ty = std::tan(0.5 * fov.fov_y_rad + fov.margin_rad);
  const double radius = std::atan(std::sqrt(tx * tx + ty * ty));
  const double dt = std::max(std::abs(ap.julian_year() - min_epoch_), std::abs(ap.julian_year() - max_epoch_));
  const double pad = ap.max_shift_rad(max_pm_rad_yr_, dt, max_parallax_rad_);
  std::vector<FoundStar> found;
  for_each_candidate(boresight_i, radius + pad, mag_max, [&](const Entry& e) {
    const Vec3 u_i = ap.apparent(motions_[e.index]);
    const Vec3 u_s = C_s_i * u_i;
    if (u_s.z() > 0.0 && std::abs(u_s.x()) <= tx * u_s.z() && std::abs(u_s.y()) <= ty * u_s.z()) {
      found.push_back({e.index, ids_[e.index], e.vmag, u_i});
    }
  });
  sort_brightest_first(found);
  return found;
}

}  // namespace starfix::catalog
