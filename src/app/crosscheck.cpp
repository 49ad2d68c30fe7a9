#include "sltune/app/crosscheck.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sltune/error.hpp"

#ifdef SLTUNE_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>

#include "../io/text.hpp"
#include "sltune/control/sampled_controller.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/sim/real_loop.hpp"
#include "sltune/sim/substeps.hpp"
#endif

namespace sltune::app {
namespace {

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

std::string numbers(const std::vector<double>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s;
}

double largest(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, x);
  return m;
}

std::string fate(bool diverged, double t) {
  return diverged ? "diverges at " + num(t) + " s" : "holds";
}

}  // namespace

std::string Crosscheck::summary() const {
  std::ostringstream s;
  for (const CrosscheckCase& c : cases)
    s << "crosscheck " << c.name << (c.plant == "true" ? "" : " (" + c.plant + ")") << ": MuJoCo "
      << (c.integrator.empty() ? "" : "(" + c.integrator + ") ")
      << fate(c.diverged_mujoco, c.t_fail_mujoco) << ", largest RMS error "
      << num(largest(c.rms_mujoco)) << " (sltune " << fate(c.diverged_sltune, c.t_fail_sltune)
      << ", " << num(largest(c.rms_sltune)) << "), peak |u| " << num(largest(c.peak_u_mujoco))
      << " (sltune " << num(largest(c.peak_u_sltune)) << "), max |q_MuJoCo - q_sltune| "
      << num(c.max_dq) << "\n";
  return s.str();
}

std::string Crosscheck::markdown() const {
  std::ostringstream s;
  s << "# " << gains << " in MuJoCo\n\nThe gain file's controller (the deployed "
    << "SampledController) run in MuJoCo at the problem's rate on " << problem
    << "'s true plant (and the box plants named), beside sltune's own sampled run of the same "
       "plant (docs/mujoco.md). "
       "Joints: "
    <<
      [&] {
        std::string j;
        for (size_t i = 0; i < joints.size(); ++i) j += (i ? ", " : "") + joints[i];
        return j;
      }()
    << "; errors in rad (m for a prismatic joint), torques in N m (N).\n\n"
    << "| case | plant | engine | run | RMS error per joint | peak \\|u\\| per joint | max "
       "\\|q_MuJoCo − q_sltune\\| |\n|---|---|---|---|---|---|---|\n";
  for (const CrosscheckCase& c : cases) {
    s << "| " << c.name << " | " << c.plant << " | MuJoCo"
      << (c.integrator.empty() ? "" : " (" + c.integrator + ")") << " | "
      << fate(c.diverged_mujoco, c.t_fail_mujoco) << " | " << numbers(c.rms_mujoco) << " | "
      << numbers(c.peak_u_mujoco) << " | " << num(c.max_dq) << " |\n";
    s << "| " << c.name << " | " << c.plant << " | sltune | "
      << fate(c.diverged_sltune, c.t_fail_sltune) << " | " << numbers(c.rms_sltune) << " | "
      << numbers(c.peak_u_sltune) << " | |\n";
  }
  return s.str();
}

std::string Crosscheck::json() const {
  nlohmann::ordered_json j;
  j["problem"] = problem;
  j["gains"] = gains;
  j["joints"] = joints;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const CrosscheckCase& c : cases) {
    auto engine = [&](bool diverged, double t, const std::vector<double>& rms,
                      const std::vector<double>& peak) {
      return nlohmann::ordered_json{{"diverged", diverged},
                                    {"t_fail", diverged ? nlohmann::ordered_json(t) : nullptr},
                                    {"rms_error", rms},
                                    {"peak_u", peak}};
    };
    rows.push_back(
        {{"case", c.name},
         {"plant", c.plant},
         {"mujoco_integrator", c.integrator.empty() ? "RK4, the rollout's substeps" : c.integrator},
         {"mujoco", engine(c.diverged_mujoco, c.t_fail_mujoco, c.rms_mujoco, c.peak_u_mujoco)},
         {"sltune", engine(c.diverged_sltune, c.t_fail_sltune, c.rms_sltune, c.peak_u_sltune)},
         {"max_abs_dq", c.max_dq}});
  }
  j["cases"] = rows;
  return j.dump(1) + "\n";
}

