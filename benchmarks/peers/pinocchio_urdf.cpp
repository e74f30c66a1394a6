// Times pinocchio::crba + pinocchio::nonLinearEffects on a model loaded from a URDF (models/urdf/*.urdf).
//
// Usage: pinocchio_urdf DESCRIPTION REPEATS [derivatives STATE]
// DESCRIPTION is the Pinocchio model that pinocchio.buildModelFromUrdf made, as plain numbers
// (urdf_pinocchio.py, model_description): the first line is the joint count, then one line per joint:
//   KIND parent ax ay az R00 R01 R02 R10 R11 R12 R20 R21 R22 tx ty tz mass cx cy cz I00 I01 ... I22
// with KIND one of RX RY RZ RU PX PY PZ PU (U: about or along the unaligned axis a), the joint placement in its
// parent (R, t) and the body's inertia (mass, centre of mass, rotational inertia about it) in the joint frame.
// The model is rebuilt here with addJoint and appendBodyToJoint, so every algorithm is compiled from Pinocchio's
// headers at this program's flags, as pinocchio_chain.cpp does; no parser library built at other flags is used.
//
// Prints one JSON object: ns per call of crba + nonLinearEffects together (median of REPEATS timed loops, and the
// fastest of 2,000 short batches of about 20 µs), the
// test state (q_i = lo + (hi - lo)(0.5 + 0.4 sin(0.7 i + 0.3)) inside each joint's limits, qd_i = cos(1.1 i)), and
// M (symmetrised) and nle at that state, which urdf_pinocchio.py compares with Python's Pinocchio.
//
// With `derivatives STATE` it times, at the state in the file STATE (four lines of nv numbers: q, v, a, tau in
// Pinocchio's v order, then the gravity vector), computeRNEADerivatives, computeABADerivatives and computeJointTorqueRegressor, each
// alone (median of REPEATS timed loops, and the fastest of 2,000 short batches), and prints their values for
// derivatives.py to check against ours:
// dtau_dq, dtau_dv, ddq_dq, ddq_dv (row-major), the regressor times the dynamic parameters (which is rnea), and
// rnea itself.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/regressor.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace {

volatile double sink;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool read_model(const char* path, pinocchio::Model& model, std::vector<std::pair<double, double>>& limits) {
  std::ifstream in(path);
  int n = 0;
  if (!(in >> n) || n < 1) return false;
  for (int j = 1; j <= n; ++j) {
    std::string kind;
    int parent;
    double v[28];
    if (!(in >> kind >> parent)) return false;
    for (double& x : v)
      if (!(in >> x)) return false;
    const Eigen::Vector3d axis(v[0], v[1], v[2]);
    Eigen::Matrix3d r;
    r << v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11];
    const pinocchio::SE3 placement(r, Eigen::Vector3d(v[12], v[13], v[14]));
    const std::string name = "joint" + std::to_string(j);
    pinocchio::JointIndex id;
    if (kind == "RX") id = model.addJoint(parent, pinocchio::JointModelRX(), placement, name);
    else if (kind == "RY") id = model.addJoint(parent, pinocchio::JointModelRY(), placement, name);
    else if (kind == "RZ") id = model.addJoint(parent, pinocchio::JointModelRZ(), placement, name);
    else if (kind == "RU") id = model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(axis), placement, name);
    else if (kind == "PX") id = model.addJoint(parent, pinocchio::JointModelPX(), placement, name);
    else if (kind == "PY") id = model.addJoint(parent, pinocchio::JointModelPY(), placement, name);
    else if (kind == "PZ") id = model.addJoint(parent, pinocchio::JointModelPZ(), placement, name);
    else if (kind == "PU") id = model.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(axis), placement, name);
    else return false;
    Eigen::Matrix3d inertia;
    inertia << v[19], v[20], v[21], v[22], v[23], v[24], v[25], v[26], v[27];
    model.appendBodyToJoint(id, pinocchio::Inertia(v[15], Eigen::Vector3d(v[16], v[17], v[18]), inertia),
                            pinocchio::SE3::Identity());
    // Revolute joints: the state stays in [-1, 1]; prismatic ones (the Panda's fingers) in [0.005, 0.035] m.
    limits.emplace_back(kind[0] == 'R' ? std::make_pair(-1.0, 1.0) : std::make_pair(0.005, 0.035));
  }
  return true;
}


