#include "sltune/io/urdf_file.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>

#include "sltune/error.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/yaml_reader.hpp"
#include "sltune/model/any_plant.hpp"
#include "text.hpp"
#include "tree.hpp"

namespace sltune::io {
namespace {

using V3 = Vec<double, 3>;
using M3 = Mat<double, 3>;

/// urdfdom reports through console_bridge: keep its first error for our one line, print none.
class FirstError : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) first = text;
  }
  std::string first;
};

V3 vec(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }
M3 rot(const urdf::Rotation& r) {
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).toRotationMatrix();
}

/// A frame fixed to a moving body (-1: the base): its rotation and origin in the body's frame.
struct Frame {
  int body = -1;
  M3 R = M3::Identity();
  V3 p = V3::Zero();
  Frame then(const urdf::Pose& pose) const {
    return {body, R * rot(pose.rotation), p + R * vec(pose.position)};
  }
};

class Reader {
 public:
  Reader(std::string path, const UrdfSettings& s) : path_(std::move(path)), settings_(s) {}

  std::shared_ptr<const model::UrdfModel> read() {
    const urdf::ModelInterfaceSharedPtr urdf = parse();
    auto m = std::make_shared<model::UrdfModel>();
    m->file = path_;
    m->gravity = settings_.gravity.value_or(V3{0.0, 0.0, -9.81});
    m->coulomb_velocity = settings_.coulomb_velocity;
    model_ = m.get();
    urdf_ = urdf.get();
    walk(urdf->getRoot(), Frame{});
    // urdfdom logs some values it cannot read (a number that is not one, say) and goes on with
    // a default: what walk's checks did not refuse in their own words is refused here.
    if (!recovered_.empty()) fail("not a valid URDF: " + recovered_);
    if (seen_.size() != urdf->links_.size())
      fail("link '" + unreached(*urdf) + "' is not connected to the root link '" +
           urdf->getRoot()->name + "'; expected one tree");
    if (m->dof() == 0) fail("no revolute, continuous or prismatic joint; expected at least one");
    if (m->dof() > model::kUrdfJoints)  // a fixed-size plant: 7, or fewer in a check build
      fail(std::to_string(m->dof()) + " moving joints; expected at most " +
           std::to_string(model::kUrdfJoints) +
           (model::kUrdfJoints < 7 ? " in this build (SLTUNE_URDF_JOINTS)" : ""));
    check_bodies();
    read_armature();
    read_sigmoid_friction();
    detail::place_parts(
        *m, settings_, path_,
        [&](const std::string& link, const std::string& what) { fail_at("link", link, what); });
    detail::name_params(*m, settings_, values_);
    return m;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ConfigError(path_, what); }
  /// Fails at the line of the <tag name="..."> element (urdfdom keeps no positions; TinyXML,
  /// its parser, does).
  [[noreturn]] void fail_at(const char* tag, const std::string& name,
                            const std::string& what) const {
    for (const TiXmlElement* e = doc_.RootElement()->FirstChildElement(tag); e != nullptr;
         e = e->NextSiblingElement(tag))
      if (const char* n = e->Attribute("name"); n != nullptr && name == n)
        throw ConfigError(path_, e->Row(), e->Column(), what);
    fail(what);
  }

  urdf::ModelInterfaceSharedPtr parse() {
    std::ifstream in(path_);
    if (!in) fail("cannot read the URDF file");
    std::stringstream text;
    text << in.rdbuf();
    doc_.Parse(text.str().c_str());
    if (doc_.Error()) {
      const std::string why = std::string("not well-formed XML: ") + doc_.ErrorDesc();
      if (doc_.ErrorRow() < 1) fail(why);  // TinyXML knows no position (e.g. at the end)
      throw ConfigError(path_, doc_.ErrorRow(), doc_.ErrorCol(), why);
    }
    check_joint_graph();
    static std::mutex lock;  // console_bridge's handler is global
    const std::lock_guard<std::mutex> guard(lock);
    FirstError errors;
    console_bridge::useOutputHandler(&errors);
    urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(text.str());
    console_bridge::restorePreviousOutputHandler();
    if (!urdf)
      fail("not a valid URDF: " + (errors.first.empty() ? "urdfdom refused it" : errors.first));
    recovered_ = errors.first;
    return urdf;
  }

