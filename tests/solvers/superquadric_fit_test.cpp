// Superquadric fitting (rock paper Sec. 3.2, Eq. (5)-(6)) against ground truth: points sampled on known
// superquadrics (makeSuperquadric's mesh, each sample moved radially onto the exact surface), full and
// top-only views, with and without noise, both error functions; plus the analytic Jacobian against
// automatic differentiation and the misuse cases.

#include <tactex/solvers/superquadric_fit.hpp>

#include "superquadric_residuals.hpp"

#include <tactex/models/mesh.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace tactex::solvers {
namespace {

struct Shape {
  const char* name;
  Eigen::Vector3d a;  // m
  Eigen::Vector2d e;
};

// Semi-axes 1-4 cm (rocks 2-8 cm across), all different so the axes are identifiable.
const Shape kShapes[] = {
    {"ellipsoid", {0.040, 0.025, 0.015}, {1.0, 1.0}},
    {"boxy", {0.030, 0.020, 0.012}, {0.3, 0.3}},
    {"pinched", {0.020, 0.035, 0.025}, {1.5, 0.5}},
};

Isometry3 randomPose(std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> where(-0.3, 0.3);
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng)).normalized().toRotationMatrix();
  T.translation() = Vec3(where(rng), where(rng), 0.1 * where(rng));
  return T;
}

/// About `count` points spread uniformly over the surface of `truth` (or only where the outward
/// normal has a positive world z: the top seen from above), exactly on the surface: mesh samples are
/// moved along the ray from the centre by F^(-e1/2).
std::vector<Vec3> sampleTruth(const Superquadric& truth, int count, bool top_only, std::mt19937_64& rng) {
  const TriangleMesh mesh = makeSuperquadric(truth.a, truth.e, 64, 96);
  const double spacing = std::sqrt(surfaceArea(mesh) / count);
  const auto up = [](const Vec3&, const Vec3&, const Vec3&, const Vec3& n) { return n.z() > 0.0; };
  std::vector<Vec3> points = top_only ? sampleSurface(mesh, truth.T_world_sq, spacing, rng, up)
                                      : sampleSurface(mesh, truth.T_world_sq, spacing, rng);
  for (Vec3& p : points) {
    const Vec3 P = truth.T_world_sq.inverse() * p;
    p = truth.T_world_sq * (P * std::pow(insideOutside(truth, p), -0.5 * truth.e[0]));
  }
  return points;
}

std::vector<Vec3> withNoise(std::vector<Vec3> points, double sigma, std::mt19937_64& rng) {
  if (sigma <= 0.0) return points;
  std::normal_distribution<double> noise(0.0, sigma);
  for (Vec3& p : points) p += Vec3(noise(rng), noise(rng), noise(rng));
  return points;
}

double meanAbsRadialDistance(const Superquadric& fit, const std::vector<Vec3>& points) {
  double sum = 0.0;
  for (const Vec3& p : points) sum += std::abs(radialDistance(fit, p));
  return sum / static_cast<double>(points.size());
}

/// For each true axis k, the fitted axis most parallel to it.
std::array<int, 3> matchAxes(const Superquadric& truth, const Superquadric& fit) {
  std::array<int, 3> match{};
  for (int k = 0; k < 3; ++k) {
    int best = 0;
    double best_cos = -1.0;
    for (int j = 0; j < 3; ++j) {
      const double c = std::abs(truth.T_world_sq.linear().col(k).dot(fit.T_world_sq.linear().col(j)));
      if (c > best_cos) best_cos = c, best = j;
    }
    match[static_cast<size_t>(k)] = best;
  }
  return match;
}

void expectCanonical(const Superquadric& sq) {
  const Mat3 R = sq.T_world_sq.linear();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
  EXPECT_TRUE((R.transpose() * R).isIdentity(1e-9));
  EXPECT_GE(sq.a.x(), sq.a.y());
  EXPECT_GE(R(2, 2), 0.0);
  EXPECT_GE(R(0, 0), 0.0);
}

// --- The sweep: shape x noise x view x error function -------------------------------------------------

struct Case {
  int shape;
  double noise;  // m, per coordinate
  bool top_only;
  SuperquadricError error;
};

