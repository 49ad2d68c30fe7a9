#include "sltune/control/sampled_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../alloc_count.hpp"
#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/sim/problem.hpp"
#include "sltune/sim/rollout.hpp"

namespace sltune::test {
namespace {

/// What the reference rollout logged of one case in the sampled reading (up to a divergence),
/// and the case's reference at its samples: the controller's inputs.
template <int N>
struct Logged {
  using V = Vec<double, N>;
  std::vector<V> q, qd, r, rd, rdd, u, dhat;
  std::vector<double> k1, k2;
};

template <class Plant>
Logged<Plant::kDof> RolloutLog(const Plant& truth, const Plant& nominal, const sim::Scenario& sc,
                               sim::SimSettings set, bool whole) {
  constexpr int N = Plant::kDof;
  set.mode = sim::Mode::kSampled;
  sim::Trace trace(N, set.steps + 1, set.loop.active());
  const sim::RolloutResult<double> res = sim::rollout(truth, nominal, sc, set, sc.design, &trace);
  if (whole) {
    EXPECT_FALSE(res.diverged) << sc.name;
  }
  EXPECT_EQ(trace.used, res.samples);
  Logged<N> log;
  for (int k = 0; k < trace.used; ++k) {
    const auto row = trace.rows.row(k);
    typename Logged<N>::V q, qd, r, rd, rdd, u, dhat;
    // With a real loop the controller steps on what it read (docs/real-arm.md).
    const int read = trace.loop ? 3 + 5 * N : 1;
    for (int i = 0; i < N; ++i) {
      q(i) = row(read + i);
      qd(i) = row(read + N + i);
      sc.reference[i].eval(k * set.step, r(i), rd(i), rdd(i));
      EXPECT_EQ(Bits(r(i)), Bits(row(1 + 2 * N + i))) << "the logged reference is the case's";
      u(i) = row(1 + 3 * N + i);
      dhat(i) = row(3 + 4 * N + i);
    }
    log.q.push_back(q);
    log.qd.push_back(qd);
    log.r.push_back(r);
    log.rd.push_back(rd);
    log.rdd.push_back(rdd);
    log.u.push_back(u);
    log.dhat.push_back(dhat);
    log.k1.push_back(row(1 + 4 * N));
    log.k2.push_back(row(2 + 4 * N));
  }
  return log;
}

/// Feeds the logged states and the case's reference to a SampledController sample by sample:
/// its u, k1, k2 and d_hat are the rollout's, every bit, and step() allocates nothing.
template <class Plant>
void ExpectTheRolloutsBits(const Plant& truth, const Plant& nominal, const sim::Scenario& sc,
                           const sim::SimSettings& set, bool whole) {
  constexpr int N = Plant::kDof;
  using C = control::SampledController<Plant>;
  const Logged<N> log = RolloutLog(truth, nominal, sc, set, whole);
  const int K = static_cast<int>(log.q.size());
  ASSERT_GT(K, 10);
  typename C::V dhat0;
  for (int i = 0; i < N; ++i) dhat0(i) = sc.dhat0[i];
  C c(sc.design, set.step, nominal, dhat0);
  std::vector<typename C::V> u(K), dhat(K);
  std::vector<double> k1(K), k2(K);
  const auto run = [&] {
    for (int k = 0; k < K; ++k) {
      k1[k] = c.k1();
      k2[k] = c.k2();
      dhat[k] = c.dhat();
      u[k] = c.step(log.q[k], log.qd[k], log.r[k], log.rd[k], log.rdd[k]);
    }
  };
  const long allocations = allocations_during(run);
  if (allocations >= 0) {
    EXPECT_EQ(allocations, 0) << "step() allocated";
  }
  int differ = 0;
  for (int k = 0; k < K && differ < 5; ++k) {
    bool same = Bits(k1[k]) == Bits(log.k1[k]) && Bits(k2[k]) == Bits(log.k2[k]);
    for (int i = 0; i < N; ++i)
      same = same && Bits(u[k](i)) == Bits(log.u[k](i)) && Bits(dhat[k](i)) == Bits(log.dhat[k](i));
    if (same) continue;
    ++differ;
    ADD_FAILURE() << sc.name << ", sample " << k << ": u " << u[k].transpose() << " against "
                  << log.u[k].transpose() << "; k1 " << k1[k] << " against " << log.k1[k] << "; k2 "
                  << k2[k] << " against " << log.k2[k];
  }
  // The run starts over after reset().
  c.reset();
  EXPECT_EQ(Bits(c.k1()), Bits(sc.design.k1_0));
  EXPECT_EQ(Bits(c.step(log.q[0], log.qd[0], log.r[0], log.rd[0], log.rdd[0])(0)),
            Bits(log.u[0](0)));
}

/// Every case of `problem_file`; `whole`: every case runs to its horizon.
void ExpectEveryCase(const std::string& problem_file, bool whole) {
  const sim::Problem p = io::load_problem(source_path(problem_file));
  for (const sim::Scenario& sc : p.cases)
    sim::visit_plants(p, [&](const auto& truth, const auto& nominal) {
      ExpectTheRolloutsBits(truth, nominal, sc, p.settings, whole);
    });
}

// The UR5e of its URDF: a 3 kg payload and friction on the true arm that the nominal model
// does not have, a pulse on the shoulder; both cases, 1000 samples each.
TEST(SampledController, IsTheSampledRolloutBitForBitOnTheUr5e) {
  const sim::Problem p = io::load_problem(source_path("problems/ur5e_robust.yaml"));
  ASSERT_NE(std::get<model::UrdfRobot6>(p.truth).p, std::get<model::UrdfRobot6>(p.nominal).p);
  ExpectEveryCase("problems/ur5e_robust.yaml", true);
}

// The Panda at 1 kHz: 7 joints, the sigmoid friction and motor inertia in the controller's
// model, a part in the hand it does not know of, its real loop (a delay, encoders, a filtered
// velocity, the drive, elastic joints); both cases, 6000 samples each.
TEST(SampledController, IsTheSampledRolloutBitForBitOnThePandaAt1kHz) {
  ExpectEveryCase("problems/panda_robust.yaml", true);
}

// The paper's three cases at 0.05 s, 1400 samples each (Case I's fast learning diverges in this
// reading within a second: its samples up to the divergence).
TEST(SampledController, IsTheSampledRolloutBitForBitOnTheClosedFormPprRobot) {
  ExpectEveryCase("problems/ppr_paper.yaml", false);
}

TEST(SampledController, AnyPlantStepsThroughSpansAsTheTypedOne) {
  const sim::Problem p = io::load_problem(source_path("problems/ur5e_robust.yaml"));
  const sim::Scenario& sc = p.cases.front();
  const auto& nominal = std::get<model::UrdfRobot6>(p.nominal);
  control::SampledController typed(sc.design, p.settings.step, nominal);
  control::AnySampledController any =
      control::AnySampledController::of(p.nominal, sc.design, p.settings.step);
  EXPECT_EQ(any.dof(), 6);
  EXPECT_EQ(any.sample_time(), p.settings.step);
  ASSERT_NE(any.get<model::UrdfRobot6>(), nullptr);
  EXPECT_EQ(any.get<model::UrdfRobot5>(), nullptr);
  using V = Vec<double, 6>;
  const V q = V::LinSpaced(-1, 1), qd = V::Constant(0.25), r = V::Constant(0.5), rd = V::Zero(),
          rdd = V::Constant(-0.125);
  for (int k = 0; k < 3; ++k) {
    const V want = typed.step(q, qd, r, rd, rdd);
    const VecX<double> got =
        any.step({q.data(), 6}, {qd.data(), 6}, {r.data(), 6}, {rd.data(), 6}, {rdd.data(), 6});
    ASSERT_EQ(got.size(), 6);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(Bits(got(i)), Bits(want(i)));
    EXPECT_EQ(Bits(any.k1()), Bits(typed.k1()));
    EXPECT_EQ(Bits(any.dhat()(5)), Bits(typed.dhat()(5)));
  }
  try {
    any.step({q.data(), 6}, {qd.data(), 5}, {r.data(), 6}, {rd.data(), 6}, {rdd.data(), 6});
    ADD_FAILURE() << "a 5-vector for a 6-joint arm was taken";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("qdot has 5 numbers; expected 6"), std::string::npos)
        << e.what();
  }
  // Several of a wrong size: the first in the call's order is named.
  try {
    any.step({q.data(), 5}, {qd.data(), 6}, {r.data(), 6}, {rd.data(), 6}, {rdd.data(), 5});
    ADD_FAILURE() << "5-vectors for a 6-joint arm were taken";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("step: q has 5 numbers; expected 6"), std::string::npos)
        << e.what();
  }
}