// The median ns per call of `f` over REPEATS loops, each calibrated to about 0.2 s (starting from `iters0`
// calls and doubling); `all` gets every loop's figure and `iters` the calls per loop.
template <typename F>
double median_ns(F f, long iters0, int repeats, std::vector<double>& all, long& iters) {
  auto run = [&](long count) {
    double acc = 0.0;
    for (long k = 0; k < count; ++k) acc += f();
    sink = acc;
  };
  iters = iters0;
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
  all.clear();
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    run(iters);
    all.push_back(seconds_since(t0) * 1e9 / static_cast<double>(iters));
  }
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  return sorted.size() % 2 ? sorted[sorted.size() / 2]
                           : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
}

// The fastest ns per call of `f` over 2,000 short batches of about 20 µs each (calls counted from `median_ns`'s
// calibration): on a shared machine the other jobs stretch some batches, never shrink one, so the fastest is the
// cost of the code itself; derivatives.py sets it beside ours, measured the same way.
template <typename F>
double fastest_ns(F f, long iters_per_200ms) {
  const long count = std::max(1L, iters_per_200ms / 10000);
  double best = 1e300, acc = 0.0;
  for (int r = 0; r < 2000; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < count; ++k) acc += f();
    best = std::min(best, seconds_since(t0) * 1e9 / static_cast<double>(count));
  }
  sink = acc;
  return best;
}

void print_list(const char* key, const Eigen::MatrixXd& m, bool last = false) {
  // Row-major, as the Rust side prints its matrices.
  std::printf(" \"%s\": [", key);
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) std::printf("%s%.17g", r || c ? ", " : "", m(r, c));
  std::printf("]%s\n", last ? "" : ",");
}

