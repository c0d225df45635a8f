#include <tactex/experiments/explorer.hpp>
#include <tactex/models/capture_replay.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/planning/collision.hpp>
#include <tactex/planning/push_geometry.hpp>
#include <tactex/planning/scene_problem.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

namespace tactex::experiments {

const char* toString(StopReason reason) {
  switch (reason) {
    case StopReason::kRotation: return "rotation";
    case StopReason::kNoGrowth: return "no_growth";
    case StopReason::kBudget: return "budget";
    case StopReason::kStuck: return "stuck";
    case StopReason::kNoPlan: return "no_plan";
    case StopReason::kNotMovable: return "not_movable";
    case StopReason::kNotPushable: return "not_pushable";
    case StopReason::kManipulatorFailed: return "manipulator_failed";
    case StopReason::kCaptureEnd: return "capture_end";
  }
  return "?";
}

const char* toString(ExploreStatus status) {
  switch (status) {
    case ExploreStatus::kOk: return "ok";
    case ExploreStatus::kNoPlane: return "no_plane";
    case ExploreStatus::kNoCandidates: return "no_candidates";
  }
  return "?";
}

PlanarMotion planarMotion(const Isometry3& T_motion_camera, const Isometry3& T_world_camera, const Vec3& c) {
  const Isometry3 T = T_world_camera * T_motion_camera * T_world_camera.inverse();
  const Vec3 moved = T * c - c;
  return {moved.x(), moved.y(), yawOf(T)};
}

Isometry3 supportFrame(const perception::Plane& plane, const Isometry3& T_wc) {
  // The plane in the world frame: n_w = R_wc n_c, d_w = d_c - n_w . t_wc.
  const Vec3 n_world = T_wc.linear() * plane.normal;
  const double d_world = plane.d - n_world.dot(T_wc.translation());
  return planning::planeFrame(n_world, d_world, Vec3::UnitX());
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kDepthScale = 0.001;  // m per unit: what the run's capture stores (CaptureWriter's default)

/// A push planned in the plane frame, in the world frame. The plane frame's x is the world's x
/// projected on the perceived support, so the two differ by the plane's small tilt only.
PushAction toWorld(PushAction a, const Isometry3& T_world_plane) {
  const auto point = [&](const Vec2& p) { return Vec2((T_world_plane * Vec3(p.x(), p.y(), 0.0)).head<2>()); };
  const auto vector = [&](const Vec2& v) { return Vec2((T_world_plane.linear() * Vec3(v.x(), v.y(), 0.0)).head<2>()); };
  const Vec2 x_axis = vector(Vec2::UnitX());
  const double yaw = std::atan2(x_axis.y(), x_axis.x());
  a.contact = point(a.contact);
  a.direction = vector(a.direction).normalized();
  a.center = point(a.center);
  for (GripperWaypoint& w : a.waypoints) {
    const Vec2 p = point(Vec2(w.x, w.y));
    w = {p.x(), p.y(), w.yaw + yaw};
  }
  return a;
}


std::vector<Eigen::Vector3f> posed(const perception::ObjectModel& m, int state) {
  const Eigen::Isometry3f T = m.T_camera_obj(state).cast<float>();
  std::vector<Eigen::Vector3f> out;
  out.reserve(m.pointsAt(state).size());
  for (const Eigen::Vector3f& p : m.pointsAt(state)) out.push_back(T * p);
  return out;
}

class Explorer {
 public:
  Explorer(Sensor& sensor, Manipulator& manipulator, const ExploreSettings& settings, const ExploreRecorder& recorder)
      : sensor_(sensor), manipulator_(manipulator), settings_(settings), recorder_(recorder), camera_(sensor.camera()),
        robot_(manipulator.robot()), tracker_(std::make_shared<perception::SceneTracker>(camera_, settings.trackerSettings())) {
    geometry_ = settings.planning.push;
    geometry_.finger_radius = robot_.gripper.finger_radius;
    geometry_.finger_gap = robot_.gripper.finger_gap;
    planner_ = planning::makePlanner(settings.planning.planner);
    result_.T_world_camera = camera_.T_world_camera;
  }

  ExploreResult run() {
    const auto t0 = Clock::now();
    const perception::PlaneFitResult& plane = tracker_->start(senseState(0));
    result_.tracker = tracker_;
    if (plane.status != perception::PlaneFitStatus::kOk) {
      result_.status = ExploreStatus::kNoPlane;
      return finish(t0);
    }
    const Isometry3& T_wc = camera_.T_world_camera;
    result_.T_world_plane = supportFrame(plane.plane, T_wc);
    T_camera_plane_ = T_wc.inverse() * result_.T_world_plane;

    perception::CandidateResult first = tracker_->candidates();
    perception::markReachable(first, T_wc, robot_);
    for (const perception::Candidate& c : first.candidates)
      if (!c.reachable) result_.unreachable.push_back(c.id);
    if (first.candidates.empty()) result_.status = ExploreStatus::kNoCandidates;

    while (static_cast<int>(result_.objects.size()) < settings_.explore.max_objects) {
      // The second of two touching objects that one push moved apart (split_motions) is explored
      // before the next candidate: it has its model, no initial push is needed.
      if (const std::string id = unexploredModel(); !id.empty()) {
        ExploredObject o;
        o.id = id;
        o.first_state = model(id)->transitions().front().from_state + 1;
        o.model_sizes.push_back(model(id)->size());
        result_.objects.push_back(o);
        followModel(static_cast<int>(result_.objects.size()) - 1);
        continue;
      }
      perception::CandidateResult candidates = currentCandidates();
      const int next = nearestUnknown(candidates);
      if (next < 0) break;
      exploreCandidate(candidates, next);
    }
    return finish(t0);
  }

 private:
  ExploreResult finish(Clock::time_point t0) {
    result_.wall_seconds = since(t0);
    return std::move(result_);
  }

  int state() const { return static_cast<int>(tracker_->observations().size()) - 1; }

  perception::Observation senseState(int state) {
    auto t = Clock::now();
    std::vector<RgbdFrame> frames = sensor_.sense(settings_.explore.frames);
    for (RgbdFrame& f : frames) quantizeDepth(f, kDepthScale);  // as the run's capture stores it
    if (recorder_.sensed) recorder_.sensed(state, frames);
    for (RgbdFrame& f : frames) {  // ground truth is for the record only
      f.instance = {};
      f.depth_ground_truth = {};
    }
    result_.seconds.sensing += since(t);
    t = Clock::now();
    std::vector<const RgbdFrame*> pointers;
    for (const RgbdFrame& f : frames) pointers.push_back(&f);
    perception::Observation o = perception::observe(pointers, camera_, state, settings_.filter);
    result_.seconds.perception += since(t);
    return o;
  }

  /// The candidates of the current view, reachability marked.
  perception::CandidateResult currentCandidates() const {
    const perception::Observation& view = tracker_->observations().back();
    perception::CandidateResult c = perception::findCandidates(view.cloud, tracker_->plane().plane,
                                                               settings_.perception.candidates, nullptr, &tracker_->plane().inliers);
    perception::markReachable(c, camera_.T_world_camera, robot_);
    return c;
  }

  /// The reachable candidate nearest the robot's base that is neither a known model (on its
  /// projected mask) nor one that could not be pushed; -1 when none is left.
  int nearestUnknown(const perception::CandidateResult& candidates) const {
    const int s = state();
    const perception::Observation& view = tracker_->observations().back();
    Image<std::uint8_t> known(view.width(), view.height(), 0);
    for (const perception::ObjectModel& m : tracker_->models()) {
      if (m.size() == 0 || !m.knowsState(s)) continue;
      // Known: explored, or found not movable. A fragment some other push made (a neighbour
      // knocked) does not make its object known: its candidate gets its initial push, and the
      // change sets then grow that fragment's model.
      bool explored = !m.movable;
      for (const ExploredObject& o : result_.objects) explored = explored || o.id == m.id();
      if (!explored) continue;
      const Image<std::uint8_t> mask = tracker_->projectedMask(m, s).mask;
      for (size_t i = 0; i < known.size(); ++i) known.data[i] |= mask.data[i];
    }
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < candidates.candidates.size(); ++k) {
      const perception::Candidate& c = candidates.candidates[k];
      if (!c.reachable) continue;
      size_t on = 0;
      for (const size_t i : c.pixels) on += known.data[i] != 0;
      if (static_cast<double>(on) > settings_.explore.known_overlap * static_cast<double>(c.pixels.size())) continue;
      bool tried = false;
      for (const Vec3& t : tried_) tried = tried || (t - c.centroid).norm() < settings_.explore.tried_distance;
      if (tried) continue;
      const Vec3 p = camera_.T_world_camera * c.centroid;
      const double d = (p.head<2>() - robot_.base).norm();
      if (d < best_distance) best_distance = d, best = static_cast<int>(k);
    }
    return best;
  }

  /// Executes `action`, senses the next state and updates the tracker; fills the step. False when
  /// the push was not executed (refused or failed: then no state was added).
  bool pushAndSense(ExploreStep& step, const std::optional<Eigen::Vector3d>& pushed_camera) {
    step.from_state = state();
    auto t = Clock::now();
    ExecutionReport report;
    try {
      report = manipulator_.execute(step.action);
    } catch (const CannotContinue&) {
      throw;
    } catch (const InputError& e) {
      step.physics_seconds = since(t);
      step.status = std::string("refused: ") + e.what();
      return false;
    } catch (const std::runtime_error& e) {
      step.physics_seconds = since(t);
      step.status = std::string("failed: ") + e.what();
      failed_ = true;
      return false;
    }
    step.physics_seconds = since(t);
    result_.seconds.physics += step.physics_seconds;
    step.executed = true;
    step.status = toString(report.status);
    step.detail = report.detail;
    step.action.landed = report.landed;
    step.action.executed = true;
    step.action.status = report.status;
    step.action.gripper_path = report.gripper_path;
    if (recorder_.pushed) recorder_.pushed(step.from_state, step.action);
    const double sensing_before = result_.seconds.sensing, perception_before = result_.seconds.perception;
    perception::Observation next = senseState(step.from_state + 1);
    t = Clock::now();
    step.report = tracker_->step(std::move(next), pushed_camera);
    result_.seconds.perception += since(t);
    step.sensing_seconds = result_.seconds.sensing - sensing_before;
    step.perception_seconds = result_.seconds.perception - perception_before;
    step.moved_model = step.report.outcome == perception::StepOutcome::kMoved ? step.report.model : "";
    step.tracked = !step.moved_model.empty() && step.report.tracking.status == perception::TrackingStatus::kOk;
    return true;
  }

  const perception::ObjectModel* model(const std::string& id) const {
    for (const perception::ObjectModel& m : tracker_->models())
      if (m.id() == id) return &m;
    return nullptr;
  }

  /// The planning problem of model `id` where it stands now (plane frame); footprint status not
  /// ok when its points give none.
  planning::PlanningProblem problemNow(const std::string& id, double& top) const {
    const int s = state();
    const perception::ObjectModel& m = *model(id);
    const std::vector<Eigen::Vector3f> points = posed(m, s);
    planning::PlanningProblem p;
    std::vector<Vec2> own = planning::projectToPlane(points, T_camera_plane_);
    if (const auto felt = felt_.find(id); felt != felt_.end()) {  // where the fingers landed on it
      const Eigen::Isometry3f T = m.T_camera_obj(s).cast<float>();
      std::vector<Eigen::Vector3f> touched;
      for (const Eigen::Vector3f& q : felt->second) touched.push_back(T * q);
      for (const Vec2& q : planning::projectToPlane(touched, T_camera_plane_)) own.push_back(q);
    }
    p.object = planning::computeFootprint(own, settings_.planning.footprint);
    const Isometry3 T_plane_camera = T_camera_plane_.inverse();
    top = 0.0;
    for (const Eigen::Vector3f& q : points) top = std::max(top, (T_plane_camera * q.cast<double>()).z());
    planning::SceneObstacles scene =
        planning::sceneObstacles(tracker_->observations().back().cloud, T_camera_plane_, own, settings_.planning.obstacles);
    p.table = std::move(scene.support);
    // The start must be admissible: what lies within the object's own footprint (grown by the
    // planner's clearance) is the object itself or a neighbour's model overlapping it by its error,
    // never room the object could leave. Obstacle points there are dropped, and so are other
    // models' hulls that overlap it (their scene points still count).
    std::vector<Vec2> grown;
    if (p.object.status == planning::FootprintStatus::kOk) {
      const double margin = settings_.planning.planner.clearance + 0.002;
      for (size_t k = 0; k < p.object.hull.size(); ++k) grown.push_back(p.object.hull[k] + margin * p.object.normals[k]);
      for (size_t k = 0; k < p.object.hull.size(); ++k)
        grown.push_back(p.object.hull[(k + 1) % p.object.hull.size()] + margin * p.object.normals[k]);
      grown = convexHull(grown);
    }
    for (const Vec2& q : scene.points)
      if (grown.empty() || !planning::pointInPolygon(grown, q)) p.obstacle_points.push_back(q);
    for (const perception::ObjectModel& other : tracker_->models()) {
      if (other.id() == id || other.size() == 0 || !other.knowsState(s)) continue;
      const Polygon2 hull = convexHull(planning::projectToPlane(posed(other, s), T_camera_plane_));
      if (hull.size() < 3) continue;
      if (!grown.empty() && polygonDistance(hull, p.object.hull) <= 0.0) continue;
      p.obstacle_polygons.push_back(hull);
    }
    const Vec3 base = T_camera_plane_.inverse() * (camera_.T_world_camera.inverse() * Vec3(robot_.base.x(), robot_.base.y(), 0.0));
    p.reach = {base.head<2>(), robot_.reach_min, robot_.reach_max};
    return p;
  }

  /// Where the fingers push: height_fraction of the object's height, within [min, max], and low
  /// enough not to tip it (tip_fraction of half its depth along the push).
  double pushHeight(double top, double depth) const {
    const PlanningSection& p = settings_.planning;
    const double h = std::min({p.height_fraction * top, p.max_height, p.tip_fraction * 0.5 * depth});
    return std::max(h, p.min_height);
  }

  static double extentAlong(const std::vector<Vec2>& hull, const Vec2& direction) {
    if (hull.empty() || !(direction.norm() > 0.0)) return 0.0;
    const Vec2 d = direction.normalized();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec2& p : hull) lo = std::min(lo, p.dot(d)), hi = std::max(hi, p.dot(d));
    return hi - lo;
  }

