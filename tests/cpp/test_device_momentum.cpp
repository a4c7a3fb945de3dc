// device_momentum's one pass against the mass matrix and Coriolis terms of KDL's own solvers,
// on a chain with what the Omni lacks: a prismatic joint, fixed links between and after the
// moving ones, and centres of mass and inertias off every axis.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "dvf_rt/device/model.hpp"

using namespace dvf_rt;

namespace {
constexpr const char* kUrdf = R"(<robot name="mixed">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.05 0.01 -0.02" rpy="0.3 0.1 -0.2"/><mass value="0.7"/>
    <inertia ixx="0.004" iyy="0.003" izz="0.002" ixy="0.0004" ixz="-0.0002" iyz="0.0003"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.0 0.08 0.01"/><mass value="0.4"/>
    <inertia ixx="0.002" iyy="0.001" izz="0.0025" ixy="0" ixz="0.0001" iyz="0"/></inertial></link>
  <link name="bracket"><inertial><origin xyz="0.02 0 0.03"/><mass value="0.2"/>
    <inertia ixx="0.0004" iyy="0.0005" izz="0.0003" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="c"><inertial><origin xyz="0.03 -0.02 0.06" rpy="-0.4 0.2 0.7"/><mass value="0.3"/>
    <inertia ixx="0.001" iyy="0.0012" izz="0.0008" ixy="0.0001" ixz="0" iyz="-0.0001"/></inertial></link>
  <link name="tip"><inertial><origin xyz="0 0 0.02"/><mass value="0.05"/>
    <inertia ixx="0.0001" iyy="0.0001" izz="0.00005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="10"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 0 0" rpy="0.2 -0.1 0"/><axis xyz="0.6 0 0.8"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="b"/><child link="bracket"/><origin xyz="0 0.1 0" rpy="0.5 0 0"/></joint>
  <joint name="j3" type="revolute"><parent link="bracket"/><child link="c"/>
    <origin xyz="0 0.05 0.02" rpy="0 0.4 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="10"/></joint>
  <joint name="tipfix" type="fixed"><parent link="c"/><child link="tip"/><origin xyz="0 0 0.1"/></joint>
</robot>)";
}  // namespace

TEST(DeviceMomentum, IsTheMassMatrixTimesQdAndTheCoriolisTransposeOfKdl) {
  const DeviceModel model = DeviceModel::from_urdf_string(kUrdf, "base", "tip", "mixed");
  ASSERT_EQ(model.dof(), 3);
  DeviceDataPtr data = make_device_data(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd M, Mp, Mm;
  VecX p(3), ct(3), c(3);
  for (int trial = 0; trial < 20; ++trial) {
    VecX q(3), qd(3);
    q << 2.5 * u(rng), 0.08 * u(rng), 2.5 * u(rng);
    qd << 3.0 * u(rng), 0.5 * u(rng), 3.0 * u(rng);
    device_momentum(model, *data, q, qd, &p, &ct);
    device_mass_matrix(model, *data, q, &M);
    EXPECT_LT((p - M * qd).norm(), 1e-14) << "trial " << trial;
    // C^T qd = Mdot qd - C qd (Mdot = C + C^T), Mdot along qd by a central difference.
    constexpr double h = 1e-5;
    device_mass_matrix(model, *data, q + h * qd, &Mp);
    device_mass_matrix(model, *data, q - h * qd, &Mm);
    device_coriolis(model, *data, q, qd, &c);
    const VecX expected = (Mp - Mm) * qd / (2.0 * h) - c;
    EXPECT_LT((ct - expected).norm(), 1e-9) << "trial " << trial;
    EXPECT_GT(ct.norm(), 1e-4) << "trial " << trial;  // not a vacuous comparison
    // the screws it went through are the spatial Jacobian, and its last frame the tip's
    Mat6X J(6, 3), J_expected(6, 3);
    SE3 g;
    device_momentum(model, *data, q, qd, &p, &ct, &J, &g);
    const SE3 g_expected = device_jacobian(model, *data, q, &J_expected);
    EXPECT_LT((J - J_expected).norm(), 1e-14) << "trial " << trial;
    EXPECT_LT((g.R - g_expected.R).norm() + (g.p - g_expected.p).norm(), 1e-14);
  }
}

TEST(DeviceMomentum, AtRestIsZero) {
  const DeviceModel model = DeviceModel::from_urdf_string(kUrdf, "base", "tip", "mixed");
  DeviceDataPtr data = make_device_data(model);
  VecX p(3), ct(3);
  device_momentum(model, *data, VecX::Constant(3, 0.3), VecX::Zero(3), &p, &ct);
  EXPECT_EQ(p.norm(), 0.0);
  EXPECT_EQ(ct.norm(), 0.0);
}
