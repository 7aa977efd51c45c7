#pragma once
// The star-sensor frame file (FITS): 16-bit unsigned pixels (BZERO = 32768), a TAN WCS that maps apparent RA/Dec
// to pixels, the pose and seeds as keywords, and a binary table TRUTH with one row per drawn source. Written by
// render, read by starid and the apps; the 0-based pixel convention becomes FITS's 1-based one only here.
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "starfix/core/camera.hpp"
#include "starfix/core/time.hpp"

namespace starfix {

class FrameFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum TruthFlag : std::uint32_t {
  kTruthFalseStar = 1u << 0,      // not in the catalogue (debris, planet, glint)
  kTruthPartlyOutside = 1u << 1,  // centre within a stamp of the edge: part of its light falls outside
  kTruthSaturated = 1u << 2,      // its brightest pixel reached the ADC or full-well limit
};

struct TruthStar {
  std::int64_t id = 0;  // catalogue id (false stars: negative)
  double x_px = 0.0;    // true mid-exposure position, pixel convention
  double y_px = 0.0;
  double flux_e = 0.0;  // expected electrons (before PRNU)
  double vmag = 0.0;
  std::uint32_t flags = 0;
  double ra_deg = 0.0;  // apparent direction drawn (false stars: the direction of their pixel)
  double dec_deg = 0.0;
  bool refracted = false;          // its ray grazes the atmosphere (drawn at the refracted place, dimmed)
  double h_g_km = std::nan("");    // tangent height of the bent ray (NaN when not refracted)
  double refraction_arcsec = 0.0;  // bending R
};

struct FrameHeader {
  Epoch t_mid;  // mid-exposure
  double exposure_s = 0.0;
  Quat q_i_s = Quat::Identity();
  Vec3 r_i = Vec3::Zero();
  Vec3 v_i = Vec3::Zero();
  std::uint64_t sensor_seed = 0;
  std::uint64_t frame_seed = 0;
  double psf_sigma_px = 0.0;
  int cosmic_ray_hits = 0;
};

// One keyword of a FITS header. name "COMMENT" is a comment card (its text in value).
struct FitsKeyword {
  std::string name;
  std::variant<bool, std::int64_t, std::uint64_t, double, std::string> value;
  std::string comment;
};

// The primary header of a frame file, in file order: the TAN WCS, dates, pose, seeds and counts. What
// write_frame_fits writes, here for those who want the header without a file (the Python module).
std::vector<FitsKeyword> frame_keywords(const FrameHeader& h, const CameraModel& camera, int n_truth);

// The TRUTH table's columns after ID (TLONGLONG), in file order: one list for the writer, the reader and the
// Python module.
struct TruthColumn {
  const char* name;
  const char* form;
  const char* unit;
  double (*get)(const TruthStar&);
  void (*set)(TruthStar&, double);
};
const std::array<TruthColumn, 10>& truth_columns();

struct FrameFile {
  std::string path;
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> dn;      // dn[y * width + x]
  std::optional<FrameHeader> header;  // present for files written by starfix (or carrying the same keywords)
  std::vector<TruthStar> truth;
  // Every keyword of the primary header but the structural ones (SIMPLE, BITPIX, NAXISn, EXTEND, BZERO, BSCALE),
  // COMMENT and HISTORY cards left out.
  std::vector<FitsKeyword> keywords;
};

// Writes atomically (temporary file, then rename). The WCS is exact for a distortion-free camera.
void write_frame_fits(const std::string& path, const FrameHeader& h, const CameraModel& camera,
                      const std::vector<std::uint16_t>& dn, const std::vector<TruthStar>& truth);

// Reads pixels (any 8/16-bit or float FITS image is accepted and converted), the starfix header when present and
// the TRUTH table when asked. Throws FrameFileError naming the file and what is wrong.
FrameFile read_frame_fits(const std::string& path, bool with_truth = true, bool with_pixels = true);

// Whether a frame file is whole: both HDUs present, as long as their headers say, with their CHECKSUM and DATASUM
// holding (write_frame_fits writes them). n_truth (NTRUTH) when whole, else problem says what fails
// ("TRUTH table: truncated: 1040000 bytes of the 2109440 its headers announce", "image: no checksum").
struct FrameCheck {
  std::optional<int> n_truth;
  std::string problem;
};
FrameCheck check_frame_file(const std::string& path);

}  // namespace starfix
