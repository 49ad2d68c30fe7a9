// A fully actuated kinematic tree read from a URDF (io::load_urdf): M(q) by the composite-
// rigid-body algorithm and C(q, q') q' + g(q) (and the controller's M v + C q' + g) by recursive
// Newton-Euler, in Featherstone's spatial algebra (Rigid Body Dynamics Algorithms, 2008, tables
// 5.1 and 6.2), written once on the scalar so that double, ceres::Jet and a SIMD batch of plants
// all run them. The tree (kinematics, names, limits) is shared by every plant of a problem; a
// plant's own values are its inertial and friction parameters.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sltune/model/plant.hpp"

namespace sltune::model {

/// One moving body: its joint (one coordinate) and the links fixed to it. The body's frame is
/// its joint's, turned so that the joint moves about or along its z axis (the reader does that:
/// the motion subspace is then a unit vector, and half of every product with it is zeros).
struct UrdfBody {
  int parent = -1;  ///< index of the parent body, -1 for the fixed base
  bool prismatic = false;
  Mat<double, 3> rotation = Mat<double, 3>::Identity();  ///< joint frame in the parent's frame
  Vec<double, 3> origin = Vec<double, 3>::Zero();        ///< ...and its origin there
};

/// A URDF link with inertia, fixed to a moving body (its own or, through fixed joints, an
/// ancestor's).
struct UrdfInertia {
  std::string link;
  int body = 0;
  Mat<double, 3> rotation = Mat<double, 3>::Identity();  ///< link frame in the body's frame
  Vec<double, 3> origin = Vec<double, 3>::Zero();
  Mat<double, 3> inertia = Mat<double, 3>::Zero();  ///< about the centre of mass, body axes
};

/// Where a joint may go and what its actuator can give (URDF <limit>).
struct UrdfLimit {
  bool bounded = false;  ///< revolute and prismatic: lower and upper hold; continuous: not
  double lower = 0, upper = 0;
  double effort = 0;    ///< 0 when the URDF gives none
  double velocity = 0;  ///< rad/s (m/s); 0 when the URDF gives none
};

/// Where a link is: the body (moving joint) it is fixed to, -1 for the base, and its frame in
/// that body's coordinates (rotation and origin).
struct UrdfLinkFrame {
  int body = -1;
  Mat<double, 3> rotation = Mat<double, 3>::Identity();
  Vec<double, 3> origin = Vec<double, 3>::Zero();
};

/// The tree of a URDF, and the names and nominal values of its plant parameters. Parameter
/// layout: per link with inertia `links.L.mass`, `.com.x`, `.com.y`, `.com.z` (link frame, m),
/// `.inertia` (a scale of its rotational inertia about the centre of mass, nominal 1); the
/// payload's `payload.mass`, `payload.com.x/y/z` (a point mass in the frame of `payload_link`);
/// per joint `joints.J.viscous` [N m s/rad or N s/m] and `joints.J.coulomb` [N m or N], the
/// Coulomb torque smoothed as coulomb * v / sqrt(v^2 + coulomb_velocity^2); then per joint
/// `joints.J.armature` [kg m^2 or kg], the motor's rotor inertia reflected through its gear
/// (rotor inertia x ratio^2), added to M(q)'s diagonal; last, only when the URDF gives the
/// law (`<sltune:sigmoid_friction>` on a joint), per joint `joints.J.sigmoid_amplitude` phi1
/// [N m or N], `.sigmoid_slope` phi2 [s/rad or s/m] and `.sigmoid_offset` phi3 [rad/s or m/s]
/// of Gaz et al.'s friction phi1 / (1 + exp(-phi2 (v + phi3))) - phi1 / (1 + exp(-phi2 phi3));
/// after them, only for elastic joints (a problem's `plant.elastic`), per joint
/// `joints.J.stiffness` K [N m/rad or N/m] and `joints.J.transmission_damping` D [N m s/rad or
/// N s/m] of Spong's model. The dynamics here never read those two: the rollout's elastic state
/// does (src/sim/real_loop.hpp), with the armature as the motor's inertia behind the spring.
struct UrdfModel {
  std::string file;
  bool mjcf = false;                ///< `file` is MJCF (io::load_mjcf), not a URDF
  std::vector<std::string> joints;  ///< coordinate names, in tree order (parents first)
  std::vector<UrdfBody> bodies;     ///< one per coordinate, same order
  std::vector<UrdfLimit> limits;    ///< one per coordinate
  std::vector<UrdfInertia> links;
  std::map<std::string, UrdfLinkFrame> frames;  ///< every link's
  std::string payload_link;                     ///< empty: no payload parameters
  int payload_body = -1;
  Mat<double, 3> payload_rotation = Mat<double, 3>::Identity();  ///< its frame in the body's
  Vec<double, 3> payload_origin = Vec<double, 3>::Zero();
  /// The part a case grasps (a problem's plant.grasp): the link that holds it and where that
  /// link is (body -1: none); its parameters grasp.mass, grasp.com.x/y/z follow the payload's.
  std::string grasp_link;
  UrdfLinkFrame grasp;
  Vec<double, 3> gravity{0.0, 0.0, -9.81};  ///< in the root link's frame
  double coulomb_velocity = 0.1;
  bool sigmoid_friction = false;         ///< the parameters of the sigmoid friction law exist
  bool elastic = false;                  ///< the parameters of elastic joints exist
  std::vector<std::string> param_names;  ///< storage of the names in `params` (never copied:
  std::vector<ParamSpec> params;         ///< a model is shared as a pointer to const)
  std::vector<double> nominal;           ///< the URDF's values of the parameters

