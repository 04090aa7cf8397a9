#include "grade_spread.h"

#include <cmath>

namespace lbdem::leach {

namespace {

constexpr double kPi = 3.14159265358979323846;

// SplitMix64 (Steele, Lea and Flood 2014): a well-mixed 64-bit sequence from any state.
std::uint64_t splitMix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Uniform in (0, 1): the top 53 bits, offset by half a unit.
double uniform(std::uint64_t& state) { return (double(splitMix(state) >> 11) + 0.5) * 0x1.0p-53; }

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The mean of exp(sigma z - sigma^2 / 2) over z normal truncated to [-b, b].
double truncatedMean(double sigma) {
  const double b = kGradeDeviateBound;
  return (normalCdf(b - sigma) - normalCdf(-b - sigma)) / (normalCdf(b) - normalCdf(-b));
}

double logSigma(double cv) { return std::sqrt(std::log1p(cv * cv)); }

}  // namespace

double gradeFactor(double cv, std::uint64_t seed, long id) {
  if (!(cv > 0.0)) return 1.0;
  std::uint64_t state = seed * 0xD1B54A32D192ED03ULL ^ std::uint64_t(id) * 0x8CB92BA72F3D8DD7ULL;
  double z;
  do {  // Box-Muller, redrawn outside the bound: the normal truncated exactly
    const double u1 = uniform(state), u2 = uniform(state);
    z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  } while (std::abs(z) > kGradeDeviateBound);
  const double sigma = logSigma(cv);
  return std::exp(sigma * z - 0.5 * sigma * sigma) / truncatedMean(sigma);
}

double largestGradeFactor(double cv) {
  if (!(cv > 0.0)) return 1.0;
  const double sigma = logSigma(cv);
  return std::exp(kGradeDeviateBound * sigma - 0.5 * sigma * sigma) / truncatedMean(sigma);
}

}  // namespace lbdem::leach
