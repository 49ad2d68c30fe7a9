// The URDF plant against KDL 1.5 on random robots (a fixed seed, so every run sees the same):
// chains and branching trees of 1-7 revolute, continuous and prismatic joints with fixed joints
// between them, random joint origins and oblique axes, random physical inertias (in rotated
// inertial frames, off the link origin, some on links hanging on fixed joints) and joint
// damping. KDL's side is built from urdfdom alone (tools/sltune/kdl_model.hpp): M(q) column by
// column from TreeIdSolver_RNE (M e_j = ID(q, 0, e_j) - ID(q, 0, 0) without gravity), C(q, q') q',
// g(q) and the inverse dynamics; on chains also ChainDynParam and ChainIdSolver_RNE.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdio>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "../../tools/sltune/kdl_model.hpp"
#include "../test_util.hpp"
#include "sltune/io/urdf_file.hpp"
#include "sltune/model/urdf_robot.hpp"

namespace {

using namespace sltune;
using V3 = Vec<double, 3>;
using kdl::relative;
constexpr double kPi = std::numbers::pi;

/// A random robot as URDF text, and the coordinates in the order the reader promises: depth
/// first from the root, the child joints of a link by name.
struct RandomRobot {
  std::string urdf;
  std::vector<std::string> coordinates;
};

class Generator {
 public:
  explicit Generator(unsigned seed) : rng_(seed) {}

