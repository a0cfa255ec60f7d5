// Pinocchio peer for `cargo xtask bench-robots`, table "constrained forward dynamics":
// nanoseconds per call of `constraintDynamics` (RigidConstraintModel, proximal solver) on one
// closed-loop mechanism, timed in C++.
//
// Usage: pinocchio_constraint_bench INPUT
//
// INPUT is a text file of whitespace-separated tokens, written by the xtask from the model
// `pinocchio_constraint_model.py` describes (the model the closed-loop tests build, by
// buildModelFromUrdf or by hand from an SDF) and from the states it draws:
//
//   gravity gx gy gz
//   joints N                                  (joints 1 .. N; joint 0 is the universe)
//   TYPE PARENT ax ay az R(9, row-major) t(3) mass cx cy cz Ixx Ixy Iyy Ixz Iyz Izz   (N lines)
//   armature a_1 .. a_nv
//   constraints K
//   3|6 JOINT1 R1(9) t1(3) JOINT2 R2(9) t2(3)                                          (K lines)
//   states S
//   q(nq) v(nv) tau(nv)                                                                (S lines)
//
// TYPE is the joint model's shortname (JointModelRX, JointModelRevoluteUnaligned, ...) and
// (ax, ay, az) the axis of the unaligned ones; each joint's inertia is appended to it at the
// identity. The constraints are LOCAL. `constraintDynamics(model, data, q, v, tau, models,
// datas, ProximalSettings(1e-14, 1e-12, 20))` is called after `initConstraintDynamics`, with
// Eigen::VectorXd arguments and std::vector of constraints: the explicit instantiation compiled
// into libpinocchio_default (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), as the pip package ships
// it (aba with Eigen::Ref arguments, likewise). Each call uses the
// next state in turn and builds a fresh ProximalSettings; the time per call is the median over
// 5 batches of about 0.1 s each. `aba` (without the loops) is timed the same way for reference.
// One entry of every result goes into a checksum that is printed, so no call can be dropped.
//
// Prints one JSON object: {"version", "nq", "nv", "rows", "ddq" (at state 0), "lambda" (at
// state 0), "ddq_mu_1e-8" (at state 0 with ProximalSettings(1e-14, 1e-8, 20), which enforces
// nearly dependent rows less), "iterations" (largest over the states), "residual" (largest over the states of
// |M ddq + nle - tau - J^T lambda|_inf), "position_error" and "velocity_error" (largest over
// the states of the loops' position error, |c1Mc2.translation|_inf or |log6(c1Mc2)|_inf, and of
// |J v|_inf: the states must be on the loops), "cd_ns", "aba_ns", "checksum"}; a failure prints
// {"error": message} and exits with status 1.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/constrained-dynamics.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"

namespace {

using pinocchio::SE3;
using Vec = Eigen::VectorXd;
using CRef = Eigen::Ref<const Eigen::VectorXd>;
// std::vector with std::allocator: the types of the library's instantiations.
using ConstraintModels = pinocchio::RigidConstraintModelVector;
using ConstraintDatas = pinocchio::RigidConstraintDataVector;

constexpr double kAccuracy = 1e-14;
constexpr double kMu = 1e-12;
constexpr int kMaxIter = 20;
constexpr double kMuCheck = 1e-8;

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Median ns per call of `call(i)` over 5 batches of about 0.1 s.
template <typename F>
double ns_per_call(F call) {
  long calib = 0;
  const double start = now();
  while (now() - start < 0.02) {
    for (int k = 0; k < 16; k++) call(calib + k);
    calib += 16;
  }
  long n = static_cast<long>(0.1 / ((now() - start) / calib));
  if (n < 1) n = 1;
  std::vector<double> times;
  for (int b = 0; b < 5; b++) {
    const double a = now();
    for (long i = 0; i < n; i++) call(i);
    times.push_back((now() - a) / n * 1e9);
  }
  std::sort(times.begin(), times.end());
  return times[2];
}

struct Reader {
  std::ifstream in;
  explicit Reader(const char *path) : in(path) {
    if (!in) throw std::runtime_error(std::string("cannot read ") + path);
  }
  std::string word() {
    std::string s;
    if (!(in >> s)) throw std::runtime_error("input ends early");
    return s;
  }
  void expect(const char *w) {
    const std::string s = word();
    if (s != w) throw std::runtime_error("expected `" + std::string(w) + "`, read `" + s + "`");
  }
  double number() {
    double x;
    if (!(in >> x)) throw std::runtime_error("a number expected");
    return x;
  }
  long integer() { return static_cast<long>(number()); }
  Vec vec(long n) {
    Vec v(n);
    for (long k = 0; k < n; k++) v[k] = number();
    return v;
  }
  SE3 se3() {
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) r(i, j) = number();
    Eigen::Vector3d t;
    for (int i = 0; i < 3; i++) t[i] = number();
    return SE3(r, t);
  }
};

