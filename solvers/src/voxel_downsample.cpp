#include <tactex/solvers/normals.hpp>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

namespace tactex::solvers {

namespace {

struct VoxelKey {
  std::int64_t x, y, z;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct VoxelHash {
  size_t operator()(const VoxelKey& k) const {
    // Large odd multipliers (Teschner et al. 2003 style spatial hash), mixed in 64 bits.
    const auto h = static_cast<std::uint64_t>(k.x) * 73856093ULL ^ static_cast<std::uint64_t>(k.y) * 19349663ULL ^
                   static_cast<std::uint64_t>(k.z) * 83492791ULL;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

std::int64_t voxelIndex(float coordinate, double inverse_voxel) {
  constexpr double kLimit = 4.0e18;  // well inside int64
  const double c = std::floor(static_cast<double>(coordinate) * inverse_voxel);
  if (!(std::abs(c) < kLimit)) throw std::invalid_argument("voxelDownsample: point too far out for this voxel size");
  return static_cast<std::int64_t>(c);
}

VoxelKey voxelKey(const Eigen::Vector3f& p, double inverse_voxel) {
  return {voxelIndex(p.x(), inverse_voxel), voxelIndex(p.y(), inverse_voxel), voxelIndex(p.z(), inverse_voxel)};
}

}  // namespace

std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, float voxel) {
  if (!(voxel > 0.0f) || !std::isfinite(voxel))
    throw std::invalid_argument("voxelDownsample: voxel must be positive and finite");
  const double inverse_voxel = 1.0 / static_cast<double>(voxel);
  std::unordered_map<VoxelKey, size_t, VoxelHash> slot_of;  // voxel -> output slot, in order of first occurrence
  slot_of.reserve(points.size());
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) continue;
    const auto [it, inserted] = slot_of.try_emplace(voxelKey(p, inverse_voxel), sums.size());
    if (inserted) {
      sums.emplace_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    sums[it->second] += p.cast<double>();
    ++counts[it->second];
  }
  std::vector<Eigen::Vector3f> out(sums.size());
  for (size_t i = 0; i < sums.size(); ++i) out[i] = (sums[i] / static_cast<double>(counts[i])).cast<float>();
  return out;
}

}  // namespace tactex::solvers