  Vec2 worldPoint(const Vec2& plane_xy) const {
    return (result_.T_world_plane * Vec3(plane_xy.x(), plane_xy.y(), 0.0)).head<2>();
  }

  /// After an executed step aimed at object `o`: its bookkeeping. True when the push moved it and
  /// was tracked (progress).
  bool account(ExploredObject& o, ExploreStep& step) {
    ++o.pushes;
    if (step.action.landed && !o.id.empty()) feelLanding(o.id, step);
    if (!step.moved_model.empty() && step.moved_model != o.id)
      result_.warnings.push_back("the push after state " + std::to_string(step.from_state) + " aimed at " + o.id + " moved " +
                                 step.moved_model);
    if (!step.report.split_model.empty()) {  // two objects in one candidate: the second is explored later
      split_models_.push_back(step.report.split_model);
      result_.warnings.push_back("the push after state " + std::to_string(step.from_state) + " showed two objects in " +
                                 (o.id.empty() ? step.report.model : o.id) + ": " + step.report.split_model + " modelled apart");
    }
    for (const perception::StepReport::OtherMotion& other : step.report.also_moved)
      result_.warnings.push_back("the push after state " + std::to_string(step.from_state) + " aimed at " + o.id + " also moved " +
                                 other.model + (other.tracked ? " (tracked apart)" : " (its motion unknown: its model restarts)"));
    const perception::ObjectModel* m = model(o.id);
    if (!step.action.landed) o.model_sizes.push_back(m ? m->size() : 0);  // a landing saw nothing new: not in the growth window
    if (step.moved_model != o.id || !step.tracked) return false;
    const Vec3 c(step.footprint_centre.x(), step.footprint_centre.y(), result_.T_world_plane.translation().z());
    step.perceived = planarMotion(step.report.tracking.T_motion, camera_.T_world_camera, c);
    o.rotation_deg += std::abs(step.perceived.dtheta) * 180.0 / M_PI;
    return true;
  }

