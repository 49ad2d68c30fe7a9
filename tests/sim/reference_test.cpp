#include <gtest/gtest.h>

#include <cmath>

#include "sltune/sim/scenario.hpp"

namespace {

using namespace sltune;

TEST(Reference, DerivativesMatchFiniteDifferences) {
  sim::CoordReference r;
  r.offset = 0.3;
  r.terms = {{1.0, 1.0, M_PI / 2}, {0.4, 0.25, 0.1}, {0.2, 3.0, -1.0}};
  for (double t : {0.0, 0.7, 3.1, 12.0}) {
    const double h = 1e-4;
    double x, xd, xdd, xp, xpd, xpdd, xm, xmd, xmdd;
    r.eval(t, x, xd, xdd);
    r.eval(t + h, xp, xpd, xpdd);
    r.eval(t - h, xm, xmd, xmdd);
    EXPECT_NEAR(xd, (xp - xm) / (2 * h), 1e-7);
    EXPECT_NEAR(xdd, (xpd - xmd) / (2 * h), 1e-7);
    EXPECT_NEAR(xdd, (xp - 2 * x + xm) / (h * h), 1e-5);
  }
}

TEST(Reference, ConstantHasZeroDerivatives) {
  sim::CoordReference r;
  r.offset = 2.0;
  double x, xd, xdd;
  r.eval(5.0, x, xd, xdd);
  EXPECT_EQ(x, 2.0);
  EXPECT_EQ(xd, 0.0);
  EXPECT_EQ(xdd, 0.0);
}

TEST(Disturbance, PulseIsActiveOnHalfOpenInterval) {
  sim::Disturbance d;
  d.constant = {0.5, 0.5, 0.5};
  d.pulses = {{0, 2.0, 30.0, 31.0}};
  EXPECT_EQ(d.at<3>(29.999)(0), 0.5);
  EXPECT_EQ(d.at<3>(30.0)(0), 2.5);
  EXPECT_EQ(d.at<3>(30.5)(0), 2.5);
  EXPECT_EQ(d.at<3>(31.0)(0), 0.5);
  EXPECT_EQ(d.at<3>(30.5)(1), 0.5);
}

}  // namespace
