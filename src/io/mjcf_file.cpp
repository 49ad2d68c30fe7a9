#include "sltune/io/mjcf_file.hpp"

#include "sltune/error.hpp"

#ifdef SLTUNE_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "sltune/io/outputs.hpp"
#include "text.hpp"
#include "tree.hpp"
#endif

namespace sltune::io {

#ifndef SLTUNE_WITH_MUJOCO

std::shared_ptr<const model::UrdfModel> load_mjcf(const std::string& path, const UrdfSettings&) {
  throw ConfigError(path,
                    "this build of sltune has no MuJoCo, which reads MJCF (install "
                    "libmujoco-dev and rebuild)");
}

#else

namespace {

using V3 = Vec<double, 3>;
using M3 = Mat<double, 3>;

V3 vec(const mjtNum* v) { return {v[0], v[1], v[2]}; }
M3 rot(const mjtNum* q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix(); }

/// A frame fixed to a moving body (-1: the base): its rotation and origin in the body's frame.
struct Frame {
  int body = -1;
  M3 R = M3::Identity();
  V3 p = V3::Zero();
};

class Reader {
 public:
  Reader(std::string path, const UrdfSettings& s) : path_(std::move(path)), settings_(s) {}
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  ~Reader() {
    if (mj_ != nullptr) mj_deleteModel(mj_);
  }

  std::shared_ptr<const model::UrdfModel> read() {
    // MuJoCo's default handlers print, write MUJOCO_LOG.TXT and exit the process.
    mju_user_error = [](const char* msg) { throw ConfigError("MuJoCo", msg); };
    mju_user_warning = [](const char*) {};
    char error[1000] = "";
    mj_ = mj_loadXML(path_.c_str(), nullptr, error, sizeof error);
    if (mj_ == nullptr) fail("MuJoCo: " + detail::one_line(error));
    const mjModel& mj = *mj_;
    auto m = std::make_shared<model::UrdfModel>();
    m->file = path_;
    m->mjcf = true;
    m->gravity = settings_.gravity.value_or(vec(mj.opt.gravity));
    m->coulomb_velocity = settings_.coulomb_velocity;
    model_ = m.get();
    if (mj.ntendon > 0) fail("tendon '" + name(mjOBJ_TENDON, 0) + "'; expected no tendons");
    if (mj.neq > 0)
      fail("equality constraint '" + name(mjOBJ_EQUALITY, 0) +
           "'; expected no equality constraints (a tree of independent joints)");
    std::vector<Frame> frame(static_cast<size_t>(mj.nbody));
    m->frames[name(mjOBJ_BODY, 0)] = {};
    for (int b = 1; b < mj.nbody; ++b) add_body(b, frame);
    if (m->dof() == 0) fail("no hinge or slide joint; expected at least one");
    if (m->dof() > model::kUrdfJoints)
      fail(std::to_string(m->dof()) + " joints; expected at most " +
           std::to_string(model::kUrdfJoints) +
           (model::kUrdfJoints < 7 ? " in this build (SLTUNE_URDF_JOINTS)" : ""));
    read_actuators();
    if (const detail::Inertialess bad = detail::body_without_inertia(*m, values_); bad.joint >= 0)
      fail("the body moved by joint '" + m->joints[static_cast<size_t>(bad.joint)] + "' has " +
           (bad.mass > 0 ? "a rotational inertia that is not positive definite (smallest "
                           "principal moment " +
                               format_number(bad.lowest) + ")"
                         : std::string("no mass")) +
           "; expected every moving body to have inertia");
    values_.sigmoid.assign(static_cast<size_t>(m->dof()), {0.0, 0.0, 0.0});
    detail::place_parts(*m, settings_, path_,
                        [&](const std::string&, const std::string& what) { fail(what); });
    detail::name_params(*m, settings_, values_);
    return m;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ConfigError(path_, what); }

  std::string name(mjtObj type, int id) const {
    const char* n = mj_id2name(mj_, type, id);
    return n != nullptr ? n : "";
  }