  /// The fingers came down on something (tactile exploration in the literal sense): where they
  /// were to come down, the object stands. The fingers that were over the object join the model's
  /// footprint (in its own frame, so they move with it); the next plan's contacts lie beyond them.
  /// A finger that lands overlaps the object somewhere on its disc, not necessarily under its
  /// centre: what joins is the disc's point nearest the object's centre (the centre would widen
  /// the footprint by up to a radius, and the next turn's finger, placed a radius off that face,
  /// would pass the object by). With one finger on the object (fingers == 1) only that one, the
  /// finger nearer the centre, joins; the other was held out beside it. A finger landing again
  /// where one landed before adds the disc's centre, then its far edge.
  void feelLanding(const std::string& id, const ExploreStep& step) {
    const perception::ObjectModel* m = model(id);
    if (!m || !m->knowsState(step.from_state)) return;
    const std::vector<GripperWaypoint> path = gripperWaypoints(step.action, geometry_.finger_radius, 0.01);
    if (path.empty()) return;
    const GripperWaypoint& w = path.front();
    const Vec2 across(-std::sin(w.yaw), std::cos(w.yaw));
    const double offset = 0.5 * geometry_.finger_gap + geometry_.finger_radius;
    const Isometry3 T_obj_camera = m->T_camera_obj(step.from_state).inverse() * camera_.T_world_camera.inverse();
    const Vec2& centre = step.footprint_centre;  // world xy
    std::vector<Vec2> fingers;
    for (const double side : {-1.0, 1.0}) fingers.push_back(Vec2(w.x, w.y) + side * offset * across);
    if (step.fingers == 1) {
      const Vec2 nearer = (fingers[0] - centre).norm() <= (fingers[1] - centre).norm() ? fingers[0] : fingers[1];
      fingers = {nearer};
    }
    std::vector<Eigen::Vector3f>& felt = felt_[id];
    for (const Vec2& f : fingers) {
      const Vec2 inward = centre - f;
      const double reach = inward.norm();
      // Landed where fingers landed before (within a radius of an earlier felt point): the object
      // reaches farther under the disc than its nearest point. The second landing there adds the
      // disc's centre, a third and later its far edge, so a plan is never repeated as it was.
      const Eigen::Vector3f at_centre = (T_obj_camera * Vec3(f.x(), f.y(), step.action.height)).cast<float>();
      int before = 0;
      for (const Eigen::Vector3f& q : felt)
        if ((q - at_centre).norm() <= 1.5 * geometry_.finger_radius) ++before;
      const double toward = before == 0 ? 1.0 : (before == 1 ? 0.0 : -1.0);  // radii towards the object's centre
      const Vec2 xy = reach > geometry_.finger_radius ? Vec2(f + toward * geometry_.finger_radius * inward / reach) : centre;
      felt.push_back((T_obj_camera * Vec3(xy.x(), xy.y(), step.action.height)).cast<float>());
    }
    ++landings_[id];
  }

