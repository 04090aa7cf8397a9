// The particles' grades drawn about the case's (coupling/leach/grade_spread.h) against the
// truncated lognormal they follow, its moments integrated here on their own; and the leaching law
// with a particle's own molar density: twice the mineral takes twice as long.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "grade_spread.h"
#include "shrinking_core.h"

using namespace lbdem::leach;

namespace {

// E[f^k] of f = exp(sigma z - sigma^2 / 2) / m, z normal truncated to [-3, 3], m making E[f] = 1:
// Simpson's rule over 6000 intervals of the truncated density.
double moment(double cv, int k) {
  const double sigma = std::sqrt(std::log(1.0 + cv * cv));
  auto integral = [&](int power) {
    const int n = 6000;
    const double a = -3.0, h = 6.0 / n;
    double sum = 0.0, mass = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double z = a + i * h, w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      const double density = std::exp(-0.5 * z * z);
      sum += w * density * std::exp(power * (sigma * z - 0.5 * sigma * sigma));
      mass += w * density;
    }
    return sum / mass;
  };
  const double mean = integral(1);
  return integral(k) / std::pow(mean, k);
}

}  // namespace

TEST(GradeSpread, NoSpreadIsTheCaseGrade) {
  for (long id : {1L, 7L, 123456L}) EXPECT_EQ(gradeFactor(0.0, 11, id), 1.0);
  EXPECT_EQ(largestGradeFactor(0.0), 1.0);
}

// 200 000 particles: the sample's mean within 4 standard errors of 1, its coefficient of
// variation within 1 % (about 4 standard errors of the estimate at this kurtosis) of the truncated
// distribution's, every factor at most the stated bound.
TEST(GradeSpread, FollowsTheTruncatedLognormal) {
  for (double cv : {0.2, 0.5, 1.0}) {
    const long n = 200000;
    double sum = 0.0, squares = 0.0, most = 0.0;
    for (long id = 1; id <= n; ++id) {
      const double f = gradeFactor(cv, 2024, id);
      sum += f;
      squares += f * f;
      most = std::max(most, f);
    }
    const double mean = sum / n, variance = squares / n - mean * mean;
    const double expectedVariance = moment(cv, 2) - 1.0;
    const double error = std::sqrt(expectedVariance / n);
    std::printf(
        "cv %.2f: mean %.5f (4 SE %.5f), cv %.4f against %.4f (untruncated %.2f), largest "
        "%.4f <= %.4f\n",
        cv, mean, 4 * error, std::sqrt(variance), std::sqrt(expectedVariance), cv, most,
        largestGradeFactor(cv));
    EXPECT_NEAR(mean, 1.0, 4.0 * error);
    EXPECT_NEAR(std::sqrt(variance) / std::sqrt(expectedVariance), 1.0, 0.01);
    EXPECT_LE(most, largestGradeFactor(cv) * (1.0 + 1e-12));
  }
}

// A particle's factor follows from the seed and its id, both mixed in: neighbouring ids and
// neighbouring seeds draw unrelated factors (no two of 1000 consecutive ids alike, nor any id's
// under two seeds; the lag-one correlation along the ids within 4 standard errors of 0).
TEST(GradeSpread, TheSeedAndTheIdBothChooseTheFactor) {
  const int n = 1000;
  std::vector<double> f(n);
  int sameSeed = 0;
  for (int k = 0; k < n; ++k) {
    f[std::size_t(k)] = gradeFactor(0.5, 7, k + 1);
    sameSeed += f[std::size_t(k)] == gradeFactor(0.5, 8, k + 1);
  }
  EXPECT_EQ(sameSeed, 0);
  std::vector<double> sorted = f;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  double mean = 0.0;
  for (double v : f) mean += v / n;
  double lag = 0.0, var = 0.0;
  for (int k = 0; k < n; ++k) {
    var += (f[std::size_t(k)] - mean) * (f[std::size_t(k)] - mean);
    if (k > 0) lag += (f[std::size_t(k)] - mean) * (f[std::size_t(k - 1)] - mean);
  }
  std::printf("lag-one correlation over %d ids: %.4f\n", n, lag / var);
  EXPECT_LT(std::abs(lag / var), 4.0 / std::sqrt(double(n)));
}

// Twice the molar density holds twice the mineral and takes twice as long to the same conversion
// at the same surface concentration (t is proportional to rhoB in both models' closed forms).
TEST(GradeSpread, ARicherParticleLeachesInProportion) {
  MineralProperties m;
  m.molarDensity = 400.0;
  m.stoichiometry = 1.5;
  m.rateConstant = 1e-5;
  m.shellDiffusivity = 2e-11;
  for (Geometry g : {Geometry::Sphere, Geometry::Cylinder}) {
    for (ParticleModel model : {ParticleModel::ShrinkingCore, ParticleModel::ShrinkingParticle}) {
      const LeachingLaw law(g, model, m);
      const LeachingParticle lean = LeachingLaw::fresh(0.004);
      const LeachingParticle rich = LeachingLaw::fresh(0.004, 800.0);
      EXPECT_NEAR(law.mineralHeld(rich) / law.mineralHeld(lean), 2.0, 1e-14);
      EXPECT_NEAR(law.timeToConvert(rich, 50.0, 0.3) / law.timeToConvert(lean, 50.0, 0.3), 2.0,
                  1e-12);
      EXPECT_EQ(law.uptakeRate(rich, 50.0), law.uptakeRate(lean, 50.0));
      LeachingParticle a = lean, b = rich;
      const double t = law.timeToConvert(lean, 50.0, 0.3);
      law.advance(a, 50.0, t);
      law.advance(b, 50.0, 2.0 * t);
      EXPECT_NEAR(law.conversion(a), 0.3, 1e-12);
      EXPECT_NEAR(law.conversion(b), 0.3, 1e-12);
    }
  }
}