  /// `moving` joints and up to 3 fixed ones.
  RandomRobot robot(bool branching, int moving) {
    const int fixed = static_cast<int>(rng_() % 4);
    std::vector<bool> is_moving(moving + fixed, false);
    std::fill_n(is_moving.begin(), moving, true);
    std::shuffle(is_moving.begin(), is_moving.end(), rng_);
    struct Joint {
      std::string name;
      bool moving;
      int child;
    };
    std::vector<std::vector<Joint>> children(moving + fixed + 1);  // per link
    std::string text = "<robot name=\"random\">\n";
    text += link(link_name(0), uniform(0, 1) < 0.5);  // the base's inertia never enters
    for (int k = 0; k < moving + fixed; ++k) {
      // Trees: the second joint on the root, later ones on any link so far.
      const int parent = !branching ? k : k == 1 ? 0 : static_cast<int>(rng_() % (k + 1));
      // A random letter first, so that the order by name is not the order of the file.
      std::string name(1, static_cast<char>('a' + rng_() % 26));
      name += std::to_string(k);
      const std::string child = link_name(k + 1);
      children[parent].push_back({name, is_moving[k], k + 1});
      text += joint(name, is_moving[k], link_name(parent), child);
      // Links on fixed joints: no inertia, a placeholder of mass 0, or a physical one.
      const double kind = uniform(0, 1);
      text += link(child, is_moving[k] || kind < 0.6, !is_moving[k] && kind >= 0.8);
    }
    RandomRobot r{text + "</robot>\n", {}};
    auto walk = [&](int at, auto&& self) -> void {
      std::vector<Joint> js = children[at];
      std::sort(js.begin(), js.end(),
                [](const Joint& a, const Joint& b) { return a.name < b.name; });
      for (const Joint& j : js) {
        if (j.moving) r.coordinates.push_back(j.name);
        self(j.child, self);
      }
    };
    walk(0, walk);
    return r;
  }

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  /// Uniform in [lo, hi)^3, drawn x first (a braced list fixes the order, arguments do not).
  V3 uniform3(double lo, double hi) {
    const std::array<double, 3> v{uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
    return {v[0], v[1], v[2]};
  }

 private:
  // Appended, not "L" + ...: GCC 12 warns falsely (-Wrestrict) on a literal before a temporary.
  static std::string link_name(int i) {
    std::string s = "L";
    return s += std::to_string(i);
  }
  static std::string num(double x) {
    char s[32];
    std::snprintf(s, sizeof s, "%.17g", x);
    return s;
  }
  static std::string triple(const V3& v) { return num(v(0)) + " " + num(v(1)) + " " + num(v(2)); }
  std::string origin(double reach) {
    const V3 xyz = uniform3(-reach, reach);
    return "<origin xyz=\"" + triple(xyz) + "\" rpy=\"" + triple(uniform3(-kPi, kPi)) + "\"/>";
  }

  /// An axis along +-x, y or z (a quarter of them) or oblique, of unit length or not.
  std::string axis() {
    V3 a = V3::Zero();
    if (uniform(0, 1) < 0.25) {
      a(rng_() % 3) = uniform(0, 1) < 0.5 ? -1 : 1;
    } else {
      do a = uniform3(-1, 1);
      while (a.norm() < 0.3);
      a *= uniform(0, 1) < 0.5 ? 1 / a.norm() : uniform(0.2, 3);
    }
    return "<axis xyz=\"" + triple(a) + "\"/>";
  }

  std::string joint(const std::string& name, bool moving, const std::string& parent,
                    const std::string& child) {
    const char* types[] = {"revolute", "continuous", "prismatic"};
    const std::string type = moving ? types[rng_() % 3] : "fixed";
    std::string j = "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
                    "\"/><child link=\"" + child + "\"/>" + origin(0.5);
    if (moving) j += axis();
    if (type == "revolute" || type == "prismatic")
      j += "<limit lower=\"-1\" upper=\"1\" effort=\"100\" velocity=\"1\"/>";
    if (moving && uniform(0, 1) < 0.7) j += "<dynamics damping=\"" + num(uniform(0, 2)) + "\"/>";
    return j + "</joint>\n";
  }

  /// A physical inertia: principal moments y + z, x + z, x + y of second moments x, y, z > 0
  /// (the triangle inequality holds), the tensor turned by a random rotation and given in an
  /// inertial frame of random rpy, off the link's origin.
  std::string link(const std::string& name, bool inertial, bool placeholder = false) {
    std::string l = "<link name=\"" + name + "\">";
    if (placeholder) {
      l +=
          "<inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" "
          "izz=\"0\"/></inertial>";
    } else if (inertial) {
      const double x = uniform(0.002, 0.1), y = uniform(0.002, 0.1), z = uniform(0.002, 0.1);
      const V3 turn = uniform3(-kPi, kPi);
      const Mat<double, 3> Q =
          (Eigen::AngleAxisd(turn(0), V3::UnitZ()) * Eigen::AngleAxisd(turn(1), V3::UnitY()) *
           Eigen::AngleAxisd(turn(2), V3::UnitX()))
              .toRotationMatrix();
      const Mat<double, 3> I = Q * V3(y + z, x + z, x + y).asDiagonal() * Q.transpose();
      const std::string at = origin(0.2);
      l += "<inertial>" + at + "<mass value=\"" + num(uniform(0.2, 5)) + "\"/><inertia ixx=\"" +
           num(I(0, 0)) + "\" ixy=\"" + num(I(0, 1)) + "\" ixz=\"" + num(I(0, 2)) + "\" iyy=\"" +
           num(I(1, 1)) + "\" iyz=\"" + num(I(1, 2)) + "\" izz=\"" + num(I(2, 2)) +
           "\"/></inertial>";
    }
    return l + "</link>\n";
  }

  std::mt19937 rng_;
};

/// What KDL gives, in our order of coordinates, with the URDF's damping added (KDL has none).
template <int N>
struct Terms {
  Mat<double, N> M;
  Vec<double, N> coriolis, gravity, tau;  // C(q, q') q' + damping q', g(q), the whole
};

/// KDL's index of each of our coordinates (the joints of `segments`), by joint name.
template <class Segments>
std::vector<int> indices(const std::vector<std::string>& ours, const Segments& segments) {
  std::map<std::string, int> theirs;
  for (const auto& [joint, index] : segments)
    if (joint.getType() != KDL::Joint::Fixed) theirs[joint.getName()] = index;
  std::vector<int> at;
  for (const std::string& name : ours) {
    EXPECT_EQ(theirs.count(name), 1u) << name;
    at.push_back(theirs.count(name) != 0 ? theirs.at(name) : 0);
  }
  EXPECT_EQ(theirs.size(), ours.size());
  return at;
}

/// The KDL models of a URDF, fed and read in our order of coordinates.
template <int N>
class Kdl {
 public:
  Kdl(const std::string& path, const model::UrdfModel& model)
      : urdf_(kdl::parse(path)), tree_(kdl::tree_of(*urdf_)) {
    std::vector<std::pair<KDL::Joint, int>> joints;
    for (const auto& [name, e] : tree_.getSegments()) {
      joints.push_back({GetTreeElementSegment(e).getJoint(), GetTreeElementQNr(e)});
      branches_ = branches_ || GetTreeElementChildren(e).size() > 1;
    }
    tree_at_ = indices(model.joints, joints);
    if (!branches_) {
      chain_ = kdl::chain_of(path);
      joints.clear();
      for (const KDL::Segment& s : chain_.segments)
        if (s.getJoint().getType() != KDL::Joint::Fixed)
          joints.push_back({s.getJoint(), static_cast<int>(joints.size())});
      chain_at_ = indices(model.joints, joints);
    }
    for (int i = 0; i < N; ++i) {
      const auto& d = urdf_->getJoint(model.joints[i])->dynamics;
      damping_(i) = d ? d->damping : 0.0;
    }
    gravity_ = KDL::Vector(model.gravity(0), model.gravity(1), model.gravity(2));
  }

  bool branches() const { return branches_; }

  /// The links of the chain after the root, in order (KDL's segments, named by their link).
  int links() const { return static_cast<int>(chain_.getNrOfSegments()); }
  std::string link(int s) const { return chain_.getSegment(s).getName(); }

