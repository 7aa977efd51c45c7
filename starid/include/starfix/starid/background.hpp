#pragma once
// Sky background and noise, SExtractor-style: the image is cut into meshes; in each, an iteratively
// sigma-clipped mean and standard deviation (and the mode 2.5 median - 1.5 mean where the clipping shows the
// mesh is crowded); a median filter over the mesh grid removes meshes spoiled by bright stars or a limb edge;
// the grids are interpolated bilinearly between mesh centres.
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

namespace starfix::starid {

struct BackgroundOptions {
  int mesh_px = 32;   // mesh size (small enough to follow a limb edge within ~16 px)
  int subsample = 3;  // use every n-th pixel of a mesh in each direction (the background is smooth)
  double clip_sigma = 3.0;
  int clip_iterations = 5;
  int median_filter = 3;  // mesh-grid median filter size (odd; 1 = none)
  // The noise is measured on the discrete Laplacian (x sqrt 20 for white noise); an image smoothed before (a Bayer
  // mosaic's luminance) has correlated noise, and this factor turns the Laplacian's spread into its pixel rms.
  double noise_scale = 1.0;
};

// noise_scale for an image smoothed by the 3 x 3 binomial [1 2 1]/4 x [1 2 1]/4: its pixel rms (3/8 of the white
// noise) over what the Laplacian of it reads as rms (sqrt(sum (L * b)^2 / 20) of the white noise).
double binomial_noise_scale();

class BackgroundMap {
 public:
  BackgroundMap() = default;
  BackgroundMap(cv::Mat level_mesh, cv::Mat rms_mesh, int width, int height, int mesh_px);

  double level(double x, double y) const;  // bilinear between mesh centres, pixel convention
  double rms(double x, double y) const;
  // The level's slopes (d/dx, d/dy, DN/px) at a pixel: its mean gradient over one mesh centred there.
  std::pair<double, double> slope(double x, double y) const;
  // One image row of the maps (width values), without allocating: the hot paths use these.
  void level_row(int y, float* out) const { interpolate_row(level_, y, out); }
  void rms_row(int y, float* out) const { interpolate_row(rms_, y, out); }
  // One pixel of those rows, the same float: for the few pixels read alone (the hot paths' neighbours and peaks).
  float level_at(int x, int y) const { return interpolate_pixel(level_, x, y); }
  float rms_at(int x, int y) const { return interpolate_pixel(rms_, x, y); }
  // Full-resolution maps (CV_32F), for tools and tests.
  cv::Mat level_image() const;
  cv::Mat rms_image() const;
  const cv::Mat& level_mesh() const { return level_; }
  const cv::Mat& rms_mesh() const { return rms_; }

 private:
  double sample(const cv::Mat& mesh, double x, double y) const;
  void interpolate_row(const cv::Mat& mesh, int y, float* out) const;
  float interpolate_pixel(const cv::Mat& mesh, int x, int y) const;
  // Along y, the row's weights (as interpolate_row computes them).
  struct RowWeights {
    int r0 = 0, r1 = 0;
    double tr = 0.0;
  };
  RowWeights row_weights(const cv::Mat& mesh, int y) const;
  cv::Mat upsample(const cv::Mat& mesh) const;
  cv::Mat level_, rms_;  // CV_64F, one value per mesh
  int width_ = 0, height_ = 0, mesh_px_ = 1;
  // Per image column the weight of the second of its two mesh columns, and the runs of columns between the same
  // two (precomputed for row interpolation: each run is one contiguous, vectorisable loop).
  struct ColumnRun {
    int begin = 0, end = 0, c0 = 0, c1 = 0;
  };
  std::vector<ColumnRun> runs_;
  std::vector<float> col_t_;
  std::vector<int> col_run_;  // per image column, its run in runs_
};

// img: CV_32F. Pixels that are not finite are ignored.
BackgroundMap estimate_background(const cv::Mat& img, const BackgroundOptions& o = {});
// The same without the pixels where ignore is non-zero: CV_8U, the image binned by 2^shift (pixel (x, y) reads
// ignore(y >> shift, x >> shift)). Meshes inside it are filled from their neighbours.
BackgroundMap estimate_background(const cv::Mat& img, const cv::Mat& ignore, int shift,
                                  const BackgroundOptions& o = {});

}  // namespace starfix::starid
