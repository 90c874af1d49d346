// Pinocchio's C++ on the URDF robots of models/robots/, timed as in the
// issue: median over rounds of 1,000 random states, ns per call, for crba
// (lower triangle filled), nonLinearEffects, both, aba, and crba + nle +
// a Cholesky solve (Eigen LLT) of M v̇ = τ − b; and the kinematics of
// issue 24: forwardKinematics + updateFramePlacements (every frame's pose)
// and forwardKinematics + computeFrameJacobian(LOCAL_WORLD_ALIGNED) of a tool
// frame added as in models/src/robots.rs (`frame(tool, link, xyz, rpy)`).
// Built and run by benches/pinocchio/run.sh, which runs the Rust side in the
// same run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

using namespace pinocchio;

// URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d urdf_rpy(const Eigen::Vector3d& rpy) {
  using A = Eigen::AngleAxisd;
  return (A(rpy(2), Eigen::Vector3d::UnitZ()) * A(rpy(1), Eigen::Vector3d::UnitY()) *
          A(rpy(0), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

template <class F>
double median_ns(int rounds, int states, F f) {
  std::vector<double> t;
  for (int r = 0; r < rounds; ++r) {
    auto a = std::chrono::steady_clock::now();
    for (int i = 0; i < states; ++i) f(i);
    auto b = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(b - a).count() / states);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

int main(int argc, char** argv) {
  std::string dir = argc > 1 ? argv[1] : "models/robots/";
  const int states = 1000, rounds = 31;
  for (std::string name : {"ur5", "panda", "solo12"}) {
    Model full, model;
    if (name == "ur5") {
      pinocchio::urdf::buildModel(dir + "ur5_robot.urdf", model);
    } else if (name == "solo12") {
      pinocchio::urdf::buildModel(dir + "solo12.urdf", model);
    } else {
      pinocchio::urdf::buildModel(dir + "panda.urdf", full);
      std::vector<JointIndex> lock = {full.getJointId("panda_finger_joint1"),
                                      full.getJointId("panda_finger_joint2")};
      model = buildReducedModel(full, lock, Eigen::VectorXd::Zero(full.nq));
    }
    // The tool frame of models/src/robots.rs.
    std::string link;
    Eigen::Vector3d xyz, rpy;
    if (name == "ur5") {
      link = "wrist_3_link";
      xyz << 0.01, -0.02, 0.15;
      rpy << 0.1, -0.2, 0.3;
    } else if (name == "panda") {
      link = "panda_hand";
      xyz << 0.0, 0.0, 0.1034;
      rpy << 0.0, 0.0, -0.785398163397448;
    } else {
      link = "FL_FOOT";
      xyz << 0.0, 0.0, -0.016;
      rpy << 0.0, 0.0, 0.0;
    }
    const FrameIndex parent = model.getFrameId(link);
    const Frame& pf = model.frames[parent];
    const FrameIndex tool = model.addFrame(
        Frame("tool", pf.parentJoint, parent,
              pf.placement * SE3(urdf_rpy(rpy), xyz), OP_FRAME));
    Data data(model);
    Data::Matrix6x jac(6, model.nv);
    std::srand(1);
    std::vector<Eigen::VectorXd> q, v, tau;
    for (int i = 0; i < states; ++i) {
      q.push_back(Eigen::VectorXd::Random(model.nq) * 3.14159);
      v.push_back(Eigen::VectorXd::Random(model.nv) * 2.0);
      tau.push_back(Eigen::VectorXd::Random(model.nv) * 10.0);
    }
    double sink = 0;
    auto crba_fill = [&](int i) {
      crba(model, data, q[i]);
      data.M.triangularView<Eigen::StrictlyLower>() =
          data.M.transpose().triangularView<Eigen::StrictlyLower>();
      sink += data.M(0, 0);
    };
    double t_crba = median_ns(rounds, states, crba_fill);
    double t_nle = median_ns(rounds, states, [&](int i) {
      nonLinearEffects(model, data, q[i], v[i]);
      sink += data.nle(0);
    });
    double t_both = median_ns(rounds, states, [&](int i) {
      crba_fill(i);
      nonLinearEffects(model, data, q[i], v[i]);
      sink += data.nle(0);
    });
    double t_aba = median_ns(rounds, states, [&](int i) {
      aba(model, data, q[i], v[i], tau[i]);
      sink += data.ddq(0);
    });
    double t_solve = median_ns(rounds, states, [&](int i) {
      crba_fill(i);
      nonLinearEffects(model, data, q[i], v[i]);
      Eigen::VectorXd a = data.M.llt().solve(tau[i] - data.nle);
      sink += a(0);
    });
    double t_frames = median_ns(rounds, states, [&](int i) {
      forwardKinematics(model, data, q[i]);
      updateFramePlacements(model, data);
      sink += data.oMf[tool].translation()(0);
    });
    double t_jacobian = median_ns(rounds, states, [&](int i) {
      forwardKinematics(model, data, q[i]);
      jac.setZero();
      computeFrameJacobian(model, data, q[i], tool, LOCAL_WORLD_ALIGNED, jac);
      sink += jac(0, 0) + data.oMf[tool].translation()(0);
    });
    std::printf(
        "pinocchio %s: %d joints, crba %.0f ns, nle %.0f ns, crba+nle %.0f ns, aba %.0f ns, "
        "crba+nle+cholesky %.0f ns (sink %g)\n",
        name.c_str(), model.nv, t_crba, t_nle, t_both, t_aba, t_solve, sink);
    std::printf(
        "pinocchio %s: %zu frames, forwardKinematics+updateFramePlacements %.0f ns, "
        "forwardKinematics+computeFrameJacobian(tool, LOCAL_WORLD_ALIGNED) %.0f ns (sink %g)\n",
        name.c_str(), model.frames.size(), t_frames, t_jacobian, sink);
  }
  return 0;
}