  int dof() const { return static_cast<int>(joints.size()); }
  int payload_index() const { return 5 * static_cast<int>(links.size()); }
  int grasp_index() const { return payload_index() + (payload_body < 0 ? 0 : 4); }
  int friction_index() const { return grasp_index() + (grasp.body < 0 ? 0 : 4); }
  int armature_index() const { return friction_index() + 2 * dof(); }
  int sigmoid_index() const { return armature_index() + dof(); }
  int elastic_index() const { return sigmoid_index() + (sigmoid_friction ? 3 * dof() : 0); }
};

/// The kinematics of one configuration, shared by the controller's model and the plant: per
/// body, the rotation E from its parent's coordinates to its own and its origin r in the
/// parent's coordinates (X = rot(E) xlt(r), Featherstone's eq. 2.24).
template <typename T, int N>
struct UrdfConfig {
  std::array<Mat<T, 3>, N> E;
  std::array<Vec<T, 3>, N> r;
};

namespace urdf {

template <typename T>
using V3 = Vec<T, 3>;

/// A spatial motion (angular w, linear v) or force (moment n, force f) vector in body
/// coordinates.
template <typename T>
struct Spatial {
  V3<T> ang, lin;
};

template <typename T>
Spatial<T> transform_motion(const Mat<T, 3>& E, const V3<T>& r, const Spatial<T>& m) {
  return {E * m.ang, E * (m.lin - r.cross(m.ang))};
}

/// X^T f: a force in the child's coordinates to the parent's.
template <typename T>
Spatial<T> transform_force_back(const Mat<T, 3>& E, const V3<T>& r, const Spatial<T>& f) {
  const V3<T> fp = E.transpose() * f.lin;
  return {V3<T>(E.transpose() * f.ang + r.cross(fp)), fp};
}

/// A rigid body's spatial inertia at its frame's origin: mass m, first moment h = m c and
/// rotational inertia Ibar about the origin (RBDA eq. 2.63).
template <typename T>
struct Inertia {
  T m;
  V3<T> h;
  Mat<T, 3> I;

