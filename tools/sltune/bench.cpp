#include "bench.hpp"

#include <ceres/jet.h>
#include <omp.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "kdl_model.hpp"
#include "sim/simd.hpp"
#include "sltune/control/sampled_controller.hpp"
#include "sltune/io/urdf_file.hpp"
#include "sltune/sim/fast_rollout.hpp"
#include "sltune/sltune.hpp"

namespace sltune::cli {
namespace {

using Clock = std::chrono::steady_clock;

/// Where timed results go, so that the work producing them is not optimised away.
volatile double sink;

/// Median wall time of f() in seconds over repeats after `warmup` calls: at least `min_reps`
/// repeats and about `budget` seconds in all.
template <class F>
double median_s(F&& f, int warmup = 3, double budget = 1.0, int min_reps = 7) {
  for (int i = 0; i < warmup; ++i) f();
  std::vector<double> t;
  const auto start = Clock::now();
  while (static_cast<int>(t.size()) < min_reps ||
         (std::chrono::duration<double>(Clock::now() - start).count() < budget && t.size() < 5000)) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

void note(bool quiet, const char* what) {
  if (!quiet) std::fprintf(stderr, "bench: %s\n", what);
}

/// Peak resident memory (MB) of one evaluation of `count` validation-like plants, measured in a
/// child process so that nothing else this process did counts.
double peak_rss_mb(const tune::TuneProblem& tp, int count, int threads, double& seconds) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    eval::Uncertainty u = tp.eval.uncertainty;
    u.validation = {{eval::Sampling::kUniform, count, 7, true}};
    eval::Evaluator ev(tp.sim, tp.eval, eval::validation_plants(tp.sim, u), {}, threads);
    const auto t0 = Clock::now();
    ev.evaluate(tp.space.start);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    const ssize_t written = write(fds[1], &s, sizeof s);
    _exit(written == sizeof s ? 0 : 1);
  }
  close(fds[1]);
  rusage ru{};
  int status = 0;
  seconds = -1;
  if (read(fds[0], &seconds, sizeof seconds) != sizeof seconds) seconds = -1;
  close(fds[0]);
  if (pid < 0 || wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return -1;
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

#if SLTUNE_URDF_JOINTS == 7  // the URDF measurements, in a build of every tree size
/// Microseconds of one continuous rollout of the first case of the problem at `path` on its
/// true plant (of `steps` samples, 0: the problem's horizon): alone, and per plant in a full
/// batch of copies of it.
std::pair<double, double> first_case_us(const std::string& path, int steps = 0) {
  const sim::Problem p = io::load_problem(path);
  const sim::Scenario& sc = p.cases.front();
  sim::SimSettings set = p.settings;
  set.mode = sim::Mode::kContinuous;
  if (steps > 0) set.steps = steps;
  return sim::visit_plants(p, [&](const auto& truth, const auto& nominal) {
    using P = std::decay_t<decltype(truth)>;
    sim::CaseGrid grid = sim::make_grid(sc, set);
    const double one = 1e6 * median_s([&] { sim::rollout_fast(truth, nominal, sc, grid, set, sc.design); });
    const int w = sim::batch_width();
    const P* truths[sim::kMaxBatchWidth];
    const sim::Scenario* scenarios[sim::kMaxBatchWidth];
    for (int l = 0; l < w; ++l) truths[l] = &truth, scenarios[l] = &sc;
    sim::RolloutResult<double> out[sim::kMaxBatchWidth];
    const double batch = 1e6 / w * median_s([&] {
      sim::build_grid(sc, set, grid);
      sim::rollout_batch(truths, scenarios, w, nominal, grid, set, sc.design, false, out);
    });
    return std::pair(one, batch);
  });
}

/// One closed-loop RK4 stage of the 6-axis arm of `path` (a problem): the controller's
/// u = M v + C q' + g on the nominal model, the plant's M and C q' + g, and the solve of
/// M q'' = u - C q' - g. In sltune's scalar path (double), its batched one (a SIMD lane per
/// plant, as the batched rollout) and with KDL 1.5 (ChainDynParam for the plant,
/// ChainIdSolver_RNE for the controller, sltune's solve), over 64 states so nothing is hoisted.
void bench_urdf_stage(nlohmann::ordered_json& j, const std::string& path) {
  using Arm = model::UrdfRobotT<6>;
  using V = Vec<double, 6>;
  using sim::Batch;
  constexpr int kStates = 64, W = static_cast<int>(Batch::size);
  const sim::Problem p = io::load_problem(path);
  const Arm& truth = std::get<Arm>(p.truth);
  const Arm& nominal = std::get<Arm>(p.nominal);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-2, 2), accel(-5, 5);
  std::vector<V> q(kStates), qd(kStates), v(kStates);
  for (int s = 0; s < kStates; ++s)
    for (int i = 0; i < 6; ++i) q[s](i) = angle(rng), qd[s](i) = rate(rng), v[s](i) = accel(rng);

  auto stage = [&](const Arm& plant, int s) {
    const auto k = nominal.config(q[s]);
    const V u = nominal.inverse_dynamics(k, qd[s], v[s]);
    Mat<double, 6> M;
    V F;
    plant.dynamics(k, qd[s], M, F);
    return model::solve_spd<double, 6>(M, u - F);
  };
  const double scalar = median_s([&] {
    double sum = 0;
    for (int s = 0; s < kStates; ++s) sum += stage(truth, s).sum();
    sink = sum;
  });

  using VB = Vec<Batch, 6>;
  auto batch_truth = nominal.template with<Batch>();
  for (size_t i = 0; i < truth.p.size(); ++i) batch_truth.p[i] = Batch(truth.p[i]);
  std::vector<VB> qb(kStates), qdb(kStates), vb(kStates);  // lane l: state s + l
  for (int s = 0; s < kStates; ++s)
    for (int i = 0; i < 6; ++i) {
      alignas(64) double a[3][W];
      for (int l = 0; l < W; ++l) {
        const int at = (s + l) % kStates;
        a[0][l] = q[at](i), a[1][l] = qd[at](i), a[2][l] = v[at](i);
      }
      qb[s](i) = Batch::load_aligned(a[0]), qdb[s](i) = Batch::load_aligned(a[1]);
      vb[s](i) = Batch::load_aligned(a[2]);
    }
  const double batch = median_s([&] {
    Batch sum(0.0);
    for (int s = 0; s < kStates; ++s) {
      const auto k = nominal.config(qb[s]);
      const VB u = nominal.inverse_dynamics(k, qdb[s], vb[s]);
      Mat<Batch, 6> M;
      VB F;
      batch_truth.dynamics(k, qdb[s], M, F);
      sum += model::solve_spd<Batch, 6>(M, VB(u - F)).sum();
    }
    sink = xsimd::hadd(sum);
  });

  // KDL's arrays are set and read through its own accessors (see kdl::from_kdl).
  const KDL::Chain chain = kdl::chain_of(nominal.model->file);
  const Vec<double, 3>& g = nominal.model->gravity;
  KDL::ChainDynParam dyn(chain, KDL::Vector(g(0), g(1), g(2)));
  KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(g(0), g(1), g(2)));
  const KDL::Wrenches no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero());
  std::vector<KDL::JntArray> kq(kStates, KDL::JntArray(6)), kqd = kq, kv = kq;
  for (int s = 0; s < kStates; ++s)
    for (int i = 0; i < 6; ++i) kq[s](i) = q[s](i), kqd[s](i) = qd[s](i), kv[s](i) = v[s](i);
  KDL::JntArray u(6), coriolis(6), gravity(6);
  KDL::JntSpaceInertiaMatrix H(6);
  auto kdl_stage = [&](int s) {
    rne.CartToJnt(kq[s], kqd[s], kv[s], no_wrenches, u);
    dyn.JntToMass(kq[s], H);
    dyn.JntToCoriolis(kq[s], kqd[s], coriolis);
    dyn.JntToGravity(kq[s], gravity);
    const V b = kdl::from_kdl<6>(u) - kdl::from_kdl<6>(coriolis) - kdl::from_kdl<6>(gravity);
    return model::solve_spd<double, 6>(kdl::from_kdl<6>(H), b);
  };
  const double with_kdl = median_s([&] {
    double sum = 0;
    for (int s = 0; s < kStates; ++s) sum += kdl_stage(s).sum();
    sink = sum;
  });
  // Both compute the same q'' on the nominal plant (KDL has no payload or friction).
  double difference = 0;
  for (int s = 0; s < kStates; ++s)
    difference = std::max(difference, kdl::relative<V>(stage(nominal, s), kdl_stage(s)));

