#pragma once
// Counter-based random numbers: every draw is a pure function of (seed, stream, frame, pixel), so an
// image's noise does not depend on the order pixels are visited in, a pixel's static pattern error
// is fixed for a seed, and the same seed always gives the same images.

#include <cstdint>

namespace tactex::sim {

/// splitmix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Named independent streams of draws.
enum class Stream : std::uint64_t { kStaticNoise = 1, kTemporalNoise = 2, kEdgeFlicker = 3, kColorNoise = 4 };

/// Key of one (seed, stream, frame): hoisted out of per-pixel loops.
inline std::uint64_t frameKey(std::uint64_t seed, Stream stream, std::uint64_t frame) {
  return mix64(mix64(seed ^ (static_cast<std::uint64_t>(stream) << 56)) ^ frame);
}
inline std::uint64_t pixelHash(std::uint64_t frame_key, std::uint64_t pixel) { return mix64(frame_key ^ pixel); }

inline std::uint64_t counterHash(std::uint64_t seed, Stream stream, std::uint64_t frame, std::uint64_t pixel) {
  return pixelHash(frameKey(seed, stream, frame), pixel);
}

/// Uniform in [0, 1) with 53 random bits.
inline double toUniform(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

/// The 2^16 standard normal quantiles at (i + 0.5) / 2^16, built once.
const float* normalQuantileTable();

/// Standard normal draw from a hash: inverse CDF looked up in normalQuantileTable() by the hash's top
/// 16 bits, so |value| <= 4.17. Fast enough for 2 draws per pixel at 30 Hz.
inline float toStandardNormal(std::uint64_t h, const float* table = normalQuantileTable()) {
  return table[h >> 48];
}

/// Inverse of the standard normal CDF, p in (0, 1) (Acklam's rational approximation, relative
/// error < 1.2e-9).
double inverseNormalCdf(double p);

}  // namespace tactex::sim