std::vector<BoxPlant> verify_plants(const sim::Problem& problem, const eval::Uncertainty& u,
                                    const std::string& verify_json, const std::string& set) {
  auto refuse = [&](const std::string& what) { throw ConfigError(verify_json, what); };
  std::ifstream in(verify_json);
  if (!in) refuse("cannot read the verification");
  nlohmann::ordered_json j;  // the file's order: its targets, as verify wrote them
  try {
    j = nlohmann::ordered_json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    refuse(std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("box") || !j.contains("rows") || !j.contains("sets"))
    refuse("not a verification (sltune verify's verify.json): expected box, sets and rows");
  // The box must be this problem's: the same parameters, bounds and disturbance scale, in order.
  std::vector<std::tuple<std::string, double, double>> box;
  std::visit(
      [&](const auto& plant) {
        for (const eval::ParamRange& r : u.params)
          box.emplace_back(std::string(plant.params()[r.index].name), r.lo, r.hi);
      },
      problem.nominal);
  if (u.disturbance_hi > u.disturbance_lo)
    box.emplace_back("disturbance", u.disturbance_lo, u.disturbance_hi);
  const nlohmann::ordered_json& jb = j["box"];
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();  // (NAN is a float)
  auto same = [](double a, double b) {
    return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a));
  };
  bool matches = jb.is_array() && jb.size() == box.size();
  for (size_t k = 0; matches && k < box.size(); ++k)
    matches = jb[k].value("name", "") == std::get<0>(box[k]) &&
              same(jb[k].value("min", kNaN), std::get<1>(box[k])) &&
              same(jb[k].value("max", kNaN), std::get<2>(box[k]));
  if (!matches)
    refuse("a verification of another uncertainty box (its parameters or bounds are not " +
           problem.source + "'s); expected the verify.json of this problem");
  const std::string name = !set.empty()        ? set
                           : j["sets"].empty() ? std::string()
                                               : j["sets"][0].get<std::string>();
  std::vector<BoxPlant> out;
  try {
    for (const nlohmann::ordered_json& row : j["rows"]) {
      if (row.at("mode").get<std::string>() != "sampled") continue;
      if (!row.at("sets").contains(name))
        refuse("no gain set '" + name + "' in the verification; its sets: " + j["sets"].dump());
      std::map<std::vector<double>, std::string> points;  // one run per distinct point
      std::vector<std::vector<double>> order;
      for (const auto& [target, w] : row["sets"][name].at("worst").items()) {
        const std::vector<double> unit = w.at("unit").get<std::vector<double>>();
        std::string& label = points[unit];
        if (label.empty()) order.push_back(unit);
        label += (label.empty() ? "worst " : ", ") + target;
      }
      for (const std::vector<double>& unit : order)
        out.push_back(
            {row.at("case").get<std::string>(), eval::box_plant(problem, u, unit, points[unit])});
    }
  } catch (const nlohmann::json::exception& e) {
    refuse(std::string("not a verification: ") + e.what());
  } catch (const ArgumentError& e) {
    refuse(std::string("a point of another box: ") + e.what());
  }
  if (out.empty())
    refuse("no rows of the sampled reading; expected a verification with mode sampled");
  return out;
}

#ifndef SLTUNE_WITH_MUJOCO

bool has_mujoco() { return false; }

Crosscheck crosscheck(const sim::Problem& problem, const std::string&, const CrosscheckOptions&) {
  throw ConfigError(problem.source,
                    "this build of sltune has no MuJoCo (install libmujoco-dev and rebuild)");
}

void mujoco_dynamics(const sim::Problem& problem, const model::AnyPlant&, const VecX<double>&,
                     const VecX<double>&, Eigen::MatrixXd&, VecX<double>&) {
  throw ConfigError(problem.source, "this build of sltune has no MuJoCo");
}

#else

bool has_mujoco() { return true; }