// g(q) = dV/dq, the potential's gradient (an independent path: the centres of mass in the root
// frame, not the recursion's bias), on arms whose friction laws (viscous, Coulomb and the
// Panda's offset sigmoid) all vanish at rest; and zero on the PPR robot, which moves in a
// horizontal plane.
template <class Plant>
void ExpectGravityIsThePotentialsGradient(const Plant& nominal, double h) {
  constexpr int N = Plant::kDof;
  using V = Vec<double, N>;
  const control::SampledController c(control::Design<double>{}, h, nominal);
  const control::AnySampledController any =
      control::AnySampledController::of(model::AnyPlant(nominal), control::Design<double>{}, h);
  for (const double phase : {0.0, 0.7, -1.9}) {
    V q;
    for (int i = 0; i < N; ++i) q(i) = std::sin(phase + 1.3 * i);
    const V g = c.gravity(q);
    constexpr double kDelta = 1e-6;
    for (int i = 0; i < N; ++i) {
      const double dV = (nominal.potential(V(q + kDelta * V::Unit(i))) -
                         nominal.potential(V(q - kDelta * V::Unit(i)))) /
                        (2 * kDelta);
      EXPECT_NEAR(g(i), dV, 1e-6 * (1 + g.cwiseAbs().maxCoeff())) << "joint " << i;
    }
    const VecX<double> g_any = any.gravity({q.data(), N});
    for (int i = 0; i < N; ++i) EXPECT_EQ(Bits(g_any(i)), Bits(g(i)));
  }
}