  /// Body `b` (its parent's frame known): a new moving body for its joint, or merged into its
  /// parent's; its mass properties a link of the moving body it is fixed to.
  void add_body(int b, std::vector<Frame>& frame) {
    const mjModel& mj = *mj_;
    const std::string body = name(mjOBJ_BODY, b);
    const Frame& up = frame[static_cast<size_t>(mj.body_parentid[b])];
    if (body.empty())
      fail("a body under '" + name(mjOBJ_BODY, mj.body_parentid[b]) +
           "' has no name; expected every body named (its parameters are links.NAME.*)");
    Frame at{up.body, up.R * rot(mj.body_quat + 4 * b), up.p + up.R * vec(mj.body_pos + 3 * b)};
    if (mj.body_jntnum[b] > 1)
      fail("body '" + body + "' has " + std::to_string(mj.body_jntnum[b]) +
           " joints; expected at most one per body (a chain of bodies for a chain of joints)");
    if (mj.body_jntnum[b] == 1) {
      const int j = mj.body_jntadr[b];
      const std::string joint = name(mjOBJ_JOINT, j);
      const std::string what =
          joint.empty() ? "the joint of body '" + body + "'" : "joint '" + joint + "'";
      const int type = mj.jnt_type[j];
      if (type != mjJNT_HINGE && type != mjJNT_SLIDE)
        fail(what + " is a " + (type == mjJNT_FREE ? "free" : "ball") +
             " joint; expected hinge or slide joints");
      if (joint.empty()) fail(what + " has no name; expected every joint named");
      if (mj.jnt_stiffness[j] != 0)
        fail(what + " has a spring (stiffness " + format_number(mj.jnt_stiffness[j]) +
             "); expected none (sltune's joints have no springs)");
      if (mj.qpos0[mj.jnt_qposadr[j]] != 0)
        fail(what + " has a reference position (ref " + format_number(mj.qpos0[mj.jnt_qposadr[j]]) +
             "); expected ref 0");
      const int dof = mj.jnt_dofadr[j];
      const V3 axis = vec(mj.jnt_axis + 3 * j), anchor = vec(mj.jnt_pos + 3 * j);
      // As for a URDF joint: the moving body's frame is the joint's, turned by A (A e_z = axis).
      M3 A = Eigen::Quaterniond::FromTwoVectors(V3::UnitZ(), axis).toRotationMatrix();
      if ((axis.array() == 0).count() == 2) A = A.array().round();  // exact for x, y, z axes
      model::UrdfBody mb;
      mb.parent = at.body;
      mb.prismatic = type == mjJNT_SLIDE;
      mb.rotation = at.R * A;
      mb.origin = at.p + at.R * anchor;
      model::UrdfLimit lim;
      lim.bounded = mj.jnt_limited[j] != 0;
      if (lim.bounded) {
        lim.lower = mj.jnt_range[2 * j];
        lim.upper = mj.jnt_range[2 * j + 1];
      }
      model_->joints.push_back(joint);
      model_->bodies.push_back(mb);
      model_->limits.push_back(lim);
      values_.friction.push_back({mj.dof_damping[dof], mj.dof_frictionloss[dof]});
      values_.armature.push_back(mj.dof_armature[dof]);
      // A point x of MuJoCo's body is A^T (x - anchor) in the moving body's frame.
      at = Frame{model_->dof() - 1, A.transpose(), -A.transpose() * anchor};
    }
    frame[static_cast<size_t>(b)] = at;
    model_->frames[body] = {at.body, at.R, at.p};
    if (at.body < 0 || !(mj.body_mass[b] > 0)) return;  // the base never moves
    const M3 Ri = rot(mj.body_iquat + 4 * b);
    const M3 I = Ri * vec(mj.body_inertia + 3 * b).asDiagonal() * Ri.transpose();
    model::UrdfInertia li;
    li.link = body;
    li.body = at.body;
    li.rotation = at.R;
    li.origin = at.p;
    li.inertia = at.R * I * at.R.transpose();
    model_->links.push_back(li);
    values_.mass.push_back(mj.body_mass[b]);
    values_.com.push_back(vec(mj.body_ipos + 3 * b));
  }

  /// Each joint's effort limit from the actuator that drives it.
  void read_actuators() {
    const mjModel& mj = *mj_;
    std::vector<bool> driven(static_cast<size_t>(model_->dof()), false);
    for (int a = 0; a < mj.nu; ++a) {
      const std::string called = name(mjOBJ_ACTUATOR, a);
      const std::string what =
          called.empty() ? "actuator " + std::to_string(a) : "actuator '" + called + "'";
      const int t = mj.actuator_trntype[a];
      if (t != mjTRN_JOINT && t != mjTRN_JOINTINPARENT)
        fail(what + " drives a tendon, site or body; expected actuators on joints");
      const std::string joint = name(mjOBJ_JOINT, mj.actuator_trnid[2 * a]);
      const size_t i = static_cast<size_t>(
          std::find(model_->joints.begin(), model_->joints.end(), joint) - model_->joints.begin());
      if (driven[i]) fail(what + " is a second actuator on joint '" + joint + "'; expected one");
      driven[i] = true;
      const double gear = std::abs(mj.actuator_gear[6 * a]);
      auto bound = [](const mjtNum* r) { return std::min(std::abs(r[0]), std::abs(r[1])); };
      const bool motor = mj.actuator_dyntype[a] == mjDYN_NONE &&
                         mj.actuator_gaintype[a] == mjGAIN_FIXED &&
                         mj.actuator_biastype[a] == mjBIAS_NONE;
      if (mj.actuator_forcelimited[a])
        model_->limits[i].effort = gear * bound(mj.actuator_forcerange + 2 * a);
      else if (motor && mj.actuator_ctrllimited[a])
        model_->limits[i].effort = gear * std::abs(mj.actuator_gainprm[mjNGAIN * a]) *
                                   bound(mj.actuator_ctrlrange + 2 * a);
    }
  }

  std::string path_;
  UrdfSettings settings_;
  mjModel* mj_ = nullptr;
  model::UrdfModel* model_ = nullptr;
  detail::TreeValues values_;
};

}  // namespace

std::shared_ptr<const model::UrdfModel> load_mjcf(const std::string& path,
                                                  const UrdfSettings& settings) {
  return Reader(path, settings).read();
}

#endif

}  // namespace sltune::io
