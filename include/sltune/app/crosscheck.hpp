// A second engine's word on a gain file: its deployed controller (control::SampledController,
// built by io::load_controller) run in MuJoCo at the problem's rate against the problem's true
// plant, beside sltune's own sampled run of the same plant (docs/mujoco.md).
#pragma once

#include <string>
#include <vector>

#include "sltune/eval/sampling.hpp"
#include "sltune/model/any_plant.hpp"
#include "sltune/scalar.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::app {

/// This build runs MuJoCo (libmujoco-dev was found when it was configured).
bool has_mujoco();

/// One case: the gain file's controller in MuJoCo and sltune's sampled run of the same plant.
struct CrosscheckCase {
  std::string name;
  std::string plant = "true";  ///< which: the true plant, or a box plant's label
  /// MuJoCo's integrator: empty for sltune's (RK4 at the rollout's substeps), else MuJoCo's own
  /// ("Euler, 0.002 s"), whose difference from sltune's run is the integrator's share.
  std::string integrator;
  bool diverged_mujoco = false, diverged_sltune = false;
  double t_fail_mujoco = 0, t_fail_sltune = 0;       ///< s, when diverged
  std::vector<double> rms_mujoco, rms_sltune;        ///< per joint: RMS of r - q over the samples
  std::vector<double> peak_u_mujoco, peak_u_sltune;  ///< per joint: max |u| [N m or N]
  double max_dq = 0;  ///< largest |q_MuJoCo - q_sltune| over the samples both ran [rad or m]
};

struct Crosscheck {
  std::string problem, gains;
  std::vector<std::string> joints;
  std::vector<CrosscheckCase> cases;

  std::string summary() const;   ///< a line per case
  std::string markdown() const;  ///< crosscheck.md
  std::string json() const;      ///< crosscheck.json
};

/// Every case of `problem` with the controller of `gains_file` in MuJoCo on the problem's true
/// plant: at each sample it reads qpos and qvel through the problem's sensing, steps the
/// controller, sends u through the delay and the drive (the real loop of docs/real-arm.md, the
/// code sltune's rollouts run) and integrates the sample by mj_step with RK4 at h / substeps.
/// The plant in MuJoCo is the URDF compiled by MuJoCo, each moving body given the true plant's
/// mass properties (its links, payload and part merged), the armature as dof_armature, sltune's
/// friction laws and the case's disturbance as applied forces (the acceleration-level part
/// through MuJoCo's own M(q)), MuJoCo's damping, limits and contacts off. ConfigError (naming
/// the problem or the gain file): no MuJoCo in this build, a plant not read from a URDF,
/// elastic joints, a gain file of another sample time or size.
/// A plant of the uncertainty box for one case (its label and disturbance scale in `sample`).
struct BoxPlant {
  std::string case_name;
  eval::PlantSample sample;
};

struct CrosscheckOptions {
  std::vector<BoxPlant> box;  ///< each case runs again on each of its box plants
  /// Each run again with MuJoCo's default integrator, semi-implicit Euler, at the model's own
  /// timestep (<option timestep>, MuJoCo's 2 ms for a URDF; as many as fit a sample), as a
  /// user's MuJoCo scene runs it.
  bool default_integrator = false;
};

Crosscheck crosscheck(const sim::Problem& problem, const std::string& gains_file,
                      const CrosscheckOptions& options = {});

/// The worst plants a verification found (`sltune verify`'s verify.json) for each case in the
/// sampled reading, for gain set `set` (empty: the file's first), as plants of `u`'s box
/// (eval::box_plant at each one's unit point), one per distinct point, labelled "worst TARGET"
/// (targets ise, divergence, peak_u:JOINT; those of one point joined by ", "). ConfigError
/// naming the file: not JSON, not a verification, no sampled rows, no set `set`, or a box that
/// is not `u`'s (other parameters or bounds).
std::vector<BoxPlant> verify_plants(const sim::Problem& problem, const eval::Uncertainty& u,
                                    const std::string& verify_json, const std::string& set = "");

/// MuJoCo's M(q) (the armature included) and its bias force C(q, q') q' + G(q) plus sltune's
/// friction at (q, qd), of `plant` (a URDF plant of `problem`) as crosscheck builds it: for tests
/// against sltune's own dynamics.
void mujoco_dynamics(const sim::Problem& problem, const model::AnyPlant& plant,
                     const VecX<double>& q, const VecX<double>& qd, Eigen::MatrixXd& M,
                     VecX<double>& bias);

}  // namespace sltune::app
