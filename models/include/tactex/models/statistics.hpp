#pragma once
// Summary statistics the evaluations print: NaN for an empty sample.

#include <vector>

namespace tactex {

/// The middle value (the mean of the two middle ones for an even count); NaN when empty.
double median(std::vector<double> values);

/// The value of rank round(q (n - 1)) in sorted order, q in [0, 1]; NaN when empty.
double percentile(std::vector<double> values, double q);

}  // namespace tactex