pinocchio::JointModel joint_model(const std::string &type, const Eigen::Vector3d &axis) {
  using namespace pinocchio;
  if (type == "JointModelRX") return JointModelRX();
  if (type == "JointModelRY") return JointModelRY();
  if (type == "JointModelRZ") return JointModelRZ();
  if (type == "JointModelRevoluteUnaligned") return JointModelRevoluteUnaligned(axis);
  if (type == "JointModelRUBX") return JointModelRUBX();
  if (type == "JointModelRUBY") return JointModelRUBY();
  if (type == "JointModelRUBZ") return JointModelRUBZ();
  if (type == "JointModelRevoluteUnboundedUnaligned") return JointModelRevoluteUnboundedUnaligned(axis);
  if (type == "JointModelPX") return JointModelPX();
  if (type == "JointModelPY") return JointModelPY();
  if (type == "JointModelPZ") return JointModelPZ();
  if (type == "JointModelPrismaticUnaligned") return JointModelPrismaticUnaligned(axis);
  throw std::runtime_error("joint type " + type + " is not handled");
}

std::string list(const Vec &v) {
  std::string s = "[";
  char buf[40];
  for (long k = 0; k < v.size(); k++) {
    std::snprintf(buf, sizeof buf, "%s%.17e", k ? ", " : "", v[k]);
    s += buf;
  }
  return s + "]";
}

