// Test support: a minimal PNG reader (8-bit RGB/RGBA, non-interlaced — what Chromium writes) so tests
// can look at screenshots: count pixels that are not background, find a plot colour.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace motortune::testing {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;                 ///< 3 (RGB) or 4 (RGBA)
  std::vector<std::uint8_t> pixels;  ///< row-major, `channels` bytes per pixel
  bool ok = false;
  std::string error;
};

inline Image decode_png(const std::string& file) {
  Image img;
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(file[at])) << 24) | (std::uint32_t(std::uint8_t(file[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(file[at + 2])) << 8) | std::uint32_t(std::uint8_t(file[at + 3]));
  };
  if (file.size() < 33 || file.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) {
    img.error = "not a PNG";
    return img;
  }
  std::string idat;
  int bit_depth = 0, colour = 0, interlace = 0;
  for (std::size_t at = 8; at + 12 <= file.size();) {
    const std::uint32_t length = be32(at);
    const std::string type = file.substr(at + 4, 4);
    if (at + 12 + length > file.size()) break;
    if (type == "IHDR") {
      img.width = static_cast<int>(be32(at + 8));
      img.height = static_cast<int>(be32(at + 12));
      bit_depth = std::uint8_t(file[at + 16]);
      colour = std::uint8_t(file[at + 17]);
      interlace = std::uint8_t(file[at + 20]);
    } else if (type == "IDAT") {
      idat.append(file, at + 8, length);
    } else if (type == "IEND") {
      break;
    }
    at += 12 + length;
  }
  if (bit_depth != 8 || (colour != 2 && colour != 6) || interlace != 0) {
    img.error = "unsupported PNG layout";
    return img;
  }
  img.channels = colour == 6 ? 4 : 3;
  const std::size_t stride = static_cast<std::size_t>(img.width) * img.channels;
  std::vector<std::uint8_t> raw((stride + 1) * static_cast<std::size_t>(img.height));
  uLongf raw_size = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())) != Z_OK ||
      raw_size != raw.size()) {
    img.error = "bad image data";
    return img;
  }
  img.pixels.resize(stride * static_cast<std::size_t>(img.height));
  const int bpp = img.channels;
  for (int y = 0; y < img.height; ++y) {
    const std::uint8_t filter = raw[static_cast<std::size_t>(y) * (stride + 1)];
    const std::uint8_t* in = &raw[static_cast<std::size_t>(y) * (stride + 1) + 1];
    std::uint8_t* out = &img.pixels[static_cast<std::size_t>(y) * stride];
    const std::uint8_t* up = y > 0 ? out - stride : nullptr;
    for (std::size_t x = 0; x < stride; ++x) {
      const int a = x >= static_cast<std::size_t>(bpp) ? out[x - bpp] : 0;
      const int b = up ? up[x] : 0;
      const int c = up && x >= static_cast<std::size_t>(bpp) ? up[x - bpp] : 0;
      int predicted = 0;
      switch (filter) {
        case 0: predicted = 0; break;
        case 1: predicted = a; break;
        case 2: predicted = b; break;
        case 3: predicted = (a + b) / 2; break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          predicted = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default: img.error = "bad filter"; return img;
      }
      out[x] = static_cast<std::uint8_t>(in[x] + predicted);
    }
  }
  img.ok = true;
  return img;
}

}  // namespace motortune::testing