  /// Every link the child of one joint at most and no cycle of joints, checked on the document
  /// before urdfdom reads it (it leaks what it built when it finds a cycle).
  void check_joint_graph() const {
    const TiXmlElement* robot = doc_.RootElement();
    if (robot == nullptr) fail("not a URDF: the document has no <robot> element");
    std::map<std::string, std::string> parent;  // child link -> parent link
    for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr;
         j = j->NextSiblingElement("joint")) {
      const TiXmlElement* p = j->FirstChildElement("parent");
      const TiXmlElement* c = j->FirstChildElement("child");
      const char* from = p != nullptr ? p->Attribute("link") : nullptr;
      const char* to = c != nullptr ? c->Attribute("link") : nullptr;
      if (from == nullptr || to == nullptr) continue;  // urdfdom says what is missing
      if (!parent.emplace(to, from).second)
        throw ConfigError(
            path_, j->Row(), j->Column(),
            "link '" + std::string(to) + "' is the child of a second joint; expected a tree");
    }
    for (const auto& [child, up] : parent) {
      std::string at = child;
      for (size_t steps = 0; parent.count(at) != 0; ++steps) {
        if (steps > parent.size())
          fail_at("link", child, "link '" + child + "' is on a cycle of joints; expected a tree");
        at = parent.at(at);
      }
    }
  }

  std::string unreached(const urdf::ModelInterface& urdf) const {
    for (const auto& [name, link] : urdf.links_)
      if (std::find(seen_.begin(), seen_.end(), name) == seen_.end()) return name;
    return "";
  }

  /// Depth first from the root: every moving joint a new body, every fixed one merged.
  void walk(const urdf::LinkConstSharedPtr& link, const Frame& frame) {
    if (std::find(seen_.begin(), seen_.end(), link->name) != seen_.end())
      fail("link '" + link->name + "' is reached twice; expected a tree without cycles");
    seen_.push_back(link->name);
    model_->frames[link->name] = {frame.body, frame.R, frame.p};
    add_inertia(*link, frame);
    std::vector<urdf::JointSharedPtr> children = link->child_joints;
    std::sort(children.begin(), children.end(),
              [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const auto& j : children) {
      const std::string what = "joint '" + j->name + "'";
      if (j->mimic)
        fail_at("joint", j->name,
                what + " is a mimic joint; expected independent joints (fully actuated)");
      const Frame at = frame.then(j->parent_to_joint_origin_transform);
      const urdf::LinkConstSharedPtr child = urdf_->getLink(j->child_link_name);
      if (j->type == urdf::Joint::FIXED) {
        walk(child, at);
        continue;
      }
      if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS &&
          j->type != urdf::Joint::PRISMATIC)
        fail_at("joint", j->name,
                what + " is " +
                    (j->type == urdf::Joint::FLOATING ? std::string("floating")
                     : j->type == urdf::Joint::PLANAR ? std::string("planar")
                                                      : std::string("of an unknown type")) +
                    "; expected revolute, continuous, prismatic or fixed");
      const V3 axis = vec(j->axis);
      if (!(axis.norm() > 1e-9)) fail_at("joint", j->name, what + " has an axis of zero length");
      // The body's frame: the joint's, turned by A (A e_z = axis) so that it moves about or
      // along its z axis; what hangs on the body is expressed in it (Frame{body, A^T, 0}).
      M3 A = Eigen::Quaterniond::FromTwoVectors(V3::UnitZ(), axis).toRotationMatrix();
      if ((axis.array() == 0).count() == 2) A = A.array().round();  // exact for x, y, z axes
      model::UrdfBody b;
      b.parent = frame.body;
      b.prismatic = j->type == urdf::Joint::PRISMATIC;
      b.rotation = at.R * A;
      b.origin = at.p;
      model::UrdfLimit lim;
      if (j->limits) {
        lim.bounded = j->type != urdf::Joint::CONTINUOUS;
        lim.lower = j->limits->lower;
        lim.upper = j->limits->upper;
        lim.effort = j->limits->effort;
        lim.velocity = j->limits->velocity;
      }
      values_.friction.push_back(
          j->dynamics ? std::array<double, 2>{j->dynamics->damping, j->dynamics->friction}
                      : std::array<double, 2>{0.0, 0.0});
      model_->joints.push_back(j->name);
      model_->bodies.push_back(b);
      model_->limits.push_back(lim);
      walk(child, Frame{model_->dof() - 1, A.transpose(), V3::Zero()});
    }
  }

  void add_inertia(const urdf::Link& link, const Frame& frame) {
    if (!link.inertial || frame.body < 0) return;  // the base never moves
    check_inertial(link);
    const urdf::Inertial& in = *link.inertial;
    const std::string what = "link '" + link.name + "'";
    if (in.mass == 0) return;  // a frame's placeholder <inertial>: no inertia
    M3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::SelfAdjointEigenSolver<M3> eig(I, Eigen::EigenvaluesOnly);
    const V3 l = eig.eigenvalues();
    const double tol = 1e-12 * std::max(1.0, l.cwiseAbs().maxCoeff());
    if (!(l(0) >= -tol) || !(l(0) + l(1) >= l(2) - tol))
      fail_at("link", link.name,
              what + " has an inertia tensor with principal moments " + format_number(l(0)) + ", " +
                  format_number(l(1)) + ", " + format_number(l(2)) +
                  "; expected moments >= 0 that satisfy the triangle inequality");
    const M3 Rin = rot(in.origin.rotation);
    model::UrdfInertia li;
    li.link = link.name;
    li.body = frame.body;
    li.rotation = frame.R;
    li.origin = frame.p;
    li.inertia = frame.R * Rin * I * Rin.transpose() * frame.R.transpose();
    model_->links.push_back(li);
    values_.mass.push_back(in.mass);
    values_.com.push_back(vec(in.origin.position));
  }

  /// A link's <inertial> holds a mass in [0, 1e6] kg, inertia components of magnitude at most
  /// 1e6 kg m^2 (a body far heavier than any robot's: a typo or an overflow) and a finite origin.
  /// Checked as written: urdfdom drops an <inertial> with a number it cannot read ("inf", "nan",
  /// 1e400) and leaves mass 0, saying so only in a log line.
  void check_inertial(const urdf::Link& link) const {
    constexpr double kMaxMass = 1e6, kMaxInertia = 1e6;
    const urdf::Inertial& in = *link.inertial;
    const TiXmlElement* xml = nullptr;
    for (const TiXmlElement* e = doc_.RootElement()->FirstChildElement("link"); e != nullptr;
         e = e->NextSiblingElement("link"))
      if (const char* n = e->Attribute("name"); n != nullptr && link.name == n)
        xml = e->FirstChildElement("inertial");
    // The numbers of attribute `attr` of <inertial>'s `child` as written (strtod reads "inf",
    // "nan" and, as inf, an overflow), or urdfdom's `read` when they are not as many.
    auto written = [&](const char* child, const char* attr, std::vector<double> read) {
      const TiXmlElement* e = xml != nullptr ? xml->FirstChildElement(child) : nullptr;
      const char* text = e != nullptr ? e->Attribute(attr) : nullptr;
      if (text == nullptr) return read;
      std::vector<double> out;
      for (char* end = nullptr;; text = end) {
        const double v = std::strtod(text, &end);
        if (end == text) break;
        out.push_back(v);
      }
      return out.size() == read.size() ? out : read;
    };
    auto number = [](double x) {
      char buf[32];
      return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
    };
    const std::string what = "link '" + link.name + "' has ";
    const double m = written("mass", "value", {in.mass})[0];
    if (!(m >= 0 && m <= kMaxMass))
      fail_at("link", link.name,
              what + "mass " + number(m) + "; expected a finite mass in [0, 1e6] kg");
    const char* names[] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    const double read[] = {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
    for (int i = 0; i < 6; ++i)
      if (const double v = written("inertia", names[i], {read[i]})[0];
          !(std::abs(v) <= kMaxInertia))
        fail_at("link", link.name,
                what + "inertia " + names[i] + " " + number(v) +
                    "; expected finite components of magnitude at most 1e6 kg m^2");
    auto finite = [&](const char* attr, const std::vector<double>& as_read) {
      const std::vector<double> v = written("origin", attr, as_read);
      if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }))
        fail_at("link", link.name,
                what + "an inertial origin " + attr + " \"" + number(v[0]) + " " + number(v[1]) +
                    " " + number(v[2]) + "\"; expected finite numbers");
    };
    const urdf::Vector3& c = in.origin.position;
    double roll = 0, pitch = 0, yaw = 0;
    in.origin.rotation.getRPY(roll, pitch, yaw);
    finite("xyz", {c.x, c.y, c.z});
    finite("rpy", {roll, pitch, yaw});
  }

  /// Every moving body needs a positive mass and a positive definite rotational inertia about
  /// its centre of mass, or some motion has no kinetic energy and M(q) is singular.
  void check_bodies() const {
    const detail::Inertialess bad = detail::body_without_inertia(*model_, values_);
    if (bad.joint < 0) return;
    const std::string& joint = model_->joints[static_cast<size_t>(bad.joint)];
    const std::string what = "the body moved by joint '" + joint + "'";
    if (!(bad.mass > 0))
      fail_at("joint", joint,
              what +
                  " has no mass (its links have no <inertial>); expected every moving link "
                  "to have inertia");
    fail_at("joint", joint,
            what +
                " has a rotational inertia that is not positive definite (smallest principal "
                "moment " +
                format_number(bad.lowest) + "); expected every moving link to have inertia");
  }

  /// Drake's reflected rotor inertia: <transmission><actuator> with <drake:rotor_inertia
  /// value=.../> and <drake:gear_ratio value=.../> (1 when absent), armature = rotor inertia x
  /// ratio^2 on the transmission's <joint>.
  void read_armature() {
    values_.armature.assign(model_->dof(), 0.0);
    std::vector<bool> given(model_->dof(), false);
    const TiXmlElement* robot = doc_.RootElement();
    for (const TiXmlElement* t = robot->FirstChildElement("transmission"); t != nullptr;
         t = t->NextSiblingElement("transmission")) {
      const TiXmlElement* actuator = t->FirstChildElement("actuator");
      const TiXmlElement* rotor =
          actuator != nullptr ? actuator->FirstChildElement("drake:rotor_inertia") : nullptr;
      const TiXmlElement* gear =
          actuator != nullptr ? actuator->FirstChildElement("drake:gear_ratio") : nullptr;
      if (rotor == nullptr && gear == nullptr) continue;  // nothing of the motor's inertia
      const TiXmlElement* joint = t->FirstChildElement("joint");
      const char* name = joint != nullptr ? joint->Attribute("name") : nullptr;
      const auto at =
          std::find(model_->joints.begin(), model_->joints.end(), name != nullptr ? name : "");
      if (at == model_->joints.end())
        throw ConfigError(path_, t->Row(), t->Column(),
                          "a <transmission> with drake:rotor_inertia or drake:gear_ratio names " +
                              (name != nullptr ? "joint '" + std::string(name) + "'"
                                               : std::string("no <joint name=...>")) +
                              "; expected a revolute, continuous or prismatic joint of the tree");
      const size_t j = static_cast<size_t>(at - model_->joints.begin());
      if (given[j])
        throw ConfigError(path_, t->Row(), t->Column(),
                          "joint '" + *at +
                              "' has a second <transmission> with a rotor inertia; "
                              "expected one per joint");
      given[j] = true;
      auto value = [&](const TiXmlElement* e, double fallback) {
        if (e == nullptr) return fallback;
        const char* v = e->Attribute("value");
        char* end = nullptr;
        const double x = v != nullptr ? std::strtod(v, &end) : NAN;
        if (v == nullptr || end == v || *end != '\0' || !std::isfinite(x) || x < 0 || x > 1e6)
          throw ConfigError(path_, e->Row(), e->Column(),
                            "<" + std::string(e->Value()) + "> has value '" +
                                (v != nullptr ? v : "") +
                                "'; expected value=\"X\" with X a number in [0, 1e6]");
        return x;
      };
      const double ratio = value(gear, 1.0);
      values_.armature[j] = value(rotor, 0.0) * ratio * ratio;
    }
  }

  /// Gaz et al.'s friction law on a joint: <sltune:sigmoid_friction amplitude="phi1"
  /// slope="phi2" offset="phi3"/>; every joint of a URDF with one gets the law's parameters
  /// (0 where it has none).
  void read_sigmoid_friction() {
    values_.sigmoid.assign(model_->dof(), {0.0, 0.0, 0.0});
    for (const TiXmlElement* j = doc_.RootElement()->FirstChildElement("joint"); j != nullptr;
         j = j->NextSiblingElement("joint")) {
      const TiXmlElement* e = j->FirstChildElement("sltune:sigmoid_friction");
      if (e == nullptr) continue;
      const char* name = j->Attribute("name");
      const auto at =
          std::find(model_->joints.begin(), model_->joints.end(), name != nullptr ? name : "");
      if (at == model_->joints.end())
        throw ConfigError(path_, e->Row(), e->Column(),
                          "<sltune:sigmoid_friction> on a joint that is not a coordinate; "
                          "expected it on a revolute, continuous or prismatic joint");
      model_->sigmoid_friction = true;
      std::array<double, 3>& phi =
          values_.sigmoid[static_cast<size_t>(at - model_->joints.begin())];
      const char* keys[] = {"amplitude", "slope", "offset"};
      for (int k = 0; k < 3; ++k) {
        const char* v = e->Attribute(keys[k]);
        char* end = nullptr;
        const double x = v != nullptr ? std::strtod(v, &end) : NAN;
        const double least = k == 2 ? -1e6 : 0.0;
        if (v == nullptr || end == v || *end != '\0' || !(x >= least && x <= 1e6))
          throw ConfigError(path_, e->Row(), e->Column(),
                            "<sltune:sigmoid_friction> has " + std::string(keys[k]) + "='" +
                                (v != nullptr ? v : "") + "'; expected a number in [" +
                                (k == 2 ? "-1e6" : "0") + ", 1e6]");
        phi[static_cast<size_t>(k)] = x;
      }
    }
  }

  std::string path_;
  UrdfSettings settings_;
  model::UrdfModel* model_ = nullptr;
  std::vector<std::string> seen_;
  const urdf::ModelInterface* urdf_ = nullptr;
  TiXmlDocument doc_;
  detail::TreeValues values_;
  std::string recovered_;  ///< urdfdom's first error on a model it still returned
};

}  // namespace

