// sltune._core: the library's public API for Python (pybind11). Thin on purpose: designs come in
// as NumPy arrays (one row per design or per case; sltune/__init__.py turns dicts, paths and
// results into them), every long call runs with the GIL released, and results leave as NumPy
// arrays, plain values or the JSON text the CLI writes.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>

#include "sltune/control/sampled_controller.hpp"
#include "sltune/eval/sampling.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "sltune/sltune.hpp"

namespace py = pybind11;
using namespace sltune;

namespace {

using Design = control::Design<double>;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
constexpr int kD = Design::kSize;

py::object g_config_error, g_output_error;  // sltune.ConfigError, sltune.OutputError

/// The `n` designs of 7 numbers each at `x`, every number finite.
std::vector<Design> designs_at(const double* x, long n) {
  std::vector<Design> out(n);
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < kD; ++k) {
      const double v = x[i * kD + k];
      if (!std::isfinite(v))
        throw py::value_error("design " + std::to_string(i) + ": " +
                              std::string(Design::kNames[k]) + " is not finite");
      out[i][k] = v;
    }
  return out;
}

/// The designs in `a`, an (n, 7) or (7,) array.
std::vector<Design> designs_of(const Array& a) {
  if ((a.ndim() != 1 && a.ndim() != 2) || a.shape(a.ndim() - 1) != kD)
    throw py::value_error(
        "a design is 7 numbers (k1d k2d alpha1 alpha2 alpha_d k1_0 k2_0): "
        "expected shape (7,) or (n, 7)");
  if (a.ndim() == 2 && a.shape(0) == 0) throw py::value_error("no designs: shape (0, 7)");
  return designs_at(a.data(), a.ndim() == 1 ? 1 : a.shape(0));
}

std::vector<double> values_of(const Design& d) {
  std::vector<double> v(kD);
  for (int k = 0; k < kD; ++k) v[k] = d[k];
  return v;
}