namespace {

/// `text` without its elements `<tag ...>...</tag>` and `<tag .../>`: MuJoCo would load the
/// meshes of visuals and collisions, which the dynamics never need.
std::string without(const std::string& text, const std::string& tag) {
  const std::string open = "<" + tag, close = "</" + tag + ">";
  std::string out;
  size_t from = 0;
  for (size_t at; (at = text.find(open, from)) != std::string::npos;) {
    const size_t name_end = at + open.size();
    const char after = name_end < text.size() ? text[name_end] : '\0';
    if (after != ' ' && after != '>' && after != '/' && after != '\n' && after != '\t' &&
        after != '\r') {  // a longer tag name
      out.append(text, from, name_end - from);
      from = name_end;
      continue;
    }
    const size_t open_end = text.find('>', at);
    if (open_end == std::string::npos) break;
    size_t end = open_end + 1;
    if (text[open_end - 1] != '/') {
      const size_t c = text.find(close, open_end);
      if (c == std::string::npos) break;
      end = c + close.size();
    }
    out.append(text, from, at - from);
    from = end;
  }
  out.append(text, from, std::string::npos);
  return out;
}

/// MuJoCo's model of the URDF `path`, read through its virtual file system without the URDF's
/// visuals and collisions; nullptr and `error` when MuJoCo refuses it.
mjModel* load_urdf(const std::string& path, char* error, int size) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw ConfigError(path, "cannot read the URDF for MuJoCo");
  const std::string urdf = without(without(text.str(), "visual"), "collision");
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "robot.urdf";
  if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(urdf.size())) != 0)
    throw ConfigError(path, "MuJoCo's virtual file system refused the URDF");
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, name)], urdf.data(), urdf.size());
  mjModel* m = mj_loadXML(name, &vfs, error, size);
  mj_deleteVFS(&vfs);
  return m;
}

/// The compiled MuJoCo model of a URDF plant and its data.
struct Engine {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  Engine() = default;
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;
  ~Engine() {
    if (d != nullptr) mj_deleteData(d);
    if (m != nullptr) mj_deleteModel(m);
  }
};

/// What the control callback needs at each RK4 stage of the sample being integrated.
struct Stage {
  std::function<void(const mjModel*, mjData*)> forces;
};
thread_local Stage* current = nullptr;
void control_callback(const mjModel* m, mjData* d) {
  if (current != nullptr) current->forces(m, d);
}

template <int N>
class MujocoArm {
 public:
  using Plant = model::UrdfRobotT<N>;
  using V = Vec<double, N>;

  explicit MujocoArm(const Plant& truth) : truth_(truth) {
    // MuJoCo's default handlers exit the process and write MUJOCO_LOG.TXT.
    mju_user_error = [](const char* msg) { throw ConfigError("MuJoCo", msg); };
    mju_user_warning = [](const char*) {};
    const model::UrdfModel& um = *truth.model;
    char error[1000] = "";
    e_.m = um.mjcf ? mj_loadXML(um.file.c_str(), nullptr, error, sizeof error)
                   : load_urdf(um.file, error, sizeof error);
    if (e_.m == nullptr) throw ConfigError(um.file, "MuJoCo: " + io::detail::one_line(error));
    mjModel* m = e_.m;
    if (m->nv != N)
      throw ConfigError(um.file, "MuJoCo compiled " + std::to_string(m->nv) +
                                     " degrees of freedom; sltune reads " + std::to_string(N));
    for (int i = 0; i < N; ++i) {
      const int j = mj_name2id(m, mjOBJ_JOINT, um.joints[i].c_str());
      if (j < 0 || (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE))
        throw ConfigError(um.file, "MuJoCo has no hinge or slide joint '" + um.joints[i] + "'");
      qadr_[i] = m->jnt_qposadr[j];
      vadr_[i] = m->jnt_dofadr[j];
      body_[i] = m->jnt_bodyid[j];
      m->dof_armature[vadr_[i]] = truth.armature(i);
    }
    m->opt.integrator = mjINT_RK4;
    // sltune's friction and forces only: no contacts, limits, friction loss (constraints), no
    // springs, damping or fluid (passive forces), no actuators (an MJCF's servos).
    m->opt.disableflags |= mjDSBL_CONSTRAINT | mjDSBL_PASSIVE | mjDSBL_ACTUATION;
    for (int a = 0; a < 3; ++a) m->opt.gravity[a] = um.gravity(a);
    for (int b = 1; b < m->nbody; ++b) {  // the moving bodies get sltune's merged inertias
      m->body_mass[b] = 0;
      for (int a = 0; a < 3; ++a) m->body_inertia[3 * b + a] = m->body_ipos[3 * b + a] = 0;
    }
    free_ = truth.inertias();
    held_ = truth.holding_part().inertias();
    e_.d = mj_makeData(m);
    set_inertias(free_);
  }

  mjModel* model() const { return e_.m; }
  mjData* data() const { return e_.d; }