TEST(SampledController, GravityIsTheGradientOfThePotential) {
  const sim::Problem panda = io::load_problem(source_path("problems/panda_robust.yaml"));
  ExpectGravityIsThePotentialsGradient(std::get<model::UrdfRobot7>(panda.nominal),
                                       panda.settings.step);
  const sim::Problem ur5e = io::load_problem(source_path("problems/ur5e_robust.yaml"));
  ExpectGravityIsThePotentialsGradient(std::get<model::UrdfRobot6>(ur5e.nominal),
                                       ur5e.settings.step);
  const control::SampledController ppr(control::Design<double>{}, 0.01, ppr_table2());
  EXPECT_EQ(ppr.gravity(Vec<double, 3>(0.3, -0.2, 1.1)), (Vec<double, 3>::Zero()));
  const control::AnySampledController any =
      control::AnySampledController::of(ur5e.nominal, control::Design<double>{}, 0.01);
  const std::vector<double> five(5, 0.0);
  try {
    any.gravity(five);
    ADD_FAILURE() << "a 5-vector for a 6-joint arm was taken";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("gravity: q has 5 numbers; expected 6"), std::string::npos)
        << e.what();
  }
}

TEST(SampledController, RefusesASampleTimeThatIsNotPositive) {
  EXPECT_THROW(control::SampledController(control::Design<double>{}, 0.0, ppr_table2()),
               ArgumentError);
}

}  // namespace
}  // namespace sltune::test
