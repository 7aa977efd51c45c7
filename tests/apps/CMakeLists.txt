
# The command line: help everywhere, usage errors exit 2, runtime errors exit 1 naming what is at fault.
starfix_add_cli_test(help RC 0 REGEX "catalog +Build, inspect" ARGS --help)
starfix_add_cli_test(help_process RC 0 REGEX "--mode" ARGS process --help)
starfix_add_cli_test(help_score RC 0 REGEX "--results" ARGS score --help)
foreach(cmd info config demo render detect centroid-tune calibrate calibrate-camera catalog "catalog;build" "catalog;info" "catalog;cone")
  string(REPLACE ";" "_" cmd_name "${cmd}")
  starfix_add_cli_test(help_${cmd_name} RC 0 REGEX "Usage:" ARGS ${cmd} --help)
endforeach()
starfix_add_cli_test(no_command RC 2 REGEX "starfix: " ARGS)
starfix_add_cli_test(unknown_command RC 2 REGEX "unknown command 'bogus' .commands: info, config" ARGS bogus)
starfix_add_cli_test(negative_seed RC 2 REGEX "'-1' is not a seed" ARGS nav --seed -1 --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(nan_magnitude RC 2 REGEX "'nan' is not a number in .-2, 30." ARGS render --random 1 --mag-max nan --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(unknown_option RC 2 REGEX "--bogus" ARGS info --bogus)
starfix_add_cli_test(missing_required RC 2 REGEX "--ra" ARGS catalog cone --dec 0 --radius 1)
starfix_add_cli_test(info_selfcheck RC 0 REGEX "TT-UTC = 67.184 s" ARGS info)
starfix_add_cli_test(config_missing_file RC 1 REGEX "/nonexistent.yaml: no such configuration file" ARGS config --sensor /nonexistent.yaml)
starfix_add_cli_test(config_bad_set RC 1 REGEX "unknown key 'optics.sigma'" ARGS config --set optics.sigma=1)
starfix_add_cli_test(catalog_missing RC 1 REGEX "/nonexistent.fits: no such catalogue file" ARGS catalog info /nonexistent.fits)
# Sirius (id 1, V -1.44) is the brightest star within 1 deg of its own position.
starfix_add_cli_test(catalog_cone_sirius RC 0 REGEX "^1,101.28" ARGS catalog cone --ra 101.287 --dec -16.716 --radius 1)
starfix_add_cli_test(catalog_cone_json RC 0 REGEX "id.: 1, .ra_deg.: 101.29" ARGS catalog cone --ra 101.287 --dec -16.716 --radius 1 --epoch 2015.0 --observer-velocity 0,7000,0 --format json)
starfix_add_cli_test(catalog_bad_velocity RC 1 REGEX "observer-velocity: expected three" ARGS catalog cone --ra 1 --dec 1 --radius 1 --epoch 2015 --observer-velocity 1,2)

# Rendering from the command line: random frames, a pose file whose bad rows are reported and skipped.
starfix_add_cli_test(render_random RC 0 REGEX "3 rendered, 0 already complete, 0 failed" SETUP rendered_frames ARGS render --random 3 --seed 1 --out ${CMAKE_BINARY_DIR}/cli_test_render_random --png)
starfix_add_cli_test(render_bad_rows RC 1 REGEX "2 rendered, 0 already complete, 3 failed" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_with_bad_rows.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_poses)
starfix_add_cli_test(render_bad_row_line RC 1 REGEX "poses_with_bad_rows.csv:4: quaternion .* has norm 0.9" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_with_bad_rows.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_poses2)
starfix_add_cli_test(render_missing_pose_file RC 1 REGEX "/nonexistent.csv: cannot open pose file" ARGS render --poses /nonexistent.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_none)
starfix_add_cli_test(render_missing_column RC 1 REGEX "lacks column 'qz'" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_missing_column.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_none)
starfix_add_cli_test(render_bad_sensor_value RC 1 REGEX "default.yaml.*detector.quantum_efficiency.*out of range" ARGS render --random 1 --set detector.quantum_efficiency=2 --out ${CMAKE_BINARY_DIR}/cli_test_render_none)
starfix_add_cli_test(render_needs_one_source RC 2 REGEX "exactly one of --poses FILE or --random N" ARGS render --out ${CMAKE_BINARY_DIR}/cli_test_render_none)

# The rasterisers: a bad name is a usage error, info lists each backend and what it gets, and EGL on the CPU draws
# the same frames as OSMesa.
starfix_add_cli_test(render_bad_rasterizer RC 2 REGEX "--rasterizer: vulkan not in .auto,egl,osmesa,cpu" ARGS render --random 1 --rasterizer vulkan --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(info_rasterizers RC 0 REGEX "^  cpu +cpu \\(double-precision reference\\)" ARGS info)
if(STARFIX_OSMESA)
  starfix_add_cli_test(info_osmesa RC 0 REGEX "^  osmesa +osmesa \\(Mesa.*, OpenGL [34]\\.[0-9]" ARGS info)
endif()
if(STARFIX_EGL)
  starfix_add_cli_test(info_egl RC 0 REGEX "^  egl \\(surfaceless\\) +egl \\(surfaceless: Mesa.*, OpenGL [34]\\.[0-9]" ARGS info)
endif()
starfix_add_cli_test(e2e_bad_rasterizer RC 1 REGEX "default.yaml:.*star_sensor.images.rasterizer" ARGS e2e --set star_sensor.images.rasterizer=vulkan --out ${CMAKE_BINARY_DIR}/cli_test_none)
if(STARFIX_OSMESA AND STARFIX_EGL)
  add_test(NAME cli.rasterizers_agree COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rasterizers_agree.sh $<TARGET_FILE:starfix>
    ${CMAKE_BINARY_DIR}/cli_test_rasterizers)
endif()

# Bad input the reliability probe found accepted or mishandled: each refused with what is wrong, the batch going on.
starfix_add_cli_test(render_header_only_poses RC 1 REGEX "poses_header_only.csv: no pose rows" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_header_only.csv --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(render_far_observer RC 1 REGEX "poses_nonsense.csv:2: columns rx_m..vz_mps: position 1e.30 m from the geocentre is beyond 1 au" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_nonsense.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_nonsense)
starfix_add_cli_test(render_faster_than_light RC 1 REGEX "poses_nonsense.csv:3: .*velocity 4e.08 m/s is not below the speed of light" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_nonsense.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_nonsense2)
starfix_add_cli_test(render_year_99999 RC 1 REGEX "poses_nonsense.csv:4: .*year 99999 is outside 1900-2200" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_nonsense.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_nonsense3)
starfix_add_cli_test(render_nonsense_goes_on RC 1 REGEX "1 rendered, 0 already complete, 3 failed" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_nonsense.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_nonsense4)
starfix_add_cli_test(scenario_duplicate_key RC 1 REGEX "scenario_duplicate_key.yaml:7: key 'trajectory.latitude_deg' is given twice .first on line 6." ARGS nav --scenario ${CMAKE_CURRENT_SOURCE_DIR}/data/scenario_duplicate_key.yaml --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(scenario_bad_time RC 1 REGEX "default.yaml:[0-9]+: key 'trajectory.launch_utc': invalid ISO-8601 UTC time 'soon'" ARGS nav --set trajectory.launch_utc=soon --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(scenario_no_windows RC 1 REGEX "key 'windows': no observation window" ARGS nav --set "windows=[]" --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(detect_out_is_input RC 2 REGEX "--out .*frame_000000.fits is one of the inputs" REQUIRES rendered_frames ARGS detect ${CMAKE_BINARY_DIR}/cli_test_render_random/frame_000000.fits --out ${CMAKE_BINARY_DIR}/cli_test_render_random/frame_000000.fits)
starfix_add_cli_test(process_unreadable_frame RC 1 REGEX "0 of 1 frames solved, 1 unreadable" ARGS process ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_missing_column.csv --out ${CMAKE_BINARY_DIR}/cli_test_process_unreadable.csv)
add_test(NAME cli.resume_cut_frame COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume_cut_frame.sh $<TARGET_FILE:starfix>
  ${CMAKE_BINARY_DIR}/cli_test_resume_cut)
add_test(NAME cli.score_bad_rows COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/score_bad_rows.sh $<TARGET_FILE:starfix>
  ${CMAKE_BINARY_DIR}/cli_test_score_bad_rows)
# The probe's cases that run in seconds (bad frames, outputs over inputs, a full disk, odd CSV, streaming poses).
add_test(NAME cli.probe COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/probe.sh $<TARGET_FILE:starfix> ${CMAKE_BINARY_DIR}/cli_test_probe)

# Detection and centroid tuning from the command line.
# Detector calibration: a small one (the default is 256 darks and 64 flats), applied by process.
starfix_add_cli_test(calibrate RC 0 REGEX "8 darks, 4 flats at 0.500 of the full well" SETUP calibration ARGS calibrate --darks 8 --flats 4 --out ${CMAKE_BINARY_DIR}/cli_test_calibration.fits)
# Camera calibration from rendered sky frames of a decentred pincushion lens (k1 0.1, principal point 530, 500),
# starting from the nominal camera: k1 within 0.005, the principal point within 0.5 px, the FOV within 0.01 %.
starfix_add_cli_test(render_distorted RC 0 REGEX "20 rendered" SETUP distorted_frames ARGS render --random 20 --seed 5 --set camera.k1=0.1 --set camera.cx_px=530 --set camera.cy_px=500 --out ${CMAKE_BINARY_DIR}/cli_test_render_distorted)
starfix_add_cli_test(calibrate_camera RC 0 REGEX "fov_x_deg (11\\.999|12\\.000)[0-9]*, focal_px [0-9.]+, cx_px 5(29\\.[5-9]|30\\.[0-4])[0-9]*, cy_px (499\\.[5-9]|500\\.[0-4])[0-9]*, k1 0\\.(09[5-9]|10[0-4])" REQUIRES distorted_frames ARGS calibrate-camera ${CMAKE_BINARY_DIR}/cli_test_render_distorted --out ${CMAKE_BINARY_DIR}/cli_test_camera.yaml)
# The same told a field of view 6 % too wide, known within +-10 %.
starfix_add_cli_test(calibrate_camera_fov_unknown RC 0 REGEX "fov_x_deg (11\\.999|12\\.000)[0-9]*, focal_px [0-9.]+, cx_px 5(29\\.[5-9]|30\\.[0-4])[0-9]*, cy_px (499\\.[5-9]|500\\.[0-4])[0-9]*, k1 0\\.(09[5-9]|10[0-4])" REQUIRES distorted_frames ARGS calibrate-camera ${CMAKE_BINARY_DIR}/cli_test_render_distorted --set camera.fov_x_deg=12.72 --fov-tolerance 0.1 --out ${CMAKE_BINARY_DIR}/cli_test_camera_fov.yaml)
# From a sensor file with the geometry alone (image size and a field of view 7 % wide, no lens, no photometry): the
# same recovery, and the calibrated file (geometry-only too) solves every frame.
starfix_add_cli_test(calibrate_camera_geometry_only RC 0 REGEX "fov_x_deg (11\\.999|12\\.000)[0-9]*, focal_px [0-9.]+, cx_px 5(29\\.[5-9]|30\\.[0-4])[0-9]*, cy_px (499\\.[5-9]|500\\.[0-4])[0-9]*, k1 0\\.(09[5-9]|10[0-4])" REQUIRES distorted_frames SETUP geometry_calibrated ARGS calibrate-camera ${CMAKE_BINARY_DIR}/cli_test_render_distorted --sensor ${CMAKE_CURRENT_SOURCE_DIR}/data/geometry_only_camera.yaml --out ${CMAKE_BINARY_DIR}/cli_test_camera_geometry.yaml)
starfix_add_cli_test(process_geometry_only RC 0 REGEX "20 of 20 frames solved" REQUIRES "distorted_frames;geometry_calibrated" ARGS process ${CMAKE_BINARY_DIR}/cli_test_render_distorted --sensor ${CMAKE_BINARY_DIR}/cli_test_camera_geometry.yaml --out ${CMAKE_BINARY_DIR}/cli_test_process_geometry.csv)
starfix_add_cli_test(calibrate_camera_no_images RC 1 REGEX "at least 2 solved images" ARGS calibrate-camera ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_missing_column.csv --out ${CMAKE_BINARY_DIR}/cli_test_camera_none.yaml)
starfix_add_cli_test(calibrate_one_flat RC 2 REGEX "--flats" ARGS calibrate --flats 1 --out ${CMAKE_BINARY_DIR}/cli_test_calibration_bad.fits)
starfix_add_cli_test(process_calibrated RC 0 REGEX "3 of 3 frames solved" REQUIRES "rendered_frames;calibration" ARGS process ${CMAKE_BINARY_DIR}/cli_test_render_random --calibration ${CMAKE_BINARY_DIR}/cli_test_calibration.fits --out ${CMAKE_BINARY_DIR}/cli_test_process_calibrated.csv)
# The centroider by name (a level fit on the same frames solves them too); a misspelt one is refused by name.
starfix_add_cli_test(process_centroid_level RC 0 REGEX "3 of 3 frames solved" REQUIRES rendered_frames ARGS process ${CMAKE_BINARY_DIR}/cli_test_render_random --centroid gauss_level --out ${CMAKE_BINARY_DIR}/cli_test_process_level.csv)
starfix_add_cli_test(process_bad_centroid RC 2 REGEX "--centroid: gaus not in" ARGS process ${CMAKE_BINARY_DIR}/cli_test_render_random --centroid gaus --out ${CMAKE_BINARY_DIR}/cli_test_process_bad_centroid.csv)
starfix_add_cli_test(process_missing_calibration RC 1 REGEX "/nonexistent.fits: no such calibration file" REQUIRES rendered_frames ARGS process ${CMAKE_BINARY_DIR}/cli_test_render_random --calibration /nonexistent.fits --out ${CMAKE_BINARY_DIR}/cli_test_process_nocal.csv)
starfix_add_cli_test(detect_frames RC 0 REGEX "3 images, [0-9]+ stars, 0 failed" REQUIRES rendered_frames ARGS detect ${CMAKE_BINARY_DIR}/cli_test_render_random --out ${CMAKE_BINARY_DIR}/cli_test_detect.csv)
# An image with no date of its own and no --epoch: one warning naming the fallback date.
starfix_add_cli_test(process_no_epoch_warns RC 0 REGEX "frame_000000.png has no date .* no --epoch was given: apparent places use 2015-01-01T00:00:00" REQUIRES rendered_frames ARGS process ${CMAKE_BINARY_DIR}/cli_test_render_random/frame_000000.png --out ${CMAKE_BINARY_DIR}/cli_test_process_png.csv)
starfix_add_cli_test(detect_png RC 0 REGEX "1 images, [0-9]+ stars, 0 failed" REQUIRES rendered_frames ARGS detect ${CMAKE_BINARY_DIR}/cli_test_render_random/frame_000000.png --out ${CMAKE_BINARY_DIR}/cli_test_detect_png.csv)
starfix_add_cli_test(detect_missing RC 1 REGEX "/nonexistent.fits: no such image" ARGS detect /nonexistent.fits --out ${CMAKE_BINARY_DIR}/cli_test_none.csv)
# A missing path among good ones: reported, and the others detected / processed.
starfix_add_cli_test(detect_missing_goes_on RC 1 REGEX "3 images, [0-9]+ stars, 1 failed" REQUIRES rendered_frames SETUP detect_missing_csv ARGS detect /nonexistent.fits ${CMAKE_BINARY_DIR}/cli_test_render_random --out ${CMAKE_BINARY_DIR}/cli_test_detect_missing.csv)
add_test(NAME cli.detect_rows_for_failed_frames COMMAND sh -c "grep -q '^nonexistent.fits,,,,,,,,error,\"/nonexistent.fits: no such image\"$' ${CMAKE_BINARY_DIR}/cli_test_detect_missing.csv")
set_tests_properties(cli.detect_rows_for_failed_frames PROPERTIES FIXTURES_REQUIRED detect_missing_csv)
starfix_add_cli_test(process_missing_goes_on RC 1 REGEX "3 of 4 frames solved, 1 unreadable" REQUIRES rendered_frames ARGS process /nonexistent.fits ${CMAKE_BINARY_DIR}/cli_test_render_random --out ${CMAKE_BINARY_DIR}/cli_test_process_missing.csv)
starfix_add_cli_test(detect_corrupt RC 1 REGEX "0 images, 0 stars, 1 failed" ARGS detect ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_missing_column.csv --out ${CMAKE_BINARY_DIR}/cli_test_none.csv)
starfix_add_cli_test(tune_small RC 0 REGEX "2 points x 2 algorithms" ARGS centroid-tune --sweep snr=20,100 --algorithms cog5,gauss --stars 300 --seed 1 --no-plots --out ${CMAKE_BINARY_DIR}/cli_test_tune)
starfix_add_cli_test(tune_bad_sweep RC 1 REGEX "unknown parameter 'sigma'" ARGS centroid-tune --sweep sigma=1 --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(tune_bad_algorithm RC 1 REGEX "unknown centroid algorithm 'magic'" ARGS centroid-tune --algorithms gauss,magic --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_test(apps_process_test process_test.cpp LINKS starfix::apps)
starfix_add_test(apps_limb_test limb_test.cpp LINKS starfix::apps)
starfix_add_test(apps_progress_test progress_test.cpp LINKS starfix::apps)

# The navigator from the command line: a small Monte Carlo, and configuration errors that name the key or window.
starfix_add_cli_test(nav_small RC 0 REGEX "constrained SINS/RCNS \\| 2 \\|" ARGS nav --case rcns --constraint on --trials 2 --seed 1 --out ${CMAKE_BINARY_DIR}/cli_test_nav)
starfix_add_cli_test(nav_calibrate RC 0 REGEX "predicted constrained RMSE at the end: 1[5-7][0-9][0-9]" ARGS nav --calibrate)
starfix_add_cli_test(nav_linear_twin RC 0 REGEX "constrained SINS \\| 4 \\|.* % \\| [0-9]+ % \\| [0-9]+\\.[0-9] % \\| [0-9]+\\.[0-9]+ \\|$" ARGS nav --case sins --constraint on --trials 4 --linear-twin --no-plots --out ${CMAKE_BINARY_DIR}/cli_test_nav_twin)
starfix_add_cli_test(nav_bad_case RC 2 REGEX "--case" ARGS nav --case ins)
starfix_add_cli_test(nav_unknown_key RC 1 REGEX "scenario_unknown_key.yaml:[0-9]+: .*filter.stepp_s" ARGS nav --scenario ${CMAKE_CURRENT_SOURCE_DIR}/data/scenario_unknown_key.yaml --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(nav_bad_value RC 1 REGEX "default.yaml.*filter.step_s.*out of range" ARGS nav --set filter.step_s=-1 --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(nav_window_in_boost RC 1 REGEX "window 1 .100.*free flight" ARGS nav --scenario ${CMAKE_CURRENT_SOURCE_DIR}/data/scenario_window_in_boost.yaml --out ${CMAKE_BINARY_DIR}/cli_test_none)
# The e2e command on one short window: the table, then a resumed run that reuses the trial. Few calibration frames
# (256 darks and 64 flats cost 5 s a run; the calibration is tested on its own above).
set(e2e_small_calibration --set star_sensor.images.calibration_darks=8 --set star_sensor.images.calibration_flats=4)
starfix_add_cli_test(e2e_short RC 0 REGEX "images \\| constrained SINS/RCNS \\| 1 \\|" SETUP e2e_short ARGS e2e --trials 1 --case rcns --constraint on --set "windows=[{start_s: 1000.0, end_s: 1002.0, azimuth_deg: 90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}]" ${e2e_small_calibration} --out ${CMAKE_BINARY_DIR}/cli_test_e2e)
starfix_add_cli_test(e2e_resume RC 0 REGEX "1 resumed" SETUP e2e_resumed REQUIRES e2e_short ARGS e2e --trials 1 --no-plots --case rcns --constraint on --resume --set "windows=[{start_s: 1000.0, end_s: 1002.0, azimuth_deg: 90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}]" ${e2e_small_calibration} --out ${CMAKE_BINARY_DIR}/cli_test_e2e)
# Another seed: the trial file of the first run is not resumed but rendered again.
starfix_add_cli_test(e2e_resume_other_seed RC 0 REGEX "1 trial files of another run" REQUIRES e2e_resumed ARGS e2e --trials 1 --no-plots --seed 2 --case rcns --constraint on --resume --set "windows=[{start_s: 1000.0, end_s: 1002.0, azimuth_deg: 90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}]" ${e2e_small_calibration} --out ${CMAKE_BINARY_DIR}/cli_test_e2e)

# The command's default files: a missing one is an error that says where it looked and what sets it.
starfix_add_cli_test(assets_variable_missing RC 1 REGEX "/nonexistent/sensors/default.yaml: not found .STARFIX_ASSETS=/nonexistent names the folder" ARGS config)
set_tests_properties(cli.assets_variable_missing PROPERTIES ENVIRONMENT "STARFIX_ASSETS=/nonexistent")
starfix_add_cli_test(catalog_variable_missing RC 1 REGEX "catalogue /nonexistent.fits not found .named by STARFIX_CATALOG" ARGS nav --trials 1 --case sins --out ${CMAKE_BINARY_DIR}/cli_test_none)
set_tests_properties(cli.catalog_variable_missing PROPERTIES ENVIRONMENT "STARFIX_CATALOG=/nonexistent.fits")
# A lone copy of the executable, with nothing beside it, says where it looked.
add_test(NAME cli.lonely_copy COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:starfix> ${CMAKE_BINARY_DIR}/cli_test_lonely/bin/starfix)
set_tests_properties(cli.lonely_copy PROPERTIES FIXTURES_SETUP lonely)
add_test(NAME cli.lonely_assets_missing COMMAND ${PROJECT_SOURCE_DIR}/tests/apps/expect_cli.sh 1
  "scenarios/default.yaml: not found in .*/cli_test_lonely/share/starfix/assets .set STARFIX_ASSETS to the folder that holds it"
  -- ${CMAKE_BINARY_DIR}/cli_test_lonely/bin/starfix nav --trials 1 --out ${CMAKE_BINARY_DIR}/cli_test_none)
set_tests_properties(cli.lonely_assets_missing PROPERTIES FIXTURES_REQUIRED lonely)
