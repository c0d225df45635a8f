#include <tactex/perception/model_refinement.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

solvers::MultiViewSettings modelRefinementDefaults() {
  solvers::MultiViewSettings s;
  s.max_correspondence_distance = 0.006;  // m: a few mm of drift over a run of pushes still pairs up
  s.loss_scale = 0.0015;                  // m: about 1.5 sigma of the averaged depth at 0.5-1 m
  s.point_sigma = 0.0015;
  s.max_points_per_view = 300;           // a view holds 1e3-1e4 points; 300 sources per view and pair suffice
                                          // (17 views: 136 pairs, 8e4 residuals)
  s.min_pair_correspondences = 100;
  s.outer_iterations = 8;
  s.solver_iterations = 15;
  s.translation_tolerance = 1e-4;         // m: 0.1 mm and ...
  s.rotation_tolerance = 2e-4;            // rad ... 0.01 deg per outer iteration: far below the depth noise
  return s;
}

std::string ModelRefinementSettings::validate() const {
  if (const std::string p = multiview.validate(); !p.empty()) return p;
  if (!(std::isfinite(prior_sigma) && prior_sigma > 0.0)) return "prior_sigma must be positive and finite";
  if (!(std::isfinite(fallback_rotation_sigma_deg) && fallback_rotation_sigma_deg > 0.0) ||
      !(std::isfinite(fallback_translation_sigma) && fallback_translation_sigma > 0.0))
    return "fallback sigmas must be positive and finite";
  if (min_view_points < 1) return "min_view_points must be at least 1";
  if (!(mask_depth_tolerance > 0.0)) return "mask_depth_tolerance must be positive";
  if (edge_margin < 0) return "edge_margin must not be negative";
  if (normal_window < 1) return "normal_window must be at least 1";
  if (!(normal_max_distance > 0.0)) return "normal_max_distance must be positive";
  if (!(max_curvature > 0.0 && max_curvature <= 1.0 / 3.0)) return "max_curvature must be in (0, 1/3]";
  if (const std::string p = turn_search.validate(); !p.empty()) return "turn_search." + p;
  return "";
}

const char* toString(ModelRefinementStatus status) {
  switch (status) {
    case ModelRefinementStatus::kOk: return "ok";
    case ModelRefinementStatus::kTooFewViews: return "too few views";
    case ModelRefinementStatus::kDisconnected: return "disconnected";
    case ModelRefinementStatus::kFailed: return "failed";
  }
  return "unknown";
}

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// A view's mask of the given pixels.
std::vector<std::uint8_t> maskOf(const Observation& view, const std::vector<std::uint32_t>& pixels) {
  std::vector<std::uint8_t> mask(static_cast<size_t>(view.width()) * static_cast<size_t>(view.height()), 0);
  for (const std::uint32_t i : pixels) mask[i] = 1;
  return mask;
}