  /// The MuJoCo bodies' mass properties from sltune's per-body inertias (at the body's joint
  /// frame, in its axes), in the URDF link's frame MuJoCo's body has; with `derive`, and the
  /// model's constants derived from them (not within a step: the dynamics need none of them,
  /// the subtree masses only place the reference point of the spatial quantities).
  void set_inertias(const std::array<model::urdf::Inertia<double>, N>& I, bool derive = true) {
    mjModel* m = e_.m;
    for (int i = 0; i < N; ++i) {
      const int b = body_[i];
      const model::UrdfLinkFrame& f = truth_.model->frames.at(mj_id2name(m, mjOBJ_BODY, b));
      const double mass = I[i].m;
      const Vec<double, 3> c_body = I[i].h / mass;
      const Mat<double, 3> I_com_body =
          I[i].I -
          mass * (c_body.squaredNorm() * Mat<double, 3>::Identity() - c_body * c_body.transpose());
      const Vec<double, 3> c = f.rotation.transpose() * (c_body - f.origin);
      const Mat<double, 3> I_com = f.rotation.transpose() * I_com_body * f.rotation;
      Eigen::SelfAdjointEigenSolver<Mat<double, 3>> eig(I_com);
      Mat<double, 3> R = eig.eigenvectors();
      if (R.determinant() < 0) R.col(2) = -R.col(2);
      const Eigen::Quaterniond qt(R);
      m->body_mass[b] = mass;
      for (int a = 0; a < 3; ++a) {
        m->body_ipos[3 * b + a] = c(a);
        m->body_inertia[3 * b + a] = eig.eigenvalues()(a);
      }
      const double quat[4] = {qt.w(), qt.x(), qt.y(), qt.z()};
      std::copy(quat, quat + 4, m->body_iquat + 4 * b);
    }
    if (!derive) return;
    // mj_setConst derives the model's constants at qpos0, through the data: keep the state.
    mjData* d = e_.d;
    const std::vector<mjtNum> qpos(d->qpos, d->qpos + m->nq), qvel(d->qvel, d->qvel + m->nv);
    const mjtNum time = d->time;
    mj_setConst(m, d);
    std::copy(qpos.begin(), qpos.end(), d->qpos);
    std::copy(qvel.begin(), qvel.end(), d->qvel);
    d->time = time;
  }

  void set_state(const V& q, const V& qd) {
    mj_resetData(e_.m, e_.d);
    for (int i = 0; i < N; ++i) {
      e_.d->qpos[qadr_[i]] = q(i);
      e_.d->qvel[vadr_[i]] = qd(i);
    }
  }
  V q() const {
    V out;
    for (int i = 0; i < N; ++i) out(i) = e_.d->qpos[qadr_[i]];
    return out;
  }
  V qd() const {
    V out;
    for (int i = 0; i < N; ++i) out(i) = e_.d->qvel[vadr_[i]];
    return out;
  }
  /// x (one per sltune joint) in MuJoCo's dof order, and back.
  void to_dofs(const V& x, mjtNum* out) const {
    for (int i = 0; i < N; ++i) out[vadr_[i]] = x(i);
  }
  V from_dofs(const mjtNum* x) const {
    V out;
    for (int i = 0; i < N; ++i) out(i) = x[vadr_[i]];
    return out;
  }

  std::array<model::urdf::Inertia<double>, N> free_, held_;
  const Plant& truth_;

 private:
  Engine e_;
  std::array<int, N> qadr_{}, vadr_{}, body_{};
};

