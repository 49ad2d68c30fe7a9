// Internal: a case's reference given as a task rather than per coordinate,
//   reference: {waypoints: [{t: 0, q: {...}}, {t: 2.5, q: {...}, qdot: {...}}, ...]}
//   reference: {file: PATH}   (a CSV: t,<coordinate>,...[,qdot:<c>,qddot:<c>]; relative to the
//                              problem file)
// in SI units (rad, m). Waypoints: quintic segments with the given (default zero) velocity and
// acceleration at each, the last held after its time. A CSV: quintic segments through the
// samples where it gives qdot and qddot, else the not-a-knot cubic spline through the positions.
#pragma once

#include <string>
#include <vector>

#include "sltune/io/yaml_reader.hpp"
#include "sltune/sim/scenario.hpp"

namespace sltune::io::detail {

/// A reference that is a task: one key, `waypoints` with a list or `file` with a scalar (so a
/// coordinate named `file` or `waypoints`, whose reference is a mapping, is not taken for one).
bool is_task_reference(const YamlNode& ref);

/// The per-coordinate references of the task `ref`; a CSV must cover [0, horizon]. A bad file
/// is refused at its line and column. `file` gets the CSV's path (unchanged for waypoints).
std::vector<sim::CoordReference> read_task_reference(const YamlNode& ref,
                                                     const std::vector<std::string>& coords,
                                                     double horizon, std::string& file);

}  // namespace sltune::io::detail
