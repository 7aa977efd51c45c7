#include "starfix/pipeline/calibration_file.hpp"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "starfix/core/fits.hpp"

namespace starfix::pipeline {

namespace {

void check(int status, const std::string& path, const std::string& what) {
  fits::check<std::runtime_error>(status, path, what);
}

}  // namespace

void write_calibration_fits(const std::string& path, const starid::DetectorCalibration& c, std::uint64_t sensor_seed) {
  if (c.empty()) throw std::invalid_argument(path + ": empty calibration");
  fits::TempFile<std::runtime_error> ff(path);
  const std::string& tmp = ff.tmp;
  {
    int status = 0;
    long naxes[2] = {c.dark_dn.cols, c.dark_dn.rows};
    auto image = [&](const cv::Mat& m, const char* name) {
      fits_create_img(ff.f, FLOAT_IMG, 2, naxes, &status);
      fits_write_key(ff.f, TSTRING, "EXTNAME", const_cast<char*>(name), "", &status);
      const cv::Mat cont = m.isContinuous() ? m : m.clone();
      fits_write_img(ff.f, TFLOAT, 1, static_cast<LONGLONG>(m.total()), const_cast<float*>(cont.ptr<float>()), &status);
      check(status, tmp, std::string(name) + " image");
    };
    image(c.dark_dn, "DARK");
    double v = c.dark_mean_dn;
    fits_write_key(ff.f, TDOUBLE, "DARKMEAN", &v, "mean of the dark frame, DN", &status);
    v = c.dark_error_dn;
    fits_write_key(ff.f, TDOUBLE, "DARKERR", &v, "rms error of the dark frame, DN", &status);
    v = c.gain_error;
    fits_write_key(ff.f, TDOUBLE, "GAINERR", &v, "rms error of the gain (fraction)", &status);
    int n = c.dark_frames;
    fits_write_key(ff.f, TINT, "NDARK", &n, "dark frames averaged", &status);
    n = c.flat_frames;
    fits_write_key(ff.f, TINT, "NFLAT", &n, "flat frames averaged", &status);
    auto seed = static_cast<LONGLONG>(sensor_seed);
    fits_write_key(ff.f, TLONGLONG, "SENSSEED", &seed, "sensor seed (fixed patterns)", &status);
    check(status, tmp, "keys");
    image(c.gain, "GAIN");
  }
  ff.commit();
}

starid::DetectorCalibration read_calibration_fits(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such calibration file");
  if (const std::string bad = fits::structure_problem(path); !bad.empty()) throw std::runtime_error(path + ": " + bad);
  fits::File ff;
  int status = 0;
  fits_open_diskfile(&ff.f, path.c_str(), READONLY, &status);  // the name as it is (no cfitsio filename syntax)
  check(status, path, "open");
  auto image = [&](const char* name) {
    int hdu_status = 0;
    fits_movnam_hdu(ff.f, IMAGE_HDU, const_cast<char*>(name), 0, &hdu_status);
    check(hdu_status, path, std::string("HDU ") + name);
    int naxis = 0;
    long naxes[2] = {0, 0};
    fits_get_img_dim(ff.f, &naxis, &status);
    fits_get_img_size(ff.f, 2, naxes, &status);
    check(status, path, std::string(name) + " size");
    if (naxis != 2) throw std::runtime_error(path + ": " + name + " is not a 2-D image");
    cv::Mat m(static_cast<int>(naxes[1]), static_cast<int>(naxes[0]), CV_32F);
    int anynul = 0;
    fits_read_img(ff.f, TFLOAT, 1, static_cast<LONGLONG>(m.total()), nullptr, m.ptr<float>(), &anynul, &status);
    check(status, path, std::string(name) + " pixels");
    return m;
  };
  starid::DetectorCalibration c;
  c.dark_dn = image("DARK");
  auto key = [&](const char* name, double& v) {
    fits_read_key(ff.f, TDOUBLE, name, &v, nullptr, &status);
    check(status, path, std::string("key ") + name + " in DARK");
  };
  key("DARKMEAN", c.dark_mean_dn);
  key("DARKERR", c.dark_error_dn);
  key("GAINERR", c.gain_error);
  fits::read_int_key(ff.f, "NDARK", c.dark_frames, status);
  fits::read_int_key(ff.f, "NFLAT", c.flat_frames, status);
  check(status, path, "keys NDARK/NFLAT in DARK");
  c.gain = image("GAIN");
  if (c.gain.size() != c.dark_dn.size()) throw std::runtime_error(path + ": GAIN and DARK differ in size");
  return c;
}

}  // namespace starfix::pipeline
