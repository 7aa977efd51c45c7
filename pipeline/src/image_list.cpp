#include "starfix/pipeline/image_list.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace starfix::pipeline {

std::vector<std::string> expand_image_list(const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const auto& in : inputs) {
    // A path that is not there stays in the list: it fails as its own item, and the batch goes on past it.
    if (!fs::is_directory(in)) {
      out.push_back(in);
      continue;
    }
    // A folder of rendered frames also holds their PNG previews: FITS files win when there are any.
    std::vector<std::string> fits, other;
    for (const auto& e : fs::directory_iterator(in)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (!e.is_regular_file()) continue;
      if (ext == ".fits" || ext == ".fit")
        fits.push_back(e.path().string());
      else if (ext == ".png" || ext == ".tif" || ext == ".tiff")
        other.push_back(e.path().string());
    }
    std::vector<std::string>& found = fits.empty() ? other : fits;
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  if (out.empty()) throw std::runtime_error("no FITS, PNG or TIFF image among the inputs");
  return out;
}

}  // namespace starfix::pipeline
