#include "sltune/sim/problem.hpp"

#include <Eigen/Eigenvalues>
#include <utility>

#include "sltune/sim/substeps.hpp"

namespace sltune::sim {

int Problem::dof() const {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::kDof; }, truth);
}

std::vector<std::string> Problem::coordinates() const {
  return std::visit(
      [](const auto& p) {
        std::vector<std::string> out;
        for (int i = 0; i < p.kDof; ++i) out.emplace_back(p.coord(i));
        return out;
      },
      truth);
}

std::vector<bool> Problem::angular() const {
  return std::visit(
      [](const auto& p) {
        std::vector<bool> out;
        for (int i = 0; i < p.kDof; ++i) out.push_back(p.angular(i));
        return out;
      },
      truth);
}

int Problem::find_case(const std::string& case_name) const {
  for (size_t i = 0; i < cases.size(); ++i)
    if (cases[i].name == case_name) return static_cast<int>(i);
  return -1;
}

RolloutResult<double> simulate(const Problem& problem, const Scenario& scenario,
                               const control::Design<double>& design, Mode mode, Trace* trace) {
  SimSettings settings = problem.settings;
  settings.mode = mode;
  if (trace != nullptr) *trace = Trace(problem.dof(), settings.steps + 1, settings.loop.active());
  return visit_plants(problem, [&](const auto& truth, const auto& nominal) {
    return rollout(truth, nominal, scenario, settings, design, trace);
  });
}

std::vector<std::string> trace_columns(const Problem& problem) {
  const std::vector<std::string> c = problem.coordinates();
  std::vector<std::string> cols{"t"};
  for (const char* prefix : {"q:", "qdot:", "ref:", "u:"})
    for (const auto& n : c) cols.push_back(prefix + n);
  cols.push_back("k1");
  cols.push_back("k2");
  for (const auto& n : c) cols.push_back("dhat:" + n);
  if (problem.settings.loop.active())
    for (const char* prefix : {"q_meas:", "qdot_meas:", "torque:"})
      for (const auto& n : c) cols.push_back(prefix + n);
  return cols;
}

Stiffness spring_modes(const Eigen::MatrixXd& inv, const Eigen::VectorXd& stiffness,
                       const Eigen::VectorXd& damping) {
  const int n = static_cast<int>(stiffness.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(2 * n, 2 * n), D = K;
  for (int i = 0; i < n; ++i)
    for (const auto& [to, v] : {std::pair{&K, stiffness(i)}, std::pair{&D, damping(i)}}) {
      (*to)(i, i) = (*to)(n + i, n + i) = v;
      (*to)(i, n + i) = (*to)(n + i, i) = -v;
    }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(4 * n, 4 * n);
  a.topRightCorner(2 * n, 2 * n).setIdentity();
  a.bottomLeftCorner(2 * n, 2 * n) = -inv * K;
  a.bottomRightCorner(2 * n, 2 * n) = -inv * D;
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(a);
  Stiffness out;
  if (eig.info() != Eigen::Success) return out;
  for (int j = 0; j < 4 * n; ++j) {
    const double rate = std::abs(eig.eigenvalues()(j));
    if (rate <= out.rate) continue;
    out.rate = rate;
    eig.eigenvectors().col(j).head(n).cwiseAbs().maxCoeff(&out.coord);
  }
  return out;
}

}  // namespace sltune::sim
