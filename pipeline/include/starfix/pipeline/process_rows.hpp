#pragma once
// The rows `starfix process` writes for one frame (results CSV, --stars-out, --refraction-out), as text: one
// formatting for the command on one process and for the ranks of an MPI job, whose rows rank 0 writes in order.
#include <string>

#include "starfix/pipeline/sequence.hpp"

namespace starfix::pipeline {

inline constexpr const char* kProcessCsvHeader =
    "frame,status,mode,n_detected,n_matched,qw,qx,qy,qz,sigma_cross_arcsec,sigma_roll_arcsec,"
    "cov_xx_arcsec2,cov_xy_arcsec2,cov_xz_arcsec2,cov_yy_arcsec2,cov_yz_arcsec2,cov_zz_arcsec2,"
    "false_probability,candidates,detect_ms,solve_ms,fov_x_deg,fov_x_sigma_deg,message\n";
inline constexpr const char* kProcessStarsHeader = "frame,id,x,y,residual_x_px,residual_y_px\n";
inline constexpr const char* kProcessRefractionHeader =
    "frame,id,refraction_arcsec,sigma_arcsec,h_g_km,predicted_arcsec,h_a_km,x,y,ux,uy,uz\n";

struct ProcessRows {
  std::string csv, stars, refraction;  // each ends in a newline (stars and refraction: empty when none)
  std::string error, note;             // the frame's error (its row says "error"), what loading did to it
  bool solved = false, fallback_epoch = false;
};

// name: the frame's file name; width_px: the image width (the field of view from the fitted focal length).
ProcessRows process_rows(const std::string& name, const SequenceFrame& frame, int width_px);

}  // namespace starfix::pipeline
