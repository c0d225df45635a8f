#pragma once
// The Stanford bunny range scans of $TACTEX_DATA_DIR/real/bunny for the ICP data tests and the ICP
// benchmark. tactex::loadMesh cannot read them (they hold no faces, only a vertex list and a
// range_grid, and assimp keeps only triangles); readPointsPly reads the vertex list.

#include <tactex/models/pose.hpp>
#include <tactex/models/ply_io.hpp>
#include <tactex/models/scan_conf.hpp>
#include <tactex/solvers/normals.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <string>
#include <vector>

namespace tactex::test {

/// The vertices of a Stanford scan PLY (InputError naming the file when it cannot be read).
inline std::vector<Eigen::Vector3f> readStanfordScan(const std::string& path) { return readPointsPly(path).points; }

/// T_000_scan (maps scan points into bun000's frame) for `scan` (e.g. "bun045.ply") from bun.conf.
inline Isometry3 stanfordPose(const std::string& conf_path, const std::string& scan) {
  for (const ConfScan& s : readScanConf(conf_path))
    if (s.file == scan) return s.T_conf_scan;
  throw std::runtime_error(conf_path + ": no bmesh line for " + scan);
}

/// The registration problem of the ICP data test and benchmark: Stanford bun045 (source) onto bun000
/// (target), both voxel-downsampled at 2 mm, with PCA normals (1 cm, at most 30 neighbours) on both
/// (the target's for point-to-plane; the source's only for libraries that want them), and the truth
/// from bun.conf.
struct BunnyPair {
  std::vector<Eigen::Vector3f> source, target;
  std::vector<Eigen::Vector3f> source_normals, target_normals;
  Isometry3 T_true = Isometry3::Identity();     // T_000_045 = T_target_source
  Eigen::Vector3d source_centroid = Eigen::Vector3d::Zero();  // where translation errors are measured
  /// The start of the fine (1 cm, 5 mm) registration: the truth, off by 3 deg about (1, -1, 2) through
  /// the source centroid and by (3, -2, 2) mm (the raw scans are 34 deg / 35 mm apart, beyond a 1 cm
  /// gate: from the identity a coarse-to-fine schedule from 5 cm is needed).
  Isometry3 T_initial = Isometry3::Identity();

  struct Error {
    double rotation_deg;
    double translation_mm;  // at the source centroid
  };
  Error error(const Isometry3& T_target_source) const {
    const double deg = rotationAngle(T_target_source.linear(), T_true.linear()) * 180.0 / 3.14159265358979323846;
    return {deg, 1e3 * (T_target_source * source_centroid - T_true * source_centroid).norm()};
  }
};

inline BunnyPair loadBunnyPair(const std::string& data_dir) {
  const std::string folder = data_dir + "/real/bunny/";
  BunnyPair pair;
  pair.source = solvers::voxelDownsample(readStanfordScan(folder + "bun045.ply"), 0.002f);
  pair.target = solvers::voxelDownsample(readStanfordScan(folder + "bun000.ply"), 0.002f);
  // Turned towards a viewpoint 1 m along +z (the sign does not enter point-to-plane).
  const Eigen::Vector3f viewpoint(0.0f, 0.0f, 1.0f);
  pair.source_normals = solvers::estimateNormals(pair.source, 0.01f, 30, viewpoint);
  pair.target_normals = solvers::estimateNormals(pair.target, 0.01f, 30, viewpoint);
  pair.T_true = stanfordPose(folder + "bun.conf", "bun000.ply").inverse() * stanfordPose(folder + "bun.conf", "bun045.ply");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : pair.source) sum += p.cast<double>();
  pair.source_centroid = sum / static_cast<double>(pair.source.size());
  const Eigen::Vector3d c = pair.source_centroid;
  Isometry3 offset = Isometry3::Identity();  // source frame: turn about c, then shift
  offset.linear() = Eigen::AngleAxisd(3.0 * 3.14159265358979323846 / 180.0, Eigen::Vector3d(1.0, -1.0, 2.0).normalized())
                        .toRotationMatrix();
  offset.translation() = c - offset.linear() * c + Eigen::Vector3d(0.003, -0.002, 0.002);
  pair.T_initial = pair.T_true * offset;
  return pair;
}

}  // namespace tactex::test
