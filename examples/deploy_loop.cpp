// The SL controller as deployed: control::SampledController in a plain fixed-rate loop (1 kHz by
// default; std::chrono::steady_clock and sleep_until), driving a simulated arm in place of the
// robot: the problem's true plant, integrated by RK4 under the held u until the next sample, with
// the problem's real loop around it (sim::Robot: the delay, the sensing, the drive, elastic
// joints; docs/real-arm.md). Prints the tracking error and the time one step() takes. How a
// ros2_control controller or a Python loop wraps the same class: docs/deploy.md.
//
//   sltune_deploy_loop [PROBLEM] [--gains FILE] [--case NAME] [--seconds S] [--rate HZ]
//
// PROBLEM (default problems/ur5e_robust.yaml) gives the arm, its reference and disturbance.
// The controller is the case's gains on the problem's nominal model at --rate, or with --gains
// the controller that gain file describes (io::load_controller: its sample time, the URDF it
// records, checked by its SHA-256). Exit 0, or 1 when the arm left the problem's bound.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "sltune/control/sampled_controller.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/sim/robot.hpp"
#include "sltune/sim/substeps.hpp"
#include "sltune/sltune.hpp"

namespace {

using namespace sltune;
using Clock = std::chrono::steady_clock;

/// Runs `c` against `truth` for `seconds`, one sample every c.sample_time() of wall time.
template <class Plant>
int run(const Plant& truth, control::SampledController<Plant>& c, const sim::Scenario& sc,
        const sim::SimSettings& problem_settings, double seconds) {
  constexpr int N = Plant::kDof;
  using V = Vec<double, N>;
  const double h = c.sample_time();
  sim::SimSettings set = problem_settings;
  set.step = h;
  set.steps = std::max(1, static_cast<int>(std::lround(seconds / h)));
  set.substeps = 0;
  const int n_sub = sim::substeps(truth, sc, set, sim::Mode::kSampled);  // RK4 kept stable
  // The arm: the problem's true plant inside its real loop (what the controller reads, what the
  // joint gets of its command, elastic joints' motors).
  sim::Robot<Plant> robot(truth, sc, set, n_sub);

  std::printf("%d joints at %g Hz for %g s (%d RK4 steps of the arm per sample)\n", N, 1 / h,
              set.steps * h, n_sub);
  std::printf("%8s %14s %14s %14s %14s %6s\n", "t [s]", "rms |e|", "max |e|", "step mean [us]",
              "step max [us]", "late");
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(h));
  const int report_every = std::max(1, static_cast<int>(std::lround(1.0 / h)));
  double sum_sq = 0, max_e = 0, step_us = 0, max_us = 0;
  int late = 0, samples = 0;
  auto next = Clock::now();
  for (int k = 0; k <= set.steps; ++k) {
    const double t = k * h;
    V r, rd, rdd;
    for (int i = 0; i < N; ++i) sc.reference[i].eval(t, r(i), rd(i), rdd(i));
    const V q = robot.q();
    V qm, qdm;
    robot.read(qm, qdm);  // the encoders and the driver's velocity

    const auto t0 = Clock::now();
    const V u = c.step(qm, qdm, r, rd, rdd);  // the control loop's one call
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();

    step_us += us;
    max_us = std::max(max_us, us);
    const V e = r - q;
    sum_sq += e.squaredNorm() / N;
    max_e = std::max(max_e, e.cwiseAbs().maxCoeff());
    ++samples;
    if (k % report_every == 0 || k == set.steps)
      std::printf("%8.3f %14.4e %14.4e %14.3f %14.3f %6d\n", t, std::sqrt(sum_sq / samples), max_e,
                  step_us / samples, max_us, late);
    if (!(std::max(q.cwiseAbs().maxCoeff(), robot.qd().cwiseAbs().maxCoeff()) <=
          set.max_abs_state)) {
      std::printf("the arm left |q|, |q'| <= %g at t = %g s\n", set.max_abs_state, t);
      return 1;
    }
    if (k == set.steps) break;

    // The robot's part: u goes through the delay and the drive; the arm moves under the
    // torque it gets until the next sample.
    robot.step(u);

    next += period;
    if (Clock::now() > next) ++late;  // the sample's work took longer than the period
    std::this_thread::sleep_until(next);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The SL controller in a plain real-time loop against a simulated arm"};
  std::string problem = std::string(SLTUNE_SOURCE_DIR) + "/problems/ur5e_robust.yaml";
  std::string gains, case_name;
  double seconds = 3, rate = 1000;
  app.add_option("problem", problem, "problem file: the arm, the reference (default: UR5e)");
  app.add_option("--gains", gains, "the controller of this gain file instead of the case's gains");
  app.add_option("--case", case_name, "the case (default: the problem's first)");
  app.add_option("--seconds", seconds, "how long to run (default 3)")->check(CLI::PositiveNumber);
  app.add_option("--rate", rate, "samples per second without --gains (default 1000)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    const sim::Problem p = io::load_problem(problem);
    const sim::Scenario& sc =
        *io::select_cases(p,
                          case_name.empty() ? std::vector<std::string>{p.cases.front().name}
                                            : std::vector<std::string>{case_name},
                          "--case")
             .front();
    return sim::visit_plants(p, [&](const auto& truth, const auto& nominal) {
      using Plant = std::decay_t<decltype(truth)>;
      if (gains.empty()) {
        control::SampledController<Plant> c(sc.design, 1 / rate, nominal);
        return run(truth, c, sc, p.settings, seconds);
      }
      control::AnySampledController any = io::load_controller(gains, case_name);
      control::SampledController<Plant>* c = any.get<Plant>();
      if (c == nullptr)
        throw ConfigError(gains, "a controller of " + std::to_string(any.dof()) +
                                     " joints; the problem's arm has " +
                                     std::to_string(Plant::kDof));
      return run(truth, *c, sc, p.settings, seconds);
    });
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
