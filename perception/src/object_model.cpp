#include <tactex/perception/object_model.hpp>

#include <tactex/solvers/correspondence.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

std::string ObjectModelSettings::validate() const {
  if (!(voxel > 0.0)) return "voxel must be positive";
  return "";
}

ObjectModel::ObjectModel(std::string id, int first_state, const ObjectModelSettings& settings)
    : id_(std::move(id)), first_state_(first_state), settings_(settings), T_camera_obj_{Isometry3::Identity()} {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("ObjectModelSettings: " + problem);
  if (first_state < 0) throw std::invalid_argument("ObjectModel: negative first state");
  segment_start_ = first_state;
}

const std::vector<Eigen::Vector3f>& ObjectModel::pointsAt(int state) const {
  for (const Segment& s : archived_)
    if (state >= s.first_state && state <= s.last_state) return s.points;
  return points_;
}

void ObjectModel::restart(int state) {
  if (!points_.empty()) archived_.push_back({segment_start_, state - 1, points_});
  segment_start_ = state;
  points_.clear(), normals_.clear(), sum_points_.clear(), sum_normals_.clear(), sum_colors_.clear();
  colors_.clear(), weights_.clear(), voxel_index_.clear();
}

const Isometry3& ObjectModel::T_camera_obj(int state) const {
  if (!knowsState(state))
    throw std::out_of_range("ObjectModel " + id_ + ": no pose for state " + std::to_string(state));
  return T_camera_obj_[static_cast<size_t>(state - first_state_)];
}

namespace {

/// 21 bits per axis, offset so that +-2 km of voxels fit: a collision-free key.
std::uint64_t voxelKey(const Eigen::Vector3f& p, double voxel) {
  const auto axis = [voxel](float c) {
    const auto k = static_cast<std::int64_t>(std::floor(static_cast<double>(c) / voxel)) + (1 << 20);
    return static_cast<std::uint64_t>(k) & 0x1FFFFFu;
  };
  return axis(p.x()) | (axis(p.y()) << 21) | (axis(p.z()) << 42);
}

}  // namespace

void ObjectModel::insert(int state, const std::vector<Eigen::Vector3f>& points_camera,
                         const std::vector<Eigen::Vector3f>& normals_camera, const std::vector<Rgb8>& colors) {
  if ((!normals_camera.empty() && normals_camera.size() != points_camera.size()) ||
      (!colors.empty() && colors.size() != points_camera.size()))
    throw std::invalid_argument("ObjectModel::insert: normals or colours differ in count from the points");
  const Isometry3 T_obj_camera = T_camera_obj(state).inverse();
  const Eigen::Matrix3f R = T_obj_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_obj_camera.translation().cast<float>();
  for (size_t k = 0; k < points_camera.size(); ++k) {
    if (!points_camera[k].allFinite()) continue;
    const Eigen::Vector3f p = R * points_camera[k] + t;
    const Eigen::Vector3f n = (!normals_camera.empty() && normals_camera[k].allFinite())
                                  ? Eigen::Vector3f(R * normals_camera[k])
                                  : Eigen::Vector3f::Zero();
    const Eigen::Vector3f c = colors.empty() ? Eigen::Vector3f::Zero()
                                             : Eigen::Vector3f(colors[k].r, colors[k].g, colors[k].b);
    const auto [it, fresh] = voxel_index_.try_emplace(voxelKey(p, settings_.voxel), static_cast<std::uint32_t>(points_.size()));
    if (fresh) {
      points_.push_back(p);
      sum_points_.push_back(p);
      normals_.push_back(n.squaredNorm() > 0.0f ? n : Eigen::Vector3f::Constant(NAN));
      sum_normals_.push_back(n);
      colors_.push_back(colors.empty() ? Rgb8{} : colors[k]);
      sum_colors_.push_back(c);
      color_weights_.push_back(colors.empty() ? 0u : 1u);
      weights_.push_back(1);
      continue;
    }
    const std::uint32_t j = it->second;  // a running mean within the voxel
    const std::uint32_t w = ++weights_[j];
    sum_points_[j] += p;
    points_[j] = sum_points_[j] / static_cast<float>(w);
    sum_normals_[j] += n;
    const float len = sum_normals_[j].norm();
    normals_[j] = len > 1e-6f ? Eigen::Vector3f(sum_normals_[j] / len) : Eigen::Vector3f::Constant(NAN);
    if (colors.empty()) continue;  // no colour observed: not black, the colour stays as it was
    sum_colors_[j] += c;
    const Eigen::Vector3f mean = sum_colors_[j] / static_cast<float>(++color_weights_[j]);
    colors_[j] = Rgb8{static_cast<std::uint8_t>(mean.x() + 0.5f), static_cast<std::uint8_t>(mean.y() + 0.5f),
                      static_cast<std::uint8_t>(mean.z() + 0.5f)};
  }
}