  std::optional<StopReason> stopRule(const ExploredObject& o) const {
    const ExploreLoopSettings& e = settings_.explore;
    if (e.stop_rotation_deg > 0.0 && o.rotation_deg >= e.stop_rotation_deg) return StopReason::kRotation;
    const size_t n = o.model_sizes.size(), w = static_cast<size_t>(e.growth_window);
    if (w > 0 && n > w && static_cast<double>(o.model_sizes[n - 1]) <= (1.0 + e.min_growth) * static_cast<double>(o.model_sizes[n - 1 - w]))
      return StopReason::kNoGrowth;
    if (o.pushes >= e.max_pushes) return StopReason::kBudget;
    return std::nullopt;
  }

  void exploreCandidate(const perception::CandidateResult& candidates, int index) {
    ExploredObject o;
    const perception::Candidate& c = candidates.candidates[static_cast<size_t>(index)];
    o.candidate = c.id;
    const int object_index = static_cast<int>(result_.objects.size());

    // The initial push (thesis Sec. 4.2): only this candidate may be chosen.
    perception::CandidateResult only = candidates;
    for (size_t k = 0; k < only.candidates.size(); ++k) only.candidates[k].reachable = static_cast<int>(k) == index;
    const perception::InitialPushResult initial =
        perception::initialPush(tracker_->observations().back().cloud, tracker_->plane().plane, only, camera_.T_world_camera,
                                settings_.perception.initial_push);
    ExploreStep step;
    step.object = object_index;
    step.kind = "initial";
    if (initial.status != perception::InitialPushStatus::kOk) {
      step.from_state = state();
      step.status = std::string("not pushed: ") + perception::toString(initial.status);
      tried_.push_back(c.centroid);
      o.movable = false;
      o.stop_reason = StopReason::kNotPushable;
      return addObject(std::move(o), std::move(step));
    }
    step.action = initial.action;
    step.has_action = true;
    step.planned = {initial.action.direction.x() * initial.action.distance, initial.action.direction.y() * initial.action.distance, 0.0};
    step.footprint_centre = (camera_.T_world_camera * c.centroid).head<2>();
    const Eigen::Vector3d pushed_camera =
        camera_.T_world_camera.inverse() * Vec3(initial.action.contact.x(), initial.action.contact.y(), initial.action.height);
    if (!pushAndSense(step, pushed_camera)) {
      tried_.push_back(c.centroid);
      o.movable = false;
      o.stop_reason = failed_ ? StopReason::kManipulatorFailed : StopReason::kNotPushable;
      failed_ = false;
      return addObject(std::move(o), std::move(step));
    }
    o.id = step.report.model;
    o.first_state = state();
    if (step.report.outcome == perception::StepOutcome::kNothingMoved) {
      ++o.pushes;
      o.movable = false;
      o.stop_reason = StopReason::kNotMovable;
      if (o.id.empty()) tried_.push_back(c.centroid);  // no model was made of it: remember where it stands
      return addObject(std::move(o), std::move(step));
    }
    // The push moved a model explored before (its candidate looked unknown: the model had restarted
    // small after an untracked push): that object's exploration goes on, in its own entry.
    for (size_t k = 0; k < result_.objects.size(); ++k) {
      ExploredObject& earlier = result_.objects[k];
      if (earlier.id.empty() || earlier.id != o.id) continue;
      step.object = static_cast<int>(k);
      account(earlier, step);
      record(std::move(step));
      if (stopRule(earlier)) {  // its budget is spent: this candidate is not to be tried again
        tried_.push_back(c.centroid);
        return;
      }
      return followModel(static_cast<int>(k));
    }
    account(o, step);
    result_.objects.push_back(o);
    record(std::move(step));
    followModel(object_index);
  }

