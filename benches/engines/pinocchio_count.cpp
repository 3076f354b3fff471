// Counting driver for Pinocchio (benches/engines/compare.py): loads an MJCF with its loop
// constraints, reads states written by compare.py and calls one Pinocchio computation N times over
// them, so that the difference between two N counted by valgrind gives Pinocchio's instructions per
// call. Pinocchio treats the parallel robot as a tree closed by six point constraints, each leg's
// platform joint (the MJCF's `connect` equalities).
//
//   pinocchio_count MODEL.xml STATES.txt inverse|forward|rk4 N|print
//
// STATES.txt: a line "count nq nv", a line with the six actuated joints' velocity indices, then per
// state q (nq values, Pinocchio's order), v (nv), a (nv: the constrained accelerations at u) and
// u (nv: the actuator forces at their joints, zero elsewhere), whitespace-separated.
//   forward: constraintDynamics at (q, v, u), Pinocchio's exact KKT solve of the constrained
//            dynamics (initConstraintDynamics once, as its documentation asks).
//   rk4:     one 1 ms step of the classical RK4 on (q, v) under u, each stage a constraintDynamics
//            and the configurations advanced by pinocchio::integrate on the Lie group.
//   inverse: Pinocchio has no inverse dynamics of a closed chain; composed from its algorithms as a
//            user would: rnea at (q, v, a) gives the tree's joint forces, computeJointJacobians
//            and the constraints' Jacobian J_c, and the actuator forces τ and constraint forces λ
//            from S^T τ + J_c^T λ = rnea by a column-pivoting QR (preallocated).
// With "print" instead of N, each state's result is printed once (forward and rk4: a, or q and v
// after the step; inverse: τ) for compare.py to check against pardyn.
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/mjcf.hpp>

#include <Eigen/QR>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

using Vec = Eigen::VectorXd;

[[noreturn]] static void fail(const std::string& what) {
  std::cerr << "pinocchio_count: " << what << "\n";
  std::exit(2);
}

int main(int argc, char** argv) {
  if (argc != 5) fail("usage: pinocchio_count MODEL.xml STATES.txt inverse|forward|rk4 N|print");
  pinocchio::Model model;
  std::vector<pinocchio::RigidConstraintModel> constraints;
  try {
    pinocchio::mjcf::buildModel(argv[1], model, constraints, false);
  } catch (const std::exception& e) {
    fail(std::string("cannot load the model: ") + e.what());
  }
  if (constraints.size() != 6) fail("the model has not six loop constraints");
  std::ifstream in(argv[2]);
  if (!in) fail(std::string("cannot open ") + argv[2]);
  int count, nq, nv;
  if (!(in >> count >> nq >> nv) || count < 1) fail("bad header");
  if (nq != model.nq || nv != model.nv) fail("the states do not fit the model");
  int actuated[6];
  for (int& j : actuated)
    if (!(in >> j) || j < 0 || j >= nv) fail("bad actuated joint index");
  std::vector<Vec> q(count, Vec(nq)), v(count, Vec(nv)), a(count, Vec(nv)), u(count, Vec(nv));
  for (int k = 0; k < count; k++)
    for (Vec* x : {&q[k], &v[k], &a[k], &u[k]})
      for (int i = 0; i < x->size(); i++)
        if (!(in >> (*x)[i])) fail("short states file");
  const std::string call = argv[3];
  const bool print = !std::strcmp(argv[4], "print");
  const long n = print ? count : std::atol(argv[4]);

  pinocchio::Data data(model);
  std::vector<pinocchio::RigidConstraintData> cdatas;
  for (const auto& c : constraints) cdatas.emplace_back(c);
  pinocchio::initConstraintDynamics(model, data, constraints, cdatas);
  pinocchio::ProximalSettings settings(1e-12, 0.0, 1);
  int nc = 0;
  for (const auto& c : constraints) nc += c.residualSize();
  Eigen::MatrixXd jc = Eigen::MatrixXd::Zero(nc, nv), system = Eigen::MatrixXd::Zero(nv, 6 + nc);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(nv, 6 + nc);
  Vec solution(6 + nc), qs(nq), vs(nv), dq[4], dv[4];
  for (int s = 0; s < 4; s++) dq[s] = Vec(nv), dv[s] = Vec(nv);
  const double dt = 1e-3;
  double sum = 0.0;
  int k = 0;
  for (long c = 0; c < n; c++) {
    k = print ? static_cast<int>(c) : (k + 1 == count ? 0 : k + 1);
    if (call == "forward") {
      const Vec& acc = pinocchio::constraintDynamics(model, data, q[k], v[k], u[k], constraints, cdatas, settings);
      sum += acc[0];
      if (print) {
        for (int i = 0; i < nv; i++) std::printf("%.17g%c", acc[i], i + 1 == nv ? '\n' : ' ');
      }
    } else if (call == "rk4") {
      // k1..k4 of (q̇, v̇) = (v, a(q, v)), the configurations on the group.
      const double weight[4] = {0.0, 0.5 * dt, 0.5 * dt, dt};
      for (int s = 0; s < 4; s++) {
        if (s == 0) {
          qs = q[k];
          vs = v[k];
        } else {
          pinocchio::integrate(model, q[k], dq[s - 1] * weight[s], qs);
          vs = v[k] + dv[s - 1] * weight[s];
        }
        dq[s] = vs;
        dv[s] = pinocchio::constraintDynamics(model, data, qs, vs, u[k], constraints, cdatas, settings);
      }
      pinocchio::integrate(model, q[k], (dq[0] + 2.0 * dq[1] + 2.0 * dq[2] + dq[3]) * (dt / 6.0), qs);
      vs = v[k] + (dv[0] + 2.0 * dv[1] + 2.0 * dv[2] + dv[3]) * (dt / 6.0);
      sum += qs[0];
      if (print) {
        for (int i = 0; i < nq; i++) std::printf("%.17g ", qs[i]);
        for (int i = 0; i < nv; i++) std::printf("%.17g%c", vs[i], i + 1 == nv ? '\n' : ' ');
      }
    } else if (call == "inverse") {
      const Vec& tree = pinocchio::rnea(model, data, q[k], v[k], a[k]);
      pinocchio::computeJointJacobians(model, data, q[k]);
      jc.setZero();  // the constraints write their nonzero columns only (Pinocchio's contract)
      int row = 0;
      for (size_t i = 0; i < constraints.size(); i++) {
        constraints[i].calc(model, data, cdatas[i]);
        constraints[i].jacobian(model, data, cdatas[i], jc.middleRows(row, constraints[i].residualSize()));
        row += constraints[i].residualSize();
      }
      system.setZero();
      for (int i = 0; i < 6; i++) system(actuated[i], i) = 1.0;
      system.rightCols(nc) = jc.transpose();
      qr.compute(system);
      solution = qr.solve(tree);
      sum += solution[0];
      if (print) {
        for (int i = 0; i < 6; i++) std::printf("%.17g%c", solution[i], i == 5 ? '\n' : ' ');
      }
    } else {
      fail("unknown call " + call);
    }
  }
  if (!print) std::printf("%g\n", sum);
  return 0;
}