template <class T, class V = std::vector<T>>
py::array_t<T> array(const V& v, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

std::vector<std::string> case_names(const sim::Problem& p) {
  std::vector<std::string> names;
  for (const auto& c : p.cases) names.push_back(c.name);
  return names;
}

std::vector<std::string> mode_names(const std::vector<sim::Mode>& modes) {
  std::vector<std::string> names;
  for (auto m : modes) names.emplace_back(sim::to_string(m));
  return names;
}

/// A problem file's simulation part.
struct PyProblem {
  sim::Problem p;

  py::tuple simulate(int c, int mode, std::optional<Array> design) const {
    if (c < 0 || c >= static_cast<int>(p.cases.size())) throw py::index_error("no such case");
    const sim::Scenario& s = p.cases[c];
    const Design d = design ? designs_of(*design).at(0) : s.design;
    const sim::Mode m = mode < 0 ? p.settings.mode : static_cast<sim::Mode>(mode);
    sim::Trace trace(p.dof(), 0);
    std::string summary;
    {
      py::gil_scoped_release release;
      const auto r = sim::simulate(p, s, d, m, &trace);
      sim::Scenario run = s;
      run.design = d;
      summary = io::summary_json(p, {{&run, m, r}});
    }
    py::array_t<double> rows(
        {static_cast<py::ssize_t>(trace.used), static_cast<py::ssize_t>(trace.rows.cols())});
    std::copy_n(trace.rows.data(), trace.used * trace.rows.cols(), rows.mutable_data());
    return py::make_tuple(rows, summary);
  }

  /// The reference r, r', r'' of case `c` at the times `t`, each (len(t), dof).
  py::tuple reference(int c, const Array& t) const {
    if (c < 0 || c >= static_cast<int>(p.cases.size())) throw py::index_error("no such case");
    if (t.ndim() != 1) throw py::value_error("t: expected a 1-D array of times");
    const py::ssize_t n = t.shape(0), dof = p.dof();
    py::array_t<double> r({n, dof}), rd({n, dof}), rdd({n, dof});
    for (py::ssize_t k = 0; k < n; ++k)
      for (py::ssize_t i = 0; i < dof; ++i)
        p.cases[c].reference[i].eval(t.data()[k], r.mutable_data()[k * dof + i],
                                     rd.mutable_data()[k * dof + i],
                                     rdd.mutable_data()[k * dof + i]);
    return py::make_tuple(r, rd, rdd);
  }

  /// The physical parameters of the true plant or of the nominal model, by name.
  static py::dict parameters(const model::AnyPlant& plant) {
    py::dict d;
    std::visit(
        [&](const auto& pl) {
          for (size_t i = 0; i < pl.params().size(); ++i)
            d[py::str(std::string(pl.params()[i].name))] = pl.p[i];
        },
        plant);
    return d;
  }

  py::array_t<double> designs() const {
    std::vector<double> v;
    for (const auto& c : p.cases)
      for (int k = 0; k < kD; ++k) v.push_back(c.design[k]);
    return array<double>(v, {static_cast<py::ssize_t>(p.cases.size()), kD});
  }
};

/// A problem file with its tuning sections, and the Evaluator a tune scores designs with (its
/// training plants, every case, the problem's own gains as the reference), made when first used.
struct PyTuneProblem {
  tune::TuneProblem tp;
  int threads = 0;  ///< of evaluate; <= 0: all cores
  std::mutex made;
  std::shared_ptr<const eval::Evaluator> ev;  // shared: a call in another thread may replace it
  int ev_threads = 0;

  std::shared_ptr<const eval::Evaluator> evaluator() {
    std::lock_guard<std::mutex> lock(made);
    if (!ev || ev_threads != threads) {
      auto e = std::make_shared<eval::Evaluator>(tp.sim, tp.eval,
                                                 eval::training_plants(tp.sim, tp.eval.uncertainty),
                                                 std::vector<int>{}, threads);
      e->set_gradient_parameters(tp.space.free());
      std::vector<Design> own;
      for (const auto& c : tp.sim.cases) own.push_back(c.design);
      e->set_reference(own);
      ev = std::move(e);
      ev_threads = threads;
    }
    return ev;
  }

  py::dict evaluate(const Array& x, bool gradient) {
    const std::vector<Design> ds = designs_of(x);
    const long n = static_cast<long>(ds.size());
    std::vector<eval::Evaluation> es(n);
    {
      py::gil_scoped_release release;
      const auto held = evaluator();
      const eval::Evaluator& e = *held;
      if (n == 1) {
        es[0] = e.evaluate(ds[0], gradient, false);
      } else {
        // One design per thread; the Evaluator's own loop nests inside and (OpenMP's default of
        // one active level) runs on that thread alone. Each result is the same bits as alone.
#pragma omp parallel for schedule(dynamic) num_threads(e.threads())
        for (long i = 0; i < n; ++i) es[i] = e.evaluate(ds[i], gradient, false);
      }
    }
    const auto& e0 = es[0];
    const long nc = static_cast<long>(e0.constraints.size());
    const long nk = static_cast<long>(e0.case_mode_cost.size());
    std::vector<double> f, g, c, dc, cost;
    std::vector<int> diverged;
    std::vector<bool> feasible;
    for (const auto& e : es) {
      f.push_back(e.objective);
      c.insert(c.end(), e.constraints.begin(), e.constraints.end());
      cost.insert(cost.end(), e.case_mode_cost.begin(), e.case_mode_cost.end());
      diverged.push_back(e.diverged);
      feasible.push_back(e.feasible(tune::kFeasibilityTolerance));
      if (!gradient) continue;
      g.insert(g.end(), e.gradient.begin(), e.gradient.end());
      for (const auto& row : e.constraint_gradients) dc.insert(dc.end(), row.begin(), row.end());
    }
    py::dict out;
    out["objective"] = array<double>(f, {n});
    out["constraint_names"] = e0.constraint_names;
    out["constraints"] = array<double>(c, {n, nc});
    out["costs"] = array<double>(cost, {n, nk});
    out["diverged"] = array<int>(diverged, {n});
    out["feasible"] = array<bool>(feasible, {n});
    if (gradient) {
      out["gradient"] = array<double>(g, {n, kD});
      out["constraint_gradients"] = array<double>(dc, {n, nc, kD});
    }
    return out;
  }

  py::tuple plants(const std::string& set) const {
    const auto& u = tp.eval.uncertainty;
    std::vector<eval::PlantSample> ps;
    if (set == "training")
      ps = eval::training_plants(tp.sim, u);
    else if (set == "validation")
      ps = eval::validation_plants(tp.sim, u);
    else if (set == "holdout")
      ps = eval::holdout_plants(tp.sim, u);
    else
      throw py::value_error("set: expected 'training', 'validation' or 'holdout', got '" + set +
                            "'");
    std::vector<std::string> columns, labels;
    std::visit(
        [&](const auto& plant) {
          for (const auto& spec : plant.params()) columns.emplace_back(spec.name);
        },
        tp.sim.truth);
    columns.emplace_back("disturbance_scale");
    std::vector<double> v;
    std::vector<bool> scored;
    for (const auto& s : ps) {
      std::visit([&](const auto& plant) { v.insert(v.end(), plant.p.begin(), plant.p.end()); },
                 s.plant);
      v.push_back(s.disturbance_scale);
      labels.push_back(s.label);
      scored.push_back(s.scored);
    }
    const auto rows = static_cast<py::ssize_t>(ps.size());
    return py::make_tuple(array<double>(v, {rows, static_cast<py::ssize_t>(columns.size())}),
                          columns, labels, scored);
  }

  py::dict space() const {
    const auto& s = tp.space;
    std::vector<double> lo, hi;
    std::vector<bool> fixed, log;
    for (const auto& p : s.p) {
      lo.push_back(p.fixed ? p.value : p.lo);
      hi.push_back(p.fixed ? p.value : p.hi);
      fixed.push_back(p.fixed);
      log.push_back(p.log && !p.fixed);
    }
    const Design start = s.project(s.start_given ? s.start : tp.sim.cases.front().design);
    py::dict d;
    d["lower"] = lo;
    d["upper"] = hi;
    d["fixed"] = fixed;
    d["log"] = log;
    d["start"] = values_of(start);
    d["free"] = s.free();
    return d;
  }
};

tune::TuneOptions options_of(const PyTuneProblem& p,
                             const std::optional<std::vector<std::string>>& stages,
                             std::optional<int> max_evals, std::optional<int> multistart,
                             std::optional<int> restarts, std::optional<bool> per_case, int threads,
                             std::optional<std::uint64_t> seed) {
  tune::TuneOptions o = p.tp.options;
  if (stages) o.stages = *stages;
  if (max_evals) o.max_evals = *max_evals;
  if (multistart) o.multistart = *multistart;
  if (restarts) o.restarts = *restarts;
  if (per_case) o.per_case = *per_case;
  if (seed) o.seed = *seed;
  o.threads = threads;
  return o;
}

/// The progress hook of a tune: after every evaluation it takes the GIL, runs Python's signal
/// handlers (Ctrl-C raises KeyboardInterrupt there) and, at most every 0.1 s, the user's callable;
/// an exception from either asks the run to stop and is raised once the outputs are written.
struct Hook {
  py::object fn;
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> error;
  std::chrono::steady_clock::time_point last{};

  void operator()(const tune::Progress& p) {
    py::gil_scoped_acquire gil;
    if (error) return;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      const auto now = std::chrono::steady_clock::now();
      if (fn.is_none() || now - last < std::chrono::milliseconds(100)) return;
      last = now;
      py::dict d;
      d["stage"] = p.stage;
      d["evals"] = p.evals;
      d["max_evals"] = p.max_evals;
      d["best"] = p.best;
      d["feasible"] = p.feasible;
      d["violation"] = p.violation;
      d["elapsed"] = p.elapsed;
      fn(d);
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      stop = true;
    }
  }
};