  /// J^T (f, n) with KDL's Jacobian of the chain up to link s (ChainJntToJacSolver: at its
  /// origin, in the base's axes), for a force f and a moment n at that link's origin in the
  /// base's axes; or, `in_link`, in the link's own (rotated by ChainFkSolverPos_recursive).
  Vec<double, N> jacobian_torques(const Vec<double, N>& q, int s, V3 f, V3 n, bool in_link) const {
    const KDL::JntArray kq = to_kdl(q, chain_at_);
    if (in_link) {
      KDL::Frame x;
      EXPECT_GE(KDL::ChainFkSolverPos_recursive(chain_).JntToCart(kq, x, s + 1), 0);
      const KDL::Vector kf = x.M * KDL::Vector(f(0), f(1), f(2)),
                        kn = x.M * KDL::Vector(n(0), n(1), n(2));
      f = V3(kf.x(), kf.y(), kf.z());
      n = V3(kn.x(), kn.y(), kn.z());
    }
    KDL::Jacobian J(N);
    EXPECT_GE(KDL::ChainJntToJacSolver(chain_).JntToJac(kq, J, s + 1), 0);
    KDL::JntArray tau(N);
    for (unsigned j = 0; j < J.columns(); ++j) {
      double t = 0;
      for (int a = 0; a < 3; ++a) t += J(a, j) * f(a) + J(3 + a, j) * n(a);
      tau(j) = t;
    }
    return from_kdl(tau, chain_at_);
  }

  /// From TreeIdSolver_RNE alone.
  Terms<N> tree(const Vec<double, N>& q, const Vec<double, N>& qd,
                const Vec<double, N>& qdd) const {
    KDL::TreeIdSolver_RNE with(tree_, gravity_), without(tree_, KDL::Vector::Zero());
    auto id = [&](KDL::TreeIdSolver_RNE& rne, const Vec<double, N>& a, const Vec<double, N>& b,
                  const Vec<double, N>& c) {
      KDL::JntArray tau(N);
      EXPECT_EQ(rne.CartToJnt(to_kdl(a, tree_at_), to_kdl(b, tree_at_), to_kdl(c, tree_at_),
                              KDL::WrenchMap(), tau),
                0);
      return from_kdl(tau, tree_at_);
    };
    const Vec<double, N> zero = Vec<double, N>::Zero();
    Terms<N> t;
    const Vec<double, N> bias = id(without, q, zero, zero);
    for (int j = 0; j < N; ++j) t.M.col(j) = id(without, q, zero, Vec<double, N>::Unit(j)) - bias;
    t.coriolis = id(without, q, qd, zero) + damping_.cwiseProduct(qd);
    t.gravity = id(with, q, zero, zero);
    t.tau = id(with, q, qd, qdd) + damping_.cwiseProduct(qd);
    return t;
  }

  /// From ChainDynParam and ChainIdSolver_RNE (when the robot is a chain).
  Terms<N> chain(const Vec<double, N>& q, const Vec<double, N>& qd,
                 const Vec<double, N>& qdd) const {
    KDL::ChainDynParam dyn(chain_, gravity_);
    KDL::ChainIdSolver_RNE rne(chain_, gravity_);
    const KDL::JntArray kq = to_kdl(q, chain_at_), kqd = to_kdl(qd, chain_at_);
    KDL::JntArray cor(N), grav(N), tau(N);
    KDL::JntSpaceInertiaMatrix H(N);
    EXPECT_EQ(dyn.JntToMass(kq, H), 0);
    EXPECT_EQ(dyn.JntToCoriolis(kq, kqd, cor), 0);
    EXPECT_EQ(dyn.JntToGravity(kq, grav), 0);
    EXPECT_EQ(rne.CartToJnt(kq, kqd, to_kdl(qdd, chain_at_),
                            KDL::Wrenches(chain_.getNrOfSegments(), KDL::Wrench::Zero()), tau),
              0);
    Terms<N> t;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) t.M(i, j) = H(chain_at_[i], chain_at_[j]);
    t.coriolis = from_kdl(cor, chain_at_) + damping_.cwiseProduct(qd);
    t.gravity = from_kdl(grav, chain_at_);
    t.tau = from_kdl(tau, chain_at_) + damping_.cwiseProduct(qd);
    return t;
  }

 private:
  // Element by element through KDL's own accessors (see kdl::from_kdl).
  static KDL::JntArray to_kdl(const Vec<double, N>& v, const std::vector<int>& at) {
    KDL::JntArray a(N);
    for (int i = 0; i < N; ++i) a(at[i]) = v(i);
    return a;
  }
  static Vec<double, N> from_kdl(const KDL::JntArray& a, const std::vector<int>& at) {
    Vec<double, N> v;
    for (int i = 0; i < N; ++i) v(i) = a(at[i]);
    return v;
  }