std::string caseName(const testing::TestParamInfo<Case>& info) {
  const Case& c = info.param;
  return std::string(kShapes[c.shape].name) + "_noise" + std::to_string(std::lround(c.noise * 1e6)) + "um_" + (c.top_only ? "top" : "full") + "_" +
         (c.error == SuperquadricError::kPaper ? "paper" : c.error == SuperquadricError::kRadial ? "radial" : "solinabajcsy");
}

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (const SuperquadricError error : {SuperquadricError::kPaper, SuperquadricError::kSolinaBajcsy, SuperquadricError::kRadial})
    for (int shape = 0; shape < 3; ++shape)
      for (const double noise : {0.0, 0.0005, 0.001})
        for (const bool top_only : {false, true}) cases.push_back({shape, noise, top_only, error});
  return cases;
}

/// A fit of one case and its errors against the truth.
struct Outcome {
  SuperquadricFit fit;
  size_t points = 0;
  double seen_mm = 0.0;        // mean |radial distance| of held-out true points of the seen part
  double all_mm = 0.0;         // ... of the whole true surface (the hidden side too)
  double centre_mm = 0.0;
  double size_error = 0.0;     // largest relative semi-axis error, axes matched by direction
  double exponent_error = 0.0; // largest exponent error (see below)
};

Outcome run(const Case& c) {
  const Shape& shape = kShapes[c.shape];
  // One pose and point set per shape, noise and view: both error functions see the same data.
  std::mt19937_64 rng(1000u + 97u * static_cast<unsigned>(c.shape) + static_cast<unsigned>(std::lround(c.noise * 1e5)) +
                      (c.top_only ? 7u : 0u));
  Superquadric truth;
  truth.a = shape.a;
  truth.e = shape.e;
  truth.T_world_sq = randomPose(rng);
  const std::vector<Vec3> points = withNoise(sampleTruth(truth, 1500, c.top_only, rng), c.noise, rng);
  const std::vector<Vec3> held_out_seen = sampleTruth(truth, 500, c.top_only, rng);
  const std::vector<Vec3> held_out_all = sampleTruth(truth, 500, false, rng);

  SuperquadricFitSettings settings;
  settings.error = c.error;
  Outcome out;
  out.points = points.size();
  out.fit = fitSuperquadric(points, settings);
  const Superquadric& sq = out.fit.superquadric;
  out.seen_mm = 1e3 * meanAbsRadialDistance(sq, held_out_seen);
  out.all_mm = 1e3 * meanAbsRadialDistance(sq, held_out_all);
  out.centre_mm = 1e3 * (sq.T_world_sq.translation() - truth.T_world_sq.translation()).norm();
  const std::array<int, 3> match = matchAxes(truth, sq);
  for (int k = 0; k < 3; ++k)
    out.size_error = std::max(out.size_error, std::abs(sq.a[match[static_cast<size_t>(k)]] / truth.a[k] - 1.0));
  // Exponents: the fitted north-south axis on the true one, or elsewhere, which is only the same shape
  // when e1 = e2 (the difference counts as error otherwise).
  out.exponent_error = match[2] == 2 ? (sq.e - truth.e).cwiseAbs().maxCoeff()
                                     : (sq.e - Eigen::Vector2d::Constant(truth.e[0])).cwiseAbs().maxCoeff() +
                                           std::abs(truth.e[0] - truth.e[1]);
  std::printf("  %-13s %-9s noise %.1f mm %-4s: seen %.3f mm, all %.3f mm, centre %.2f mm, size %5.1f%%, "
              "e (%.2f, %.2f) err %.3f, rms radial %.3f mm, %s, %d it, %.1f ms\n",
              toString(c.error), shape.name, 1e3 * c.noise, c.top_only ? "top" : "full", out.seen_mm, out.all_mm,
              out.centre_mm, 100.0 * out.size_error, sq.e[0], sq.e[1], out.exponent_error,
              1e3 * out.fit.rms_radial_distance, toString(out.fit.status), out.fit.iterations, 1e3 * out.fit.seconds);
  return out;
}

class SuperquadricFitSweep : public testing::TestWithParam<Case> {};