template <int N>
CrosscheckCase run_case(const sim::Problem& problem, const sim::Scenario& sc,
                        const model::UrdfRobotT<N>& truth, control::AnySampledController& ctl,
                        const control::Design<double>& design, bool default_integrator) {
  using V = Vec<double, N>;
  CrosscheckCase out;
  out.name = sc.name;
  sim::SimSettings set = problem.settings;
  set.mode = sim::Mode::kSampled;
  const double h = set.step;
  const int K = set.steps;
  MujocoArm<N> arm(truth);
  int n_sub = sim::substeps(truth, sc, set, set.mode);
  if (default_integrator) {  // MuJoCo's semi-implicit Euler at the model's own timestep
    arm.model()->opt.integrator = mjINT_EULER;
    n_sub = std::max(1, static_cast<int>(std::lround(h / arm.model()->opt.timestep)));
    out.integrator = "Euler, " + num(h / n_sub) + " s";
  }
  const double hs = h / n_sub;

  sim::Trace trace(N, K + 1);
  const sim::RolloutResult<double> own = sim::simulate(problem, sc, design, set.mode, &trace);
  out.diverged_sltune = own.diverged;
  out.t_fail_sltune = own.diverged ? own.t_fail : 0;
  for (int i = 0; i < N; ++i) {
    out.rms_sltune.push_back(std::sqrt(own.whole.sum_sq(i) / own.samples));
    out.peak_u_sltune.push_back(own.peak_u(i));
  }

  arm.model()->opt.timestep = hs;
  const model::UrdfRobotT<N> held = truth.holding_part();
  V q0, qd0;
  for (int i = 0; i < N; ++i) {
    q0(i) = sc.q0[i];
    qd0(i) = sc.qd0[i];
  }
  arm.set_state(q0, qd0);
  const std::uint64_t key = sim::plant_key(truth.p);
  sim::LoopRun<double, N> loop(set, sc, n_sub, &key);
  bool holding = false;
  double t_k = 0;
  int k = 0;
  Stage stage{[&](const mjModel* m, mjData* d) {
    // Grid point s of the sample (0: t_k, 2 n_sub: t_{k+1}) and its time, as sim::Robot takes
    // them.
    const int s =
        std::clamp(static_cast<int>(std::lround((d->time - t_k) / (hs / 2))), 0, 2 * n_sub);
    const double t = s == 2 * n_sub ? (k + 1) * h : t_k + (s / 2) * hs + (s % 2) * (0.5 * hs);
    if (const bool now = sc.grasp.holds(t); now != holding) {  // the part, from this stage on
      holding = now;
      arm.set_inertias(holding ? arm.held_ : arm.free_, false);
      mj_fwdPosition(m, d);
      mj_fwdVelocity(m, d);
    }
    const model::UrdfRobotT<N>& plant = holding ? held : truth;
    const V qs = arm.from_dofs(d->qpos), qds = arm.from_dofs(d->qvel);
    const V tau = sc.disturbance.pushed(plant, plant.config(qs), V(loop.torque(s)), t);
    std::vector<mjtNum> dof(m->nv), md(m->nv);
    arm.to_dofs(sc.disturbance.at<N>(t), dof.data());
    mj_mulM(m, d, md.data(), dof.data());  // the acceleration-level part through MuJoCo's M
    arm.to_dofs(V(tau - plant.friction(qds)), d->qfrc_applied);
    for (int v = 0; v < m->nv; ++v) d->qfrc_applied[v] += md[v];
  }};
  current = &stage;
  mjcb_control = control_callback;
  std::vector<double> sum_sq(N, 0.0);
  out.peak_u_mujoco.assign(N, 0.0);
  int samples = 0;
  for (;; ++k) {
    t_k = k * h;
    V r, rd, rdd;
    for (int i = 0; i < N; ++i) sc.reference[i].eval(t_k, r(i), rd(i), rdd(i));
    const V q = arm.q(), qd = arm.qd();
    V qm, qdm;
    loop.measure(k, q, qd, qm, qdm);
    const VecX<double> u =
        ctl.step({qm.data(), N}, {qdm.data(), N}, {r.data(), N}, {rd.data(), N}, {rdd.data(), N});
    ++samples;
    for (int i = 0; i < N; ++i) {
      sum_sq[i] += (r(i) - q(i)) * (r(i) - q(i));
      out.peak_u_mujoco[i] = std::max(out.peak_u_mujoco[i], std::abs(u(i)));
      if (k < trace.used) out.max_dq = std::max(out.max_dq, std::abs(q(i) - trace.rows(k, 1 + i)));
    }
    if (k == K) break;
    loop.command(V(u));
    for (int j = 0; j < n_sub; ++j) mj_step(arm.model(), arm.data());
    loop.end_sample(2 * n_sub);
    const V qn = arm.q(), qdn = arm.qd();
    const bool bounded = (qn.cwiseAbs().maxCoeff() <= set.max_abs_state) &&
                         (qdn.cwiseAbs().maxCoeff() <= set.max_abs_state);
    if (!bounded || !loop.within()) {
      out.diverged_mujoco = true;
      out.t_fail_mujoco = (k + 1) * h;
      break;
    }
  }
  mjcb_control = nullptr;
  current = nullptr;
  for (int i = 0; i < N; ++i) out.rms_mujoco.push_back(std::sqrt(sum_sq[i] / samples));
  return out;
}

