// The Pinocchio half of scripts/compare-pinocchio.sh: reads the model file written by
// `cargo run -p flextraj-dynamics --example pinocchio_compare`, builds the same arm in
// Pinocchio (fixed base, and on a free-flyer root carrying the base body), checks that its mass
// matrix and inverse dynamics match flextraj's at the file's state, then times CRBA, the
// floating-base CRBA, RNEA and ABA on the thread's CPU clock (least of 15 rounds, as the Rust
// half does) and prints one line per algorithm: `name nanoseconds_per_call`. For CRBA and ABA
// both of Pinocchio's conventions (LOCAL, WORLD) are timed and the faster one is printed.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace pin = pinocchio;

static std::map<std::string, std::vector<double>> read_records(const char *path) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "cannot read " << path << "\n";
    std::exit(2);
  }
  std::map<std::string, std::vector<double>> records;
  std::string line;
  int joint = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key == "joint") key += std::to_string(joint++);
    double v;
    while (s >> v) records[key].push_back(v);
  }
  return records;
}

static pin::SE3 pose(const std::vector<double> &r, size_t at) {
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = r[at + 3 * i + j];
  return pin::SE3(rot, Eigen::Vector3d(r[at + 9], r[at + 10], r[at + 11]));
}

static pin::Inertia inertia(const std::vector<double> &r, size_t at) {
  Eigen::Matrix3d ic;
  ic << r[at + 4], r[at + 5], r[at + 7], r[at + 5], r[at + 6], r[at + 8], r[at + 7], r[at + 8],
      r[at + 9];
  return pin::Inertia(r[at], Eigen::Vector3d(r[at + 1], r[at + 2], r[at + 3]), ic);
}

// Adds a revolute joint with the specialised model for a unit coordinate axis (as Pinocchio's
// URDF parser does), else the general one.
static pin::JointIndex add_revolute(pin::Model &model, pin::JointIndex parent, const pin::SE3 &x,
                                    const Eigen::Vector3d &axis, const std::string &name) {
  const double tol = 1e-12;
  if ((axis - Eigen::Vector3d::UnitX()).norm() < tol)
    return model.addJoint(parent, pin::JointModelRX(), x, name);
  if ((axis - Eigen::Vector3d::UnitY()).norm() < tol)
    return model.addJoint(parent, pin::JointModelRY(), x, name);
  if ((axis - Eigen::Vector3d::UnitZ()).norm() < tol)
    return model.addJoint(parent, pin::JointModelRZ(), x, name);
  return model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), x, name);
}

static pin::Model build(const std::map<std::string, std::vector<double>> &r, bool floating) {
  pin::Model model;
  const int n = int(r.at("joints")[0]);
  pin::JointIndex root = 0;
  pin::SE3 mount = pin::SE3::Identity();
  if (floating) {
    root = model.addJoint(0, pin::JointModelFreeFlyer(), pin::SE3::Identity(), "base");
    model.appendBodyToJoint(root, inertia(r.at("base"), 0), pin::SE3::Identity());
    mount = pose(r.at("mount"), 0);
  }
  std::vector<pin::JointIndex> ids;
  for (int i = 0; i < n; ++i) {
    const auto &j = r.at("joint" + std::to_string(i));
    const int parent = int(j[0]);
    pin::SE3 origin = pose(j, 1);
    Eigen::Vector3d axis(j[13], j[14], j[15]);
    pin::JointIndex p = parent < 0 ? root : ids[parent];
    if (parent < 0) origin = mount * origin;
    ids.push_back(add_revolute(model, p, origin, axis, "j" + std::to_string(i)));
    model.appendBodyToJoint(ids.back(), inertia(j, 16), pin::SE3::Identity());
  }
  return model;
}

static double cpu_ns() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e9 + double(t.tv_nsec);
}

template <class F> static double time_calls(int calls, F f) {
  double best = std::numeric_limits<double>::infinity();
  for (int round = 0; round < 15; ++round) {
    const double start = cpu_ns();
    for (int k = 0; k < calls; ++k) f();
    best = std::min(best, (cpu_ns() - start) / calls);
  }
  return best;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    std::cerr << "usage: compare MODEL_FILE\n";
    return 2;
  }
  const auto r = read_records(argv[1]);
  const int n = int(r.at("joints")[0]);
  pin::Model fixed = build(r, false), floating = build(r, true);
  // The case study is in orbit: no gravity (Pinocchio's default is 9.81 m/s² down z).
  fixed.gravity.setZero();
  floating.gravity.setZero();
  pin::Data data(fixed), fdata(floating);
  Eigen::VectorXd q(n), qd(n), qdd(n), tau(n);
  for (int i = 0; i < n; ++i) {
    q[i] = r.at("q")[i];
    qd[i] = r.at("qd")[i];
    qdd[i] = r.at("qdd")[i];
    tau[i] = r.at("tau")[i];
  }
  Eigen::VectorXd fq = Eigen::VectorXd::Zero(7 + n);
  fq[6] = 1.0;  // identity quaternion (x, y, z, w)
  fq.tail(n) = q;

  // The same model: mass matrix and inverse dynamics against flextraj's.
  pin::crba(fixed, data, q);
  data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose();
  double m_err = 0.0, m_scale = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m_err = std::max(m_err, std::abs(data.M(i, j) - r.at("crba")[j * n + i]));
      m_scale = std::max(m_scale, std::abs(data.M(i, j)));
    }
  pin::rnea(fixed, data, q, qd, qdd);
  double t_err = 0.0, t_scale = 0.0;
  for (int i = 0; i < n; ++i) {
    t_err = std::max(t_err, std::abs(data.tau[i] - r.at("rnea")[i]));
    t_scale = std::max(t_scale, std::abs(data.tau[i]));
  }
  pin::crba(floating, fdata, fq);
  const double mass_err = std::abs(fdata.M(0, 0) - r.at("system_mass")[0]);
  std::fprintf(stderr,
               "check: mass matrix %.1e relative, RNEA %.1e relative, system mass %.1e kg "
               "(Pinocchio %s)\n",
               m_err / m_scale, t_err / t_scale, mass_err, PINOCCHIO_VERSION);
  if (m_err > 1e-9 * m_scale || t_err > 1e-9 * t_scale || mass_err > 1e-6) {
    std::cerr << "the Pinocchio model differs from flextraj's\n";
    return 1;
  }

  const int calls = 20000;
  volatile double sink = 0.0;
  const double crba_local = time_calls(calls, [&] { sink = pin::crba(fixed, data, q)(0, 0); });
  const double crba_world = time_calls(
      calls, [&] { sink = pin::crba(fixed, data, q, pin::Convention::WORLD)(0, 0); });
  const double fcrba_local =
      time_calls(calls, [&] { sink = pin::crba(floating, fdata, fq)(0, 0); });
  const double fcrba_world = time_calls(
      calls, [&] { sink = pin::crba(floating, fdata, fq, pin::Convention::WORLD)(0, 0); });
  const double rnea = time_calls(calls, [&] { sink = pin::rnea(fixed, data, q, qd, qdd)[0]; });
  const double aba_local =
      time_calls(calls, [&] { sink = pin::aba(fixed, data, q, qd, tau)[0]; });
  const double aba_world = time_calls(
      calls, [&] { sink = pin::aba(fixed, data, q, qd, tau, pin::Convention::WORLD)[0]; });
  std::printf("crba %.1f\nfloating_crba %.1f\nrnea %.1f\naba %.1f\n",
              std::min(crba_local, crba_world), std::min(fcrba_local, fcrba_world), rnea,
              std::min(aba_local, aba_world));
  return 0;
}