TEST_P(SuperquadricFitSweep, RecoversTheSurface) {
  const Case& c = GetParam();
  const Outcome o = run(c);
  const SuperquadricFit& fit = o.fit;
  const double noise_mm = 1e3 * c.noise;
  const bool paper = c.error == SuperquadricError::kPaper;
  EXPECT_EQ(fit.error, c.error);
  EXPECT_EQ(fit.points, o.points);
  EXPECT_EQ(fit.starts, 3);
  EXPECT_LE(fit.final_cost, fit.initial_cost);
  expectCanonical(fit.superquadric);

  if (c.noise == 0.0 && paper && c.top_only && c.shape == 1) {
    // kPaper on the boxy shape's top, even noise-free: from the moment starts (e = 1) the residuals
    // shrink faster by rounding the shape (see below) than by squaring it, and the fit ends at
    // e1 = 2 with a seen-surface error of ~2 mm (kNotConverged) instead of the truth's zero.
    EXPECT_NE(fit.status, SuperquadricFitStatus::kFailed);
    EXPECT_LT(o.seen_mm, 4.0) << "held-out seen surface";
    return;
  }
  if (c.noise == 0.0) {
    // Noise-free: both error functions are zero at the truth and recover it, from either view.
    EXPECT_EQ(fit.status, SuperquadricFitStatus::kOk);
    EXPECT_LT(o.seen_mm, 0.02) << "held-out seen surface";
    EXPECT_LT(o.all_mm, 0.05) << "held-out whole surface";
    EXPECT_LT(o.centre_mm, 0.05) << "centre";
    EXPECT_LT(o.size_error, 0.01) << "semi-axes";
    EXPECT_LT(o.exponent_error, 0.01) << "exponents";
    return;
  }
  if (paper) {
    // kPaper with noise, rock paper Eq. (6): F - 1 is about (2 / e) times the relative radial error, so
    // rounder exponents shrink every residual and the fit drifts towards e -> 2 (the boxy shape comes
    // out with an exponent at 2 and semi-axes off by 150-170%); on a top view nothing holds the hidden
    // side (it can grow to max_size, 100 iterations then end kNotConverged). Checked: a usable result
    // whose seen surface is within a few millimetres.
    EXPECT_NE(fit.status, SuperquadricFitStatus::kFailed);
    EXPECT_LT(o.seen_mm, 4.0) << "held-out seen surface";
    if (!c.top_only) {
      EXPECT_LT(o.centre_mm, 1.0) << "centre";
    }
    return;
  }
  if (c.error == SuperquadricError::kRadial) {
    // kRadial with noise: the residual is the distance itself, so the seen surface is within half the
    // noise from either view, and on full views the centre, semi-axes and exponents too. On a top
    // view nothing holds the hidden side (no volume term): it is not checked (up to 5.5 mm off here).
    EXPECT_EQ(fit.status, SuperquadricFitStatus::kOk);
    EXPECT_LT(o.seen_mm, 0.5 * noise_mm) << "held-out seen surface";
    if (!c.top_only) {
      EXPECT_LT(o.centre_mm, 0.5) << "centre";
      EXPECT_LT(o.size_error, 0.05) << "semi-axes";
      EXPECT_LT(o.exponent_error, 0.1) << "exponents";
    }
    return;
  }
  // kSolinaBajcsy with noise: the seen surface within half the noise (sigma per coordinate), and on
  // full views the centre, semi-axes (10%) and exponents.
  EXPECT_EQ(fit.status, SuperquadricFitStatus::kOk);
  if (!c.top_only) {
    EXPECT_LT(o.seen_mm, 0.5 * noise_mm) << "held-out surface";
    EXPECT_LT(o.centre_mm, 0.5) << "centre";
    EXPECT_LT(o.size_error, 0.10) << "semi-axes";
    EXPECT_LT(o.exponent_error, 0.2) << "exponents";
    EXPECT_LT(fit.rms_radial_distance, 1.5 * c.noise) << "rms radial distance of the points (includes the noise)";
  } else if (c.shape != 2) {
    EXPECT_LT(o.seen_mm, 0.5 * noise_mm) << "held-out seen surface";
    EXPECT_LT(o.all_mm, 1.5 * noise_mm) << "held-out whole surface (the hidden side extrapolated)";
  } else {
    // The pinched shape's top at this pose: none of the three moment starts reaches the truth's basin
    // (about 25 deg wide; the partial view tilts the moment axes ~40 deg off), and the fit settles in a
    // local minimum with an RMS radial distance of ~1.5 mm against ~0.55 mm at the truth: the seen
    // surface within a few millimetres only.
    EXPECT_LT(o.seen_mm, 1.5) << "held-out seen surface";
  }
}

