// The benchmark chain as a pinocchio::Model; times crba + nonLinearEffects at the test state.
//
// Usage: pinocchio_chain N REPEATS
// Prints one JSON object: ns per call of crba + nonLinearEffects together (median of REPEATS timed loops, and
// as "fastest" the fastest of 2,000 short batches of about 20 µs, which other jobs can stretch but not shrink),
// and M (symmetrised: crba fills the upper triangle) and nle = C(q, qd) qd + g(q) at the test state.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

volatile double sink;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s N REPEATS\n", argv[0]);
    return 2;
  }
  const int n = std::atoi(argv[1]);
  const int repeats = std::atoi(argv[2]);
  if (n < 1 || repeats < 1) {
    std::fprintf(stderr, "N and REPEATS must be positive\n");
    return 2;
  }

  pinocchio::Model model;
  pinocchio::JointIndex parent = 0;
  double prev_l = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double m = 1.0 + 0.1 * i, l = 0.2 + 0.01 * i;
    const double ixx = 0.02 + 0.002 * i, iyy = 0.01 + 0.001 * i, izz = 0.025 + 0.002 * i;
    // Joint 1 at the world origin, joint i+1 at (0, -2 l_i, 0) in body i; no rotation at rest.
    const pinocchio::SE3 placement(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, -2.0 * prev_l, 0.0));
    const std::string name = "joint" + std::to_string(i);
    pinocchio::JointIndex id;
    if (i % 2 == 1)
      id = model.addJoint(parent, pinocchio::JointModelRZ(), placement, name);
    else
      id = model.addJoint(parent, pinocchio::JointModelRX(), placement, name);
    const Eigen::Matrix3d Ic = Eigen::Vector3d(ixx, iyy, izz).asDiagonal();
    model.appendBodyToJoint(id, pinocchio::Inertia(m, Eigen::Vector3d(0.0, -l, 0.0), Ic), pinocchio::SE3::Identity());
    parent = id;
    prev_l = l;
  }
  model.gravity.linear(Eigen::Vector3d(0.0, -9.81, 0.0));
  model.gravity.angular().setZero();
  pinocchio::Data data(model);

  Eigen::VectorXd q(n), qd(n);
  for (int i = 1; i <= n; ++i) {
    q[i - 1] = std::sin(0.7 * i + 0.3);
    qd[i - 1] = std::cos(1.1 * i);
  }

  auto run = [&](long iters) {
    double acc = 0.0;
    for (long k = 0; k < iters; ++k) {
      pinocchio::crba(model, data, q);
      pinocchio::nonLinearEffects(model, data, q, qd);
      acc += data.M(0, n - 1) + data.nle[n - 1];
    }
    sink = acc;
  };

  // Calibrate the loop length to about 0.2 s, then time REPEATS loops.
  long iters = 64;
  for (;;) {
    const auto t0 = std::chrono::steady_clock::now();
    run(iters);
    const double s = seconds_since(t0);
    if (s > 0.05) {
      iters = std::max(1L, static_cast<long>(iters * 0.2 / s));
      break;
    }
    iters *= 2;
  }
  std::vector<double> ns;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    run(iters);
    ns.push_back(seconds_since(t0) * 1e9 / static_cast<double>(iters));
  }
  double fastest = 1e300;
  const long count = std::max(1L, iters / 10000);
  for (int r = 0; r < 2000; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    run(count);
    fastest = std::min(fastest, seconds_since(t0) * 1e9 / static_cast<double>(count));
  }
  std::vector<double> sorted = ns;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.size() % 2 ? sorted[sorted.size() / 2]
                                          : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);

  pinocchio::crba(model, data, q);
  pinocchio::nonLinearEffects(model, data, q, qd);
  Eigen::MatrixXd M = data.M;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();

  std::printf("{\"n\": %d, \"iters\": %ld, \"ns\": %.6g, \"fastest\": %.6g, \"ns_all\": [", n, iters, median,
              fastest);
  for (int r = 0; r < repeats; ++r) std::printf("%s%.6g", r ? ", " : "", ns[r]);
  std::printf("],\n \"M\": [");
  for (int r = 0; r < n; ++r) {
    std::printf("%s[", r ? ", " : "");
    for (int c = 0; c < n; ++c) std::printf("%s%.17g", c ? ", " : "", M(r, c));
    std::printf("]");
  }
  std::printf("],\n \"nle\": [");
  for (int r = 0; r < n; ++r) std::printf("%s%.17g", r ? ", " : "", data.nle[r]);
  std::printf("]}\n");
  return 0;
}
