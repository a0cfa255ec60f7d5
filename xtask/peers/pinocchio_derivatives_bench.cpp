// Pinocchio peer for the derivatives table of `cargo xtask bench-robots`: nanoseconds per call
// of `computeABADerivatives` (the three derivatives of the forward dynamics, ∂q̈/∂q, ∂q̈/∂v and
// M⁻¹), `computeRNEADerivatives` and, for reference, `aba` on one URDF robot, timed in C++.
//
// Usage: pinocchio_derivatives_bench URDF FLOATING   (FLOATING: 1 for a free-flyer root joint,
// 0 for a fixed base; mimic joints are independent joints, as buildModel reads them by default)
//
// Built by the xtask with g++ -O2 against the pip `pin` package's headers and libraries, as
// pinocchio_bench.cpp is; the derivative algorithms are the header templates instantiated here.
// Eight random states as in pinocchio_bench.cpp; each call uses the next state in turn; the
// time per call is the median over 5 batches of about 0.1 s each. One entry of every result
// goes into a checksum that is printed, so no call can be dropped.
//
// Prints one JSON object: {"version", "nv", "aba_ns", "aba_derivatives_ns",
// "rnea_derivatives_ns", "checksum"}; a failure prints {"error": message} and exits with
// status 1.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "pinocchio/algorithm/aba-derivatives.hpp"
#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/rnea-derivatives.hpp"
#include "pinocchio/multibody.hpp"
#include "pinocchio/parsers/urdf.hpp"

namespace {

using CRef = Eigen::Ref<const Eigen::VectorXd>;
constexpr int kStates = 8;

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Median ns per call of `call(i)` over 5 batches of about 0.1 s.
template <typename F>
double ns_per_call(F call) {
  long calib = 0;
  const double start = now();
  while (now() - start < 0.02) {
    for (int k = 0; k < 4; k++) call(calib + k);
    calib += 4;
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

int run(const std::string &urdf, bool floating) {
  pinocchio::Model model;
  if (floating) {
    pinocchio::urdf::buildModel(urdf, pinocchio::JointModelFreeFlyer(), model);
  } else {
    pinocchio::urdf::buildModel(urdf, model);
  }
  pinocchio::Data data(model);
  if (floating) {
    const int iq = model.idx_qs[1];
    for (int k = 0; k < 3; k++) {
      model.lowerPositionLimit[iq + k] = -1.0;
      model.upperPositionLimit[iq + k] = 1.0;
    }
  }
  for (int k = 0; k < model.nq; k++) {
    if (!std::isfinite(model.lowerPositionLimit[k])) model.lowerPositionLimit[k] = -M_PI;
    if (!std::isfinite(model.upperPositionLimit[k])) model.upperPositionLimit[k] = M_PI;
  }
  std::srand(7);
  std::vector<Eigen::VectorXd> q, v, tau;
  for (int s = 0; s < kStates; s++) {
    q.push_back(pinocchio::randomConfiguration(model));
    v.push_back(Eigen::VectorXd::Random(model.nv));
    tau.push_back(Eigen::VectorXd::Random(model.nv));
  }
  double checksum = 0.0;
  const double aba = ns_per_call([&](long i) {
    const int s = static_cast<int>(i % kStates);
    checksum += pinocchio::aba(model, data, CRef(q[s]), CRef(v[s]), CRef(tau[s]))[0];
  });
  const double aba_d = ns_per_call([&](long i) {
    const int s = static_cast<int>(i % kStates);
    pinocchio::computeABADerivatives(model, data, q[s], v[s], tau[s]);
    checksum += data.ddq_dq(0, 0) + data.ddq_dv(0, 0) + data.Minv(0, 0);
  });
  const double rnea_d = ns_per_call([&](long i) {
    const int s = static_cast<int>(i % kStates);
    pinocchio::computeRNEADerivatives(model, data, q[s], v[s], tau[s]);
    checksum += data.dtau_dq(0, 0) + data.dtau_dv(0, 0) + data.M(0, 0);
  });
  std::printf(
      "{\"version\": \"%s\", \"nv\": %d, \"aba_ns\": %.6e, \"aba_derivatives_ns\": %.6e, "
      "\"rnea_derivatives_ns\": %.6e, \"checksum\": %.17e}\n",
      PINOCCHIO_VERSION, model.nv, aba, aba_d, rnea_d, checksum);
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 3) {
    std::printf("{\"error\": \"usage: pinocchio_derivatives_bench URDF FLOATING(0|1)\"}\n");
    return 1;
  }
  try {
    return run(argv[1], std::string(argv[2]) == "1");
  } catch (const std::exception &e) {
    std::string msg = e.what();
    std::replace(msg.begin(), msg.end(), '"', '\'');
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    std::printf("{\"error\": \"%s\"}\n", msg.c_str());
    return 1;
  }
}