TEST(SuperquadricFitComparison, SolinaBajcsyFitsNoisyDataBetterThanThePapersError) {
  // The same noisy cases as the sweep (three shapes, 0.5 and 1 mm, full and top views) with both error
  // functions: the mean held-out surface error, the reason kSolinaBajcsy is the default.
  double sum_paper = 0.0, sum_solina = 0.0, worst_paper = 0.0, worst_solina = 0.0;
  int cases = 0;
  for (const Case& c : allCases()) {
    if (c.noise == 0.0 || c.error != SuperquadricError::kPaper) continue;
    const Outcome paper = run(c);
    Case other = c;
    other.error = SuperquadricError::kSolinaBajcsy;
    const Outcome solina = run(other);
    sum_paper += paper.seen_mm, sum_solina += solina.seen_mm;
    worst_paper = std::max(worst_paper, paper.seen_mm), worst_solina = std::max(worst_solina, solina.seen_mm);
    ++cases;
  }
  std::printf("  mean (worst) held-out seen-surface error over %d noisy cases: paper %.3f (%.3f) mm, "
              "solina-bajcsy %.3f (%.3f) mm\n",
              cases, sum_paper / cases, worst_paper, sum_solina / cases, worst_solina);
  EXPECT_EQ(cases, 12);
  EXPECT_LT(sum_solina, 0.5 * sum_paper);
  EXPECT_LT(worst_solina, worst_paper);
}

TEST(SuperquadricFitComparison, RadialFitsClosedViewsBestAndLeavesAnOpenSideFree) {
  // The noisy cases again, kRadial against kSolinaBajcsy: on full views (the surface closed all round)
  // the radial distance fits the held-out surface better; on top views its hidden side is free (no
  // volume term), so Solina-Bajcsy's whole-surface error is lower there. The rocks close that side
  // with footprints on the terrain and fit kRadial (notebooks_docs/rocks.md).
  double full_radial = 0.0, full_solina = 0.0, top_all_radial = 0.0, top_all_solina = 0.0;
  int full = 0, top = 0;
  for (const Case& c : allCases()) {
    if (c.noise == 0.0 || c.error != SuperquadricError::kRadial) continue;
    const Outcome radial = run(c);
    Case other = c;
    other.error = SuperquadricError::kSolinaBajcsy;
    const Outcome solina = run(other);
    if (c.top_only) {
      top_all_radial += radial.all_mm, top_all_solina += solina.all_mm, ++top;
    } else {
      full_radial += radial.all_mm, full_solina += solina.all_mm, ++full;
    }
  }
  std::printf("  mean held-out whole-surface error: full views radial %.3f / solina-bajcsy %.3f mm (%d cases), "
              "top views %.3f / %.3f mm (%d)\n",
              full_radial / full, full_solina / full, full, top_all_radial / top, top_all_solina / top, top);
  ASSERT_EQ(full, 6);
  ASSERT_EQ(top, 6);
  EXPECT_LT(full_radial, full_solina);
  EXPECT_GT(top_all_radial, top_all_solina);
}

INSTANTIATE_TEST_SUITE_P(Superquadric, SuperquadricFitSweep, testing::ValuesIn(allCases()), caseName);

// --- The definitions ------------------------------------------------------------------------------------

