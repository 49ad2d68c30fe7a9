// The controller a gain file is for: what a gain file records of it under sltune.* (the sample
// time, the readings it was tuned in, the URDF by path and SHA-256, the nominal model's
// overrides) and the control::AnySampledController built back from such a file.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sltune/control/sampled_controller.hpp"
#include "sltune/sim/problem.hpp"

namespace sltune::io {

/// The metadata of the controller of `problem` tuned in `modes`: sample_time, modes and, for a
/// URDF plant, urdf (the file's absolute path), urdf_sha256 (for a plant read from MJCF: mjcf
/// and mjcf_sha256), joints (the coordinates' names,
/// in the order step() takes them), urdf_gravity, urdf_coulomb_velocity, urdf_payload_link and
/// nominal.NAME for every parameter of the nominal model that differs from the URDF's own value
/// (the payload's counted from zero).
std::map<std::string, std::string> deployment_metadata(const sim::Problem& problem,
                                                       const std::vector<sim::Mode>& modes);

/// The plant of a URDF model (load_urdf's) with the parameters `p`, as the AnyPlant of its size.
model::AnyPlant urdf_plant(std::shared_ptr<const model::UrdfModel> model, std::vector<double> p);

/// The controller a gain file of a URDF problem describes (as `sltune tune` writes it): its
/// design for `case_name` (the file's one design when empty, or its only case), its sample
/// time, and the URDF (or MJCF) it records (a relative path beside the gain file; when the path
/// is gone, a file of its name beside the gain file; or `urdf` instead) with the recorded nominal
/// overrides; d_hat starts at zero. ConfigError naming the gain file: no deployment metadata,
/// an unknown case, a URDF that cannot be read, or one whose SHA-256 is not the recorded one
/// (both files and both hashes named).
control::AnySampledController load_controller(const std::string& gains_file,
                                              const std::string& case_name = "",
                                              const std::string& urdf = "");

}  // namespace sltune::io
