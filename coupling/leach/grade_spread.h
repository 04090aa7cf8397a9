#pragma once
// A bed whose grade varies from particle to particle (leach.grade_spread): each particle's molar
// density is the case's times a factor drawn from a lognormal distribution of mean 1 and
// coefficient of variation cv (ore grades spread so: a few rich particles, many near the mean),
// its normal deviate truncated to [-3, 3] so that no particle's grade exceeds a bound known
// before the run, and rescaled so that the truncated distribution's mean is 1 exactly. A
// particle's factor follows from (seed, id) alone: the same on every rank and whatever the order
// of the bed, and the same particle keeps it through a restart or a settling.

#include <cstdint>

namespace lbdem::leach {

inline constexpr double kGradeDeviateBound = 3.0;

// The factor of particle `id` (1 for cv = 0). cv >= 0.
double gradeFactor(double cv, std::uint64_t seed, long id);

// The largest factor gradeFactor can return for this cv: exp(3 sigma - sigma^2 / 2) over the
// truncated mean, sigma^2 = ln(1 + cv^2).
double largestGradeFactor(double cv);

}  // namespace lbdem::leach
