#include "server/api/costmap_png.hpp"

#include <png.h>

#include <stdexcept>

#include "robot/mapping/costmap.hpp"

namespace we::server {

std::string encode_costmap_png(const mapping::Costmap& costmap) {
  // libpng's simplified API (1.6.29+): one call, no setjmp.
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(costmap.width());
  image.height = static_cast<png_uint_32>(costmap.height());
  image.format = PNG_FORMAT_GRAY;
  const auto& costs = costmap.costs();  // row-major, row 0 = the smallest y
  // A negative stride writes the rows bottom-up: the last row (largest y) first.
  const png_int_32 stride = -static_cast<png_int_32>(costmap.width());
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, costs.data(), stride, nullptr))
    throw std::runtime_error(std::string("PNG size of the costmap: ") + image.message);
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&image, out.data(), &size, 0, costs.data(), stride, nullptr))
    throw std::runtime_error(std::string("PNG of the costmap: ") + image.message);
  out.resize(size);
  return out;
}

}  // namespace we::server