// The derivatives mode (see the header).
int derivatives(pinocchio::Model& model, pinocchio::Data& data, const char* state_path, int repeats) {
  const int n = model.nv;
  std::ifstream in(state_path);
  Eigen::VectorXd q(n), v(n), a(n), tau(n);
  for (Eigen::VectorXd* x : {&q, &v, &a, &tau})
    for (int i = 0; i < n; ++i)
      if (!(in >> (*x)[i])) {
        std::fprintf(stderr, "cannot read the state %s (four lines of %d numbers, then gravity)\n", state_path, n);
        return 2;
      }
  Eigen::Vector3d gravity;
  for (int i = 0; i < 3; ++i)
    if (!(in >> gravity[i])) {
      std::fprintf(stderr, "cannot read the gravity vector after the state in %s\n", state_path);
      return 2;
    }
  model.gravity.linear(gravity);
  Eigen::MatrixXd dtau_dq = Eigen::MatrixXd::Zero(n, n), dtau_dv = Eigen::MatrixXd::Zero(n, n),
                  dtau_da = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd ddq_dq = Eigen::MatrixXd::Zero(n, n), ddq_dv = Eigen::MatrixXd::Zero(n, n),
                  ddq_dtau = Eigen::MatrixXd::Zero(n, n);
  std::vector<double> all_rnea, all_aba, all_reg;
  long it_rnea = 0, it_aba = 0, it_reg = 0;
  auto rnea_derivatives = [&]() {
    pinocchio::computeRNEADerivatives(model, data, q, v, a, dtau_dq, dtau_dv, dtau_da);
    return dtau_dq(0, n - 1) + dtau_dv(n - 1, 0);
  };
  auto aba_derivatives = [&]() {
    pinocchio::computeABADerivatives(model, data, q, v, tau, ddq_dq, ddq_dv, ddq_dtau);
    return ddq_dq(0, n - 1) + ddq_dv(n - 1, 0);
  };
  auto regressor = [&]() {
    pinocchio::computeJointTorqueRegressor(model, data, q, v, a);
    return data.jointTorqueRegressor(0, 0) + data.jointTorqueRegressor(n - 1, 10 * n - 1);
  };
  const double ns_rnea = median_ns(rnea_derivatives, 16, repeats, all_rnea, it_rnea);
  const double ns_aba = median_ns(aba_derivatives, 16, repeats, all_aba, it_aba);
  const double ns_reg = median_ns(regressor, 16, repeats, all_reg, it_reg);
  const double fast_rnea = fastest_ns(rnea_derivatives, it_rnea);
  const double fast_aba = fastest_ns(aba_derivatives, it_aba);
  const double fast_reg = fastest_ns(regressor, it_reg);
  // The values, computed once more outside the timing.
  pinocchio::computeRNEADerivatives(model, data, q, v, a, dtau_dq, dtau_dv, dtau_da);
  const Eigen::MatrixXd rq = dtau_dq, rv = dtau_dv;
  pinocchio::computeABADerivatives(model, data, q, v, tau, ddq_dq, ddq_dv, ddq_dtau);
  const Eigen::MatrixXd aq = ddq_dq, av = ddq_dv;
  const Eigen::VectorXd qdd = pinocchio::aba(model, data, q, v, tau);
  pinocchio::computeJointTorqueRegressor(model, data, q, v, a);
  Eigen::VectorXd pi(10 * model.njoints - 10);
  for (int j = 1; j < model.njoints; ++j) pi.segment<10>(10 * (j - 1)) = model.inertias[j].toDynamicParameters();
  const Eigen::VectorXd yp = data.jointTorqueRegressor * pi;
  const Eigen::VectorXd rnea = pinocchio::rnea(model, data, q, v, a);
  std::printf("{\"nv\": %d, \"ns_rnea_derivatives\": %.6g, \"ns_aba_derivatives\": %.6g, \"ns_regressor\": %.6g,\n",
              n, ns_rnea, ns_aba, ns_reg);
  std::printf(" \"iters\": [%ld, %ld, %ld],\n", it_rnea, it_aba, it_reg);
  std::printf(" \"fastest_ns\": [%.6g, %.6g, %.6g],\n", fast_rnea, fast_aba, fast_reg);
  print_list("dtau_dq", rq);
  print_list("dtau_dv", rv);
  print_list("ddq_dq", aq);
  print_list("ddq_dv", av);
  print_list("qdd", qdd.transpose());
  print_list("regressor_tau", yp.transpose());
  print_list("rnea", rnea.transpose(), true);
  std::printf("}\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && !(argc == 5 && std::string(argv[3]) == "derivatives")) {
    std::fprintf(stderr, "usage: %s DESCRIPTION REPEATS [derivatives STATE]\n", argv[0]);
    return 2;
  }
  const int repeats = std::atoi(argv[2]);
  pinocchio::Model model;
  std::vector<std::pair<double, double>> limits;
  if (repeats < 1 || !read_model(argv[1], model, limits)) {
    std::fprintf(stderr, "%s: cannot read the model description %s (or REPEATS is not positive)\n", argv[0], argv[1]);
    return 2;
  }
  model.gravity.linear(Eigen::Vector3d(0.0, 0.0, -9.81));
  model.gravity.angular().setZero();
  pinocchio::Data data(model);
  const int n = model.nv;

  Eigen::VectorXd q(n), qd(n);
  for (int i = 1; i <= n; ++i) {
    const double lo = limits[i - 1].first, hi = limits[i - 1].second;
    q[i - 1] = lo + (hi - lo) * (0.5 + 0.4 * std::sin(0.7 * i + 0.3));
    qd[i - 1] = std::cos(1.1 * i);
  }

  if (argc == 5) return derivatives(model, data, argv[4], repeats);

  std::vector<double> ns;
  long iters = 0;
  auto crba_nle = [&]() {
    pinocchio::crba(model, data, q);
    pinocchio::nonLinearEffects(model, data, q, qd);
    return data.M(0, n - 1) + data.nle[n - 1];
  };
  const double median = median_ns(crba_nle, 16, repeats, ns, iters);
  const double fastest = fastest_ns(crba_nle, iters);

  pinocchio::crba(model, data, q);
  pinocchio::nonLinearEffects(model, data, q, qd);
  Eigen::MatrixXd M = data.M;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();

  std::printf("{\"nv\": %d, \"iters\": %ld, \"ns\": %.6g, \"fastest\": %.6g, \"ns_all\": [", n, iters, median,
              fastest);
  for (int r = 0; r < repeats; ++r) std::printf("%s%.6g", r ? ", " : "", ns[r]);
  std::printf("],\n \"q\": [");
  for (int r = 0; r < n; ++r) std::printf("%s%.17g", r ? ", " : "", q[r]);
  std::printf("],\n \"qd\": [");
  for (int r = 0; r < n; ++r) std::printf("%s%.17g", r ? ", " : "", qd[r]);
  std::printf("],\n \"M\": [");
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) std::printf("%s%.17g", r || c ? ", " : "", M(r, c));
  std::printf("],\n \"nle\": [");
  for (int r = 0; r < n; ++r) std::printf("%s%.17g", r ? ", " : "", data.nle[r]);
  std::printf("]}\n");
  return 0;
}