/// The object's points at `pixels` of a view, each with the normal of a plane fitted (PCA) to the
/// object's points in its pixel window (`on` marks them) within max_distance in 3D. Points whose
/// neighbourhood is far from planar (smallest eigenvalue over the sum above max_curvature: a corner,
/// the mixed pixels of a silhouette) or too sparse are left out: there the view's own
/// normals (organizedNormals, which average across edges and reach into the background) would bias
/// every point-to-plane residual they enter.
void appendPlanarPoints(const Observation& view, const std::vector<std::uint32_t>& pixels, const std::vector<std::uint8_t>& on,
                        const ModelRefinementSettings& settings, solvers::RefinementView& out) {
  const int W = view.width(), H = view.height(), r = settings.normal_window;
  const float max_d2 = static_cast<float>(settings.normal_max_distance * settings.normal_max_distance);
  for (const std::uint32_t i : pixels) {
    const Eigen::Vector3f& p = view.cloud.points[i];
    if (!p.allFinite()) continue;
    const int u = static_cast<int>(i % static_cast<std::uint32_t>(W)), v = static_cast<int>(i / static_cast<std::uint32_t>(W));
    bool inside = true;  // away from the object's silhouette and the change set's border
    for (int dv = -settings.edge_margin; dv <= settings.edge_margin && inside; ++dv)
      for (int du = -settings.edge_margin; du <= settings.edge_margin && inside; ++du) {
        const int uu = u + du, vv = v + dv;
        inside = uu >= 0 && vv >= 0 && uu < W && vv < H && on[static_cast<size_t>(vv) * static_cast<size_t>(W) + static_cast<size_t>(uu)];
      }
    if (!inside) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int count = 0;
    for (int dv = -r; dv <= r; ++dv)
      for (int du = -r; du <= r; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const size_t j = static_cast<size_t>(vv) * static_cast<size_t>(W) + static_cast<size_t>(uu);
        const Eigen::Vector3f& q = view.cloud.points[j];
        if (!on[j] || !q.allFinite() || (q - p).squaredNorm() > max_d2) continue;
        const Eigen::Vector3d d = (q - p).cast<double>();  // about p: well conditioned
        sum += d;
        outer += d * d.transpose();
        ++count;
      }
    if (count < 6) continue;
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d covariance = outer / count - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
    const double total = eigen.eigenvalues().sum();
    if (!(total > 0.0) || eigen.eigenvalues()(0) > settings.max_curvature * total) continue;
    Eigen::Vector3f n = eigen.eigenvectors().col(0).cast<float>();
    if (n.dot(p) > 0.0f) n = -n;  // towards the camera
    // The point moved onto its window's plane: the depth's static noise and its quantisation steps
    // (terraces fixed to the camera, not to the object) would otherwise bias every pair's alignment.
    out.points.push_back(p + n * n.dot(mean.cast<float>()));
    out.normals.push_back(n);
  }
}

/// The object's points at `pixels` of a view as measured, with the view's own normals (NaN where it
/// has none): the turn search's, which needs the thin curved parts (a mug's handle) that
/// appendPlanarPoints leaves out.
void appendRawPoints(const Observation& view, const std::vector<std::uint32_t>& pixels, solvers::RefinementView& out) {
  for (const std::uint32_t i : pixels) {
    const Eigen::Vector3f& p = view.cloud.points[i];
    if (!p.allFinite()) continue;
    out.points.push_back(p);
    out.normals.push_back(i < view.normals.size() ? view.normals[i] : Eigen::Vector3f::Constant(NAN));
  }
}

template <typename T>
std::vector<T> pick(const std::vector<T>& all, const std::vector<std::uint32_t>& pixels) {
  std::vector<T> out;
  if (all.empty()) return out;
  out.reserve(pixels.size());
  for (const std::uint32_t i : pixels) out.push_back(all[i]);
  return out;
}

void checkObservations(const ObjectModel& model, const std::vector<Observation>& observations, const char* who) {
  if (static_cast<int>(observations.size()) <= model.lastState())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(observations.size()) + " observations for model " +
                                model.id() + " with states up to " + std::to_string(model.lastState()));
  for (const ModelTransition& t : model.transitions()) {
    const size_t pixels = static_cast<size_t>(observations[static_cast<size_t>(t.from_state)].width()) *
                          static_cast<size_t>(observations[static_cast<size_t>(t.from_state)].height());
    for (const auto* set : {&t.minus_pixels, &t.plus_pixels})
      for (const std::uint32_t i : *set)
        if (i >= pixels) throw std::invalid_argument(std::string(who) + ": a change-set pixel outside the view");
  }
}