detail::Inertialess detail::body_without_inertia(const model::UrdfModel& m, const TreeValues& v) {
  for (int b = 0; b < m.dof(); ++b) {
    double mass = 0;
    V3 h = V3::Zero();
    M3 I = M3::Zero();
    for (size_t l = 0; l < m.links.size(); ++l) {
      const model::UrdfInertia& li = m.links[l];
      if (li.body != b) continue;
      const V3 c = li.rotation * v.com[l] + li.origin;
      mass += v.mass[l];
      h += v.mass[l] * c;
      I += li.inertia + v.mass[l] * (c.dot(c) * M3::Identity() - c * c.transpose());
    }
    if (!(mass > 0)) return {b, mass, 0};
    const V3 c = h / mass;
    const M3 Ic = I - mass * (c.dot(c) * M3::Identity() - c * c.transpose());
    const double lowest =
        Eigen::SelfAdjointEigenSolver<M3>(Ic, Eigen::EigenvaluesOnly).eigenvalues()(0);
    if (!(lowest > 1e-12 * std::max(1.0, Ic.norm()))) return {b, mass, lowest};
  }
  return {};
}

void detail::place_parts(model::UrdfModel& m, const UrdfSettings& s, const std::string& file,
                         const std::function<void(const std::string&, const std::string&)>& fixed) {
  std::vector<std::string> links;
  for (const auto& [name, frame] : m.frames) links.push_back(name);
  auto find = [&](const std::string& link, const char* what, const char* key) {
    const auto at = m.frames.find(link);
    if (at == m.frames.end())
      throw UnknownPayloadLink(file,
                               "no link '" + link + "' for the " + what + "; its links: " +
                                   detail::join(links, ", ") + suggestion(link, links),
                               links, key);
    return at->second;
  };
  if (!s.payload_link.empty()) {
    const model::UrdfLinkFrame f = find(s.payload_link, "payload", "payload");
    if (f.body < 0)
      fixed(s.payload_link, "the payload link '" + s.payload_link +
                                "' is fixed to the base; expected a link that moves");
    m.payload_link = s.payload_link;
    m.payload_body = f.body;
    m.payload_rotation = f.rotation;
    m.payload_origin = f.origin;
  }
  if (!s.grasp_link.empty()) {
    m.grasp = find(s.grasp_link, "grasped part", "grasp");
    if (m.grasp.body < 0)
      fixed(s.grasp_link, "the grasping link '" + s.grasp_link +
                              "' is fixed to the base; expected a link that moves");
    m.grasp_link = s.grasp_link;
  }
}

