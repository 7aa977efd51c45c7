#include "starfix/starid/pattern_db.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "starfix/catalog/apparent.hpp"
#include "starfix/core/sky_direction.hpp"
#include "starfix/core/text_file.hpp"
#include "starfix/core/units.hpp"

namespace starfix::starid {

namespace {

constexpr char kMagic[8] = {'S', 'F', 'X', 'P', 'D', 'B', '0', '1'};
constexpr std::size_t kMagicFamily = 6;  // "SFXPDB": any version of the format is starfix's own

double angle(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  return h;
}

}  // namespace

PatternShape pattern_shape(const std::array<Vec3, 4>& u) {
  PatternShape s;
  const Vec3 mean = (u[0] + u[1] + u[2] + u[3]).normalized();
  std::array<double, 4> d{};
  for (int k = 0; k < 4; ++k) d[k] = angle(u[k], mean);
  s.order = {0, 1, 2, 3};
  std::sort(s.order.begin(), s.order.end(), [&](int a, int b) { return d[a] < d[b]; });
  std::array<double, 6> e{};
  int n = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) e[n++] = angle(u[a], u[b]);
  std::sort(e.begin(), e.end());
  s.largest_rad = e[5];
  for (int k = 0; k < 5; ++k) s.ratios[k] = e[k] / e[5];
  return s;
}

std::uint64_t PatternDatabase::catalogue_fingerprint(const catalog::Catalog& cat) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const auto& s : cat.stars) {
    std::uint64_t ra = 0, dec = 0;
    std::memcpy(&ra, &s.ra_deg, sizeof ra);
    std::memcpy(&dec, &s.dec_deg, sizeof dec);
    h = mix(mix(mix(h, static_cast<std::uint64_t>(s.id)), ra), dec);
  }
  return h;
}

std::uint64_t PatternDatabase::key_of(const std::array<int, 5>& q) const {
  std::uint64_t k = 0;
  for (int v : q) k = (k << 8) | static_cast<std::uint64_t>(v & 0xff);
  return k;
}

PatternDatabase PatternDatabase::build(const catalog::Catalog& cat, const PatternDbOptions& o) {
  if (!(o.bin > 0.0 && o.bin <= 0.1) || o.stars_per_circle < 4 || !(o.max_edge_deg > 0.5 && o.max_edge_deg < 60.0)) {
    throw std::invalid_argument("PatternDatabase: options out of range");
  }
  PatternDatabase db;
  db.options_ = o;
  db.fingerprint_ = catalogue_fingerprint(cat);
  db.catalogue_size_ = cat.stars.size();

  // Pattern stars: brightest first, skipping a star once stars_per_circle brighter ones lie within half a field.
  std::vector<std::int32_t> by_mag;
  for (std::size_t k = 0; k < cat.stars.size(); ++k)
    if (cat.stars[k].vmag <= o.mag_max) by_mag.push_back(static_cast<std::int32_t>(k));
  std::stable_sort(by_mag.begin(), by_mag.end(),
                   [&](std::int32_t a, std::int32_t b) { return cat.stars[a].vmag < cat.stars[b].vmag; });
  std::vector<Vec3> kept_u;
  const double cos_half = std::cos(0.5 * o.max_edge_deg * kDeg);
  for (const std::int32_t k : by_mag) {
    const Vec3 u = direction_from_radec(cat.stars[k].ra_deg * kDeg, cat.stars[k].dec_deg * kDeg);
    int near = 0;
    for (const Vec3& v : kept_u) near += u.dot(v) >= cos_half;
    if (near >= o.stars_per_circle) continue;
    db.pattern_stars_.push_back(k);
    kept_u.push_back(u);
  }

  // Every 4-subset whose pairwise angles are all within the field width, generated once from its first member.
  const double cos_max = std::cos(o.max_edge_deg * kDeg);
  const std::size_t n = kept_u.size();
  std::vector<std::int32_t> nb;
  for (std::size_t a = 0; a < n; ++a) {
    nb.clear();
    for (std::size_t j = a + 1; j < n; ++j)
      if (kept_u[a].dot(kept_u[j]) >= cos_max) nb.push_back(static_cast<std::int32_t>(j));
    for (std::size_t i1 = 0; i1 < nb.size(); ++i1)
      for (std::size_t i2 = i1 + 1; i2 < nb.size(); ++i2) {
        if (kept_u[nb[i1]].dot(kept_u[nb[i2]]) < cos_max) continue;
        for (std::size_t i3 = i2 + 1; i3 < nb.size(); ++i3) {
          if (kept_u[nb[i1]].dot(kept_u[nb[i3]]) < cos_max || kept_u[nb[i2]].dot(kept_u[nb[i3]]) < cos_max) continue;
          const std::array<std::int32_t, 4> members{static_cast<std::int32_t>(a), nb[i1], nb[i2], nb[i3]};
          const PatternShape s =
              pattern_shape({kept_u[members[0]], kept_u[members[1]], kept_u[members[2]], kept_u[members[3]]});
          Pattern p;
          for (int k = 0; k < 4; ++k) p.star[k] = db.pattern_stars_[members[s.order[k]]];
          p.largest_rad = static_cast<float>(s.largest_rad);
          for (int k = 0; k < 5; ++k) p.ratios[k] = static_cast<float>(s.ratios[k]);
          db.patterns_.push_back(p);
        }
      }
  }
  db.build_table();
  return db;
}