py::dict gains_dict(const io::GainSet& g) {
  py::dict d, cases;
  d["node"] = g.node;
  d["all"] = g.all ? py::cast(values_of(*g.all)) : py::none();
  for (const auto& [name, design] : g.per_case) cases[py::str(name)] = values_of(design);
  d["cases"] = cases;
  d["metadata"] = g.metadata;
  return d;
}

io::GainSet gain_set(const py::dict& d) {
  io::GainSet g;
  g.node = d["node"].cast<std::string>();
  if (!d["all"].is_none()) g.all = designs_of(d["all"].cast<Array>()).at(0);
  for (auto [name, design] : d["cases"].cast<py::dict>())
    g.per_case[name.cast<std::string>()] = designs_of(design.cast<Array>()).at(0);
  g.metadata = d["metadata"].cast<std::map<std::string, std::string>>();
  return g;
}

py::dict set_dict(const tune::TuneOptions& o, const app::TunedSet& s) {
  const tune::TuneResult& r = s.result;
  const eval::Verdict& v = s.verdict;
  py::dict d;
  d["budget"] = s.budget;
  d["dir"] = s.dir.empty() ? py::object(py::none()) : py::str(s.dir);
  std::vector<std::vector<double>> designs;
  for (const auto& x : r.designs) designs.push_back(values_of(x));
  d["designs"] = designs;
  d["case_names"] = r.case_names;
  d["objectives"] = r.objectives;
  d["feasible"] = r.feasible();
  d["evaluations"] = r.evals;
  d["rollouts"] = r.rollouts;
  d["seconds"] = r.seconds;
  d["interrupted"] = r.interrupted;
  d["brief"] = r.brief();
  d["verdict"] = io::verdict_line(v);
  d["adopt"] = v.adoption.adopt;
  d["reasons"] = v.adoption.reasons;
  py::list worse;
  for (const auto& w : v.adoption.worse)
    worse.append(py::dict(py::arg("criterion") = w.criterion, py::arg("ratio") = w.ratio,
                          py::arg("where") = w.where));
  d["worse"] = worse;
  py::list at_bounds;
  for (const tune::AtBound& b : tune::at_bounds(s.problem.space, r)) {
    py::dict a(py::arg("name") = std::string(b.name()),
               py::arg("bound") = b.upper ? "upper" : "lower", py::arg("value") = b.value);
    if (!b.case_name.empty()) a["case"] = b.case_name;
    at_bounds.append(a);
  }
  d["at_bounds"] = at_bounds;
  d["gain_set"] = gains_dict(io::gains_from_result(s.problem, o, r));
  d["report"] = io::tune_report_json(s.problem, o, r, v);
  return d;
}