void detail::name_params(model::UrdfModel& m, const UrdfSettings& s, const TreeValues& v) {
  auto add = [&](std::string name, double value) {
    m.param_names.push_back(std::move(name));
    m.nominal.push_back(value);
  };
  std::vector<std::pair<std::string_view, model::Domain>> kinds;
  for (size_t l = 0; l < m.links.size(); ++l) {
    const std::string base = "links." + m.links[l].link + ".";
    add(base + "mass", v.mass[l]);
    for (int i = 0; i < 3; ++i) add(base + "com." + "xyz"[i], v.com[l](i));
    add(base + "inertia", 1.0);
    kinds.insert(kinds.end(), {{"kg", model::Domain::kPositive},
                               {"m", model::Domain::kAny},
                               {"m", model::Domain::kAny},
                               {"m", model::Domain::kAny},
                               {"1", model::Domain::kPositive}});
  }
  if (m.payload_body >= 0) {
    add("payload.mass", s.payload_mass);
    for (int i = 0; i < 3; ++i) add(std::string("payload.com.") + "xyz"[i], s.payload_com(i));
    kinds.insert(kinds.end(), {{"kg", model::Domain::kNonNegative},
                               {"m", model::Domain::kAny},
                               {"m", model::Domain::kAny},
                               {"m", model::Domain::kAny}});
  }
  if (m.grasp.body >= 0) {
    add("grasp.mass", s.grasp_mass);
    for (int i = 0; i < 3; ++i) add(std::string("grasp.com.") + "xyz"[i], s.grasp_com(i));
    kinds.insert(kinds.end(), {{"kg", model::Domain::kNonNegative},
                               {"m", model::Domain::kAny},
                               {"m", model::Domain::kAny},
                               {"m", model::Domain::kAny}});
  }
  for (int j = 0; j < m.dof(); ++j) {
    const bool pr = m.bodies[j].prismatic;
    add("joints." + m.joints[j] + ".viscous", v.friction[j][0]);
    add("joints." + m.joints[j] + ".coulomb", v.friction[j][1]);
    kinds.insert(kinds.end(), {{pr ? "N s/m" : "N m s/rad", model::Domain::kNonNegative},
                               {pr ? "N" : "N m", model::Domain::kNonNegative}});
  }
  for (int j = 0; j < m.dof(); ++j) {
    add("joints." + m.joints[j] + ".armature", v.armature[j]);
    kinds.push_back({m.bodies[j].prismatic ? "kg" : "kg m^2", model::Domain::kNonNegative});
  }
  for (int j = 0; m.sigmoid_friction && j < m.dof(); ++j) {
    const bool pr = m.bodies[j].prismatic;
    const std::array<double, 3>& phi = v.sigmoid[static_cast<size_t>(j)];
    add("joints." + m.joints[j] + ".sigmoid_amplitude", phi[0]);
    add("joints." + m.joints[j] + ".sigmoid_slope", phi[1]);
    add("joints." + m.joints[j] + ".sigmoid_offset", phi[2]);
    kinds.insert(kinds.end(), {{pr ? "N" : "N m", model::Domain::kNonNegative},
                               {pr ? "s/m" : "s/rad", model::Domain::kNonNegative},
                               {pr ? "m/s" : "rad/s", model::Domain::kAny}});
  }
  m.elastic = s.elastic;
  for (int j = 0; m.elastic && j < m.dof(); ++j) {  // values: the problem file's plant.elastic
    const bool pr = m.bodies[j].prismatic;
    add("joints." + m.joints[j] + ".stiffness", 0.0);
    add("joints." + m.joints[j] + ".transmission_damping", 0.0);
    kinds.insert(kinds.end(), {{pr ? "N/m" : "N m/rad", model::Domain::kPositive},
                               {pr ? "N s/m" : "N m s/rad", model::Domain::kNonNegative}});
  }
  for (size_t i = 0; i < m.param_names.size(); ++i)
    m.params.push_back({m.param_names[i], kinds[i].first, kinds[i].second});
}

std::shared_ptr<const model::UrdfModel> load_urdf(const std::string& path,
                                                  const UrdfSettings& settings) {
  return Reader(path, settings).read();
}

}  // namespace sltune::io
