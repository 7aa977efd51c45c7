// libFuzzer targets, one per reader of user files (STARFIX_FUZZ_READER picks it when compiled for libFuzzer; the
// replay build takes it from its command line): every input must end in a result or a std::exception with a
// message; a crash, a sanitizer report, a hang or any other exception is a finding.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "fuzz_input.hpp"
#include "starfix/catalog/io.hpp"
#include "starfix/config/scenario.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/frame_file.hpp"
#include "starfix/pipeline/calibration_file.hpp"
#include "starfix/sim/poses.hpp"
#include "starfix/sim/score.hpp"
#include "starfix/starid/image_file.hpp"

namespace {

using starfix::fuzz::input_file;

#ifdef STARFIX_FUZZ_READER
std::string g_reader = STARFIX_FUZZ_READER;
#else
std::string g_reader;
#endif

void read(const std::uint8_t* data, std::size_t size) {
  const std::string& reader = g_reader;
  if (reader == "frame") {
    const std::string path = input_file(data, size, ".fits");
    (void)starfix::check_frame_file(path);
    (void)starfix::read_frame_fits(path);
  } else if (reader == "catalog") {
    (void)starfix::catalog::read_catalog_fits(input_file(data, size, ".fits"));
  } else if (reader == "calibration") {
    (void)starfix::pipeline::read_calibration_fits(input_file(data, size, ".fits"));
  } else if (reader == "poses") {
    (void)starfix::sim::read_pose_csv(input_file(data, size, ".csv"));
  } else if (reader == "results") {
    // Rows naming frames that are not there are bad rows; the reader must still get through the file.
    (void)starfix::sim::score_attitudes(input_file(data, size, ".csv"), "/nonexistent", 60.0);
  } else if (reader == "sensor") {
    (void)starfix::config::load_sensor_config(input_file(data, size, ".yaml"));
  } else if (reader == "scenario") {
    (void)starfix::config::load_scenario(input_file(data, size, ".yaml"));
  } else if (reader == "png") {
    (void)starfix::starid::load_image(input_file(data, size, ".png"));
  } else if (reader == "tiff") {
    (void)starfix::starid::load_image(input_file(data, size, ".tif"));
  }
}

}  // namespace

// The replay's way to choose the reader (replay_main.cpp).
bool starfix_fuzz_set_reader(const std::string& reader) {
  for (const char* r : {"frame", "catalog", "calibration", "poses", "results", "sensor", "scenario", "png", "tiff"})
    if (reader == r) {
      g_reader = reader;
      return true;
    }
  return false;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    read(data, size);
  } catch (const std::exception&) {
    // A refused file: what a reader should do with most of these inputs.
  }
  return 0;
}