  const double us_scalar = 1e6 * scalar / kStates, us_batch = 1e6 * batch / (kStates * W),
               us_kdl = 1e6 * with_kdl / kStates;
  j["urdf6_stage_us_scalar"] = us_scalar;
  j["urdf6_stage_us_batch_per_plant"] = us_batch;
  j["urdf6_stage_us_kdl"] = us_kdl;
  j["urdf6_stage_over_kdl"] = us_kdl / us_batch;
  j["urdf6_stage_scalar_over_kdl"] = us_kdl / us_scalar;
  j["urdf6_stage_kdl_difference"] = difference;
}

/// Mean microseconds of one step() of the deployed controller (control::SampledController) of
/// an N-joint URDF at 1 kHz, its own values the nominal model, over a second of a smooth
/// trajectory (the states of a tracking run, not constants the compiler could hoist).
template <int N>
double deployed_step_us(const std::shared_ptr<const model::UrdfModel>& model,
                        const control::Design<double>& design) {
  using V = Vec<double, N>;
  constexpr int kSamples = 1000;
  constexpr double h = 1e-3;
  std::vector<V> q(kSamples), qd(kSamples), r(kSamples), rd(kSamples), rdd(kSamples);
  for (int k = 0; k < kSamples; ++k)
    for (int i = 0; i < N; ++i) {
      const double w = 1.0 + 0.2 * i, t = k * h + 0.1 * i;
      r[k](i) = 0.5 * std::sin(w * t);
      rd[k](i) = 0.5 * w * std::cos(w * t);
      rdd[k](i) = -0.5 * w * w * std::sin(w * t);
      q[k](i) = r[k](i) - 0.01 * std::cos(3 * t);
      qd[k](i) = rd[k](i) + 0.03 * std::sin(3 * t);
    }
  control::SampledController<model::UrdfRobotT<N>> c(design, h, {model, model->nominal});
  V u = V::Zero();
  const double s = median_s([&] {
    c.reset();
    for (int k = 0; k < kSamples; ++k) u += c.step(q[k], qd[k], r[k], rd[k], rdd[k]);
  });
  sink = u.sum();
  return 1e6 * s / kSamples;
}