/// The turn search (turn_search.hpp) at every weak link j (between solver views j - 1 and j), in
/// chain order: the `window` views on each side, in obj_0 at the current poses. A correction moves
/// every view from j on (T_world_view, world = obj_0) and the prior across the link with them;
/// priors among the moved views are unchanged (both ends move alike).
void searchWeakLinks(const std::vector<solvers::RefinementView>& views, const std::vector<bool>& weak_link,
                     const std::vector<int>& view_states, const Eigen::Vector3d& up, const TurnSearchSettings& settings,
                     std::vector<Isometry3>& T_world_view, std::vector<solvers::RelativePosePrior>& priors,
                     std::vector<LinkTurnSearch>& out) {
  const int m = static_cast<int>(views.size()), w = settings.window;
  const auto gather = [&](int first, int last, std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f>& normals) {
    for (int v = std::max(first, 0); v <= std::min(last, m - 1); ++v) {
      const Eigen::Isometry3f T = T_world_view[static_cast<size_t>(v)].cast<float>();
      const solvers::RefinementView& view = views[static_cast<size_t>(v)];
      for (size_t i = 0; i < view.points.size(); ++i) {
        points.push_back(T * view.points[i]);
        normals.push_back(i < view.normals.size() ? Eigen::Vector3f(T.linear() * view.normals[i]) : Eigen::Vector3f::Constant(NAN));
      }
    }
  };
  for (int j = 1; j < m; ++j) {
    if (!weak_link[static_cast<size_t>(j)]) continue;
    std::vector<Eigen::Vector3f> a, a_normals, b, b_normals;
    gather(j - w, j - 1, a, a_normals);
    gather(j, j + w - 1, b, b_normals);
    LinkTurnSearch link;
    link.state = view_states[static_cast<size_t>(j)];
    link.search = searchTurn(a, a_normals, b, b_normals, up, settings);
    if (link.search.corrected) {
      for (int v = j; v < m; ++v) T_world_view[static_cast<size_t>(v)] = link.search.T_correction * T_world_view[static_cast<size_t>(v)];
      for (solvers::RelativePosePrior& p : priors)
        if ((p.a >= j) != (p.b >= j))
          p.T_a_b = T_world_view[static_cast<size_t>(p.a)].inverse() * T_world_view[static_cast<size_t>(p.b)];
    }
    out.push_back(link);
  }
}

}  // namespace

