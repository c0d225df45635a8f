#include <tactex/sim/counter_rng.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex::sim {
namespace {

TEST(CounterRng, InverseNormalCdfKnownQuantiles) {
  EXPECT_NEAR(inverseNormalCdf(0.5), 0.0, 1e-9);
  EXPECT_NEAR(inverseNormalCdf(0.975), 1.959963984540054, 1e-8);
  EXPECT_NEAR(inverseNormalCdf(0.001), -3.090232306167813, 1e-7);
  EXPECT_THROW(inverseNormalCdf(0.0), std::domain_error);
}

TEST(CounterRng, NormalDrawsHaveUnitMomentsAndStreamsAreIndependent) {
  const int n = 200000;
  double s = 0, s2 = 0, cross = 0;
  for (int i = 0; i < n; ++i) {
    const double a = toStandardNormal(counterHash(5, Stream::kStaticNoise, 0, i));
    const double b = toStandardNormal(counterHash(5, Stream::kTemporalNoise, 0, i));
    s += a;
    s2 += a * a;
    cross += a * b;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.015);
  EXPECT_NEAR(cross / n, 0.0, 0.01);
  EXPECT_EQ(counterHash(1, Stream::kEdgeFlicker, 2, 3), counterHash(1, Stream::kEdgeFlicker, 2, 3));
  EXPECT_NE(counterHash(1, Stream::kEdgeFlicker, 2, 3), counterHash(1, Stream::kEdgeFlicker, 3, 2));
}

}  // namespace
}  // namespace tactex::sim
