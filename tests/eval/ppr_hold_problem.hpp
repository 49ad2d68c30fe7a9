// The small problem the tests of joint and velocity limits share: the PPR robot (a URDF the
// test writes beside it as robot.urdf) from rest to x = 1 with the problem's gains (k2d = 1.2,
// an underdamped error), one constraint line of its own, a small uncertainty box and a short
// COBYLA tune.
#pragma once

#include <string>

#include "../test_util.hpp"

namespace sltune::test {

/// The problem `name` with `constraint` (a line under constraints:).
inline std::string PprHoldProblem(const std::string& name, const std::string& constraint) {
  return Replace(Replace(R"(name: NAME
plant:
  model: urdf
  file: robot.urdf
  true: {links.link1.mass: 5, links.link2.mass: 10, links.link3.mass: 15}
simulation: {step: 0.05, horizon: 15}
initial:
  q: {x: 0, y: 0, theta: 0}
cases:
  - name: hold
    reference:
      x: {constant: 1}
      y: {constant: 2}
      theta: {unit: deg, constant: 90}
    gains: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}
uncertainty:
  parameters:
    links.link1.mass: {relative: 0.2}
    links.link2.mass: {relative: 0.2}
  include: [true]
  training: {method: sobol, count: 3, seed: 1}
objective:
  modes: [continuous, sampled]
  aggregate: mean
  normalise: problem_gains
constraints:
  condition21_margin: 0.1
  CONSTRAINT
design:
  k1d: {min: 0.1, max: 20}
  k2d: {min: 0.1, max: 20}
  alpha1: {min: 0.01, max: 20}
  alpha2: {min: 0.01, max: 20}
  alpha_d: {min: 0.01, max: 20}
  k1_0: {min: 0.1, max: 20}
  k2_0: {min: 0.1, max: 20}
optimizer:
  stages: [nlopt:LN_COBYLA]
  max_evals: 150
  seed: 1
)",
                         "NAME", name),
                 "CONSTRAINT", constraint);
}

}  // namespace sltune::test