py::dict run(PyTuneProblem& p, std::optional<std::string> out,
             std::optional<std::vector<std::string>> stages, std::optional<int> max_evals,
             std::optional<int> multistart, std::optional<int> restarts,
             std::optional<bool> per_case, std::vector<double> front, int threads,
             std::optional<std::uint64_t> seed, bool resume, bool overwrite,
             std::optional<std::string> front_from, const std::string& front_of,
             py::object progress, bool box) {
  const tune::TuneOptions o =
      options_of(p, stages, max_evals, multistart, restarts, per_case, threads, seed);
  if (!out && resume) throw py::value_error("resume=True needs the folder of the run: out=...");
  if (front_from && (!out || front.empty()))
    throw py::value_error("front_from=... needs a front and its folder: front=[...], out=...");
  if (resume && overwrite)
    throw py::value_error("resume=True and overwrite=True exclude each other");
  const std::optional<tune::FrontOf> kind = tune::front_of(front_of);
  if (!kind)
    throw py::value_error("front_of: expected 'peak' or 'settled', got '" + front_of + "'");
  Hook hook;
  hook.fn = std::move(progress);
  app::RunOptions ro;
  ro.out = out.value_or("");
  ro.resume = resume;
  ro.overwrite = overwrite;
  ro.front = front;
  ro.front_from = front_from.value_or("");
  ro.front_of = *kind;
  ro.box = box;
  ro.progress = [&hook](const tune::Progress& pr) { hook(pr); };
  ro.stop = &hook.stop;
  std::optional<app::TuneRun> r;
  {
    py::gil_scoped_release release;
    r = app::run_tune(p.tp, o, ro);
  }
  py::list sets;
  for (const app::TunedSet& s : r->sets) sets.append(set_dict(o, s));
  py::dict d;
  d["sets"] = sets;
  d["front"] = !front.empty();
  d["interrupted"] = r->interrupted;
  d["summary"] = r->summary();
  d["out"] = out ? py::object(py::str(*out)) : py::none();
  if (hook.error) {  // the stopped run's result goes with the exception (sltune.tune: e.result)
    if (py::hasattr(hook.error->value(), "__dict__")) hook.error->value().attr("sltune_run") = d;
    throw *hook.error;
  }
  return d;
}