  urdf::ModelInterfaceSharedPtr urdf_;
  KDL::Tree tree_;
  KDL::Chain chain_;
  std::vector<int> tree_at_, chain_at_;
  bool branches_ = false;
  Vec<double, N> damping_;
  KDL::Vector gravity_;
};

class UrdfKdlRandom : public test::TempDirTest {
 protected:
  UrdfKdlRandom() : TempDirTest("sltune_urdf_kdl_") {}

  /// Checks `count` random robots at 5 random states each; returns how many branch.
  int Check(unsigned seed, int count, bool branching) {
    Generator gen(seed);
    int branched = 0;
    for (int r = 0; r < count; ++r) {
      const RandomRobot robot = gen.robot(branching, 1 + r % kMaxDof);
      const std::string path = Write("robot" + std::to_string(r) + ".urdf", robot.urdf);
      SCOPED_TRACE("robot " + std::to_string(r) + ":\n" + robot.urdf);
      io::UrdfSettings s;
      s.gravity = 9.81 * gen.uniform3(-1, 1).normalized();
      const auto model = io::load_urdf(path, s);
      EXPECT_EQ(model->joints, robot.coordinates);
      branched += Dispatch<1>(model, path, gen);
    }
    return branched;
  }

  template <int N>
  int Dispatch(const std::shared_ptr<const model::UrdfModel>& model, const std::string& path,
               Generator& gen) {
    if constexpr (N <= kMaxDof) {
      if (model->dof() != N) return Dispatch<N + 1>(model, path, gen);
      return Compare<N>(model, path, gen);
    }
    ADD_FAILURE() << model->dof() << " coordinates";
    return 0;
  }

  template <int N>
  int Compare(const std::shared_ptr<const model::UrdfModel>& model, const std::string& path,
              Generator& gen) {
    const model::UrdfRobotT<N> plant{model, model->nominal};
    const Kdl<N> kdl(path, *model);
    for (int trial = 0; trial < 5; ++trial) {
      Vec<double, N> q, qd, qdd;
      for (int i = 0; i < N; ++i) {
        q(i) = model->bodies[i].prismatic ? gen.uniform(-0.5, 0.5) : gen.uniform(-kPi, kPi);
        qd(i) = gen.uniform(-2, 2);
        qdd(i) = gen.uniform(-5, 5);
      }
      Mat<double, N> M, M0;
      Vec<double, N> F, F0;
      plant.dynamics(q, qd, M, F);
      plant.dynamics(q, Vec<double, N>::Zero().eval(), M0, F0);
      const Vec<double, N> id = plant.inverse_dynamics(plant.config(q), qd, qdd);
      auto expect = [&](const Terms<N>& t, const char* oracle) {
        const double errors[] = {relative(M, t.M), relative<Vec<double, N>>(F - F0, t.coriolis),
                                 relative(F0, t.gravity), relative(id, t.tau)};
        const char* what[] = {"M", "C qd + damping qd", "g", "inverse dynamics"};
        for (int k = 0; k < 4; ++k)
          EXPECT_LE(errors[k], 1e-12) << what[k] << " against " << oracle << ", state " << trial;
      };
      expect(kdl.tree(q, qd, qdd), "TreeIdSolver_RNE");
      if (kdl.branches()) continue;
      expect(kdl.chain(q, qd, qdd), "ChainDynParam");
      // A wrench on each link of the chain: J^T w, in the world's axes and in the link's.
      const V3 f = gen.uniform3(-10, 10), n = gen.uniform3(-3, 3);
      for (int s = 0; s < kdl.links(); ++s)
        for (bool in_link : {false, true}) {
          const Vec<double, N> ours =
              plant.wrench_torques(plant.config(q), model->frames.at(kdl.link(s)), !in_link, f, n);
          const Vec<double, N> theirs = kdl.jacobian_torques(q, s, f, n, in_link);
          EXPECT_LE((ours - theirs).norm(), 1e-12 * std::max(1.0, theirs.norm()))
              << "J^T w on link " << kdl.link(s) << (in_link ? " in its axes" : " in the world's")
              << ", state " << trial;
        }
    }
    return kdl.branches() ? 1 : 0;
  }
};

// 1 to 7 moving joints, each size three or four times; none branches (so ChainDynParam and
// KDL's Jacobian of every link, for J^T of a wrench on it, are checked on every one).
TEST_F(UrdfKdlRandom, ChainsMatchKdl) { EXPECT_EQ(Check(7, 24, false), 0); }

// Every tree of two joints or more branches at the root at least (only those of one moving and
// no fixed joint, at most 4 of the 24, cannot); most branch further up too.
TEST_F(UrdfKdlRandom, TreesMatchKdl) { EXPECT_GE(Check(11, 24, true), 20); }

}  // namespace