  Spatial<T> times(const Spatial<T>& v) const {
    return {V3<T>(I * v.ang + h.cross(v.lin)), V3<T>(m * v.lin - h.cross(v.ang))};
  }
  /// The same body seen from the parent: X^T I X (RBDA eq. 2.66, with r the child's origin).
  Inertia in_parent(const Mat<T, 3>& E, const V3<T>& r) const {
    const Mat<T, 3> Et = E.transpose();
    const V3<T> hr = Et * h;
    Inertia out{m, V3<T>(hr + m * r), Mat<T, 3>()};
    // I_parent = E^T I E - [hr]x[r]x - [r]x[hr]x - m [r]x^2, with -[a]x[b]x - [b]x[a]x =
    // 2 (a.b) 1 - a b^T - b a^T and -[r]x^2 = |r|^2 1 - r r^T.
    out.I = Et * I * E;
    const T hr_r = hr.dot(r), rr = r.dot(r);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out.I(i, j) += -hr(i) * r(j) - r(i) * hr(j) - m * r(i) * r(j) +
                       (i == j ? T(2.0 * hr_r + m * rr) : T(0.0));
    return out;
  }
};

/// A point mass m at c (body coordinates) added to `body`: (m, m c, -m [c]x^2).
template <typename T, typename P>
void add_point(Inertia<T>& body, const P& m, const V3<P>& c, const Mat<P, 3>& rotational) {
  body.m += m;
  body.h += (m * c).template cast<T>();
  const P cc = c.dot(c);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      body.I(i, j) += rotational(i, j) + m * ((i == j ? cc : P(0.0)) - c(i) * c(j));
}

}  // namespace urdf

/// A URDF plant with N coordinates; `P` is the type of its parameters (double, or a SIMD batch
/// holding one plant per lane).
template <int N, typename P = double>
struct UrdfRobotT {
  static constexpr int kDof = N;
  static constexpr std::string_view kName = "urdf";
  static constexpr bool kIdentityInput = true;
  /// Every moving body has a positive mass and a positive definite rotational inertia (the
  /// reader refuses a URDF without), and the parameter domains keep them so (mass and inertia
  /// scale > 0; payload and friction >= 0): then no motion has zero kinetic energy and M(q) > 0
  /// for every plant of a box within the domains.
  static constexpr InertiaCheck kInertiaCheck = InertiaCheck::kDomains;
  template <typename Q>
  using With = UrdfRobotT<N, Q>;
  template <typename T>
  using Config = UrdfConfig<T, N>;

  /// What the parameters fix for a whole run: each body's inertia and the sigmoid friction's
  /// value at rest.
  struct Fixed {
    std::array<urdf::Inertia<P>, N> inertia;
    std::array<P, N> at_rest;
  };

  std::shared_ptr<const UrdfModel> model;
  std::vector<P> p;
  /// Set by freeze() once p holds its last values; copies share it, with<Q>() does not.
  std::shared_ptr<const Fixed> fixed = nullptr;
  /// The hand holds the grasped part (UrdfModel::grasp): a point mass grasp.mass at grasp.com
  /// in its link's frame.
  bool holding = false;

  /// This plant with the part in its hand (frozen if this one is).
  UrdfRobotT holding_part() const {
    UrdfRobotT out = *this;
    out.holding = true;
    if (fixed) out.freeze();
    return out;
  }

  /// Computes once what every call of the dynamics would recompute from p: the rollouts call
  /// it on their own copies of the plants, whose p then does not change.
  void freeze() {
    Fixed f{inertias(), {}};
    for (int i = 0; i < N; ++i) f.at_rest[i] = sigmoid_at_rest(i);
    fixed = std::make_shared<const Fixed>(f);
  }

  /// Spong's elastic joints (UrdfModel::elastic): the motor's inertia B (the armature), the
  /// spring's stiffness K and damping D of joint i.
  bool elastic() const { return model->elastic; }
  const P& armature(int i) const { return p[model->armature_index() + i]; }
  const P& stiffness(int i) const { return p[model->elastic_index() + 2 * i]; }
  const P& transmission_damping(int i) const { return p[model->elastic_index() + 2 * i + 1]; }
  /// The link side of an elastic arm: this plant without the armature (which sits behind the
  /// spring, on the motor side).
  UrdfRobotT link_side() const {
    UrdfRobotT out{model, p};
    out.holding = holding;
    for (int i = 0; i < N; ++i) out.p[model->armature_index() + i] = P(0.0);
    return out;
  }