/// deployed_step_us_7dof on robots/panda.urdf, or deployed_step_us_6dof on robots/ur5e.urdf
/// while there is no 7-axis arm (the robots beside the problems of `args`), with the gains of
/// the 6-axis arm's first case.
void bench_deployed_step(nlohmann::ordered_json& j, const BenchArgs& args, bool quiet) {
  note(quiet, "one step() of the deployed controller at 1 kHz");
  const std::filesystem::path robots =
      std::filesystem::path(args.urdf6).parent_path().parent_path() / "robots";
  std::filesystem::path urdf = robots / "panda.urdf";
  if (!std::filesystem::exists(urdf)) urdf = robots / "ur5e.urdf";
  const auto model = io::load_urdf(urdf.string());
  const control::Design<double> design = io::load_problem(args.urdf6).cases.front().design;
  const std::string key = "deployed_step_us_" + std::to_string(model->dof()) + "dof";
  if (model->dof() == 7) j[key] = deployed_step_us<7>(model, design);
  if (model->dof() == 6) j[key] = deployed_step_us<6>(model, design);
}
#endif

/// The measurements as one JSON object, or a line each.
int print(const nlohmann::ordered_json& j, bool json) {
  if (json) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  for (const auto& [key, v] : j.items()) {
    if (v.is_array()) {
      for (const auto& row : v) std::printf("%-34s %s\n", key.c_str(), row.dump().c_str());
    } else if (v.is_number_float())
      std::printf("%-34s %12.4g\n", key.c_str(), v.get<double>());
    else
      std::printf("%-34s %12s\n", key.c_str(), v.is_string() ? v.get<std::string>().c_str() : v.dump().c_str());
  }
  return 0;
}