TEST(SuperquadricFit, EnclosePointsRaisesOnlyTheSemiAxesThePointsExceed) {
  std::mt19937_64 rng(7);
  Superquadric sq;
  sq.a = Vec3(0.02, 0.03, 0.01);
  sq.e = Eigen::Vector2d(0.5, 1.2);
  sq.T_world_sq = randomPose(rng);
  // In the superquadric's frame: beyond a1 along x, within a2 along y, beyond a3 below; a NaN.
  const std::vector<Vec3> local = {{0.025, 0.0, 0.0}, {0.0, -0.01, 0.0}, {0.001, 0.002, -0.015}, {-0.01, 0.02, 0.005}};
  std::vector<Vec3> points;
  for (const Vec3& p : local) points.push_back(sq.T_world_sq * p);
  points.push_back(Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  const Superquadric out = enclosePoints(sq, points);
  EXPECT_NEAR(out.a.x(), 0.025, 1e-12);
  EXPECT_NEAR(out.a.y(), 0.03, 1e-12);
  EXPECT_NEAR(out.a.z(), 0.015, 1e-12);
  EXPECT_EQ(out.e, sq.e);
  EXPECT_TRUE(out.T_world_sq.isApprox(sq.T_world_sq, 1e-15));
  EXPECT_EQ(enclosePoints(sq, {}).a, sq.a);
}

/// `points` of a superquadric centred at `centre`, moved along the ray from it by 1 + amplitude
/// sin(3 azimuth) cos(2 elevation): a bumpy rock the shape model cannot follow.
std::vector<Vec3> bumped(std::vector<Vec3> points, const Vec3& centre, double amplitude) {
  for (Vec3& p : points) {
    const Vec3 d = p - centre;
    const double azimuth = std::atan2(d.y(), d.x()), elevation = std::atan2(d.z(), std::hypot(d.x(), d.y()));
    p = centre + d * (1.0 + amplitude * std::sin(3.0 * azimuth) * std::cos(2.0 * elevation));
  }
  return points;
}

TEST(SuperquadricFitComparison, EnclosingAFitToATopViewRecoversTheExtentsItSees) {
  // A rock-like superquadric standing upright, seen from above (its top half, down to the widest
  // part all round), 0.3 mm noise; then the same with 12 % bumps. The horizontal extents are seen end
  // to end. On the smooth one Solina-Bajcsy's fit is right and raising its semi-axes to the points'
  // extents (enclose_points) costs the noise's extremes; on the bumpy one the fit passes through the
  // bumps, short of the extents, and enclosing brings them back.
  Superquadric truth;
  truth.a = Vec3(0.03, 0.02, 0.015);
  truth.e = Eigen::Vector2d(0.7, 0.9);
  truth.T_world_sq.translation() = Vec3(0.1, -0.05, 0.02);
  const Vec3 centre = truth.T_world_sq.translation();
  for (const double amplitude : {0.0, 0.12}) {
    std::mt19937_64 rng(11);
    const std::vector<Vec3> points = withNoise(bumped(sampleTruth(truth, 1500, true, rng), centre, amplitude), 0.0003, rng);
    // The true half-extents along x and y: of the whole bumpy surface, noise-free.
    const std::vector<Vec3> surface = bumped(sampleTruth(truth, 6000, false, rng), centre, amplitude);
    Vec3 extent = Vec3::Zero();
    for (const Vec3& p : surface) extent = extent.cwiseMax((p - centre).cwiseAbs());
    SuperquadricFitSettings settings;
    const SuperquadricFit fitted = fitSuperquadric(points, settings);
    settings.enclose_points = true;
    const SuperquadricFit enclosed = fitSuperquadric(points, settings);
    ASSERT_EQ(enclosed.status, fitted.status);
    EXPECT_TRUE(enclosed.fitted_a.isApprox(fitted.superquadric.a, 1e-12));  // the same fit underneath
    EXPECT_TRUE(enclosed.superquadric.T_world_sq.isApprox(fitted.superquadric.T_world_sq, 1e-12));
    const std::array<int, 3> match = matchAxes(truth, enclosed.superquadric);
    for (int k = 0; k < 2; ++k) {
      const int j = match[static_cast<size_t>(k)];
      const double before = fitted.superquadric.a[j] / extent[k] - 1.0, after = enclosed.superquadric.a[j] / extent[k] - 1.0;
      std::printf("  bumps %.2f, semi-axis %d against the extent: fitted %+.3f, enclosed %+.3f\n", amplitude, k, before, after);
      EXPECT_GE(enclosed.superquadric.a[j], fitted.superquadric.a[j]);
      EXPECT_LE(std::abs(after), 0.04) << amplitude << " " << k;
      if (amplitude > 0.0) {
        EXPECT_LT(std::abs(after), std::abs(before) - 0.03) << k;
      }
    }
  }
}

TEST(SuperquadricFit, InsideOutsideFollowsMakeSuperquadricsConvention) {
  // makeSuperquadric's vertices are on F = 1 (z north-south with e1, x and y with e2), for a pinched
  // shape whose exponents tell the axes apart; scaling a point about the centre by s gives F = s^(2/e1)
  // and a radial distance (s - 1) |p - c|.
  Superquadric sq;
  sq.a = Vec3(0.03, 0.02, 0.01);
  sq.e = Eigen::Vector2d(1.6, 0.4);
  const TriangleMesh mesh = makeSuperquadric(sq.a, sq.e, 16, 24);
  sq.T_world_sq.translate(Vec3(0.1, -0.2, 0.05)).rotate(Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, 3.0).normalized()));
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const Vec3 p = sq.T_world_sq * v.cast<double>();
    EXPECT_NEAR(insideOutside(sq, p), 1.0, 1e-5);
    EXPECT_NEAR(radialDistance(sq, p), 0.0, 1e-7);
    const Vec3 c = sq.T_world_sq.translation();
    for (const double s : {0.5, 1.3}) {
      EXPECT_NEAR(insideOutside(sq, c + s * (p - c)), std::pow(s, 2.0 / sq.e[0]), 1e-4);
      EXPECT_NEAR(radialDistance(sq, c + s * (p - c)), (s - 1.0) * (p - c).norm(), 1e-7);
    }
  }
  EXPECT_LT(insideOutside(sq, sq.T_world_sq.translation()), 1e-12);
  EXPECT_LT(radialDistance(sq, sq.T_world_sq.translation()), 0.0);
}

