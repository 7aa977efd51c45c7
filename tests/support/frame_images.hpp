#pragma once
// Rendered frames as the pipeline takes them, and the error of a solved attitude, for the pipeline tests.
#include <opencv2/core.hpp>

#include "starfix/core/rotation.hpp"
#include "starfix/render/frame_renderer.hpp"

namespace starfix::test_support {

// The frame's digital numbers as a CV_32F image (what load_image gives for its FITS file).
inline cv::Mat dn_image(const render::RenderedFrame& f) {
  cv::Mat dn;
  cv::Mat(f.image.height, f.image.width, CV_16U, const_cast<std::uint16_t*>(f.image.dn.data())).convertTo(dn, CV_32F);
  return dn;
}

// theta of C_s_i,true = exp(-[theta x]) C_s_i,est (the pipeline's error convention, sensor frame), rad.
inline Vec3 attitude_error_rad(const Quat& q_i_s_true, const Mat3& C_s_i_est) {
  return -rotvec_from_dcm(q_i_s_true.toRotationMatrix().transpose() * C_s_i_est.transpose());
}

}  // namespace starfix::test_support