/// Case I's rollouts on the problem's plant: one plant (fast path, reference, Jet gradient) and
/// a batch of mismatched plants.
void bench_rollouts(nlohmann::ordered_json& j, const tune::TuneProblem& tp, const BenchArgs& args,
                    bool quiet) {
  const sim::Problem& p = tp.sim;
  const sim::Scenario& sc = p.cases.front();
  sim::SimSettings set = p.settings;
  set.mode = sim::Mode::kContinuous;
  const auto validation = eval::validation_plants(p, tp.eval.uncertainty);
  sim::visit_plants(p, [&](const auto& truth, const auto& nominal) {
    using P = std::decay_t<decltype(truth)>;
    note(quiet, "one rollout, one plant at a time");
    sim::CaseGrid grid = sim::make_grid(sc, set);
    j["case"] = sc.name;
    j["case1_rollout_us"] = 1e6 * median_s([&] { sim::rollout_fast(truth, nominal, sc, grid, set, sc.design); });
    j["case1_reference_rollout_us"] = 1e6 * median_s([&] { sim::rollout(truth, nominal, sc, set, sc.design); });
    j["case1_grid_us"] = 1e6 * median_s([&] { sim::build_grid(sc, set, grid); });

    note(quiet, "a batch of mismatched plants, its grid built inside the timed region");
    const int w = std::min<int>(sim::batch_width(), static_cast<int>(validation.size()));
    std::vector<sim::Scenario> scaled;
    const P* truths[sim::kMaxBatchWidth];
    const sim::Scenario* scenarios[sim::kMaxBatchWidth];
    for (int l = 0; l < w; ++l) {
      scaled.push_back(sc);
      scaled.back().disturbance.scale(validation[l].disturbance_scale);
    }
    for (int l = 0; l < w; ++l) {
      truths[l] = &std::get<P>(validation[l].plant);
      scenarios[l] = &scaled[l];
    }
    sim::RolloutResult<double> out[sim::kMaxBatchWidth];
    j["case1_rollout_us_batch"] = 1e6 / w * median_s([&] {
      sim::build_grid(sc, set, grid);
      sim::rollout_batch(truths, scenarios, w, nominal, grid, set, sc.design, false, out);
    });
    if (args.rollout_only) return;

    note(quiet, "cost and gradient in all 7 design parameters");
    control::Design<sim::Jet8> dj = sc.design.template cast<sim::Jet8>();
    for (int k = 0; k < control::Design<double>::kSize; ++k) dj[k].v[k] = 1.0;
    const double value = j["case1_rollout_us"];
    const double grad = 1e6 * median_s([&] { sim::rollout_fast(truth, nominal, sc, grid, set, dj); });
    j["value_and_gradient_over_value"] = grad / value;
    j["value_and_gradient_path"] = "scalar against scalar: one plant, forward mode (ceres::Jet<double, 8>)";
    j["value_us_per_rollout"] = value;
    j["value_and_gradient_us_per_rollout"] = grad;
  });
}

/// The URDF plants' rollouts and the problem's evaluations (256 plants on 1 thread and all,
/// the training set with and without gradients).
void bench_evaluations(nlohmann::ordered_json& j, const tune::TuneProblem& tp,
                       const BenchArgs& args, int threads, bool quiet) {
  const sim::Problem& p = tp.sim;
#if SLTUNE_URDF_JOINTS == 7
  note(quiet, "URDF plants: the PPR robot and a 6-axis arm, Case I, one and a batch");
  {
    const auto [ppr_one, ppr_batch] = first_case_us(args.urdf_ppr);
    j["urdf_ppr_rollout_us"] = ppr_one;
    j["urdf_ppr_rollout_us_batch"] = ppr_batch;
    j["urdf_ppr_over_closed_form_batch"] = ppr_batch / j["case1_rollout_us_batch"].get<double>();
    const auto [arm_one, arm_batch] = first_case_us(args.urdf6);
    j["urdf6_rollout_us"] = arm_one;
    j["urdf6_rollout_us_batch"] = arm_batch;
    note(quiet, "a 7-axis arm at 1 kHz, 10^4 steps, one and a batch");
    const auto [arm7_one, arm7_batch] = first_case_us(args.urdf7, 10000);
    j["urdf7_rollout_us"] = arm7_one;
    j["urdf7_rollout_us_batch"] = arm7_batch;
  }
  note(quiet, "one RK4 stage of the 6-axis arm: sltune, one and a batch, against KDL");
  bench_urdf_stage(j, args.urdf6);
  bench_deployed_step(j, args, quiet);
#else
  note(quiet, "no URDF measurements: this build has trees of up to SLTUNE_URDF_JOINTS joints");
  (void)args;
#endif

  note(quiet, "a 256-plant evaluation, 1 thread and all");
  {
    eval::Uncertainty u = tp.eval.uncertainty;
    u.validation = {{eval::Sampling::kUniform, 256, 2, true}};
    const auto plants = eval::validation_plants(p, u);
    const eval::Evaluator one(p, tp.eval, plants, {}, 1), all(p, tp.eval, plants, {}, threads);
    const double t1 = median_s([&] { one.evaluate(tp.space.start); }, 1, 3.0, 5);
    const double tn = median_s([&] { all.evaluate(tp.space.start); }, 1, 3.0, 5);
    j["evaluation_256_ms_1_thread"] = 1e3 * t1;
    j["evaluation_256_ms"] = 1e3 * tn;
    j["thread_speedup"] = t1 / tn;
  }

  note(quiet, "one evaluation of the training set");
  {
    const eval::Evaluator ev(p, tp.eval, eval::training_plants(p, tp.eval.uncertainty), {}, threads);
    j["evaluation_rollouts"] = ev.jobs();
    j["evaluation_ms"] = 1e3 * median_s([&] { ev.evaluate(tp.space.start); }, 1, 2.0, 5);
    j["evaluation_gradient_ms"] = 1e3 * median_s([&] { ev.evaluate(tp.space.start, true); }, 1, 3.0, 3);
  }
}