/// The gain sets of compare and verify: `designs` (sets x cases x 7) labelled, then with
/// `paper` the problem's own.
std::vector<eval::LabelledGains> gain_sets(const sim::Problem& sp,
                                           const std::vector<std::string>& labels,
                                           const Array& designs, bool paper, const char* what) {
  const auto nc = static_cast<py::ssize_t>(sp.cases.size());
  if (designs.ndim() != 3 || designs.shape(1) != nc || designs.shape(2) != kD ||
      designs.shape(0) != static_cast<py::ssize_t>(labels.size()))
    throw py::value_error(std::string(what) + ": expected one design per case for every gain set");
  const std::vector<Design> all = designs_at(designs.data(), designs.shape(0) * nc);
  std::vector<eval::LabelledGains> sets;
  for (size_t i = 0; i < labels.size(); ++i)
    sets.push_back({labels[i], {all.begin() + i * nc, all.begin() + (i + 1) * nc}});
  return app::gain_sets(std::move(sets), sp, paper);
}

std::string verify(const PyTuneProblem& p, std::vector<std::string> labels, const Array& designs,
                   bool paper, const eval::VerifyOptions& options, const std::string& out,
                   bool overwrite) {
  const std::vector<eval::LabelledGains> sets =
      gain_sets(p.tp.sim, labels, designs, paper, "verify");
  if (sets.empty())
    throw ConfigError(p.tp.sim.source, "verify needs a gain set: gains=[A], paper=True, or both");
  py::gil_scoped_release release;
  return app::run_verify(p.tp, sets, options, out, overwrite).json;
}

std::string compare(const PyTuneProblem& p, std::vector<std::string> labels, const Array& designs,
                    bool paper, int threads, const std::string& out, bool overwrite) {
  const sim::Problem& sp = p.tp.sim;
  const std::vector<eval::LabelledGains> sets = gain_sets(sp, labels, designs, paper, "compare");
  if (sets.size() < 2)
    throw ConfigError(sp.source,
                      "compare needs two gain sets: gains=[A, B], or gains=[A] with "
                      "paper=True");
  py::gil_scoped_release release;
  return app::run_compare(p.tp, sets, threads, out, overwrite).json;
}

/// Raises sltune.ConfigError(message, file, line, column) from `what` (FILE:LINE:COL: message or
/// FILE: message) and sltune.OutputError from an IoError (PATH: what failed: reason).
void raise(const py::object& type, const std::string& what, bool positioned) {
  static const std::regex at(R"(^(.*?):(\d+):(\d+): (.*)$)"), file(R"(^(.*?): (.*)$)");
  std::smatch m;
  py::object e;
  if (positioned && std::regex_match(what, m, at))
    e = type(what, m[1].str(), std::stoi(m[2].str()), std::stoi(m[3].str()), m[4].str());
  else if (std::regex_match(what, m, file))
    e = type(what, m[1].str(), py::none(), py::none(), m[2].str());
  else
    e = type(what, py::none(), py::none(), py::none(), what);
  PyErr_SetObject(type.ptr(), e.ptr());
}

