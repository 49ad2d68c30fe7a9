// A simulation problem as plain data: the true plant, the controller's nominal model, the time
// grid and the cases. Loaded by io::load_problem; run by sim::simulate.
#pragma once

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "sltune/model/any_plant.hpp"
#include "sltune/sim/rollout.hpp"
#include "sltune/sim/scenario.hpp"

namespace sltune::sim {

struct Problem {
  std::string name;
  std::string source;      ///< file it was loaded from
  model::AnyPlant truth;   ///< the plant simulated
  model::AnyPlant nominal; ///< the model inside the controller (same plant type as truth)
  SimSettings settings;
  std::vector<Scenario> cases;
  std::vector<std::string> warnings;  ///< what the loader warns of (front ends print them)
  std::vector<std::string> reference_files;  ///< the CSV trajectories its cases read

  int dof() const;
  std::vector<std::string> coordinates() const;
  std::vector<bool> angular() const;
  /// Index of the case called `name`, or -1.
  int find_case(const std::string& name) const;
};

/// Calls f(truth, nominal) with both plants as their concrete type.
template <class F>
decltype(auto) visit_plants(const Problem& p, F&& f) {
  return std::visit(
      [&](const auto& truth) -> decltype(auto) {
        using P = std::decay_t<decltype(truth)>;
        return f(truth, std::get<P>(p.nominal));
      },
      p.truth);
}

/// Runs one case of `problem` with `design` in `mode`; fills `trace` when given (it is resized
/// to the run's samples before the run starts).
RolloutResult<double> simulate(const Problem& problem, const Scenario& scenario,
                               const control::Design<double>& design, Mode mode,
                               Trace* trace = nullptr);

/// CSV column names of a trace: t, q:<c>, qdot:<c>, ref:<c>, u:<c>, k1, k2, dhat:<c>.
std::vector<std::string> trace_columns(const Problem& problem);

}  // namespace sltune::sim