  std::span<const ParamSpec> params() const { return model->params; }
  std::string_view coord(int i) const { return model->joints[i]; }
  bool angular(int i) const { return !model->bodies[i].prismatic; }
  /// A plant of the same tree with parameters of type Q (all zero).
  template <typename Q>
  With<Q> with() const {
    return {model, std::vector<Q>(p.size(), Q(0.0))};
  }

  template <typename T>
  Config<T> config(const Vec<T, N>& q) const {
    Config<T> k;
    for (int i = 0; i < N; ++i) {
      const UrdfBody& b = model->bodies[i];
      const Mat<double, 3> A = b.rotation.transpose();
      if (b.prismatic) {
        k.E[i] = A.template cast<T>();
        k.r[i] = b.origin.template cast<T>() + b.rotation.col(2).template cast<T>() * q(i);
      } else {  // E = (R0 Rz(q))^T = Rz(-q) R0^T
        T s, c;
        sin_cos(q(i), s, c);
        for (int col = 0; col < 3; ++col) {
          k.E[i](0, col) = c * A(0, col) + s * A(1, col);
          k.E[i](1, col) = c * A(1, col) - s * A(0, col);
          k.E[i](2, col) = T(A(2, col));
        }
        k.r[i] = b.origin.template cast<T>();
      }
    }
    return k;
  }

  /// Each body's spatial inertia at its origin, from the parameters.
  std::array<urdf::Inertia<P>, N> inertias() const {
    std::array<urdf::Inertia<P>, N> out;
    for (auto& b : out) b = {P(0.0), urdf::V3<P>::Zero(), Mat<P, 3>::Zero()};
    const auto& links = model->links;
    for (size_t l = 0; l < links.size(); ++l) {
      const P* v = &p[5 * l];
      const UrdfInertia& li = links[l];
      const urdf::V3<P> c = li.rotation.template cast<P>() * urdf::V3<P>(v[1], v[2], v[3]) +
                            li.origin.template cast<P>();
      urdf::add_point<P>(out[li.body], v[0], c, Mat<P, 3>(li.inertia.template cast<P>() * v[4]));
    }
    if (model->payload_body >= 0) {
      const P* v = &p[model->payload_index()];
      const urdf::V3<P> c =
          model->payload_rotation.template cast<P>() * urdf::V3<P>(v[1], v[2], v[3]) +
          model->payload_origin.template cast<P>();
      urdf::add_point<P>(out[model->payload_body], v[0], c, Mat<P, 3>::Zero().eval());
    }
    if (holding && model->grasp.body >= 0) {
      const P* v = &p[model->grasp_index()];
      const urdf::V3<P> c =
          model->grasp.rotation.template cast<P>() * urdf::V3<P>(v[1], v[2], v[3]) +
          model->grasp.origin.template cast<P>();
      urdf::add_point<P>(out[model->grasp.body], v[0], c, Mat<P, 3>::Zero().eval());
    }
    return out;
  }

