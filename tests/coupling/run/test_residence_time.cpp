// The residence-time analysis of a breakthrough curve (coupling/run/residence_time.h): moments of
// the sampled curve, the two models against what is known of them in closed form, and the fits
// recovering the parameters of curves made from the models.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "residence_time.h"

using namespace lbdem::coupling;

namespace {

std::vector<double> times(double end, int n) {
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) t[std::size_t(k)] = end * (k + 1) / n;
  return t;
}

// The inverse Gaussian has area 1, mean tau and variance 2 tau^2 / Pe; the trapezoidal rule on
// 4000 samples over 5 tau leaves 1e-6 of those.
TEST(ResidenceTime, AdvectionDispersionCurveHasTheMomentsOfTheModel) {
  const double tau = 120.0, pe = 30.0;
  const std::vector<double> t = times(5 * tau, 4000);
  std::vector<double> e;
  for (double s : t) e.push_back(advectionDispersionE(s, tau, pe));
  const ResidenceTimeMoments m = curveMoments(t, e);
  EXPECT_NEAR(m.area, 1.0, 1e-6);
  EXPECT_NEAR(m.mean / tau, 1.0, 1e-6);
  EXPECT_NEAR(m.variance / (2 * tau * tau / pe), 1.0, 1e-5);
}

// With beta = 1 the mobile-immobile transform is the ADE's, whose inverse is closed-form: the
// Talbot inversion reproduces it to 1e-8 of the peak. With beta < 1 the mean time stays tau (the
// whole liquid's), the variance grows, and the tail is longer.
TEST(ResidenceTime, MobileImmobileModelReducesToTheAdvectionDispersionOneAndKeepsTheMeanTime) {
  const double tau = 100.0, pe = 40.0;
  const double peak = advectionDispersionE(tau * (std::sqrt(1 + 9 / (pe * pe)) - 3 / pe), tau, pe);
  for (double s : {20.0, 60.0, 90.0, 100.0, 130.0, 250.0}) {
    EXPECT_NEAR(mobileImmobileE(s, tau, pe, 1.0, 1.0), advectionDispersionE(s, tau, pe),
                1e-8 * peak)
        << "t = " << s;
  }
  const std::vector<double> t = times(12 * tau, 6000);
  std::vector<double> e;
  for (double s : t) e.push_back(mobileImmobileE(s, tau, pe, 0.7, 1.5));
  const ResidenceTimeMoments m = curveMoments(t, e);
  std::printf("MIM beta 0.7 omega 1.5: area %.7f, mean / tau %.7f, variance / ADE's %.3f\n", m.area,
              m.mean / tau, m.variance / (2 * tau * tau / pe));
  EXPECT_NEAR(m.area, 1.0, 1e-5);
  EXPECT_NEAR(m.mean / tau, 1.0, 1e-4);
  EXPECT_GT(m.variance, 2.0 * (2 * tau * tau / pe));
}

// Fits to curves made from the models (sampled as a run would write them) recover their
// parameters; the ADE fitted to a mobile-immobile curve leaves a residual many times the MIM's.
TEST(ResidenceTime, FitsRecoverTheParametersOfTheirModels) {
  const double tau = 150.0, pe = 25.0;
  const std::vector<double> t = times(6 * tau, 600);
  std::vector<double> ade, mim;
  for (double s : t) {
    ade.push_back(advectionDispersionE(s, tau, pe));
    mim.push_back(mobileImmobileE(s, tau, pe, 0.65, 0.8));
  }
  const ModelFit a = fitAdvectionDispersion(t, ade);
  EXPECT_TRUE(a.converged);
  EXPECT_NEAR(a.tau / tau, 1.0, 1e-6);
  EXPECT_NEAR(a.peclet / pe, 1.0, 1e-6);
  EXPECT_LT(a.residual, 1e-8);

  const ModelFit m = fitMobileImmobile(t, mim);
  std::printf("MIM fit: tau %.6f, Pe %.6f, beta %.6f, omega %.6f, residual %.2e (%d iterations)\n",
              m.tau, m.peclet, m.mobileFraction, m.omega, m.residual, m.iterations);
  EXPECT_TRUE(m.converged);
  // The curve is exact to the inversion's 1e-9 of the peak: the parameters to 1e-6.
  EXPECT_NEAR(m.tau / tau, 1.0, 1e-6);
  EXPECT_NEAR(m.peclet / pe, 1.0, 1e-6);
  EXPECT_NEAR(m.mobileFraction, 0.65, 1e-6);
  EXPECT_NEAR(m.omega / 0.8, 1.0, 1e-6);
  const ModelFit wrong = fitAdvectionDispersion(t, mim);
  std::printf("ADE fitted to the MIM curve: tau %.3f, Pe %.3f, residual %.2e\n", wrong.tau,
              wrong.peclet, wrong.residual);
  EXPECT_GT(wrong.residual, 100 * m.residual);
}

}  // namespace