void PatternDatabase::build_table() {
  std::size_t size = 1;
  while (size < 2 * patterns_.size() + 1) size <<= 1;
  table_.assign(size, 0);
  table_keys_.assign(size, 0);
  for (std::size_t k = 0; k < patterns_.size(); ++k) {
    std::array<int, 5> q{};
    for (int r = 0; r < 5; ++r) q[r] = static_cast<int>(patterns_[k].ratios[r] / options_.bin);
    const std::uint64_t key = key_of(q);
    std::size_t slot = (key * 0x9e3779b97f4a7c15ULL) & (size - 1);
    while (table_[slot]) slot = (slot + 1) & (size - 1);
    table_[slot] = static_cast<std::uint32_t>(k + 1);
    table_keys_[slot] = key;
  }
}

std::vector<std::int32_t> PatternDatabase::lookup(const PatternShape& shape, double ratio_tol,
                                                  double edge_tol_rad) const {
  std::vector<std::int32_t> out;
  if (table_.empty()) return out;
  std::array<int, 5> lo{}, hi{};
  for (int r = 0; r < 5; ++r) {
    lo[r] = static_cast<int>(std::max(0.0, shape.ratios[r] - ratio_tol) / options_.bin);
    hi[r] = static_cast<int>(std::min(1.0, shape.ratios[r] + ratio_tol) / options_.bin);
  }
  const std::size_t mask = table_.size() - 1;
  std::array<int, 5> q = lo;
  for (;;) {
    const std::uint64_t key = key_of(q);
    for (std::size_t slot = (key * 0x9e3779b97f4a7c15ULL) & mask; table_[slot]; slot = (slot + 1) & mask) {
      if (table_keys_[slot] != key) continue;
      const std::int32_t k = static_cast<std::int32_t>(table_[slot] - 1);
      const Pattern& p = patterns_[static_cast<std::size_t>(k)];
      if (std::abs(p.largest_rad - shape.largest_rad) > edge_tol_rad) continue;
      bool close = true;
      for (int r = 0; r < 5 && close; ++r) close = std::abs(p.ratios[r] - shape.ratios[r]) <= ratio_tol;
      if (close) out.push_back(k);
    }
    // Next bin combination (odometer over lo..hi).
    int r = 0;
    while (r < 5 && ++q[r] > hi[r]) q[r] = lo[r], ++r;
    if (r == 5) break;
  }
  return out;
}

void PatternDatabase::save(const std::string& path) const {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  auto put = [&](const auto& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
  out.write(kMagic, sizeof kMagic);
  put(options_);
  put(fingerprint_);
  put(catalogue_size_);
  const std::uint64_t ns = pattern_stars_.size(), np = patterns_.size();
  put(ns);
  put(np);
  out.write(reinterpret_cast<const char*>(pattern_stars_.data()),
            static_cast<std::streamsize>(ns * sizeof(std::int32_t)));
  out.write(reinterpret_cast<const char*>(patterns_.data()), static_cast<std::streamsize>(np * sizeof(Pattern)));
  file.commit();
}

bool PatternDatabase::is_own_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[sizeof kMagic];
  in.read(magic, sizeof magic);
  return in && std::memcmp(magic, kMagic, kMagicFamily) == 0;
}

PatternDatabase PatternDatabase::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open pattern database");
  char magic[8];
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kMagic, sizeof magic) != 0) {
    throw std::runtime_error(path + ": not a starfix pattern database (or an older format)");
  }
  PatternDatabase db;
  auto get = [&](auto& v) { in.read(reinterpret_cast<char*>(&v), sizeof v); };
  get(db.options_);
  get(db.fingerprint_);
  get(db.catalogue_size_);
  std::uint64_t ns = 0, np = 0;
  get(ns);
  get(np);
  if (!in || ns > (1u << 24) || np > (1u << 28)) throw std::runtime_error(path + ": corrupt pattern database header");
  db.pattern_stars_.resize(ns);
  db.patterns_.resize(np);
  in.read(reinterpret_cast<char*>(db.pattern_stars_.data()), static_cast<std::streamsize>(ns * sizeof(std::int32_t)));
  in.read(reinterpret_cast<char*>(db.patterns_.data()), static_cast<std::streamsize>(np * sizeof(Pattern)));
  if (!in) throw std::runtime_error(path + ": truncated pattern database");
  db.build_table();
  return db;
}

bool PatternDatabase::built_from(const catalog::Catalog& cat, const PatternDbOptions& o) const {
  return catalogue_size_ == cat.stars.size() && fingerprint_ == catalogue_fingerprint(cat) &&
         options_.max_edge_deg == o.max_edge_deg && options_.mag_max == o.mag_max &&
         options_.stars_per_circle == o.stars_per_circle && options_.bin == o.bin;
}

}  // namespace starfix::starid
