// Replays files through the fuzz targets without libFuzzer (any compiler): `fuzz_replay READER DIR...` runs every
// file of the folders once through that reader and says how many. A crash or sanitizer report fails it; the seed
// corpus and the regressions found by `make fuzz` are replayed by ctest this way.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
bool starfix_fuzz_set_reader(const std::string& reader);

int main(int argc, char** argv) {
  if (argc < 3 || !starfix_fuzz_set_reader(argv[1])) {
    std::fprintf(stderr,
                 "usage: fuzz_replay READER DIR... (READER: frame, catalog, calibration, poses, results, "
                 "sensor, scenario, png, tiff)\n");
    return 2;
  }
  std::size_t n = 0;
  for (int a = 2; a < argc; ++a) {
    if (!std::filesystem::is_directory(argv[a])) continue;  // a reader may have no regressions yet
    for (const auto& e : std::filesystem::directory_iterator(argv[a])) {
      if (!e.is_regular_file()) continue;
      std::ifstream in(e.path(), std::ios::binary);
      const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++n;
    }
  }
  std::printf("replayed %zu inputs\n", n);
  return n > 0 ? 0 : 1;
}