  /// Recursive Newton-Euler (RBDA table 5.1): M(q) qdd + C(q, q') q' + g(q) + friction(q'),
  /// M with the armature on its diagonal.
  template <typename T>
  Vec<T, N> inverse_dynamics(const Config<T>& k, const Vec<T, N>& qd, const Vec<T, N>& qdd) const {
    if (fixed) return inverse_dynamics(k, qd, qdd, fixed->inertia);
    return inverse_dynamics(k, qd, qdd, inertias());
  }
  template <typename T>
  Vec<T, N> inverse_dynamics(const Config<T>& k, const Vec<T, N>& qd, const Vec<T, N>& qdd,
                             const std::array<urdf::Inertia<P>, N>& I) const {
    using S = urdf::Spatial<T>;
    std::array<S, N> v, a, f;
    // gravity as an upward acceleration of the base
    const S a0{urdf::V3<T>::Zero(), (-model->gravity).template cast<T>()};
    for (int i = 0; i < N; ++i) {
      const UrdfBody& b = model->bodies[i];
      S vi = b.parent < 0 ? S{urdf::V3<T>::Zero(), urdf::V3<T>::Zero()}
                          : urdf::transform_motion(k.E[i], k.r[i], v[b.parent]);
      S ai = urdf::transform_motion(k.E[i], k.r[i], b.parent < 0 ? a0 : a[b.parent]);
      // v += S qd; a += S qdd + v x (S qd), with S = (e_z, 0) or (0, e_z)
      if (b.prismatic) {
        vi.lin(2) += qd(i);
        ai.lin(0) += vi.ang(1) * qd(i);
        ai.lin(1) -= vi.ang(0) * qd(i);
        ai.lin(2) += qdd(i);
      } else {
        vi.ang(2) += qd(i);
        ai.ang(0) += vi.ang(1) * qd(i);
        ai.ang(1) -= vi.ang(0) * qd(i);
        ai.ang(2) += qdd(i);
        ai.lin(0) += vi.lin(1) * qd(i);
        ai.lin(1) -= vi.lin(0) * qd(i);
      }
      v[i] = vi;
      a[i] = ai;
      const auto& In = I[i];
      const urdf::Inertia<T> It{T(In.m), In.h.template cast<T>(), In.I.template cast<T>()};
      const S Ia = It.times(ai), Iv = It.times(vi);
      // f = I a + v x* (I v)
      f[i] = {Ia.ang + vi.ang.cross(Iv.ang) + vi.lin.cross(Iv.lin), Ia.lin + vi.ang.cross(Iv.lin)};
    }
    Vec<T, N> tau;
    const P* armature = &p[model->armature_index()];
    for (int i = N - 1; i >= 0; --i) {
      const UrdfBody& b = model->bodies[i];
      tau(i) = (b.prismatic ? f[i].lin(2) : f[i].ang(2)) + armature[i] * qdd(i);
      if (b.parent >= 0) {
        const S fp = urdf::transform_force_back(k.E[i], k.r[i], f[i]);
        f[b.parent].ang += fp.ang;
        f[b.parent].lin += fp.lin;
      }
    }
    return tau + friction(qd);
  }

  /// J(q)^T w: the joint torques of a wrench on a link, a force f [N] and a moment n [N m] at
  /// the link's origin, in the link's axes or (`world`) the world's (the root link's), carried
  /// back through each joint to the base.
  template <typename T, typename F>
  Vec<T, N> wrench_torques(const Config<T>& k, const UrdfLinkFrame& at, bool world,
                           const Vec<F, 3>& f, const Vec<F, 3>& n) const {
    using V3 = urdf::V3<T>;
    Mat<T, 3> R = at.rotation.template cast<T>();  // the wrench's axes to the body's
    if (world) {
      R = Mat<T, 3>::Identity();
      for (int i = at.body; i >= 0; i = model->bodies[i].parent) R = R * k.E[i];
    }
    const V3 fb = R * f.template cast<T>();
    urdf::Spatial<T> w{V3(R * n.template cast<T>() + at.origin.template cast<T>().cross(fb)), fb};
    Vec<T, N> tau = Vec<T, N>::Zero();
    for (int i = at.body; i >= 0; i = model->bodies[i].parent) {
      tau(i) = model->bodies[i].prismatic ? w.lin(2) : w.ang(2);
      w = urdf::transform_force_back(k.E[i], k.r[i], w);
    }
    return tau;
  }

  /// Joint friction: viscous plus smoothed Coulomb, plus the sigmoid law where the URDF has it.
  template <typename T>
  Vec<T, N> friction(const Vec<T, N>& qd) const {
    Vec<T, N> out;
    const int at = model->friction_index();
    const double eps2 = model->coulomb_velocity * model->coulomb_velocity;
    for (int i = 0; i < N; ++i) {
      using std::sqrt;
      out(i) = p[at + 2 * i] * qd(i) + p[at + 2 * i + 1] * qd(i) / sqrt(qd(i) * qd(i) + eps2);
    }
    if (model->sigmoid_friction) {
      const P* phi = &p[model->sigmoid_index()];
      for (int i = 0; i < N; ++i) {
        using std::exp;
        const P &amplitude = phi[3 * i], &slope = phi[3 * i + 1], &offset = phi[3 * i + 2];
        out(i) += amplitude / (T(1.0) + exp(-slope * (qd(i) + offset))) -
                  (fixed ? fixed->at_rest[i] : sigmoid_at_rest(i));
      }
    }
    return out;
  }
  /// The sigmoid friction's first term at rest, phi1 / (1 + e^(-phi2 phi3)) (0 without the law).
  P sigmoid_at_rest(int i) const {
    if (!model->sigmoid_friction) return P(0.0);
    using std::exp;
    const P* phi = &p[model->sigmoid_index() + 3 * i];
    return phi[0] / (P(1.0) + exp(-phi[1] * phi[2]));
  }