void ObjectModel::addTransition(ModelTransition transition, const std::vector<Eigen::Vector3f>& minus_normals,
                                const std::vector<Eigen::Vector3f>& plus_normals, const std::vector<Rgb8>& minus_colors,
                                const std::vector<Rgb8>& plus_colors) {
  if (transition.from_state != lastState())
    throw std::invalid_argument("ObjectModel " + id_ + ": transition from state " + std::to_string(transition.from_state) +
                                " but the model's last state is " + std::to_string(lastState()));
  const int old_state = transition.from_state;
  // Thesis Eq. (3.2): O_n = T O_(n-1) u T C- u C+. In the model's own frame O_(n-1) stays put and the
  // pose chain takes T; C- enters through the old pose, C+ through the new one (Eq. 3.1 either way).
  T_camera_obj_.push_back(transition.T_motion * T_camera_obj_.back());
  if (transition.tracked) {
    insert(old_state, transition.minus, minus_normals, minus_colors);
  } else {  // unknown motion: start again from what the new view shows (C+), keep the old as a segment
    restart(old_state + 1);
  }
  insert(old_state + 1, transition.plus, plus_normals, plus_colors);
  transitions_.push_back(std::move(transition));
}

void ObjectModel::addStillState() { T_camera_obj_.push_back(T_camera_obj_.back()); }

void ObjectModel::keepPoints(const std::vector<bool>& keep) {
  std::vector<std::uint32_t> new_index(points_.size(), std::numeric_limits<std::uint32_t>::max());
  size_t kept = 0;
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!keep[i]) continue;
    new_index[i] = static_cast<std::uint32_t>(kept);
    points_[kept] = points_[i], normals_[kept] = normals_[i], sum_points_[kept] = sum_points_[i];
    sum_normals_[kept] = sum_normals_[i], sum_colors_[kept] = sum_colors_[i], color_weights_[kept] = color_weights_[i];
    colors_[kept] = colors_[i], weights_[kept] = weights_[i];
    ++kept;
  }
  for (auto* v : {&points_, &normals_, &sum_points_, &sum_normals_, &sum_colors_}) v->resize(kept);
  color_weights_.resize(kept), colors_.resize(kept), weights_.resize(kept);
  // The voxel keys stay those the points were inserted under (a running mean may drift off its voxel).
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  for (const auto& [key, i] : voxel_index_)
    if (new_index[i] != std::numeric_limits<std::uint32_t>::max()) index.emplace(key, new_index[i]);
  voxel_index_ = std::move(index);
}

ObjectModel ObjectModel::splitOff(const std::vector<bool>& take, std::string id, double max_distance) {
  if (take.size() != points_.size())
    throw std::invalid_argument("ObjectModel::splitOff: " + std::to_string(take.size()) + " flags for " +
                                std::to_string(points_.size()) + " points");
  ObjectModel other = *this;
  other.id_ = std::move(id);
  std::vector<bool> stay(take.size());
  for (size_t i = 0; i < take.size(); ++i) stay[i] = !take[i];
  keepPoints(stay);
  other.keepPoints(take);
  // Change-set and segment points to the nearer part (obj_0 frame).
  const auto radius = static_cast<float>(max_distance);
  const std::vector<Eigen::Vector3f> none;
  const solvers::NearestNeighborTarget mine(points_, none, radius), theirs(other.points_, none, radius);
  const auto nearer = [&](const Eigen::Vector3f& p_obj) {  // 0: this part, 1: the other, -1: neither
    solvers::TargetPoint a, b;
    const bool in_a = !points_.empty() && mine.find(p_obj, radius, a);
    const bool in_b = !other.points_.empty() && theirs.find(p_obj, radius, b);
    if (!in_a && !in_b) return -1;
    return in_a && (!in_b || a.squared_distance <= b.squared_distance) ? 0 : 1;
  };
  for (size_t k = 0; k < transitions_.size(); ++k) {
    ModelTransition& t = transitions_[k];
    ModelTransition& u = other.transitions_[k];
    const Eigen::Isometry3f T_obj_old = T_camera_obj(t.from_state).inverse().cast<float>();
    const Eigen::Isometry3f T_obj_new = T_camera_obj(t.from_state + 1).inverse().cast<float>();
    const auto share = [&](std::vector<Eigen::Vector3f>& points, std::vector<std::uint32_t>& pixels,
                           std::vector<Eigen::Vector3f>& other_points, std::vector<std::uint32_t>& other_pixels,
                           const Eigen::Isometry3f& T_obj_camera) {
      std::vector<Eigen::Vector3f> p0, p1;
      std::vector<std::uint32_t> i0, i1;
      for (size_t j = 0; j < points.size(); ++j) {
        const int side = nearer(T_obj_camera * points[j]);
        if (side < 0) continue;
        (side == 0 ? p0 : p1).push_back(points[j]);
        if (j < pixels.size()) (side == 0 ? i0 : i1).push_back(pixels[j]);
      }
      points = std::move(p0), pixels = std::move(i0), other_points = std::move(p1), other_pixels = std::move(i1);
    };
    share(t.minus, t.minus_pixels, u.minus, u.minus_pixels, T_obj_old);
    share(t.plus, t.plus_pixels, u.plus, u.plus_pixels, T_obj_new);
  }
  for (size_t k = 0; k < archived_.size(); ++k) {
    std::vector<Eigen::Vector3f> p0, p1;
    for (const Eigen::Vector3f& p : archived_[k].points) {
      const int side = nearer(p);
      if (side >= 0) (side == 0 ? p0 : p1).push_back(p);
    }
    archived_[k].points = std::move(p0);
    other.archived_[k].points = std::move(p1);
  }
  return other;
}

}  // namespace tactex::perception