TEST(SuperquadricFit, AnalyticJacobianMatchesAutomaticDifferentiation) {
  // The solver's residuals and Jacobian (evaluated straight, and after a residual-only evaluation at
  // the same parameters, which reuses its powers) against Ceres' automatic differentiation of the
  // definitions, at random parameters (small and large turns) over 300 points (three chunks, the last
  // one partial), some of them on the frame's planes or at its centre, where |X/a1| etc. are 0.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double inverse_volume = 1.0 / (0.02 * 0.02 * 0.02);
  int checked = 0;
  for (const detail::Evaluation evaluation : {detail::Evaluation::kAnalytic, detail::Evaluation::kAnalyticAfterResiduals}) {
    for (const SuperquadricError error : {SuperquadricError::kPaper, SuperquadricError::kSolinaBajcsy, SuperquadricError::kRadial}) {
      for (int trial = 0; trial < 8; ++trial) {
        detail::SuperquadricParameters x;
        x << 0.01 + 0.04 * u(rng), 0.01 + 0.04 * u(rng), 0.01 + 0.04 * u(rng), 0.1 + 1.9 * u(rng), 0.1 + 1.9 * u(rng),
            Vec3(unit(rng), unit(rng), unit(rng)).normalized() * (trial % 4 == 0 ? 1e-9 : 2.0 * u(rng)),
            0.01 * unit(rng), 0.01 * unit(rng), 0.01 * unit(rng);
        Mat3 R;  // the frame of the parameters, for points on its planes
        R = Eigen::AngleAxisd(x.segment<3>(5).norm(), x.segment<3>(5).normalized()).toRotationMatrix();
        const Vec3 t = x.tail<3>();
        std::vector<Vec3> q;
        for (int i = 0; i < 300; ++i) {
          Vec3 P = 0.04 * Vec3(unit(rng), unit(rng), unit(rng));
          if (i % 7 == 1) P.x() = 0.0;
          if (i % 11 == 2) P.z() = 0.0;
          if (i == 3) P.setZero();
          q.push_back(R * P + t);
        }
        Eigen::MatrixXd J_analytic, J_automatic;
        const Eigen::VectorXd r_analytic = detail::superquadricResiduals(x, q, error, inverse_volume, evaluation, &J_analytic);
        const Eigen::VectorXd r_automatic =
            detail::superquadricResiduals(x, q, error, inverse_volume, detail::Evaluation::kAutomatic, &J_automatic);
        ASSERT_TRUE(r_analytic.allFinite());
        ASSERT_TRUE(J_analytic.allFinite());
        ASSERT_EQ(J_analytic.rows(), 300);
        for (Eigen::Index i = 0; i < r_analytic.size(); ++i) {
          EXPECT_NEAR(r_analytic[i], r_automatic[i], 1e-10 * std::max(1.0, std::abs(r_automatic[i])));
          // On a plane (X = 0, Z = 0) |X/a1|^(2/e) has an unbounded second derivative for e > 1: the two
          // rotations' round-off (1e-18 m) moves the pose derivatives by up to ~1e-7 of the row there.
          const bool on_plane = i % 7 == 1 || i % 11 == 2 || i == 3;
          const double scale = std::max(1.0, J_automatic.row(i).cwiseAbs().maxCoeff()) * (on_plane ? 1e-6 : 1e-8);
          for (int k = 0; k < 11; ++k)
            ASSERT_NEAR(J_analytic(i, k), J_automatic(i, k), scale)
                << toString(error) << ", trial " << trial << ", point " << i << ", entry " << k;
        }
        const Eigen::VectorXd r_only = detail::superquadricResiduals(x, q, error, inverse_volume, evaluation, nullptr);
        EXPECT_EQ(r_only, r_analytic);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 48);
}

// --- Inputs and settings --------------------------------------------------------------------------------

Superquadric rock() {
  Superquadric sq;
  sq.a = Vec3(0.025, 0.02, 0.015);
  sq.e = Eigen::Vector2d(0.8, 0.6);
  sq.T_world_sq.translate(Vec3(0.2, 0.1, 0.01)).rotate(Eigen::AngleAxisd(0.4, Vec3::UnitZ()));
  return sq;
}

TEST(SuperquadricFit, TooFewPointsIsAStatus) {
  std::mt19937_64 rng(5);
  std::vector<Vec3> points = sampleTruth(rock(), 300, true, rng);
  points.resize(19);
  const SuperquadricFit fit = fitSuperquadric(points);
  EXPECT_EQ(fit.status, SuperquadricFitStatus::kTooFewPoints);
  EXPECT_EQ(fit.points, 19u);
  EXPECT_EQ(fit.starts, 0);
  EXPECT_STREQ(toString(fit.status), "too few points");
  // Twenty, but one of them NaN.
  points.push_back(Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(fitSuperquadric(points).status, SuperquadricFitStatus::kTooFewPoints);
  EXPECT_EQ(fitSuperquadric({}).status, SuperquadricFitStatus::kTooFewPoints);
}

TEST(SuperquadricFit, NonFinitePointsAreSkipped) {
  std::mt19937_64 rng(6);
  const std::vector<Vec3> clean = withNoise(sampleTruth(rock(), 400, true, rng), 0.0005, rng);
  std::vector<Vec3> dirty;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < clean.size(); ++i) {
    if (i % 10 == 0) dirty.emplace_back(nan, 0.0, 0.0);
    if (i % 25 == 0) dirty.emplace_back(0.0, -inf, 0.0);
    dirty.push_back(clean[i]);
  }
  const SuperquadricFit a = fitSuperquadric(clean), b = fitSuperquadric(dirty);
  ASSERT_EQ(b.status, SuperquadricFitStatus::kOk);
  EXPECT_EQ(b.points, clean.size());
  EXPECT_EQ(a.superquadric.a, b.superquadric.a);
  EXPECT_EQ(a.superquadric.e, b.superquadric.e);
  EXPECT_TRUE(a.superquadric.T_world_sq.isApprox(b.superquadric.T_world_sq, 0.0));
  EXPECT_TRUE(std::isfinite(b.rms_radial_distance));
}

TEST(SuperquadricFit, MaxPointsTakesEveryKthPoint) {
  std::mt19937_64 rng(7);
  std::vector<Vec3> points = sampleTruth(rock(), 5000, true, rng);  // about 2,500 on the top
  ASSERT_GE(points.size(), 2001u);
  points.resize(2001);
  SuperquadricFitSettings settings;
  settings.max_points = 500;  // k = ceil(2001 / 500) = 5: points 0, 5, ..., 2000
  const SuperquadricFit fit = fitSuperquadric(points, settings);
  EXPECT_EQ(fit.status, SuperquadricFitStatus::kOk);
  EXPECT_EQ(fit.points, 401u);
  std::vector<Vec3> every_fifth;
  for (size_t i = 0; i < points.size(); i += 5) every_fifth.push_back(points[i]);
  settings.max_points = 0;
  const SuperquadricFit same = fitSuperquadric(every_fifth, settings);
  EXPECT_EQ(same.points, 401u);
  EXPECT_EQ(fit.superquadric.a, same.superquadric.a);
  EXPECT_LT(1e3 * meanAbsRadialDistance(fit.superquadric, sampleTruth(rock(), 300, true, rng)), 0.3);
}

TEST(SuperquadricFit, InitialGuessIsTheOnlyStart) {
  std::mt19937_64 rng(8);
  const Superquadric truth = rock();
  const std::vector<Vec3> points = withNoise(sampleTruth(truth, 1000, true, rng), 0.0005, rng);
  Superquadric guess = truth;
  guess.a *= 1.3;
  guess.a.z() = 2.0;  // beyond max_size: clamped
  guess.e = Eigen::Vector2d(1.0, 0.05);  // e2 below min_exponent: clamped
  guess.T_world_sq.translate(Vec3(0.004, -0.003, 0.005)).rotate(Eigen::AngleAxisd(0.2, Vec3::UnitX()));
  const SuperquadricFit fit = fitSuperquadric(points, guess);
  ASSERT_EQ(fit.status, SuperquadricFitStatus::kOk);
  EXPECT_EQ(fit.starts, 1);
  EXPECT_DOUBLE_EQ(fit.initial.a.z(), SuperquadricFitSettings{}.max_size);
  EXPECT_DOUBLE_EQ(fit.initial.e[1], SuperquadricFitSettings{}.min_exponent);
  EXPECT_LT(1e3 * meanAbsRadialDistance(fit.superquadric, sampleTruth(truth, 300, true, rng)), 0.8);
  guess.e[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fitSuperquadric(points, guess), std::invalid_argument);
}

TEST(SuperquadricFit, OneStartOrNoSubsampleFitAsWell) {
  // The rock lies with its north-south axis up: the single start along the principal axis closest to
  // world z finds it, and so do the three starts run on all points instead of a subsample.
  std::mt19937_64 rng(12);
  const Superquadric truth = rock();
  const std::vector<Vec3> points = withNoise(sampleTruth(truth, 2000, true, rng), 0.0005, rng);
  const std::vector<Vec3> held_out = sampleTruth(truth, 500, true, rng);
  SuperquadricFitSettings one;
  one.all_axis_starts = false;
  SuperquadricFitSettings no_subsample;
  no_subsample.start_points = 0;
  for (const SuperquadricFitSettings& settings : {SuperquadricFitSettings{}, one, no_subsample}) {
    const SuperquadricFit fit = fitSuperquadric(points, settings);
    ASSERT_EQ(fit.status, SuperquadricFitStatus::kOk);
    EXPECT_EQ(fit.starts, settings.all_axis_starts ? 3 : 1);
    EXPECT_LT(1e3 * meanAbsRadialDistance(fit.superquadric, held_out), 0.15);
    EXPECT_NEAR(fit.superquadric.T_world_sq.linear()(2, 2), 1.0, 0.01);  // z_sq up, as the truth's
    // Seen from above, the top's height is determined; the centre and a3 only up to a trade-off
    // (a3 came out 17.4 mm for 15 mm, the centre 2.4 mm lower, the same top within 0.1 mm).
    const double top = fit.superquadric.T_world_sq.translation().z() + fit.superquadric.a.z();
    EXPECT_NEAR(top, truth.T_world_sq.translation().z() + truth.a.z(), 0.0005);
    EXPECT_NEAR(fit.superquadric.a.z(), truth.a.z(), 0.2 * truth.a.z());
    EXPECT_NEAR(fit.superquadric.e[0], truth.e[0], 0.1);
  }
}

TEST(SuperquadricFit, AutomaticDifferentiationGivesTheSameFit) {
  std::mt19937_64 rng(9);
  const std::vector<Vec3> points = withNoise(sampleTruth(rock(), 500, true, rng), 0.0005, rng);
  for (const SuperquadricError error : {SuperquadricError::kPaper, SuperquadricError::kSolinaBajcsy, SuperquadricError::kRadial}) {
    SuperquadricFitSettings settings;
    settings.error = error;
    const SuperquadricFit analytic = fitSuperquadric(points, settings);
    settings.analytic_jacobian = false;
    const SuperquadricFit automatic = fitSuperquadric(points, settings);
    ASSERT_EQ(analytic.status, SuperquadricFitStatus::kOk);
    ASSERT_EQ(automatic.status, SuperquadricFitStatus::kOk);
    EXPECT_NEAR(analytic.final_cost, automatic.final_cost, 1e-6 * analytic.final_cost);
    EXPECT_TRUE(analytic.superquadric.a.isApprox(automatic.superquadric.a, 1e-4)) << toString(error);
    EXPECT_TRUE(analytic.superquadric.e.isApprox(automatic.superquadric.e, 1e-4)) << toString(error);
  }
}

TEST(SuperquadricFit, InvalidSettingsThrowWithOneLine) {
  std::mt19937_64 rng(10);
  const std::vector<Vec3> points = sampleTruth(rock(), 200, true, rng);
  EXPECT_EQ(SuperquadricFitSettings{}.validate(), "");
  const auto bad = [](auto change) {
    SuperquadricFitSettings s;
    change(s);
    return s;
  };
  const std::vector<SuperquadricFitSettings> invalid = {
      bad([](SuperquadricFitSettings& s) { s.min_exponent = 0.0; }),
      bad([](SuperquadricFitSettings& s) { s.max_exponent = 0.05; }),
      bad([](SuperquadricFitSettings& s) { s.max_exponent = 5.0; }),
      bad([](SuperquadricFitSettings& s) { s.min_size = -0.001; }),
      bad([](SuperquadricFitSettings& s) { s.max_size = std::numeric_limits<double>::infinity(); }),
      bad([](SuperquadricFitSettings& s) { s.max_size = 0.0005; }),
      bad([](SuperquadricFitSettings& s) { s.max_iterations = 0; }),
      bad([](SuperquadricFitSettings& s) { s.function_tolerance = std::numeric_limits<double>::quiet_NaN(); }),
      bad([](SuperquadricFitSettings& s) { s.min_points = 5; }),
      bad([](SuperquadricFitSettings& s) { s.max_points = 15; }),
      bad([](SuperquadricFitSettings& s) { s.start_points = 15; }),
      bad([](SuperquadricFitSettings& s) { s.error = static_cast<SuperquadricError>(7); }),
  };
  for (const SuperquadricFitSettings& s : invalid) {
    const std::string text = s.validate();
    EXPECT_FALSE(text.empty());
    try {
      fitSuperquadric(points, s);
      ADD_FAILURE() << "no exception for: " << text;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what, "fitSuperquadric: " + text);
      EXPECT_EQ(what.find('\n'), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace tactex::solvers
