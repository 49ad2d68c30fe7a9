// A planar arm whose wrist is light and damped, as makers' URDFs often are: two vertical joint
// axes (no gravity torque), a 2 kg upper arm and a 0.2 kg hand of 1e-3 kg m^2 about its axis,
// <dynamics damping="0.5"> on the wrist. By hand, in every configuration (the hand's centre is
// on the wrist axis): M11 = 0.03 + 2 (0.2)^2 + 1e-3 + 0.2 (0.4)^2 = 0.143, M12 = 1e-3 and
// M22 = 1e-3 + the armature, so M(q)^-1 D has the one eigenvalue 0.5 M11 / det M: 503.5 /s
// without armature, h lambda = 5.03 at 100 Hz, outside RK4's stability region (-2.79).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace sltune::test {

inline constexpr double kWristM11 = 0.03 + 2 * 0.2 * 0.2 + 1e-3 + 0.2 * 0.4 * 0.4;
inline constexpr double kWristDamping = 0.5;

/// The wrist's one fast rate, 0.5 M11 / det M, for an armature on the wrist (by hand).
inline double WristRate(double armature) {
  const double m22 = 1e-3 + armature;
  return kWristDamping * kWristM11 / (kWristM11 * m22 - 1e-3 * 1e-3);
}

/// The arm's URDF; with `armature` > 0 a Drake-style transmission gives the wrist a rotor of
/// armature / 100^2 behind a 100:1 gear.
inline std::string WristUrdf(double armature = 0) {
  std::string s = R"(<robot name="wrist">
  <link name="base"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.2 0 0"/><mass value="2"/>
      <inertia ixx="0.01" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="upper"/><child link="hand"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="hand">
    <inertial><mass value="0.2"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
)";
  if (armature > 0)
    s += R"(  <transmission name="wrist_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="wrist_motor">
      <drake:rotor_inertia value=")" +
         std::to_string(armature / 1e4) + R"("/>
      <drake:gear_ratio value="100"/>
    </actuator>
  </transmission>
)";
  return s + "</robot>\n";
}

/// A problem for the arm of `urdf` (a path): 100 Hz, 2 s, both joints tracking sinusoids with
/// the desired error dynamics e'' + 4 e' + 4 e = 0; `substeps` and `mode` as the file says them.
inline std::string WristProblem(const std::string& urdf, const std::string& substeps,
                                const std::string& mode = "sampled") {
  return "name: wrist\n"
         "plant: {model: urdf, file: " + urdf + "}\n"
         "simulation: {step: 0.01, horizon: 2, mode: " + mode + ", substeps: " + substeps + "}\n"
         "cases:\n"
         "  - name: track\n"
         "    reference:\n"
         "      shoulder: {sin: {amplitude: 0.5, omega: 1}}\n"
         "      wrist: {sin: {amplitude: 0.5, omega: 2}}\n"
         "    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}\n";
}

}  // namespace sltune::test
