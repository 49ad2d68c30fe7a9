// The URDF plant against KDL 1.5 (ChainDynParam, ChainIdSolver_RNE) on a chain built straight
// from the URDF with urdfdom, sharing nothing with our reader or dynamics: M(q), C(q, q') q',
// g(q) and the inverse dynamics at random states, with the URDF's parameters and with
// perturbed ones (through the parameter vector on our side, the inertias on KDL's). KDL has no
// friction: for the Panda (robots/panda.urdf, Gaz et al.'s sigmoid law on every joint) KDL's
// C q' and inverse dynamics gain the law written here from the paper's formula.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "../../tools/sltune/kdl_model.hpp"
#include "sltune/io/urdf_file.hpp"
#include "sltune/model/urdf_robot.hpp"

namespace {

using namespace sltune;

using kdl::Perturbation;
using kdl::relative;

/// The largest relative error over 20 random states.
/// With `armature`, joint i carries a rotor of (i + 1) armature [kg m^2 or kg], which KDL has no
/// notion of: ours must be KDL's M plus that diagonal, and KDL's torques plus its a_i q''_i.
template <int N>
double compare(const std::shared_ptr<const model::UrdfModel>& model, const KDL::Chain& chain,
               const Perturbation& d, double armature) {
  EXPECT_EQ(static_cast<int>(chain.getNrOfJoints()), N);
  std::vector<double> p = model->nominal;
  for (size_t l = 0; l < model->links.size(); ++l) {
    p[5 * l] *= d.mass;
    for (int i = 0; i < 3; ++i) p[5 * l + 1 + i] += d.com(i);
    p[5 * l + 4] *= d.inertia;
  }
  Vec<double, N> a;
  for (int i = 0; i < N; ++i) p[model->armature_index() + i] = a(i) = armature * (i + 1);
  const model::UrdfRobotT<N> plant{model, p};
  // Gaz et al. 2019: tau_f = phi1 / (1 + e^(-phi2 (qd + phi3))) - phi1 / (1 + e^(-phi2 phi3))
  auto friction = [&](const Vec<double, N>& v) {
    Vec<double, N> out = Vec<double, N>::Zero();
    for (int i = 0; model->sigmoid_friction && i < N; ++i) {
      const double* phi = &p[model->sigmoid_index() + 3 * i];
      out(i) = phi[0] / (1 + std::exp(-phi[1] * (v(i) + phi[2]))) -
               phi[0] / (1 + std::exp(-phi[1] * phi[2]));
    }
    return out;
  };

  const Vec<double, 3>& g = model->gravity;
  KDL::ChainDynParam dyn(chain, KDL::Vector(g(0), g(1), g(2)));
  KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(g(0), g(1), g(2)));
  const KDL::Wrenches no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero());
  KDL::JntArray q(N), qd(N), qdd(N), coriolis(N), gravity(N), tau(N);
  KDL::JntSpaceInertiaMatrix H(N);

  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi), rate(-2, 2),
      accel(-5, 5);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    for (int i = 0; i < N; ++i) q(i) = angle(rng), qd(i) = rate(rng), qdd(i) = accel(rng);
    EXPECT_EQ(dyn.JntToMass(q, H), 0);
    EXPECT_EQ(dyn.JntToCoriolis(q, qd, coriolis), 0);
    EXPECT_EQ(dyn.JntToGravity(q, gravity), 0);
    EXPECT_EQ(rne.CartToJnt(q, qd, qdd, no_wrenches, tau), 0);

    const Vec<double, N> qv = kdl::from_kdl<N>(q), qdv = kdl::from_kdl<N>(qd),
                         qddv = kdl::from_kdl<N>(qdd);
    Mat<double, N> M, M0;
    Vec<double, N> F, F0;
    plant.dynamics(qv, qdv, M, F);
    plant.dynamics(qv, Vec<double, N>::Zero().eval(), M0, F0);
    const Vec<double, N> id = plant.inverse_dynamics(plant.config(qv), qdv, qddv);

    const Mat<double, N> H_rotors = kdl::from_kdl<N>(H) + Mat<double, N>(a.asDiagonal());
    const Vec<double, N> tau_rotors = kdl::from_kdl<N>(tau) + a.cwiseProduct(qddv) + friction(qdv);
    const double errors[] = {relative(M, H_rotors),
                             relative<Vec<double, N>>(F - F0, kdl::from_kdl<N>(coriolis) +
                                                                  friction(qdv)),
                             relative(F0, kdl::from_kdl<N>(gravity)), relative(id, tau_rotors)};
    const char* what[] = {"M", "C qd", "g", "inverse dynamics"};
    for (int k = 0; k < 4; ++k) {
      EXPECT_LE(errors[k], 1e-12) << what[k] << " at trial " << trial;
      worst = std::max(worst, errors[k]);
    }
  }
  return worst;
}

double compare(const std::string& robot, const Perturbation& d, const Vec<double, 3>& gravity,
               double armature = 0) {
  const std::string path = std::string(SLTUNE_SOURCE_DIR) + "/robots/" + robot + ".urdf";
  io::UrdfSettings settings;
  settings.gravity = gravity;
  const auto model = io::load_urdf(path, settings);
  const KDL::Chain chain = kdl::chain_of(path, d);
  switch (model->dof()) {
    case 2:
      return compare<2>(model, chain, d, armature);
    case 3:
      return compare<3>(model, chain, d, armature);
    case 6:
      return compare<6>(model, chain, d, armature);
    case 7:
      return compare<7>(model, chain, d, armature);
  }
  ADD_FAILURE() << robot << " has " << model->dof() << " coordinates";
  return 0;
}

const char* const kRobots[] = {"ppr", "arm2", "ur5e", "panda"};

TEST(UrdfKdl, NominalParametersMatchKdl) {
  for (const char* robot : kRobots) {
    SCOPED_TRACE(robot);
    compare(robot, {}, {0.0, 0.0, -9.81});
  }
}

// Gravity with a component along every axis, so that the PPR robot's prismatic joints and
// horizontal plane feel it too.
TEST(UrdfKdl, PerturbedParametersMatchKdl) {
  const Perturbation d{1.3, KDL::Vector(0.05, -0.05, 0.05), 0.7};
  for (const char* robot : kRobots) {
    SCOPED_TRACE(robot);
    compare(robot, d, {1.5, -2.5, -9.81});
  }
}

// The motors' reflected inertia is M's diagonal and nothing else: the Coriolis and gravity terms
// stay KDL's, M and the inverse dynamics gain a_i on the diagonal.
TEST(UrdfKdl, ArmatureAddsToTheDiagonal) {
  for (const char* robot : kRobots) {
    SCOPED_TRACE(robot);
    compare(robot, {}, {0.0, 0.0, -9.81}, 0.2);
  }
}

}  // namespace
