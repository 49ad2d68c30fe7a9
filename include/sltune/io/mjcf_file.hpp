// MJCF files: a robot read by MuJoCo's own compiler (mj_loadXML) into model::UrdfModel, the same
// tree a URDF gives (the plant `model: mjcf` of a problem file), so that every plant path,
// parameter name and key works on it as on a URDF's. Needs a build with MuJoCo.
#pragma once

#include <memory>
#include <string>

#include "sltune/io/urdf_file.hpp"

namespace sltune::io {

/// Reads `path` through MuJoCo's compiler and converts the compiled model: each body with one
/// hinge or slide joint a moving body (its frame at jnt_pos, turned so that it moves about or
/// along z), each body without one merged into its parent; a body's mass properties (body_mass,
/// body_ipos, body_iquat, body_inertia, as compiled: from <inertial> or from its geoms) are the
/// link `links.BODY.*`; dof_damping is the viscous friction, dof_frictionloss the Coulomb
/// friction (smoothed as sltune's is; MuJoCo's is a constraint), dof_armature the armature;
/// jnt_range the joint limits; an actuator on the joint its effort limit (|gear| x its
/// forcerange, or x its ctrlrange for a plain motor; the smaller bound of an asymmetric range);
/// gravity the MJCF's unless `settings` gives one. Coordinates in MuJoCo's order (its qpos).
/// Refused (ConfigError naming the file, and the element's name): MuJoCo's own errors (with
/// its line), free and ball joints, a body with more than one joint, a joint with a spring
/// (stiffness) or a reference position (ref), unnamed bodies or joints, tendons, equality
/// constraints, actuators on anything but a joint or two on one joint, a body without inertia,
/// more than 7 coordinates or none, an unknown payload or grasp body; and, in a build without
/// MuJoCo, every file.
std::shared_ptr<const model::UrdfModel> load_mjcf(const std::string& path,
                                                  const UrdfSettings& settings = {});

}  // namespace sltune::io
