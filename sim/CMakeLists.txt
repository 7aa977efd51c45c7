# sim: the simulations and studies that join the modules: poses, simulated calibration frames, centroid tuning,
# the image loop (render + pipeline) and its trial store, the Monte Carlo set-up, the e2e and nav runners, and
# scoring against the truth. Depends on everything but apps.
starfix_add_library(sim
  SOURCES src/poses.cpp src/render_batch.cpp src/calibration_frames.cpp src/centroid_tune.cpp src/image_loop.cpp src/trial_store.cpp
  src/monte_carlo.cpp src/runs.cpp src/score.cpp
  PUBLIC_LINKS starfix::core starfix::catalog starfix::render starfix::starid starfix::nav starfix::pipeline
  starfix::config
  PRIVATE_LINKS opencv_imgproc opencv_imgcodecs)