/// Evaluations of 64..4096 plants and of 35..140 s horizons.
void bench_scaling(nlohmann::ordered_json& j, const tune::TuneProblem& tp, int threads) {
  const sim::Problem& p = tp.sim;
  auto evaluation = [&](const sim::Problem& prob, int plants) {
    eval::Uncertainty u = tp.eval.uncertainty;
    u.validation = {{eval::Sampling::kUniform, plants, 2, true}};
    const eval::Evaluator ev(prob, tp.eval, eval::validation_plants(prob, u), {}, threads);
    const double s = median_s([&] { ev.evaluate(tp.space.start); }, 1, 2.0, 3);
    return nlohmann::ordered_json{{"plants", plants},
                                  {"diverged", ev.evaluate(tp.space.start).diverged},
                                  {"horizon_s", prob.settings.horizon()},
                                  {"rollouts", ev.jobs()},
                                  {"ms", 1e3 * s},
                                  {"us_per_rollout", 1e6 * s / ev.jobs()}};
  };
  for (int n : {64, 256, 1024, 4096}) j["scaling_plants"].push_back(evaluation(p, n));
  for (double horizon : {35.0, 70.0, 140.0}) {
    sim::Problem longer = p;
    longer.settings.steps = static_cast<int>(std::lround(horizon / p.settings.step));
    j["scaling_horizon"].push_back(evaluation(longer, 256));
  }
}

}  // namespace

int run_bench(const BenchArgs& args) {
  const tune::TuneProblem tp = io::load_tune_problem(args.problem);
  const int threads = args.threads > 0 ? args.threads : omp_get_max_threads();
  const bool quiet = args.json && ::isatty(STDERR_FILENO) == 0;
  nlohmann::ordered_json j;
  j["problem"] = args.problem;
  j["cpu"] = cpu_model();
  j["cores"] = omp_get_num_procs();
  j["threads"] = threads;
  j["build"] = build_info();
  j["batch_width"] = sim::batch_width();

  // Before any parallel region in this process: the child forks a clean OpenMP runtime.
  double rss_eval_s = 0, rss = 0;
  if (!args.rollout_only) {
    note(quiet, "peak memory of a 10,000-plant evaluation (child process)");
    rss = peak_rss_mb(tp, 10000, threads, rss_eval_s);
  }
  bench_rollouts(j, tp, args, quiet);
  if (args.rollout_only) return print(j, args.json);
  bench_evaluations(j, tp, args, threads, quiet);
  if (!args.skip_tune) {
    note(quiet, "the problem's default tune");
    tune::TuneOptions o = tp.options;
    o.threads = threads;
    const tune::TuneResult r = tune::tune(tp, o);
    j["tune_s"] = r.seconds;
    j["tune_evaluations"] = r.evals;
    j["tune_rollouts"] = r.rollouts;
    j["tune_rollouts_per_s"] = static_cast<double>(r.rollouts) / r.seconds;
  }
  if (args.scaling) {
    note(quiet, "scaling with plants and horizon");
    bench_scaling(j, tp, threads);
  }
  j["peak_rss_mb"] = rss;
  j["peak_rss_evaluation_s"] = rss_eval_s;
  j["peak_rss_plants"] = 10000;
  return print(j, args.json);
}

}  // namespace sltune::cli
