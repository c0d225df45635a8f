#pragma once
// Every configuration key, once: `visitFields` walks the settings structs and hands each field to a
// visitor by its YAML name. The YAML reader and the JSON writer are two such visitors, so reading,
// writing and the default file cannot disagree on a key. A visitor has
//   section(name, body)            a nested map; body() visits its fields
//   value(name, field)             double, int, long, bool, std::string, std::uint64_t, std::vector<double>
//   choice(name, field, {{"a", A}, ...})   an enum by name

#include <tactex/experiments/explore_settings.hpp>

#include <utility>
#include <vector>

namespace tactex::experiments {

template <typename E>
using Names = std::vector<std::pair<const char*, E>>;

template <class V>
void visitFields(V& v, perception::NoisyPixelSettings& s) {
  v.value("eps_std", s.eps_std);
  v.value("max_missing_fraction", s.max_missing_fraction);
  v.value("max_drift", s.max_drift);
}

template <class V>
void visitFields(V& v, perception::ObservationSettings& s) {
  v.section("noisy_pixels", [&] { visitFields(v, s.noisy_pixels); });
  v.value("normal_radius", s.normal_radius);
}

template <class V>
void visitFields(V& v, perception::PlaneFitSettings& s) {
  v.value("inlier_threshold", s.inlier_threshold);
  v.value("iterations", s.iterations);
  v.value("confidence", s.confidence);
  v.value("stride", s.stride);
  v.value("min_inlier_fraction", s.min_inlier_fraction);
  v.value("refinements", s.refinements);
}

template <class V>
void visitFields(V& v, perception::CandidateSettings& s) {
  v.value("min_height", s.min_height);
  v.value("max_height", s.max_height);
  v.value("neighbour_distance", s.neighbour_distance);
  v.value("min_points", s.min_points);
  v.value("within_support", s.within_support);
}

template <class V>
void visitFields(V& v, perception::InitialPushSettings& s) {
  v.section("regions", [&] {
    v.value("normal_radius", s.regions.normal_radius);
    v.value("eps_deg", s.regions.eps_deg);
    v.value("min_points", s.regions.min_points);
  });
  v.value("max_parallel_deg", s.max_parallel_deg);
  v.value("distance", s.distance);
  v.value("height_fraction", s.height_fraction);
  v.value("min_height", s.min_height);
  v.value("tip_fraction", s.tip_fraction);
  using W = perception::InitialPushSettings::WithoutFace;
  v.choice("without_face", s.without_face, Names<W>{{"none", W::kNone}, {"near_side", W::kNearSide}});
}

template <class V>
void visitFields(V& v, PerceptionSection& s) {
  v.section("plane", [&] { visitFields(v, s.plane); });
  v.section("candidates", [&] { visitFields(v, s.candidates); });
  v.section("initial_push", [&] { visitFields(v, s.initial_push); });
}

template <class V>
void visitFields(V& v, perception::ColorBorderSettings& s) {
  v.value("enabled", s.enabled);
  v.value("band", s.band);
  v.value("gap", s.gap);
  v.value("window", s.window);
  v.value("min_samples", s.min_samples);
  v.value("min_contrast", s.min_contrast);
}

template <class V>
void visitFields(V& v, perception::HoleFillSettings& s) {
  v.value("enabled", s.enabled);
  v.value("max_fraction", s.max_fraction);
  v.value("depth_tolerance", s.depth_tolerance);
  v.value("min_measured", s.min_measured);
  v.value("min_consistent", s.min_consistent);
}

template <class V>
void visitFields(V& v, perception::TrackingSettings& s) {
  v.section("icp", [&] {
    v.value("max_iterations", s.icp.max_iterations);
    v.value("loss_scale", s.icp.loss_scale);
    v.value("min_correspondences", s.icp.min_correspondences);
    v.value("relative_cost_tolerance", s.icp.relative_cost_tolerance);
    v.value("max_normal_angle_deg", s.icp.max_normal_angle_deg);
  });
  v.value("coarse_distances", s.coarse_distances);
  v.value("fine_distances", s.fine_distances);
  using A = perception::TrackingSettings::Association;
  v.choice("fine_association", s.fine_association, Names<A>{{"projective", A::kProjective}, {"nearest", A::kNearest}});
  v.value("coarse_stride", s.coarse_stride);
  v.value("coarse_max_points", s.coarse_max_points);
  v.value("fine_max_points", s.fine_max_points);
  v.value("fine_window", s.fine_window);
  v.value("coarse_tolerance", s.coarse_tolerance);
  v.value("coarse_max_iterations", s.coarse_max_iterations);
  v.value("coarse_damping", s.coarse_damping);
  v.value("target_margin", s.target_margin);
  v.value("min_points", s.min_points);
  v.value("min_fitness", s.min_fitness);
  v.value("max_inverse_displacement", s.max_inverse_displacement);
  v.value("max_inverse_rotation_deg", s.max_inverse_rotation_deg);
  v.value("check_inverse", s.check_inverse);
  using C = perception::TrackingSettings::CheckAlong;
  v.choice("check_along", s.check_along, Names<C>{{"either", C::kEither}, {"minus", C::kMinus}});
  v.value("check_plus_max_share", s.check_plus_max_share);
  v.value("check_min_points", s.check_min_points);
  v.value("check_max_distance", s.check_max_distance);
  using P = perception::TrackingSettings::Planar;
  v.choice("planar", s.planar, Names<P>{{"none", P::kNone}, {"coarse", P::kCoarse}, {"all", P::kAll}});
  v.value("average_directions", s.average_directions);
  v.value("average_max_loop_deg", s.average_max_loop_deg);
}

template <class V>
void visitFields(V& v, perception::SceneTrackerSettings& s) {
  v.section("change_sets", [&] {
    v.section("noise", [&] {
      v.value("a", s.change_sets.noise.a);
      v.value("b", s.change_sets.noise.b);
      v.value("z0", s.change_sets.noise.z0);
    });
    v.value("tau_sigmas", s.change_sets.tau_sigmas);
    v.value("tau_min", s.change_sets.tau_min);
    v.value("use_color", s.change_sets.use_color);
    v.value("color_threshold", s.change_sets.color_threshold);
  });
  v.section("icp", [&] { visitFields(v, s.tracking); });
  v.section("model", [&] { v.value("voxel", s.model.voxel); });
  v.section("projection", [&] {
    v.value("splat_size", s.projection.splat_size);
    v.value("occlusion_tolerance", s.projection.occlusion_tolerance);
    v.value("see_through_tolerance", s.projection.see_through_tolerance);
    v.value("close_radius", s.projection.close_radius);
  });
  v.value("support_margin", s.support_margin);
  v.value("unmeasured_is_far", s.unmeasured_is_far);
  v.value("fill_to_support", s.fill_to_support);
  v.value("fill_by_color", s.fill_by_color);
  v.section("color_border", [&] { visitFields(v, s.color_border); });
  v.section("hole_fill", [&] { visitFields(v, s.hole_fill); });
  v.value("min_moved_pixels", s.min_moved_pixels);
  v.value("min_component_pixels", s.min_component_pixels);
  v.value("max_motion", s.max_motion);
  v.value("max_push_distance", s.max_push_distance);
  v.value("enlarge_change_sets", s.enlarge_change_sets);
  v.value("enlarge_below", s.enlarge_below);
  v.value("enlarge_states", s.enlarge_states);
  v.value("initial_from_previous", s.initial_from_previous);
  v.value("max_tilt_deg", s.max_tilt_deg);
  v.value("max_free_space", s.max_free_space);
  v.value("free_space_margin", s.free_space_margin);
  v.value("free_space_lateral", s.free_space_lateral);
  v.value("free_space_min_points", s.free_space_min_points);
  v.value("free_space_grazing_deg", s.free_space_grazing_deg);
  v.value("model_support_margin", s.model_support_margin);
  v.value("split_motions", s.split_motions);
  v.value("split_distance", s.split_distance);
  v.value("split_min_explained", s.split_min_explained);
  v.value("split_min_gain", s.split_min_gain);
  v.value("split_parts", s.split_parts);
  v.value("other_motions", s.other_motions);
  v.value("relocalize", s.relocalize);
  v.value("relocalize_max_free_space", s.relocalize_max_free_space);
  v.value("relocalize_tie", s.relocalize_tie);
  v.value("relocalize_min_fitness", s.relocalize_min_fitness);
  v.value("relocalize_placed_max_distance", s.relocalize_placed_max_distance);
  v.value("relocalize_turn_cost", s.relocalize_turn_cost);
}

template <class V>
void visitFields(V& v, PlanningSection& s) {
  planning::PlannerSettings& p = s.planner;
  v.value("kind", p.kind);
  v.value("cell", p.cell);
  v.value("theta_step_deg", p.theta_step_deg);
  v.value("xi1", p.xi1);
  v.value("xi2", p.xi2);
  v.value("theta_star_deg", p.theta_star_deg);
  v.value("sigma_d", p.sigma_d);
  v.value("sigma_theta_deg", p.sigma_theta_deg);
  v.value("w_d", p.w_d);
  v.value("w_theta", p.w_theta);
  v.value("d_max", p.d_max);
  v.value("clearance", p.clearance);
  v.value("astar_epsilon", p.astar_epsilon);
  v.value("max_expansions", p.max_expansions);
  v.value("nlopt_global_evaluations", p.nlopt_global_evaluations);
  v.value("nlopt_local_evaluations", p.nlopt_local_evaluations);
  v.section("push", [&] {
    planning::PushGeometrySettings& g = s.push;
    v.value("max_slide", g.max_slide);
    v.value("one_finger_when_narrow", g.one_finger_when_narrow);
    v.value("touch_tolerance", g.touch_tolerance);
    v.value("touch_overlap", g.touch_overlap);
    v.value("end_margin", g.end_margin);
    v.value("descent_clearance", g.descent_clearance);
    v.value("hull_simplify", g.hull_simplify);
    v.value("min_translation", g.min_translation);
    v.value("min_rotation_deg", g.min_rotation_deg);
    v.value("quasi_static_rotation", g.quasi_static_rotation);
    using S = planning::PushGeometrySettings::Support;
    v.choice("support", g.support, Names<S>{{"rim", S::kRim}, {"area", S::kArea}});
    v.value("height_fraction", s.height_fraction);
    v.value("min_height", s.min_height);
    v.value("max_height", s.max_height);
    v.value("tip_fraction", s.tip_fraction);
    v.value("max_rotation_shift", s.max_rotation_shift);
    v.value("rotation_shift_slack", s.rotation_shift_slack);
  });
  v.section("turn_response", [&] {
    planning::TurnResponseSettings& t = s.turn_response;
    v.value("enabled", t.enabled);
    v.value("min_arc_deg", t.min_arc_deg);
    v.value("min_gain", t.min_gain);
    v.value("max_gain", t.max_gain);
    v.value("min_samples", t.min_samples);
  });
  v.section("footprint", [&] {
    planning::FootprintSettings& f = s.footprint;
    v.value("grid", f.grid);
    v.value("alpha", f.alpha);
    v.value("min_coverage", f.min_coverage);
    v.value("circular_axis_ratio", f.circular_axis_ratio);
    v.value("circular_roundness", f.circular_roundness);
  });
  v.section("obstacles", [&] {
    planning::SceneObstacleSettings& o = s.obstacles;
    v.value("support_margin", o.support_margin);
    v.value("max_height", o.max_height);
    v.value("own_distance", o.own_distance);
    v.value("support_tolerance", o.support_tolerance);
  });
}

template <class V>
void visitFields(V& v, ExploreLoopSettings& s) {
  v.value("frames", s.frames);
  v.value("max_pushes", s.max_pushes);
  v.value("max_objects", s.max_objects);
  v.value("max_stuck_pushes", s.max_stuck_pushes);
  v.value("max_landings", s.max_landings);
  v.value("stop_rotation_deg", s.stop_rotation_deg);
  v.value("growth_window", s.growth_window);
  v.value("min_growth", s.min_growth);
  v.value("known_overlap", s.known_overlap);
  v.value("tried_distance", s.tried_distance);
  v.value("min_model_points", s.min_model_points);
}

template <class V>
void visitFields(V& v, RefineSection& s) {
  v.value("enabled", s.enabled);
  perception::ModelRefinementSettings& m = s.model;
  v.value("whole_views", m.whole_views);
  v.value("mask_depth_tolerance", m.mask_depth_tolerance);
  v.value("edge_margin", m.edge_margin);
  v.value("normal_window", m.normal_window);
  v.value("normal_max_distance", m.normal_max_distance);
  v.value("max_curvature", m.max_curvature);
  v.value("min_view_points", m.min_view_points);
  v.value("prior_sigma", m.prior_sigma);
  v.value("fallback_rotation_sigma_deg", m.fallback_rotation_sigma_deg);
  v.value("fallback_translation_sigma", m.fallback_translation_sigma);
  v.section("solver", [&] {
    solvers::MultiViewSettings& o = m.multiview;
    v.value("max_correspondence_distance", o.max_correspondence_distance);
    v.value("max_normal_angle_deg", o.max_normal_angle_deg);
    using L = solvers::RefinementLoss;
    v.choice("loss", o.loss, Names<L>{{"none", L::kNone}, {"huber", L::kHuber}, {"cauchy", L::kCauchy}});
    v.value("loss_scale", o.loss_scale);
    v.value("point_sigma", o.point_sigma);
    v.value("max_points_per_view", o.max_points_per_view);
    v.value("min_pair_correspondences", o.min_pair_correspondences);
    v.value("outer_iterations", o.outer_iterations);
    v.value("solver_iterations", o.solver_iterations);
    v.value("translation_tolerance", o.translation_tolerance);
    v.value("rotation_tolerance", o.rotation_tolerance);
  });
  v.section("turn_search", [&] {
    perception::TurnSearchSettings& t = m.turn_search;
    v.value("enabled", t.enabled);
    v.value("every_link", t.every_link);
    v.value("step_deg", t.step_deg);
    v.value("window", t.window);
    v.value("max_points", t.max_points);
    v.value("gate", t.gate);
    v.value("reach", t.reach);
    v.value("clash", t.clash);
    v.value("candidates", t.candidates);
    v.value("max_ratio", t.max_ratio);
    v.value("min_drop", t.min_drop);
    v.value("min_agreement_ratio", t.min_agreement_ratio);
  });
}

template <class V>
void visitFields(V& v, ExploreSettings& s) {
  v.value("seed", s.seed);
  v.section("filter", [&] { visitFields(v, s.filter); });
  v.section("perception", [&] { visitFields(v, s.perception); });
  v.section("tracking", [&] { visitFields(v, s.tracking); });
  v.section("planner", [&] { visitFields(v, s.planning); });
  v.section("explore", [&] { visitFields(v, s.explore); });
  v.section("refine", [&] { visitFields(v, s.refine); });
}

}  // namespace tactex::experiments
