#include <tactex/perception/hole_fill.hpp>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

std::string HoleFillSettings::validate() const {
  if (!(max_fraction >= 0.0)) return "max_fraction must be >= 0";
  if (!(depth_tolerance >= 0.0)) return "depth_tolerance must be >= 0";
  if (!(min_measured >= 0.0 && min_measured <= 1.0) || !(min_consistent >= 0.0 && min_consistent <= 1.0))
    return "min_measured and min_consistent must be in [0, 1]";
  return "";
}

HoleFillResult fillEnclosedHoles(ProjectedMask& mask, const Observation& view, const std::vector<std::uint8_t>& above_support,
                                 const HoleFillSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("HoleFillSettings: " + problem);
  const int W = mask.mask.width, H = mask.mask.height;
  const size_t N = mask.mask.size();
  const Image<float>& depth = view.frame.depth;
  if (!depth.sameSize(W, H) || view.frame.status.size() != N || above_support.size() != N)
    throw std::invalid_argument("fillEnclosedHoles: the view differs in size from the mask");
  HoleFillResult out;
  if (mask.pixels == 0) return out;
  const size_t max_pixels = static_cast<size_t>(settings.max_fraction * static_cast<double>(mask.pixels));
  // Only within the mask's box grown by a pixel: a region reaching its edge is outside the mask.
  int u0 = W, v0 = H, u1 = -1, v1 = -1;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (mask.mask.data[static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u)])
        u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
  if (u1 < 0) return out;
  u0 = std::max(0, u0 - 1), v0 = std::max(0, v0 - 1), u1 = std::min(W - 1, u1 + 1), v1 = std::min(H - 1, v1 + 1);
  // Regions outside the mask, 4-connected, one at a time.
  std::vector<std::uint8_t> seen(N, 0);
  std::vector<std::uint32_t> region, stack;
  for (int sv = v0; sv <= v1; ++sv) {
    for (int su = u0; su <= u1; ++su) {
      const size_t start = static_cast<size_t>(sv) * static_cast<size_t>(W) + static_cast<size_t>(su);
      if (mask.mask.data[start] || seen[start]) continue;
      region.clear();
      stack.assign(1, static_cast<std::uint32_t>(start));
      seen[start] = 1;
      bool enclosed = true;
      float z_min = std::numeric_limits<float>::infinity(), z_max = 0.0f;  // the mask's depths around it
      while (!stack.empty()) {
        const std::uint32_t i = stack.back();
        stack.pop_back();
        region.push_back(i);
        const int u = static_cast<int>(i % static_cast<std::uint32_t>(W)), v = static_cast<int>(i / static_cast<std::uint32_t>(W));
        if (u == u0 || v == v0 || u == u1 || v == v1) enclosed = false;
        const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < u0 || vv < v0 || uu > u1 || vv > v1) continue;
          const size_t j = static_cast<size_t>(vv) * static_cast<size_t>(W) + static_cast<size_t>(uu);
          if (mask.mask.data[j]) {
            if (view.reliable(j) && depth.data[j] > 0.0f) z_min = std::min(z_min, depth.data[j]), z_max = std::max(z_max, depth.data[j]);
          } else if (!seen[j]) {
            seen[j] = 1;
            stack.push_back(static_cast<std::uint32_t>(j));
          }
        }
      }
      if (!enclosed) continue;  // the background around the object, or a region reaching the image's edge
      ++out.holes;
      if (region.size() > max_pixels || !(z_max > 0.0f)) continue;
      size_t measured = 0, consistent = 0;
      const float tolerance = static_cast<float>(settings.depth_tolerance);
      for (const std::uint32_t i : region) {
        if (!view.reliable(i) || !(depth.data[i] > 0.0f)) continue;
        ++measured;
        const float z = depth.data[i];
        consistent += above_support[i] && z >= z_min - tolerance && z <= z_max + tolerance;
      }
      if (static_cast<double>(measured) < settings.min_measured * static_cast<double>(region.size()) ||
          static_cast<double>(consistent) < settings.min_consistent * static_cast<double>(measured))
        continue;
      for (const std::uint32_t i : region) mask.mask.data[i] = 1;
      ++out.filled;
      out.pixels += region.size();
    }
  }
  mask.pixels += out.pixels;
  return out;
}

}  // namespace tactex::perception