/// `f(truth)` for a URDF plant, refusing any other.
template <class F>
void on_urdf_plant(const sim::Problem& problem, const model::AnyPlant& plant, F&& f) {
  std::visit(
      [&](const auto& p) {
        if constexpr (requires { p.model->limits; }) {
          f(p);
        } else {
          throw ConfigError(
              problem.source,
              "crosscheck needs a plant read from a URDF or MJCF (plant.model: urdf or mjcf)");
        }
      },
      plant);
}

}  // namespace

Crosscheck crosscheck(const sim::Problem& problem, const std::string& gains_file,
                      const CrosscheckOptions& options) {
  Crosscheck out;
  out.problem = problem.source;
  out.gains = gains_file;
  out.joints = problem.coordinates();
  if (problem.settings.loop.elastic)
    throw ConfigError(problem.source,
                      "crosscheck: elastic joints (plant.elastic) have no MuJoCo counterpart "
                      "here; crosscheck the rigid arm (remove plant.elastic)");
  const io::GainSet gains = io::load_gains(gains_file, problem);
  on_urdf_plant(problem, problem.truth, [&](const auto& truth) {
    constexpr int N = std::decay_t<decltype(truth)>::kDof;
    for (const sim::Scenario& sc : problem.cases) {
      control::AnySampledController ctl = io::load_controller(gains_file, sc.name);
      if (ctl.dof() != N)
        throw ConfigError(gains_file, "a controller of " + std::to_string(ctl.dof()) +
                                          " joints; the problem's arm has " + std::to_string(N));
      if (std::abs(ctl.sample_time() - problem.settings.step) > 1e-12 * problem.settings.step)
        throw ConfigError(gains_file, "a controller sampled every " + num(ctl.sample_time()) +
                                          " s; the problem's step is " +
                                          num(problem.settings.step) + " s");
      const control::Design<double>& design = *gains.for_case(sc.name);
      // The controller anew (d_hat from zero) on each plant, with each integrator.
      auto run = [&](const sim::Problem& on, const sim::Scenario& scaled, const auto& plant,
                     const std::string& label) {
        if constexpr (std::decay_t<decltype(plant)>::kDof == N) {
          for (const bool own : {false, true}) {
            if (own && !options.default_integrator) break;
            ctl = io::load_controller(gains_file, sc.name);
            out.cases.push_back(run_case<N>(on, scaled, plant, ctl, design, own));
            out.cases.back().plant = label;
          }
        }
      };
      run(problem, sc, truth, "true");
      for (const BoxPlant& b : options.box) {
        if (b.case_name != sc.name) continue;
        sim::Problem on = problem;
        on.truth = b.sample.plant;
        sim::Scenario scaled = sc;
        scaled.disturbance.scale(b.sample.disturbance_scale);
        on_urdf_plant(problem, on.truth,
                      [&](const auto& plant) { run(on, scaled, plant, b.sample.label); });
      }
    }
  });
  return out;
}

void mujoco_dynamics(const sim::Problem& problem, const model::AnyPlant& plant,
                     const VecX<double>& q, const VecX<double>& qd, Eigen::MatrixXd& M,
                     VecX<double>& bias) {
  on_urdf_plant(problem, plant, [&](const auto& truth) {
    constexpr int N = std::decay_t<decltype(truth)>::kDof;
    MujocoArm<N> arm(truth);
    arm.set_state(q.head<N>(), qd.head<N>());
    mj_forward(arm.model(), arm.data());
    std::vector<mjtNum> full(arm.model()->nv * arm.model()->nv);
    mj_fullM(arm.model(), full.data(), arm.data()->qM);
    const int nv = arm.model()->nv;
    Vec<double, N> index;
    for (int i = 0; i < N; ++i) index(i) = i;
    std::vector<mjtNum> at(nv);
    arm.to_dofs(index, at.data());  // at[dof] = the sltune joint of that dof
    M.resize(N, N);
    for (int a = 0; a < nv; ++a)
      for (int b = 0; b < nv; ++b)
        M(static_cast<int>(at[a]), static_cast<int>(at[b])) = full[a * nv + b];
    bias = arm.from_dofs(arm.data()->qfrc_bias) + truth.friction(Vec<double, N>(qd.head<N>()));
  });
}

#endif

}  // namespace sltune::app
