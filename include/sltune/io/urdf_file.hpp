// URDF files: a fully actuated kinematic tree read with urdfdom into model::UrdfModel (the
// plant `model: urdf` of a problem file). What the plant cannot be is refused with one line.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sltune/error.hpp"
#include "sltune/model/urdf_robot.hpp"

namespace sltune::io {

/// What a problem file adds to the URDF.
struct UrdfSettings {
  /// In the root link's frame; unset: (0, 0, -9.81) for a URDF, the MJCF's own <option gravity>.
  std::optional<Vec<double, 3>> gravity;
  std::string payload_link;                 ///< empty: no payload parameters
  double payload_mass = 0;
  Vec<double, 3> payload_com = Vec<double, 3>::Zero();  ///< in the payload link's frame
  /// The part a case grasps (plant.grasp): on this link, empty for none; its parameters
  /// grasp.mass, grasp.com.x/y/z, with these values.
  std::string grasp_link;
  double grasp_mass = 0;
  Vec<double, 3> grasp_com = Vec<double, 3>::Zero();
  double coulomb_velocity = 0.1;  ///< rad/s or m/s: the width of the smoothed Coulomb friction
  /// Elastic joints: the parameters joints.J.stiffness and .transmission_damping exist (their
  /// values, 0 here, are the problem file's to set).
  bool elastic = false;
};

/// Reads `path`. Revolute, continuous and prismatic joints are the coordinates, in tree order
/// (parents first, siblings by joint name); fixed joints merge their child into the parent; a
/// link whose <inertial> has mass 0 (a frame's placeholder) has no inertia.
/// Refused (ConfigError naming the file): XML or URDF errors (urdfdom's message), floating,
/// planar and mimic joints, an axis of zero length, a moving body without positive mass and a
/// positive definite rotational inertia (a link without inertia that carries a moving child is
/// one), an inertia tensor that breaks the triangle inequality, a moving link's mass outside
/// [0, 1e6] kg, inertia component beyond 1e6 kg m^2 in magnitude or non-finite inertial origin
/// (inf and nan included, as written), an unknown payload link, a tree with more than 7
/// coordinates or none.
std::shared_ptr<const model::UrdfModel> load_urdf(const std::string& path,
                                                  const UrdfSettings& settings = {});

/// load_urdf's refusal of a payload link the URDF has not: its message names the URDF, the
/// link, the URDF's links and the nearest name; `links` holds them for a reader that places the
/// refusal at the problem file's own key.
class UnknownPayloadLink : public ConfigError {
 public:
  UnknownPayloadLink(const std::string& file, const std::string& detail,
                     std::vector<std::string> link_names, std::string key_name = "payload")
      : ConfigError(file, detail), links(std::move(link_names)), key(std::move(key_name)) {}
  std::vector<std::string> links;  ///< the URDF's links
  std::string key;                 ///< the problem file's key: payload or grasp
};

}  // namespace sltune::io
