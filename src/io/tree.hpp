// Internal: what the two robot readers share once they have built a model::UrdfModel's tree —
// the URDF reader (urdf_file.cpp, urdfdom) and the MJCF reader (mjcf_file.cpp, MuJoCo's
// compiler): the check that every moving body has inertia, the payload's and the grasped
// part's links, and the plant parameters' names and values.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "sltune/io/urdf_file.hpp"

namespace sltune::io::detail {

/// The values of a tree's parameters, as its file gives them.
struct TreeValues {
  std::vector<double> mass;                     ///< per model.links, kg
  std::vector<Vec<double, 3>> com;              ///< per model.links, in the link's frame
  std::vector<std::array<double, 2>> friction;  ///< per joint: viscous, Coulomb
  std::vector<double> armature;                 ///< per joint
  std::vector<std::array<double, 3>> sigmoid;   ///< per joint, when model.sigmoid_friction
};

/// A moving body without inertia: its joint, and its mass and smallest principal moment about
/// its centre of mass (joint -1: every body has a positive mass and a positive definite
/// rotational inertia, so M(q) is positive definite).
struct Inertialess {
  int joint = -1;
  double mass = 0, lowest = 0;
};
Inertialess body_without_inertia(const model::UrdfModel& m, const TreeValues& v);

/// Places the payload's and the grasped part's links of `s` (model.frames must hold every
/// link): UnknownPayloadLink for a name the file has not; `fixed(link, message)`, which must
/// throw, for a link fixed to the base.
void place_parts(model::UrdfModel& m, const UrdfSettings& s, const std::string& file,
                 const std::function<void(const std::string&, const std::string&)>& fixed);

/// The plant parameters of model::UrdfModel's layout, named and valued.
void name_params(model::UrdfModel& m, const UrdfSettings& s, const TreeValues& v);

}  // namespace sltune::io::detail