int run(const char *path) {
  Reader r(path);
  pinocchio::Model model;
  r.expect("gravity");
  model.gravity.linear(r.vec(3));
  r.expect("joints");
  const long nj = r.integer();
  for (long j = 1; j <= nj; j++) {
    const std::string type = r.word();
    const long parent = r.integer();
    const Eigen::Vector3d axis = r.vec(3);
    const SE3 placement = r.se3();
    const double mass = r.number();
    const Eigen::Vector3d lever = r.vec(3);
    const Vec c = r.vec(6);
    Eigen::Matrix3d inertia;
    inertia << c[0], c[1], c[3], c[1], c[2], c[4], c[3], c[4], c[5];
    const auto id = model.addJoint(static_cast<pinocchio::JointIndex>(parent), joint_model(type, axis), placement,
                                   "j" + std::to_string(j));
    model.appendBodyToJoint(id, pinocchio::Inertia(mass, lever, inertia), SE3::Identity());
  }
  r.expect("armature");
  model.armature = r.vec(model.nv);
  r.expect("constraints");
  const long nc = r.integer();
  ConstraintModels cms;
  for (long k = 0; k < nc; k++) {
    const long kind = r.integer();
    const long j1 = r.integer();
    const SE3 p1 = r.se3();
    const long j2 = r.integer();
    const SE3 p2 = r.se3();
    cms.emplace_back(kind == 6 ? pinocchio::CONTACT_6D : pinocchio::CONTACT_3D, model,
                     static_cast<pinocchio::JointIndex>(j1), p1, static_cast<pinocchio::JointIndex>(j2), p2,
                     pinocchio::LOCAL);
  }
  r.expect("states");
  const long ns = r.integer();
  std::vector<Vec> q, v, tau;
  for (long s = 0; s < ns; s++) {
    q.push_back(r.vec(model.nq));
    v.push_back(r.vec(model.nv));
    tau.push_back(r.vec(model.nv));
  }
  if (ns < 1) throw std::runtime_error("no states");

  pinocchio::Data data(model), check(model);
  ConstraintDatas cds, cds_check;
  int rows = 0;
  for (const auto &cm : cms) {
    cds.emplace_back(cm);
    cds_check.emplace_back(cm);
    rows += cm.residualSize();
  }
  pinocchio::initConstraintDynamics(model, data, cms, cds);
  // One call per state: q̈ and λ at state 0, the proximal iterations and the dynamics residual.
  Vec ddq0, lambda0;
  int iterations = 0;
  double residual = 0.0, position_error = 0.0, velocity_error = 0.0;
  Eigen::MatrixXd jac(rows, model.nv);
  for (long s = 0; s < ns; s++) {
    pinocchio::ProximalSettings prox(kAccuracy, kMu, kMaxIter);
    const Vec ddq = pinocchio::constraintDynamics(model, data, q[s], v[s], tau[s], cms, cds, prox);
    const Vec lambda = data.lambda_c;
    if (s == 0) {
      ddq0 = ddq;
      lambda0 = lambda;
    }
    iterations = std::max(iterations, prox.iter);
    Vec res = pinocchio::rnea(model, check, q[s], v[s], ddq) - tau[s];
    pinocchio::computeJointJacobians(model, check, q[s]);
    for (size_t k = 0; k < cms.size(); k++) cms[k].calc(model, check, cds_check[k]);
    jac.setZero();
    pinocchio::getConstraintsJacobian(model, check, cms, cds_check, jac);
    res -= jac.transpose() * lambda;
    residual = std::max(residual, res.cwiseAbs().maxCoeff());
    velocity_error = std::max(velocity_error, (jac * v[s]).cwiseAbs().maxCoeff());
    for (size_t k = 0; k < cms.size(); k++) {
      const auto &c1c2 = cds_check[k].c1Mc2;
      const double e = cms[k].type == pinocchio::CONTACT_3D ? c1c2.translation().cwiseAbs().maxCoeff()
                                                           : pinocchio::log6(c1c2).toVector().cwiseAbs().maxCoeff();
      position_error = std::max(position_error, e);
    }
  }

  // q̈ at state 0 with a larger proximal parameter, for the check of near-dependent rows.
  pinocchio::ProximalSettings prox_check(kAccuracy, kMuCheck, kMaxIter);
  const Vec ddq_check = pinocchio::constraintDynamics(model, data, q[0], v[0], tau[0], cms, cds, prox_check);

  double checksum = 0.0;
  const double cd = ns_per_call([&](long i) {
    const long s = i % ns;
    pinocchio::ProximalSettings prox(kAccuracy, kMu, kMaxIter);
    checksum += pinocchio::constraintDynamics(model, data, q[s], v[s], tau[s], cms, cds, prox)[0];
  });
  const double aba = ns_per_call([&](long i) {
    const long s = i % ns;
    checksum += pinocchio::aba(model, data, CRef(q[s]), CRef(v[s]), CRef(tau[s]), pinocchio::Convention::LOCAL)[0];
  });
  std::printf(
      "{\"version\": \"%s\", \"nq\": %d, \"nv\": %d, \"rows\": %d, \"ddq\": %s, \"lambda\": %s, \"ddq_mu_1e-8\": %s, "
      "\"iterations\": %d, "
      "\"residual\": %.6e, \"position_error\": %.6e, \"velocity_error\": %.6e, \"cd_ns\": %.6e, \"aba_ns\": %.6e, \"checksum\": %.17e}\n",
      PINOCCHIO_VERSION, model.nq, model.nv, rows, list(ddq0).c_str(), list(lambda0).c_str(), list(ddq_check).c_str(), iterations, residual,
      position_error, velocity_error, cd, aba, checksum);
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::printf("{\"error\": \"usage: pinocchio_constraint_bench INPUT\"}\n");
    return 1;
  }
  try {
    return run(argv[1]);
  } catch (const std::exception &e) {
    std::string msg = e.what();
    std::replace(msg.begin(), msg.end(), '"', '\'');
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    std::printf("{\"error\": \"%s\"}\n", msg.c_str());
    return 1;
  }
}