ModelRefinementResult refineModelPoses(const ObjectModel& model, const std::vector<Observation>& observations,
                                       const ModelRefinementSettings& settings, const std::vector<Image<std::uint8_t>>* object_masks,
                                       const Eigen::Vector3d& support_normal_camera) {
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("ModelRefinementSettings: " + p);
  checkObservations(model, observations, "refineModelPoses");
  const auto t0 = std::chrono::steady_clock::now();
  ModelRefinementResult result;
  for (int s = 0; s <= model.lastState(); ++s)
    result.T_camera_obj_sequential.push_back(model.knowsState(s) ? model.T_camera_obj(s) : Isometry3::Identity());
  result.T_camera_obj_refined = result.T_camera_obj_sequential;

  // One view per pose: transition k takes the object from view k to view k + 1. C- of transition k
  // is in the camera frame of its from_state, C+ in that of from_state + 1; the states in between
  // two transitions see the object still, so both change sets of a view describe one pose.
  const std::vector<ModelTransition>& transitions = model.transitions();
  const size_t n = transitions.size() + 1;
  const bool searching = settings.turn_search.enabled && support_normal_camera.norm() > 0.0;
  std::vector<solvers::RefinementView> all(n), raw(n);  // raw: as measured, for the turn search
  std::vector<int> state_of(n, model.firstState());
  for (size_t k = 0; k < transitions.size(); ++k) {
    const ModelTransition& t = transitions[k];
    state_of[k + 1] = t.from_state + 1;
  }
  // A view's points: the object's mask in the view's state when given, else its C+ and C- (pixels
  // of one camera frame when both are of one state). Normals from the same pixels only.
  for (size_t v = 0; v < n; ++v) {
    const size_t state = static_cast<size_t>(state_of[v]);
    if (object_masks && state < object_masks->size() && !(*object_masks)[state].empty()) {
      const Image<std::uint8_t>& mask = (*object_masks)[state];
      const Observation& view = observations[state];
      if (mask.width != view.width() || mask.height != view.height())
        throw std::invalid_argument("refineModelPoses: the object mask of state " + std::to_string(state) + " is not the view's size");
      std::vector<std::uint8_t> on(mask.data.begin(), mask.data.end());
      std::vector<std::uint32_t> pixels;
      for (size_t i = 0; i < on.size(); ++i)
        if (on[i]) pixels.push_back(static_cast<std::uint32_t>(i));
      appendPlanarPoints(view, pixels, on, settings, all[v]);
      if (searching) appendRawPoints(view, pixels, raw[v]);
      continue;
    }
    const ModelTransition* in = v > 0 ? &transitions[v - 1] : nullptr;
    const ModelTransition* out = v < transitions.size() ? &transitions[v] : nullptr;
    if (in) {
      const Observation& view = observations[static_cast<size_t>(in->from_state + 1)];
      std::vector<std::uint8_t> on = maskOf(view, in->plus_pixels);
      if (out && out->from_state == in->from_state + 1)
        for (const std::uint32_t i : out->minus_pixels) on[i] = 1;
      appendPlanarPoints(view, in->plus_pixels, on, settings, all[v]);
      if (searching) appendRawPoints(view, in->plus_pixels, raw[v]);
    }
    if (out) {
      const Observation& view = observations[static_cast<size_t>(out->from_state)];
      std::vector<std::uint8_t> on = maskOf(view, out->minus_pixels);
      if (in && out->from_state == in->from_state + 1)
        for (const std::uint32_t i : in->plus_pixels) on[i] = 1;
      appendPlanarPoints(view, out->minus_pixels, on, settings, all[v]);
      if (searching) appendRawPoints(view, out->minus_pixels, raw[v]);
    }
  }
  // Views too small to hold a pose drop out; a prior then spans the gap (the motions compose).
  std::vector<int> index(n, -1);  // view -> solver index
  std::vector<solvers::RefinementView> views, raw_views;
  std::vector<Isometry3> T_world_view;  // world = obj_0: T_obj_camera(s) = T_camera_obj(s)^-1
  for (size_t v = 0; v < n; ++v) {
    if (v > 0 && static_cast<int>(all[v].points.size()) < settings.min_view_points) continue;  // view 0 is the gauge
    index[v] = static_cast<int>(views.size());
    views.push_back(std::move(all[v]));
    raw_views.push_back(std::move(raw[v]));
    T_world_view.push_back(model.T_camera_obj(state_of[v]).inverse());
    result.view_states.push_back(state_of[v]);
    result.view_points.push_back(views.back().points.size());
  }
  if (views.size() < 2) {
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }

  // Priors: the tracked motions between consecutive kept views. With T_world_v = T_camera_obj(s_v)^-1,
  // T_(k+1)_k = T_world_(k+1)^-1 T_world_k = T_camera_obj(s') T_camera_obj(s)^-1 = T_motion, in the
  // new view's frame, where the ICP's information lives (solvers/icp.hpp: left twist, target frame).
  // Across a dropped view the motions compose; the chain's information is taken as its weakest
  // link's (a lower bound would be (L1^-1 + Ad L2^-1 Ad^T)^-1; the weakest link is close when one
  // dominates, as a tiny change set's does).
  std::vector<solvers::RelativePosePrior> priors;
  // The ICP's J^T W J sums one term per correspondence as if their errors were independent; they are
  // not (one bias moves them all), so it is normalised to one point's worth (its translation block's
  // trace is the weighted count) and scaled by 1 / prior_sigma^2: the shape of the information (its
  // sliding directions stay weak) with the confidence of one point.
  const auto normalised = [&](const Matrix6d& jtj) {
    const double count = jtj.bottomRightCorner<3, 3>().trace();
    return Matrix6d(jtj / (count * settings.prior_sigma * settings.prior_sigma));
  };
  Matrix6d fallback = Matrix6d::Zero();
  const double r = settings.fallback_rotation_sigma_deg * M_PI / 180.0, tr = settings.fallback_translation_sigma;
  fallback.diagonal() << 1 / (r * r), 1 / (r * r), 1 / (r * r), 1 / (tr * tr), 1 / (tr * tr), 1 / (tr * tr);
  size_t from = 0;  // the last kept view
  std::vector<bool> weak_link(views.size(), false);  // per solver view: a relocalized or untracked
                                                     // transition lies between it and the view before
  bool chain_weak = false;
  bool chain_tracked = true;
  Isometry3 T_chain = Isometry3::Identity();
  Matrix6d chain_information = Matrix6d::Zero();
  for (size_t k = 0; k < transitions.size(); ++k) {
    const ModelTransition& t = transitions[k];
    const bool known = t.information.allFinite() && t.information.bottomRightCorner<3, 3>().trace() > 0.0;
    const Matrix6d information = known ? normalised(t.information) : fallback;
    chain_tracked = chain_tracked && t.tracked;
    chain_weak = chain_weak || t.relocalized || !t.tracked;
    T_chain = t.T_motion * T_chain;
    if (k == from || information.trace() < chain_information.trace()) chain_information = information;
    if (index[k + 1] < 0) continue;
    weak_link[static_cast<size_t>(index[k + 1])] = chain_weak || settings.turn_search.every_link;
    if (chain_tracked) {
      priors.push_back({index[k + 1], index[from], T_chain, chain_information});
      ++result.priors;
    }
    from = k + 1;
    chain_tracked = true;
    chain_weak = false;
    T_chain = Isometry3::Identity();
  }
  if (searching)
    searchWeakLinks(raw_views, weak_link, result.view_states, support_normal_camera, settings.turn_search, T_world_view, priors,
                    result.turn_searches);

  result.multiview = solvers::refineMultiView(views, T_world_view, priors, settings.multiview);
  result.view_connected = result.multiview.connected;
  if (result.multiview.status == solvers::RefinementStatus::kFailed) {
    result.status = ModelRefinementStatus::kFailed;
  } else {
    result.status = result.multiview.status == solvers::RefinementStatus::kDisconnected ? ModelRefinementStatus::kDisconnected
                                                                                      : ModelRefinementStatus::kOk;
    // Every state takes the pose of its view; the states of a dropped view keep their tracked pose
    // relative to the nearest kept view before it.
    size_t v = 0, kept = 0;
    for (int s = model.firstState(); s <= model.lastState(); ++s) {
      while (v < transitions.size() && transitions[v].from_state < s) ++v;  // s is in view v
      if (index[v] >= 0) kept = v;
      const Isometry3 T_refined_kept = result.multiview.T_world_view[static_cast<size_t>(index[kept])].inverse();
      const Isometry3& T_sequential_kept = result.T_camera_obj_sequential[static_cast<size_t>(state_of[kept])];
      result.T_camera_obj_refined[static_cast<size_t>(s)] =
          result.T_camera_obj_sequential[static_cast<size_t>(s)] * T_sequential_kept.inverse() * T_refined_kept;
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

ObjectModel rebuildModel(const ObjectModel& model, const std::vector<Isometry3>& T_camera_obj,
                         const std::vector<Observation>& observations) {
  checkObservations(model, observations, "rebuildModel");
  if (static_cast<int>(T_camera_obj.size()) <= model.lastState())
    throw std::invalid_argument("rebuildModel: " + std::to_string(T_camera_obj.size()) + " poses for model " + model.id() +
                                " with states up to " + std::to_string(model.lastState()));
  if (model.transitions().empty() && model.size() > 0)
    throw std::invalid_argument("rebuildModel: model " + model.id() + " holds points no transition made");
  ObjectModel rebuilt(model.id(), model.firstState(), model.settings());
  rebuilt.movable = model.movable;
  size_t k = 0;
  for (int s = model.firstState(); s < model.lastState(); ++s) {
    if (k >= model.transitions().size() || model.transitions()[k].from_state != s) {
      rebuilt.addStillState();
      continue;
    }
    ModelTransition t = model.transitions()[k++];
    const Observation& P = observations[static_cast<size_t>(s)];
    const Observation& Q = observations[static_cast<size_t>(s + 1)];
    // The rebuilt chain starts at identity, as every model does: only the motions count.
    t.T_motion = T_camera_obj[static_cast<size_t>(s + 1)] * T_camera_obj[static_cast<size_t>(s)].inverse();
    rebuilt.addTransition(t, pick(P.normals, t.minus_pixels), pick(Q.normals, t.plus_pixels), pick(P.cloud.colors, t.minus_pixels),
                          pick(Q.cloud.colors, t.plus_pixels));
  }
  return rebuilt;
}

}  // namespace tactex::perception