  /// A model split off by a push (split_motions, split_parts) of at least explore.min_model_points that no
  /// object entry has explored yet.
  std::string unexploredModel() const {
    for (const perception::ObjectModel& m : tracker_->models()) {
      if (!m.movable || m.size() < static_cast<size_t>(settings_.explore.min_model_points) || !m.knowsState(state())) continue;
      if (std::find(split_models_.begin(), split_models_.end(), m.id()) == split_models_.end()) continue;
      bool explored = false;
      for (const ExploredObject& o : result_.objects) explored = explored || o.id == m.id();
      if (!explored) return m.id();
    }
    return "";
  }

  /// Plan -> translate -> sense -> update -> rotate -> sense -> update, until a rule ends the object.
  void followModel(int object_index) {
    const auto landingsOf = [&]() {
      const auto it = landings_.find(result_.objects[static_cast<size_t>(object_index)].id);
      return it == landings_.end() ? 0 : it->second;
    };
    int stuck = 0, counted_landings = landingsOf();  // an object's exploration may resume (its landings so far are old)
    std::optional<StopReason> stop;
    while (!(stop = stopRule(result_.objects[static_cast<size_t>(object_index)]))) {
      const Progress progress = planAndPush(object_index);
      if (failed_) {
        stop = StopReason::kManipulatorFailed;
        failed_ = false;
        break;
      }
      if (progress == Progress::kNoPlan) {  // no plan now is no plan next time: nothing changed in between
        stop = StopReason::kNoPlan;
        break;
      }
      // A push whose fingers landed on the object taught where it stands (feelLanding): not stuck,
      // up to max_landings of them.
      const int landings = landingsOf();
      if (progress == Progress::kMoved || (landings > counted_landings && landings <= settings_.explore.max_landings)) stuck = 0;
      else ++stuck;
      counted_landings = landings;
      if (stuck >= settings_.explore.max_stuck_pushes) {
        stop = StopReason::kStuck;
        break;
      }
    }
    ExploredObject& me = result_.objects[static_cast<size_t>(object_index)];
    me.stop_reason = *stop;
    if (const perception::ObjectModel* m = model(me.id)) me.movable = m->movable;
    if (settings_.refine.enabled && me.movable && model(me.id)) refine(me);
  }

