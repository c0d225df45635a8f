#include <tactex/perception/height_basins.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace tactex::perception {

std::string HeightBasinSettings::validate() const {
  if (!(min_prominence >= 0.0) || !std::isfinite(min_prominence)) return "min_prominence must be >= 0 (m)";
  if (!(relative_prominence >= 0.0 && relative_prominence <= 1.0)) return "relative_prominence must lie in [0, 1]";
  return {};
}

HeightBasins splitAtSaddles(const Image<float>& height, const Image<std::uint8_t>& mask, const HeightBasinSettings& settings) {
  if (!mask.sameSize(height.width, height.height)) throw std::invalid_argument("splitAtSaddles: height and mask differ in size");
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("HeightBasinSettings: " + p);
  const int W = height.width, H = height.height;
  std::vector<int> order;
  for (int i = 0; i < W * H; ++i)
    if (mask.data[static_cast<size_t>(i)] && std::isfinite(height.data[static_cast<size_t>(i)])) order.push_back(i);
  // Highest first; ties by index, so the result does not depend on the sort's stability.
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const float ha = height.data[static_cast<size_t>(a)], hb = height.data[static_cast<size_t>(b)];
    return ha != hb ? ha > hb : a < b;
  });
  // Union-find over pixels; a root holds its piece's peak height.
  std::vector<int> parent(static_cast<size_t>(W) * H, -1);  // -1: not visited yet
  std::vector<float> peak(static_cast<size_t>(W) * H, 0.0f);
  auto find = [&](int i) {
    while (parent[static_cast<size_t>(i)] != i) {
      parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
      i = parent[static_cast<size_t>(i)];
    }
    return i;
  };
  const double rel = settings.relative_prominence, abs_min = settings.min_prominence;
  std::vector<int> roots;
  for (const int i : order) {
    const int u = i % W, v = i / W;
    const float h = height.data[static_cast<size_t>(i)];
    roots.clear();
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        if ((du == 0 && dv == 0) || !mask.contains(u + du, v + dv)) continue;
        const int j = (v + dv) * W + (u + du);
        if (parent[static_cast<size_t>(j)] < 0) continue;
        const int r = find(j);
        if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
      }
    if (roots.empty()) {  // a new peak
      parent[static_cast<size_t>(i)] = i;
      peak[static_cast<size_t>(i)] = h;
      continue;
    }
    // The pixel joins the piece with the highest peak; the others meet it here, at a saddle of height h.
    const int top = *std::max_element(roots.begin(), roots.end(), [&](int a, int b) {
      return peak[static_cast<size_t>(a)] != peak[static_cast<size_t>(b)] ? peak[static_cast<size_t>(a)] < peak[static_cast<size_t>(b)] : a > b;
    });
    parent[static_cast<size_t>(i)] = top;
    for (const int r : roots) {
      if (r == top) continue;
      const double low_peak = peak[static_cast<size_t>(r)];
      if (low_peak - h < std::max(abs_min, rel * low_peak)) parent[static_cast<size_t>(r)] = top;  // a bump: merged
    }
  }
  HeightBasins out;
  out.labels = Image<std::int32_t>(W, H, 0);
  std::vector<int> label_of(static_cast<size_t>(W) * H, 0);
  for (const int i : order) {  // labels numbered by peak height, highest first
    const int r = find(i);
    if (label_of[static_cast<size_t>(r)] == 0) label_of[static_cast<size_t>(r)] = ++out.count;
    out.labels.data[static_cast<size_t>(i)] = label_of[static_cast<size_t>(r)];
  }
  return out;
}

}  // namespace tactex::perception
