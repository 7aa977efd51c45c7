starfix_add_test(apps_config_test config_test.cpp LINKS starfix::apps)

# The command line: help everywhere, usage errors exit 2, runtime errors exit 1 naming what is at fault.
starfix_add_cli_test(help RC 0 REGEX "catalog +Build, inspect" ARGS --help)
foreach(cmd info config demo render detect centroid-tune catalog "catalog;build" "catalog;info" "catalog;cone")
  string(REPLACE ";" "_" cmd_name "${cmd}")
  starfix_add_cli_test(help_${cmd_name} RC 0 REGEX "Usage:" ARGS ${cmd} --help)
endforeach()
starfix_add_cli_test(no_command RC 2 REGEX "starfix: " ARGS)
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
starfix_add_test(apps_pose_csv_test pose_csv_test.cpp LINKS starfix::apps)

# Rendering from the command line: random frames, a pose file whose bad rows are reported and skipped.
starfix_add_cli_test(render_random RC 0 REGEX "3 rendered, 0 already complete, 0 failed" SETUP rendered_frames ARGS render --random 3 --seed 1 --out ${CMAKE_BINARY_DIR}/cli_test_render_random --png)
starfix_add_cli_test(render_bad_rows RC 1 REGEX "2 rendered, 0 already complete, 3 failed" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_with_bad_rows.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_poses)
starfix_add_cli_test(render_bad_row_line RC 1 REGEX "poses_with_bad_rows.csv:4: quaternion .* has norm 0.9" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_with_bad_rows.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_poses2)
starfix_add_cli_test(render_missing_pose_file RC 1 REGEX "/nonexistent.csv: cannot open pose file" ARGS render --poses /nonexistent.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_none)
starfix_add_cli_test(render_missing_column RC 1 REGEX "lacks column 'qz'" ARGS render --poses ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_missing_column.csv --out ${CMAKE_BINARY_DIR}/cli_test_render_none)
starfix_add_cli_test(render_bad_sensor_value RC 1 REGEX "default.yaml.*detector.quantum_efficiency.*out of range" ARGS render --random 1 --set detector.quantum_efficiency=2 --out ${CMAKE_BINARY_DIR}/cli_test_render_none)
starfix_add_cli_test(render_needs_one_source RC 1 REGEX "exactly one of --poses FILE or --random N" ARGS render --out ${CMAKE_BINARY_DIR}/cli_test_render_none)

# Detection and centroid tuning from the command line.
starfix_add_cli_test(detect_frames RC 0 REGEX "3 images, [0-9]+ stars, 0 failed" REQUIRES rendered_frames ARGS detect ${CMAKE_BINARY_DIR}/cli_test_render_random --out ${CMAKE_BINARY_DIR}/cli_test_detect.csv)
starfix_add_cli_test(detect_png RC 0 REGEX "1 images, [0-9]+ stars, 0 failed" REQUIRES rendered_frames ARGS detect ${CMAKE_BINARY_DIR}/cli_test_render_random/frame_000000.png --out ${CMAKE_BINARY_DIR}/cli_test_detect_png.csv)
starfix_add_cli_test(detect_missing RC 1 REGEX "/nonexistent.fits: no such file or folder" ARGS detect /nonexistent.fits --out ${CMAKE_BINARY_DIR}/cli_test_none.csv)
starfix_add_cli_test(detect_corrupt RC 1 REGEX "0 images, 0 stars, 1 failed" ARGS detect ${CMAKE_CURRENT_SOURCE_DIR}/data/poses_missing_column.csv --out ${CMAKE_BINARY_DIR}/cli_test_none.csv)
starfix_add_cli_test(tune_small RC 0 REGEX "2 points x 2 algorithms" ARGS centroid-tune --sweep snr=20,100 --algorithms cog5,gauss --stars 300 --seed 1 --no-plots --out ${CMAKE_BINARY_DIR}/cli_test_tune)
starfix_add_cli_test(tune_bad_sweep RC 1 REGEX "unknown parameter 'sigma'" ARGS centroid-tune --sweep sigma=1 --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_cli_test(tune_bad_algorithm RC 1 REGEX "unknown centroid algorithm 'magic'" ARGS centroid-tune --algorithms gauss,magic --out ${CMAKE_BINARY_DIR}/cli_test_none)
starfix_add_test(apps_centroid_tune_test centroid_tune_test.cpp LINKS starfix::apps)
