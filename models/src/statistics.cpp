#include <tactex/models/statistics.hpp>

#include <algorithm>
#include <cmath>

namespace tactex {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double rank = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  return v[std::min(v.size() - 1, static_cast<size_t>(rank + 0.5))];
}

}  // namespace tactex
