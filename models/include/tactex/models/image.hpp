#pragma once
// A plain row-major image container; keeps OpenCV out of public headers.

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace tactex {

template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;  // row-major, width * height (* channels folded into T)

  Image() = default;
  Image(int w, int h, T fill = T{}) : width(w), height(h), data(static_cast<size_t>(w) * h, fill) {
    if (w < 0 || h < 0) throw std::invalid_argument("Image: negative size");
  }

  bool empty() const { return data.empty(); }
  size_t size() const { return data.size(); }
  size_t index(int u, int v) const { return static_cast<size_t>(v) * width + u; }
  T& operator()(int u, int v) { return data[index(u, v)]; }
  const T& operator()(int u, int v) const { return data[index(u, v)]; }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width && v < height; }
  bool sameSize(int w, int h) const { return width == w && height == h; }
};

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8& a, const Rgb8& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(const Rgb8& a, const Rgb8& b) { return !(a == b); }
};
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed 8-bit RGB");

}  // namespace tactex