  void refine(ExploredObject& o) {
    refineExploredObject(*tracker_, o, settings_.refine);
    result_.seconds.refinement += o.refinement.seconds;
  }

  void addObject(ExploredObject o, ExploreStep step) {
    result_.objects.push_back(std::move(o));
    record(std::move(step));
  }

  void record(ExploreStep step) {
    result_.objects[static_cast<size_t>(step.object)].steps.push_back(static_cast<int>(result_.steps.size()));
    result_.steps.push_back(std::move(step));
  }

  enum class Progress { kMoved, kNotMoved, kNoPlan };

  /// One plan and its two pushes: kMoved when at least one of them moved the object and was tracked.
  Progress planAndPush(int object_index) {
    ExploredObject& object = result_.objects[static_cast<size_t>(object_index)];  // objects do not grow meanwhile
    const auto t = Clock::now();
    double top = 0.0;
    const planning::PlanningProblem problem = problemNow(object.id, top);
    ExploreStep translate;
    translate.object = object_index;
    translate.kind = "translate";
    translate.from_state = state();
    translate.footprint_centre = worldPoint(problem.object.centre);
    planning::PlanResult plan;
    if (problem.object.status != planning::FootprintStatus::kOk) {
      translate.plan_status = std::string("footprint ") + planning::toString(problem.object.status);
    } else if (const std::string bad = problem.validate(); !bad.empty()) {
      translate.plan_status = "problem: " + bad;
    } else {
      const planning::SceneCollision collision(problem);
      plan = planner_->plan(planning::PotentialField(problem, settings_.planning.planner), collision);
      const planning::Configuration start{problem.object.centre.x(), problem.object.centre.y(), 0.0};
      const double start_clearance = collision.signedDistance(start);
      if (plan.status == planning::PlanStatus::kStartInvalid && start_clearance > 0.001 && collision.inReach(start)) {
        // Pushed against a neighbour, the object stands closer to it than the planner's clearance
        // (but does not touch it): plan again with half the clearance it has.
        planning::PlannerSettings closer = settings_.planning.planner;
        closer.clearance = std::min(closer.clearance, 0.5 * start_clearance);
        plan = planning::makePlanner(closer)->plan(planning::PotentialField(problem, closer), collision);
        translate.plan_status = std::string(planning::toString(plan.status)) + " (clearance " +
                                std::to_string(closer.clearance * 1e3) + " mm)";
      } else {
        translate.plan_status = planning::toString(plan.status);
      }
      if (plan.status == planning::PlanStatus::kStartInvalid)  // why, for the trace
        translate.status = "not pushed: the start is inadmissible (FCL clearance " + std::to_string(start_clearance * 1e3) +
                           " mm, in reach " + (collision.inReach(start) ? "yes" : "no") + ")";
      if (plan.status == planning::PlanStatus::kOk) {
        const Vec2 translation(plan.goal.x - plan.start.x, plan.goal.y - plan.start.y);
        geometry_.height = pushHeight(top, extentAlong(problem.object.hull, translation));
        planning::TranslationalPush push = planning::translationalPush(problem.object, translation, geometry_);
        double clearance = push.ok ? planning::gripperClearance(push.action, geometry_, collision) : 0.0;
        if (push.ok && push.one_finger && clearance < 0.0) {
          // One finger pushes a narrow footprint: the other one may have room on the other side.
          planning::TranslationalPush other = planning::translationalPush(problem.object, translation, geometry_, -1.0);
          if (other.ok && other.one_finger) {
            push = std::move(other);
            clearance = planning::gripperClearance(push.action, geometry_, collision);
          }
        }
        if (!push.ok) {
          translate.status = "not pushed: " + push.why;
        } else if (clearance < 0.0) {
          translate.status = "not pushed: the fingers' path meets another object";
        } else {
          translate.action = toWorld(push.action, result_.T_world_plane);
          translate.has_action = true;
          translate.fingers = push.one_finger ? 1 : 2;
          const Vec2 d = (result_.T_world_plane.linear() * Vec3(translation.x(), translation.y(), 0.0)).head<2>();
          translate.planned = {d.x(), d.y(), 0.0};
        }
      }
    }
    translate.plan_seconds = since(t);  // the plan and its push geometry
    result_.seconds.planning += translate.plan_seconds;
    bool progress = false;
    const bool translated = translate.status.empty() && plan.status == planning::PlanStatus::kOk &&
                            pushAndSense(translate, std::nullopt);
    if (translated) progress = account(object, translate);
    if (translate.status.empty()) translate.status = "not pushed: no plan";
    const std::string plan_status = translate.plan_status;
    record(std::move(translate));
    if (plan.status != planning::PlanStatus::kOk) return Progress::kNoPlan;
    if (failed_) return Progress::kNotMoved;
    if (stopRule(object)) return progress ? Progress::kMoved : Progress::kNotMoved;

    // The rotation, planned on the footprint where the object now stands.
    const auto t2 = Clock::now();
    const planning::PlanningProblem here = problemNow(object.id, top);
    ExploreStep rotate;
    rotate.object = object_index;
    rotate.kind = "rotate";
    rotate.from_state = state();
    rotate.plan_status = plan_status;
    if (here.object.status != planning::FootprintStatus::kOk) {
      rotate.status = std::string("not pushed: footprint ") + planning::toString(here.object.status);
    } else if (here.object.near_circular) {
      rotate.status = "not pushed: near-circular footprint";  // thesis Sec. 5.2.3
    } else {
      rotate.footprint_centre = worldPoint(here.object.centre);
      geometry_.height = pushHeight(top, std::min(here.object.l1, here.object.l2));
      // A centre of rotation q far off drags the object along (its centre moves 2 |q - c| sin(angle / 2)):
      // beyond max_rotation_shift the turn is made smaller (the next plan turns it on), so that the
      // quasi-static arc stays accurate, and it must leave the object in the robot's reach.
      const planning::SceneCollision here_collision(here);
      const auto boundedTurn = [&](double angle) {
        return planning::boundedRotationalPush(here.object, angle, geometry_, settings_.planning.max_rotation_shift,
                                               settings_.planning.rotation_shift_slack, here_collision);
      };
      planning::BoundedTurn bounded = boundedTurn(plan.goal.theta);
      // The arc for the turn wanted, by how far this object turned for its earlier arcs under the
      // same number of fingers (planning/turn_response.hpp); the bound on the shift applies to the arc.
      double gain = 1.0;
      if (bounded.push.ok) {
        gain = turn_responses_[{object.id, bounded.push.both_fingers}].gain(settings_.planning.turn_response);
        if (gain != 1.0) {
          planning::BoundedTurn scaled = boundedTurn(plan.goal.theta / gain);
          if (scaled.push.ok && scaled.push.both_fingers == bounded.push.both_fingers) bounded = std::move(scaled);
          else gain = 1.0;
        }
      }
      const planning::RotationalPush& push = bounded.push;
      const double angle = bounded.angle;
      rotate.arc = angle;
      rotate.turn_gain = gain;
      rotate.fingers = push.both_fingers ? 2 : 1;
      if (!push.ok) {
        rotate.status = "not pushed: " + push.why;
      } else if (planning::gripperClearance(push.action, geometry_, here_collision) < 0.0) {
        rotate.status = "not pushed: the fingers' path meets another object";
      } else {
        rotate.action = toWorld(push.action, result_.T_world_plane);
        rotate.has_action = true;
        const Vec2 moved = bounded.shift;
        const Vec2 d = (result_.T_world_plane.linear() * Vec3(moved.x(), moved.y(), 0.0)).head<2>();
        rotate.planned = {d.x(), d.y(), gain * angle};
      }
    }
    rotate.plan_seconds = since(t2);
    result_.seconds.planning += rotate.plan_seconds;
    if (rotate.status.empty() && pushAndSense(rotate, std::nullopt)) {
      const bool turned = account(object, rotate);
      progress = turned || progress;
      if (turned && rotate.status == "ok" && !rotate.action.landed)
        turn_responses_[{object.id, rotate.fingers == 2}].add(rotate.arc, rotate.perceived.dtheta,
                                                             settings_.planning.turn_response);
    }
    record(std::move(rotate));
    return progress ? Progress::kMoved : Progress::kNotMoved;
  }