/// `p`, with what its loader warns of raised as Python warnings (UserWarning).
const sim::Problem& warned(const sim::Problem& p) {
  for (const std::string& w : p.warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
  return p;
}

void def_problem(py::module_& m) {
  py::class_<PyProblem>(m, "Problem")
      .def_static("load",
                  [](const std::string& path) { return PyProblem{warned(io::load_problem(path))}; })
      .def_property_readonly("name", [](const PyProblem& p) { return p.p.name; })
      .def_property_readonly("source", [](const PyProblem& p) { return p.p.source; })
      .def_property_readonly("cases", [](const PyProblem& p) { return case_names(p.p); })
      .def_property_readonly("coordinates", [](const PyProblem& p) { return p.p.coordinates(); })
      .def_property_readonly("mode",
                             [](const PyProblem& p) { return sim::to_string(p.p.settings.mode); })
      .def_property_readonly("step", [](const PyProblem& p) { return p.p.settings.step; })
      .def_property_readonly("steps", [](const PyProblem& p) { return p.p.settings.steps; })
      .def_property_readonly("columns", [](const PyProblem& p) { return sim::trace_columns(p.p); })
      .def_property_readonly("truth",
                             [](const PyProblem& p) { return PyProblem::parameters(p.p.truth); })
      .def_property_readonly("nominal",
                             [](const PyProblem& p) { return PyProblem::parameters(p.p.nominal); })
      .def("designs", &PyProblem::designs)
      .def("simulate", &PyProblem::simulate, py::arg("case"), py::arg("mode"),
           py::arg("design").none(true))
      .def("reference", &PyProblem::reference, py::arg("case"), py::arg("t"))
      .def("deployment_metadata",
           [](const PyProblem& p, const std::vector<std::string>& modes) {
             std::vector<sim::Mode> ms;
             for (const auto& m : modes)
               ms.push_back(m == "sampled" ? sim::Mode::kSampled : sim::Mode::kContinuous);
             return io::deployment_metadata(p.p, ms);
           })
      .def("margins", [](const PyProblem& p, const Array& designs) {
        const std::vector<Design> ds = designs_of(designs);
        if (ds.size() != p.p.cases.size()) throw py::value_error("one design per case expected");
        std::vector<double> m;
        for (const auto& d : ds) m.push_back(control::condition21_margin(d, d.k1_0, d.k2_0));
        return m;
      });
}

void def_tune_problem(py::module_& m) {
  py::class_<PyTuneProblem>(m, "TuneProblem")
      .def_static("load",
                  [](const std::string& path) {
                    auto p = std::make_unique<PyTuneProblem>();
                    p->tp = io::load_tune_problem(path);
                    warned(p->tp.sim);
                    return p;
                  })
      .def_property_readonly("problem", [](const PyTuneProblem& p) { return PyProblem{p.tp.sim}; })
      .def_property_readonly("description", [](const PyTuneProblem& p) { return p.tp.description; })
      .def_property_readonly(
          "modes", [](const PyTuneProblem& p) { return mode_names(p.tp.eval.objective.modes); })
      .def_readwrite("threads", &PyTuneProblem::threads)
      .def_property_readonly("options",
                             [](const PyTuneProblem& p) {
                               py::dict d;
                               tune::option_fields(
                                   p.tp.options,
                                   [&](const char* name, const auto& v, bool) { d[name] = v; });
                               return d;
                             })
      .def("space", &PyTuneProblem::space)
      .def("evaluate", &PyTuneProblem::evaluate, py::arg("x"), py::arg("gradient") = false)
      .def("plants", &PyTuneProblem::plants, py::arg("set"))
      .def("time_evaluate",  // seconds per call of the C++ evaluation, for
                             // python/bench/evaluate_overhead.py
           [](PyTuneProblem& p, const Array& x, int repeats) {
             const Design d = designs_of(x).at(0);
             py::gil_scoped_release release;
             const auto ev = p.evaluator();
             std::vector<double> s;
             for (int i = 0; i < repeats; ++i) {
               const auto t0 = std::chrono::steady_clock::now();
               const eval::Evaluation r = ev->evaluate(d, false, false);
               s.push_back(
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
             }
             return s;
           })
      .def("to_x", [](const PyTuneProblem& p,
                      const Array& d) { return p.tp.space.to_x(designs_of(d).at(0)); })
      .def("from_x",
           [](const PyTuneProblem& p, const Array& x) {
             const auto free = p.tp.space.free();
             if (x.ndim() != 1 || x.shape(0) != static_cast<py::ssize_t>(free.size()))
               throw py::value_error("x: expected " + std::to_string(free.size()) +
                                     " numbers, one per free parameter");
             return values_of(p.tp.space.from_x(x.data()));
           })
      .def("x_bounds",
           [](const PyTuneProblem& p) {
             return py::make_tuple(p.tp.space.lower(), p.tp.space.upper());
           })
      .def("validate", [](const PyTuneProblem& p, std::optional<std::vector<std::string>> stages,
                          std::optional<int> max_evals, std::optional<int> multistart,
                          std::optional<int> restarts, std::optional<bool> per_case) {
        options_of(p, stages, max_evals, multistart, restarts, per_case, 0, std::nullopt)
            .validate(p.tp.space, p.tp.eval, p.tp.sim.source);
      });
}

/// A problem's true plant (or it with some parameters changed) stepped a sample at a time.
void def_robot(py::module_& m) {
  using Vector = py::array_t<double, py::array::c_style | py::array::forcecast>;
  py::class_<sim::AnyRobot>(m, "Robot")
      .def(py::init([](const PyProblem& p, int c, const std::map<std::string, double>& set,
                       bool nominal) {
             if (c < 0 || c >= static_cast<int>(p.p.cases.size()))
               throw py::index_error("no such case");
             model::AnyPlant plant = nominal ? p.p.nominal : p.p.truth;
             std::visit(
                 [&](auto& pl) {
                   std::vector<std::string> names;
                   for (const auto& q : pl.params()) names.emplace_back(q.name);
                   for (const auto& [name, value] : set) {
                     const auto at = std::find(names.begin(), names.end(), name);
                     if (at == names.end())
                       throw py::value_error("Robot: no parameter '" + name + "' of the plant" +
                                             io::suggestion(name, names));
                     pl.p[at - names.begin()] = value;
                   }
                 },
                 plant);
             return sim::AnyRobot(p.p, c, plant);
           }),
           py::arg("problem"), py::arg("case"), py::arg("set"), py::arg("nominal"))
      .def("read",
           [](sim::AnyRobot& r) {
             VecX<double> q, qd;
             r.read(q, qd);
             return py::make_tuple(array<double>(q, {q.size()}), array<double>(qd, {qd.size()}));
           })
      .def("step",
           [](sim::AnyRobot& r, const Vector& u) {
             if (u.ndim() != 1)
               throw py::value_error("Robot.step: expected a 1-D array of " +
                                     std::to_string(r.dof()) + " numbers, one per joint");
             try {
               r.step({u.data(), static_cast<size_t>(u.shape(0))});
             } catch (const ArgumentError& e) {
               throw py::value_error(e.what());
             }
           })
      .def("reset", &sim::AnyRobot::reset)
      .def_property_readonly("q",
                             [](const sim::AnyRobot& r) {
                               const VecX<double> v = r.q();
                               return array<double>(v, {v.size()});
                             })
      .def_property_readonly("qdot",
                             [](const sim::AnyRobot& r) {
                               const VecX<double> v = r.qd();
                               return array<double>(v, {v.size()});
                             })
      .def_property_readonly("torque",
                             [](const sim::AnyRobot& r) {
                               const VecX<double> v = r.torque();
                               return array<double>(v, {v.size()});
                             })
      .def_property_readonly("sample", &sim::AnyRobot::sample)
      .def_property_readonly("diverged", &sim::AnyRobot::diverged)
      .def_property_readonly("dof", &sim::AnyRobot::dof)
      .def_property_readonly("substeps", &sim::AnyRobot::substeps)
      .def_property_readonly("sample_time", &sim::AnyRobot::sample_time);
}

/// The deployed controller (io::load_controller): step() takes dof() numbers each, returns u.
void def_controller(py::module_& m) {
  using control::AnySampledController;
  using Vector = py::array_t<double, py::array::c_style | py::array::forcecast>;
  py::class_<AnySampledController>(m, "Controller")
      .def(py::init(
               [](const std::string& gains, const std::string& case_name, const std::string& urdf) {
                 return io::load_controller(gains, case_name, urdf);
               }),
           py::arg("gains"), py::arg("case"), py::arg("urdf"))
      .def("step",
           [](AnySampledController& c, const Vector& q, const Vector& qd, const Vector& r,
              const Vector& rd, const Vector& rdd) {
             auto span = [&](const Vector& a) {
               if (a.ndim() != 1)
                 throw py::value_error("Controller.step: expected 1-D arrays of " +
                                       std::to_string(c.dof()) + " numbers, one per joint");
               return std::span<const double>(a.data(), a.shape(0));
             };
             VecX<double> u;
             try {
               u = c.step(span(q), span(qd), span(r), span(rd), span(rdd));
             } catch (const ArgumentError& e) {
               throw py::value_error(e.what());
             }
             return array<double>(u, {u.size()});
           })
      .def("gravity",
           [](const AnySampledController& c, const Vector& q) {
             if (q.ndim() != 1)
               throw py::value_error("Controller.gravity: expected a 1-D array of " +
                                     std::to_string(c.dof()) + " numbers, one per joint");
             VecX<double> g;
             try {
               g = c.gravity({q.data(), static_cast<size_t>(q.shape(0))});
             } catch (const ArgumentError& e) {
               throw py::value_error(e.what());
             }
             return array<double>(g, {g.size()});
           })
      .def("reset", &AnySampledController::reset)
      .def_property_readonly("k1", &AnySampledController::k1)
      .def_property_readonly("k2", &AnySampledController::k2)
      .def_property_readonly("dhat",
                             [](const AnySampledController& c) {
                               const VecX<double> d = c.dhat();
                               return array<double>(d, {d.size()});
                             })
      .def_property_readonly("dof", &AnySampledController::dof)
      .def_property_readonly("sample_time", &AnySampledController::sample_time);
}

void def_functions(py::module_& m) {
  m.def("tune", &run, py::arg("problem"), py::arg("out"), py::arg("stages"), py::arg("max_evals"),
        py::arg("multistart"), py::arg("restarts"), py::arg("per_case"), py::arg("front"),
        py::arg("threads"), py::arg("seed"), py::arg("resume"), py::arg("overwrite"),
        py::arg("front_from"), py::arg("front_of"), py::arg("progress"), py::arg("box"));
  m.def("compare", &compare, py::arg("problem"), py::arg("labels"), py::arg("designs"),
        py::arg("paper"), py::arg("threads"), py::arg("out"), py::arg("overwrite"));
  m.def(
      "verify",
      [](const PyTuneProblem& p, std::vector<std::string> labels, const Array& designs, bool paper,
         int points, int iterations, double epsilon, double beta, double budget, std::uint64_t seed,
         int threads, const std::string& out, bool overwrite) {
        if (points < 0 || iterations < 0 || !(epsilon > 0 && epsilon < 1) ||
            !(beta > 0 && beta < 1) || budget < 0 || threads < 0)
          throw py::value_error(
              "verify: expected points, iterations, budget, threads >= 0, epsilon, beta in (0, 1)");
        eval::VerifyOptions o;
        o.search_points = points;
        o.polish_iterations = iterations;
        o.epsilon = epsilon;
        o.beta = beta;
        o.budget = budget;
        o.seed = seed;
        o.threads = threads;
        return verify(p, std::move(labels), designs, paper, o, out, overwrite);
      },
      py::arg("problem"), py::arg("labels"), py::arg("designs"), py::arg("paper"),
      py::arg("points"), py::arg("iterations"), py::arg("epsilon"), py::arg("beta"),
      py::arg("budget"), py::arg("seed"), py::arg("threads"), py::arg("out"), py::arg("overwrite"));
  m.def(
      "read_gains",
      [](const std::string& path, const PyProblem* p) {
        return gains_dict(io::load_gains(path, p ? p->p : sim::Problem{}));
      },
      py::arg("path"), py::arg("problem").none(true));
  m.def("write_gains", [](const std::string& path, const py::dict& gains) {
    const io::GainSet g = gain_set(gains);
    py::gil_scoped_release release;
    io::write_gains(path, g);
  });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "sltune's C++ core; use the sltune package, not this module.";
  m.attr("version") = sltune::version();
  m.attr("build_info") = sltune::build_info();
  m.attr("design_names") = std::vector<std::string>(Design::kNames.begin(), Design::kNames.end());
  m.attr("feasibility_tolerance") = tune::kFeasibilityTolerance;
  m.attr("option_names") = tune::option_names();
  m.attr("plot_candidates") =
      std::vector<std::string>{SLTUNE_PLOT_SCRIPT_SOURCE, SLTUNE_PLOT_SCRIPT_INSTALLED};

  m.def("_register_errors", [](py::object config, py::object output) {
    g_config_error = std::move(config);
    g_output_error = std::move(output);
  });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      raise(g_config_error, e.what(), true);
    } catch (const IoError& e) {
      raise(g_output_error, e.what(), false);
    }
  });

  def_problem(m);
  def_tune_problem(m);
  def_functions(m);
  def_controller(m);
  def_robot(m);
}