  /// Composite-rigid-body algorithm (RBDA table 6.2) for M(q) (plus the armature on its
  /// diagonal), Newton-Euler with q'' = 0 for F.
  template <typename T>
  void dynamics(const Config<T>& k, const Vec<T, N>& qd, Mat<T, N>& M, Vec<T, N>& F) const {
    std::array<urdf::Inertia<P>, N> own;
    const std::array<urdf::Inertia<P>, N>& I = fixed ? fixed->inertia : (own = inertias());
    M.setConstant(T(0.0));  // bodies on other branches do not couple
    F = inverse_dynamics(k, qd, Vec<T, N>::Zero().eval(), I);
    std::array<urdf::Inertia<T>, N> Ic;
    for (int i = 0; i < N; ++i)
      Ic[i] = {T(I[i].m), I[i].h.template cast<T>(), I[i].I.template cast<T>()};
    for (int i = N - 1; i >= 0; --i) {
      const int parent = model->bodies[i].parent;
      if (parent < 0) continue;
      const urdf::Inertia<T> up = Ic[i].in_parent(k.E[i], k.r[i]);
      Ic[parent].m += up.m;
      Ic[parent].h += up.h;
      Ic[parent].I += up.I;
    }
    const P* armature = &p[model->armature_index()];
    for (int i = 0; i < N; ++i) {
      // F = Ic S, with S = (e_z, 0): (Ibar e_z, -h x e_z); S = (0, e_z): (h x e_z, m e_z)
      const urdf::Inertia<T>& C = Ic[i];
      urdf::Spatial<T> F6;
      if (model->bodies[i].prismatic) {
        F6 = {urdf::V3<T>(C.h(1), -C.h(0), T(0.0)), urdf::V3<T>(T(0.0), T(0.0), C.m)};
        M(i, i) = C.m + armature[i];
      } else {
        F6 = {C.I.col(2), urdf::V3<T>(-C.h(1), C.h(0), T(0.0))};
        M(i, i) = C.I(2, 2) + armature[i];
      }
      for (int j = i; model->bodies[j].parent >= 0;) {
        F6 = urdf::transform_force_back(k.E[j], k.r[j], F6);
        j = model->bodies[j].parent;
        M(i, j) = M(j, i) = model->bodies[j].prismatic ? F6.lin(2) : F6.ang(2);
      }
    }
  }
  template <typename T>
  void dynamics(const Vec<T, N>& q, const Vec<T, N>& qd, Mat<T, N>& M, Vec<T, N>& F) const {
    dynamics(config(q), qd, M, F);
  }

  /// Gravitational potential energy -sum_b m_b g . c_b (centres of mass in the root frame).
  template <typename T>
  T potential(const Vec<T, N>& q) const {
    const Config<T> k = config(q);
    const auto I = inertias();
    std::array<Mat<T, 3>, N> R;  // body to root
    std::array<urdf::V3<T>, N> o;
    T U(0.0);
    for (int i = 0; i < N; ++i) {
      const int parent = model->bodies[i].parent;
      const Mat<T, 3> Rp = parent < 0 ? Mat<T, 3>::Identity().eval() : R[parent];
      const urdf::V3<T> op = parent < 0 ? urdf::V3<T>::Zero().eval() : o[parent];
      R[i] = Rp * k.E[i].transpose();
      o[i] = op + Rp * k.r[i];
      const urdf::V3<T> g = model->gravity.template cast<T>();
      U -= g.dot(T(I[i].m) * o[i] + R[i] * I[i].h.template cast<T>());
    }
    return U;
  }
};

}  // namespace sltune::model