  Sensor& sensor_;
  Manipulator& manipulator_;
  const ExploreSettings& settings_;
  const ExploreRecorder& recorder_;
  PinholeCamera camera_;
  RobotSpec robot_;
  std::shared_ptr<perception::SceneTracker> tracker_;
  planning::PushGeometrySettings geometry_;
  std::unique_ptr<planning::PushPlanner> planner_;
  Isometry3 T_camera_plane_ = Isometry3::Identity();
  std::vector<Vec3> tried_;  // camera-frame centroids of candidates that could not be pushed
  std::vector<std::string> split_models_;  // models split off by a push (the second object)
  std::map<std::string, std::vector<Eigen::Vector3f>> felt_;  // per model: where fingers landed on it (model frame)
  std::map<std::string, int> landings_;
  std::map<std::pair<std::string, bool>, planning::TurnResponse> turn_responses_;  // per model and both fingers
  bool failed_ = false;      // the last push failed in the arm (or simulation)
  ExploreResult result_;
};

}  // namespace

void refineExploredObject(perception::SceneTracker& tracker, ExploredObject& o, const RefineSection& settings) {
  const auto t = Clock::now();
  const perception::ModelRefinementResult r = tracker.refineModel(o.id, settings.model);
  ObjectRefinement& out = o.refinement;
  if (out.ran && !out.T_camera_obj_sequential.empty()) {  // refined before: keep the tracked chain of then
    const size_t known = out.T_camera_obj_sequential.size();
    // Motions compose on the left (T(s) = T_motion T(s - 1)): the new motions since state known - 1.
    const Isometry3 T_then = r.T_camera_obj_sequential[known - 1].inverse() * out.T_camera_obj_sequential[known - 1];
    for (size_t s = known; s < r.T_camera_obj_sequential.size(); ++s)
      out.T_camera_obj_sequential.push_back(r.T_camera_obj_sequential[s] * T_then);
  } else {
    out.T_camera_obj_sequential = r.T_camera_obj_sequential;
  }
  out.ran = true;
  out.status = r.status;
  out.solver_status = r.multiview.status;
  out.views = static_cast<int>(r.view_states.size());
  out.view_states = r.view_states;
  out.view_points = r.view_points;
  out.priors = r.priors;
  out.pairs = static_cast<int>(r.multiview.pairs.size());
  out.outer_iterations = r.multiview.outer_iterations;
  out.solver_iterations = r.multiview.solver_iterations;
  out.initial_cost = r.multiview.initial_cost;
  out.final_cost = r.multiview.final_cost;
  out.turn_searches = r.turn_searches;
  out.seconds = since(t);
}

ExploreResult explore(Sensor& sensor, Manipulator& manipulator, const ExploreSettings& settings, const ExploreRecorder& recorder) {
  if (const std::string problem = settings.validate(); !problem.empty()) throw std::invalid_argument("ExploreSettings: " + problem);
  return Explorer(sensor, manipulator, settings, recorder).run();
}

}  // namespace tactex::experiments
