// A URDF as KDL 1.5 sees it, built straight from urdfdom and sharing nothing with sltune's
// reader or dynamics: the independent oracle of the URDF plant in the tests
// (tests/model/urdf_kdl*_test.cpp) and the reference of `sltune bench`'s URDF stage.
#pragma once

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <kdl/chain.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <stdexcept>
#include <string>

#include "sltune/scalar.hpp"

namespace sltune::kdl {

/// Changes applied to every link's inertial values.
struct Perturbation {
  double mass = 1;                        ///< factor
  KDL::Vector com = KDL::Vector::Zero();  ///< added, link frame
  double inertia = 1;                     ///< factor of the rotational inertia about the COM
};

inline KDL::Frame frame(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  const urdf::Vector3& p = pose.position;
  return {KDL::Rotation::Quaternion(r.x, r.y, r.z, r.w), KDL::Vector(p.x, p.y, p.z)};
}

/// The segment's inertia in the child link's frame. KDL's RigidBodyInertia(m, c, Ic) takes Ic
/// about the centre of mass (it adds m (|c|^2 1 - c c^T) itself), in the link's axes: the URDF
/// tensor is in the inertial frame, so rotate it by the inertial rpy first.
inline KDL::RigidBodyInertia inertia(const urdf::Link& link, const Perturbation& d) {
  if (!link.inertial) return KDL::RigidBodyInertia::Zero();
  const urdf::Inertial& in = *link.inertial;
  const KDL::Frame at = frame(in.origin);
  const KDL::RotationalInertia I(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz);
  const KDL::RotationalInertia Ic =
      (at.M * KDL::RigidBodyInertia(0, KDL::Vector::Zero(), I)).getRotationalInertia();
  return KDL::RigidBodyInertia(d.mass * in.mass, at.p + d.com, d.inertia * Ic);
}

/// One segment per URDF joint, named after its child link, its joint after the URDF joint. The
/// root link is the tree's root (no inertia: the base never moves).
inline KDL::Tree tree_of(const urdf::ModelInterface& urdf, const Perturbation& d = {}) {
  KDL::Tree tree(urdf.getRoot()->name);
  auto add = [&](const urdf::Link& parent, auto&& add_children) -> void {
    for (const urdf::JointSharedPtr& jp : parent.child_joints) {
      const urdf::Joint& j = *jp;
      const KDL::Frame F = frame(j.parent_to_joint_origin_transform);
      KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
      axis.Normalize();
      // KDL's Joint(name, origin, axis, type) wants both in the parent's frame; Segment(joint,
      // F) wants the child's frame in the parent's at q = 0.
      const KDL::Joint joint =
          j.type == urdf::Joint::FIXED
              ? KDL::Joint(j.name, KDL::Joint::Fixed)
              : KDL::Joint(
                    j.name, F.p, F.M * axis,
                    j.type == urdf::Joint::PRISMATIC ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
      const urdf::LinkConstSharedPtr child = urdf.getLink(j.child_link_name);
      if (!tree.addSegment(KDL::Segment(child->name, joint, F, inertia(*child, d)), parent.name))
        throw std::runtime_error("KDL refuses the segment of joint " + j.name);
      add_children(*child, add_children);
    }
  };
  add(*urdf.getRoot(), add);
  return tree;
}

inline urdf::ModelInterfaceSharedPtr parse(const std::string& path) {
  urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(path);
  if (!urdf) throw std::runtime_error("urdfdom cannot read " + path);
  return urdf;
}

/// Root to tip, for a URDF that is a chain (throws if it branches).
inline KDL::Chain chain_of(const std::string& path, const Perturbation& d = {}) {
  const KDL::Tree tree = tree_of(*parse(path), d);
  std::string tip;
  for (const auto& [name, element] : tree.getSegments())
    if (GetTreeElementChildren(element).empty()) {
      if (!tip.empty()) throw std::runtime_error(path + " branches: not a chain");
      tip = name;
    }
  KDL::Chain chain;
  if (!tree.getChain(tree.getRootSegment()->first, tip, chain))
    throw std::runtime_error("KDL has no chain to " + tip);
  return chain;
}

// KDL's arrays are read element by element through its own (out-of-line) accessors: it was
// built without -march=native, so its Eigen buffers lack the alignment our Eigen assumes.
template <int N>
Vec<double, N> from_kdl(const KDL::JntArray& a) {
  Vec<double, N> v;
  for (int i = 0; i < N; ++i) v(i) = a(i);
  return v;
}
template <int N>
Mat<double, N> from_kdl(const KDL::JntSpaceInertiaMatrix& a) {
  Mat<double, N> m;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) m(i, j) = a(i, j);
  return m;
}

/// |a - b|_inf / max(1, |b|_inf): how far `a` is from KDL's `b`.
template <class A>
double relative(const A& a, const A& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

}  // namespace sltune::kdl
