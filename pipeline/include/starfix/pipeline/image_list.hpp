#pragma once
#include <string>
#include <vector>

namespace starfix::pipeline {

// Files given on the command line, with folders expanded to their images in name order: the FITS files
// (*.fits, *.fit) when the folder has any, else *.png, *.tif, *.tiff. A path that does not exist is kept (it
// fails as its own item when read); throws std::runtime_error when no image is left at all.
std::vector<std::string> expand_image_list(const std::vector<std::string>& inputs);

}  // namespace starfix::pipeline
