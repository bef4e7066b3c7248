// Pinocchio timings for the items that `scripts/bench_compare.py` puts next to our criterion ids.
//
//   bench_pinocchio URDF [--tip FRAME] [--lock J1,J2,...] [--batches 11] [--batch-ms 20]
//                        [--warmup-ms 50] [--stats] [--control PARAMS]
//
// Output: lines starting with '#' (model, build, self-checks), then one line per item,
// `name median_ns` (with --stats also: min_ns max_ns calls_per_batch). The figure is the median
// over the batches of the mean time of one call. Every call takes the next of 64 seeded random
// states (q inside the joint limits, qd inside the velocity limits, qdd in [-5, 5], tau inside
// the effort limits). Exit codes: 0 ok, 1 a self-check failed, 2 bad arguments or model.
//
// --control PARAMS (a parameter file that scripts/bench_compare.py writes from a scenario TOML,
// see control_tick.hpp): also the full control ticks of the proposed law (full and lean) and of
// the conventional law, checked against the τ of `hfic tick` on every tick of each state set in
// the file before any timing, then timed as hybrid_tick[_lean][_traj], conventional_tick[_traj].
//
// Built by scripts/bench_compare.py against the Pinocchio wheel from PyPI (see README.md there).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "control_tick.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <random>
#include <string>
#include <vector>

#ifndef HFIC_BENCH_BUILD
#define HFIC_BENCH_BUILD "unknown flags"
#endif

namespace {

namespace pin = pinocchio;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr std::size_t kPool = 64;  // power of two: the state index is `call & (kPool - 1)`

struct Options
{
  std::string urdf;
  std::string tip;
  std::vector<std::string> locked;
  std::string control;
  int batches = 11;
  double batch_ms = 20.0;
  double warmup_ms = 50.0;
  bool stats = false;
};

// An optimisation barrier: the compiler must assume `value` is read, so the work that produced
// it cannot be removed or moved out of the timing loop.
template<typename T>
inline void consume(const T & value)
{
  asm volatile("" : : "r"(&value) : "memory");
}

using Clock = std::chrono::steady_clock;

double elapsed_ns(Clock::time_point from, Clock::time_point to)
{
  return std::chrono::duration<double, std::nano>(to - from).count();
}

// Times `call(i)` for i = 0, 1, 2, ...: a warm-up that also measures the cost of one call, then
// `batches` batches of a fixed number of calls sized to about `batch_ms` each.
class Timer
{
public:
  explicit Timer(const Options & o) : opt_(o) {}

  template<typename Call>
  void run(const char * name, Call && call) const
  {
    std::size_t done = 0;
    const Clock::time_point start = Clock::now();
    double spent = 0.0;
    while (spent < opt_.warmup_ms * 1e6)
    {
      for (int r = 0; r < 8; ++r) call(done++);
      spent = elapsed_ns(start, Clock::now());
    }
    const double per_call = spent / double(done);
    const std::size_t calls = std::max<std::size_t>(8, std::size_t(opt_.batch_ms * 1e6 / per_call));

    std::vector<double> mean(opt_.batches);
    for (int b = 0; b < opt_.batches; ++b)
    {
      const Clock::time_point t0 = Clock::now();
      for (std::size_t i = 0; i < calls; ++i) call(i);
      mean[b] = elapsed_ns(t0, Clock::now()) / double(calls);
    }
    std::vector<double> sorted = mean;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    if (opt_.stats)
      std::printf("%-24s %10.1f %10.1f %10.1f %zu\n", name, median, sorted.front(), sorted.back(),
                  calls);
    else
      std::printf("%-24s %10.1f\n", name, median);
    std::fflush(stdout);
  }

private:
  const Options & opt_;
};

std::vector<std::string> split_commas(const std::string & s)
{
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= s.size())
  {
    const std::size_t end = std::min(s.find(',', begin), s.size());
    if (end > begin) out.push_back(s.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

void usage(const char * argv0)
{
  std::fprintf(stderr,
               "usage: %s URDF [--tip FRAME] [--lock J1,J2,...] [--batches 11] [--batch-ms 20]\n"
               "       [--warmup-ms 50] [--stats] [--control PARAMS]\n",
               argv0);
}

bool parse(int argc, char ** argv, Options & o)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&](const char * flag) -> const char * {
      if (i + 1 >= argc)
      {
        std::fprintf(stderr, "%s needs a value\n", flag);
        return nullptr;
      }
      return argv[++i];
    };
    const char * v = nullptr;
    if (a == "-h" || a == "--help") return false;
    if (a == "--stats") o.stats = true;
    else if (a == "--tip") { if (!(v = value("--tip"))) return false; o.tip = v; }
    else if (a == "--lock") { if (!(v = value("--lock"))) return false; o.locked = split_commas(v); }
    else if (a == "--control") { if (!(v = value("--control"))) return false; o.control = v; }
    else if (a == "--batches") { if (!(v = value("--batches"))) return false; o.batches = std::max(1, std::atoi(v)); }
    else if (a == "--batch-ms") { if (!(v = value("--batch-ms"))) return false; o.batch_ms = std::max(0.1, std::atof(v)); }
    else if (a == "--warmup-ms") { if (!(v = value("--warmup-ms"))) return false; o.warmup_ms = std::max(0.0, std::atof(v)); }
    else if (!a.empty() && a[0] == '-') { std::fprintf(stderr, "unknown option %s\n", a.c_str()); return false; }
    else if (o.urdf.empty()) o.urdf = a;
    else { std::fprintf(stderr, "unexpected argument %s\n", a.c_str()); return false; }
  }
  if (o.urdf.empty()) std::fprintf(stderr, "no URDF given\n");
  return !o.urdf.empty();
}

// A finite interval for sampling: the limit if it is usable, otherwise [-fallback, fallback].
void sample_box(double lo, double hi, double fallback, double cap, double & a, double & b)
{
  if (std::isfinite(lo) && std::isfinite(hi) && hi > lo) { a = std::max(lo, -cap); b = std::min(hi, cap); }
  else { a = -fallback; b = fallback; }
}

struct States
{
  std::vector<VectorXd> q, qd, qdd, tau;
};

States draw_states(const pin::Model & model, unsigned seed)
{
  std::mt19937_64 gen(seed);
  auto uniform = [&gen](double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); };
  const int n = model.nv;
  States s;
  for (std::size_t k = 0; k < kPool; ++k)
  {
    VectorXd q(n), qd(n), qdd(n), tau(n);
    for (int i = 0; i < n; ++i)
    {
      double a, b;
      sample_box(model.lowerPositionLimit[i], model.upperPositionLimit[i], M_PI, 1e300, a, b);
      q[i] = uniform(a, b);
      const double vmax = model.upperVelocityLimit[i];
      sample_box(-vmax, vmax, 1.0, 10.0, a, b);
      qd[i] = uniform(a, b);
      qdd[i] = uniform(-5.0, 5.0);
      const double emax = model.upperEffortLimit[i];
      sample_box(-emax, emax, 10.0, 500.0, a, b);
      tau[i] = uniform(a, b);
    }
    s.q.push_back(q);
    s.qd.push_back(qd);
    s.qdd.push_back(qdd);
    s.tau.push_back(tau);
  }
  return s;
}

// Pinocchio fills only the upper triangle of M and Minv: copy it into the lower one.
void symmetrise(MatrixXd & X)
{
  X.triangularView<Eigen::StrictlyLower>() = X.transpose().triangularView<Eigen::StrictlyLower>();
}

// max |a - b| / max(1, max |b|)
double rel_err(const MatrixXd & a, const MatrixXd & b)
{
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

struct Check
{
  const char * what;
  double worst = 0.0;
  void add(double e) { worst = std::max(worst, std::isfinite(e) ? e : INFINITY); }
};

template<int N>
void time_fixed_llt(const Timer & timer, const MatrixXd & M)
{
  using Fixed = Eigen::Matrix<double, N, N>;
  const Fixed A = M;
  Eigen::LLT<Fixed> llt;
  const std::string name = "llt_eigen_fixed" + std::to_string(N) + "x" + std::to_string(N);
  timer.run(name.c_str(), [&](std::size_t) {
    llt.compute(A);
    consume(llt);
  });
}

// ---- the control ticks of control_tick.hpp: checked against `hfic tick`, then timed ----

class ControlBench
{
public:
  virtual ~ControlBench() = default;
  // every law on every state set from a fresh controller, tick by tick; false if a τ is off
  virtual bool check() = 0;
  virtual void time(const Timer & timer) = 0;
};

constexpr double kTauRtol = 1e-9;  // max_k ‖τ_k − τ_ref,k‖_∞ / ‖τ_ref,k‖_∞ must stay below

template<int N>
class ControlBenchN : public ControlBench
{
  using VecN = Eigen::Matrix<double, N, 1>;
  struct Set
  {
    std::string name;
    std::vector<double> t, f;
    std::vector<VecN> q, qd, tau_ref[2];
  };

public:
  ControlBenchN(const hfic::Params & prm, const pin::Model & model)
  : prm_(prm), model_(model), hyb_(prm.law("hybrid")), conv_(prm.law("conventional"))
  {
    for (const hfic::StateSet & s : prm.sets)
    {
      Set d;
      d.name = s.name;
      d.t = s.t;
      d.f = s.f_meas;
      for (std::size_t k = 0; k < s.t.size(); ++k)
      {
        d.q.push_back(s.q[k]);
        d.qd.push_back(s.qd[k]);
        d.tau_ref[0].push_back(s.tau_ref[0][k]);
        d.tau_ref[1].push_back(s.tau_ref[1][k]);
      }
      sets_.push_back(std::move(d));
    }
  }

  bool check() override
  {
    bool ok = true;
    for (const Set & s : sets_)
    {
      hfic::Proposed<N> full(model_, prm_, hyb_, false), lean(model_, prm_, hyb_, true);
      hfic::Conventional<N> conv(model_, prm_, conv_);
      ok = report(item("hybrid_tick", s), s, worst(full, s, 0)) && ok;
      ok = report(item("hybrid_tick_lean", s), s, worst(lean, s, 0)) && ok;
      ok = report(item("conventional_tick", s), s, worst(conv, s, 1)) && ok;
      work(item("hybrid_tick", s), s, full);
    }
    return ok;
  }

  void time(const Timer & timer) override
  {
    for (const Set & s : sets_)
    {
      for (bool lean : {false, true})
      {
        auto law = std::make_unique<hfic::Proposed<N>>(model_, prm_, hyb_, lean);
        time_law(timer, item(lean ? "hybrid_tick_lean" : "hybrid_tick", s), *law, s);
      }
    }
    for (const Set & s : sets_)
    {
      auto law = std::make_unique<hfic::Conventional<N>>(model_, prm_, conv_);
      time_law(timer, item("conventional_tick", s), *law, s);
    }
  }

private:
  // the item of a state set: `random` times as NAME, any other set as NAME_SET (hybrid_tick_traj)
  static std::string item(const char * name, const Set & s)
  {
    return s.name == "random" ? std::string(name) : std::string(name) + "_" + s.name;
  }

  template<typename Law>
  static double worst(Law & law, const Set & s, int ref)
  {
    VecN tau;
    double w = 0.0;
    for (std::size_t k = 0; k < s.t.size(); ++k)
    {
      if (!law.step(s.t[k], s.q[k], s.qd[k], s.f[k], tau)) return INFINITY;
      const VecN & r = s.tau_ref[ref][k];
      const double e = (tau - r).template lpNorm<Eigen::Infinity>() / r.template lpNorm<Eigen::Infinity>();
      w = std::max(w, std::isfinite(e) ? e : INFINITY);
    }
    return w;
  }

  // the mean iterations of the warm-started loops over a pass through the set (what the
  // timings depend on besides the dynamics)
  static void work(const std::string & name, const Set & s, hfic::Proposed<N> & law)
  {
    VecN tau;
    double pmin = 0, pmax = 0, sweeps = 0;
    for (std::size_t k = 0; k < s.t.size(); ++k)
    {
      law.step(s.t[k], s.q[k], s.qd[k], s.f[k], tau);
      pmin += law.iters_min;
      pmax += law.iters_max;
      sweeps += law.damping.sweeps;
    }
    const double c = double(s.t.size());
    std::printf("# control %-22s %-6s mean per tick (2nd pass): power iterations (lean: "
                "squarings) sigma_min %.1f, sigma_max %.1f; Jacobi sweeps %.1f\n", name.c_str(), s.name.c_str(), pmin / c, pmax / c,
                sweeps / c);
  }

  static bool report(const std::string & name, const Set & s, double e)
  {
    const bool pass = e < kTauRtol;
    std::printf("# check tau %-22s %-6s %4zu ticks: max_k |dtau|_inf/|tau_ref|_inf %.1e %s\n", name.c_str(),
                s.name.c_str(), s.t.size(), e, pass ? "ok" : "FAILED");
    return pass;
  }

  template<typename Law>
  static void time_law(const Timer & timer, const std::string & name, Law & law, const Set & s)
  {
    VecN tau = VecN::Zero();
    const std::size_t count = s.t.size();
    timer.run(name.c_str(), [&](std::size_t i) {
      const std::size_t k = i % count;
      const bool ok = law.step(s.t[k], s.q[k], s.qd[k], s.f[k], tau);
      consume(ok);
      consume(tau);
    });
  }

  const hfic::Params & prm_;
  const pin::Model & model_;
  const hfic::LawParams & hyb_;
  const hfic::LawParams & conv_;
  std::vector<Set> sets_;
};

int run(const Options & opt)
{
  pin::Model urdf_model, model;
  pin::urdf::buildModel(opt.urdf, urdf_model);
  std::vector<pin::JointIndex> lock_ids;
  for (const std::string & name : opt.locked)
  {
    if (!urdf_model.existJointName(name))
    {
      std::fprintf(stderr, "the model has no joint named %s\n", name.c_str());
      return 2;
    }
    lock_ids.push_back(urdf_model.getJointId(name));
  }
  if (lock_ids.empty())
    model = urdf_model;
  else  // locked joints stay at the neutral configuration (0 for revolute and prismatic joints)
    pin::buildReducedModel(urdf_model, lock_ids, pin::neutral(urdf_model), model);
  model.gravity.linear(Eigen::Vector3d(0.0, 0.0, -9.81));
  model.gravity.angular().setZero();
  if (model.nq != model.nv)
  {
    std::fprintf(stderr, "only models with nq == nv are supported (nq=%d nv=%d)\n", model.nq, model.nv);
    return 2;
  }
  const std::string tip = opt.tip.empty() ? model.frames.back().name : opt.tip;
  if (!model.existFrame(tip))
  {
    std::fprintf(stderr, "the model has no frame named %s\n", tip.c_str());
    return 2;
  }
  const pin::FrameIndex tip_id = model.getFrameId(tip);
  const int n = model.nv;
  pin::Data data(model);
  const States s = draw_states(model, 20251213u);
  const VectorXd zero = VectorXd::Zero(n);
  const MatrixXd eye = MatrixXd::Identity(n, n);

  std::printf("# model %s: nq=%d nv=%d, tip %s, %zu joint(s) locked\n", model.name.c_str(), model.nq,
              n, tip.c_str(), lock_ids.size());
  std::printf("# build: %s\n", HFIC_BENCH_BUILD);
  std::printf("# eigen %d.%d.%d, SIMD %s, EIGEN_MAX_ALIGN_BYTES=%d\n", EIGEN_WORLD_VERSION,
              EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, Eigen::SimdInstructionSetsInUse(),
              EIGEN_MAX_ALIGN_BYTES);
  std::printf("# timing: %zu states, warm-up %.0f ms, median of %d batches of ~%.0f ms\n", kPool,
              opt.warmup_ms, opt.batches, opt.batch_ms);

  // ---- the control ticks' scenario (--control): its own model, locked joints at their values ----
  hfic::Params control;
  pin::Model control_model;
  std::unique_ptr<ControlBench> ticks;
  if (!opt.control.empty())
  {
    control = hfic::read_params(opt.control);
    control_model = hfic::scenario_model(control);
    if (control_model.nv != 7 || control_model.nq != 7)
    {
      std::fprintf(stderr, "--control: the control ticks are built for 7 joints (nq=%d nv=%d)\n",
                   control_model.nq, control_model.nv);
      return 2;
    }
    ticks = std::make_unique<ControlBenchN<7>>(control, control_model);
    std::printf("# control ticks: %s, tool %s, null joint %s, %zu state set(s)\n", control.urdf.c_str(),
                control.tool.c_str(), control.null_joints.empty() ? "-" : control.null_joints[0].c_str(),
                control.sets.size());
  }

  // ---- hybrid_step set-up (not timed): the model terms of one force-impedance control tick ----
  pin::Data::Matrix6x J = pin::Data::Matrix6x::Zero(6, n);
  const bool with_step = n >= 6;
  // Z(q_k): n - 6 orthonormal rows spanning the null space of J(q_k), from an SVD.
  std::vector<MatrixXd> Z(kPool);
  for (std::size_t k = 0; with_step && k < kPool; ++k)
  {
    pin::computeFrameJacobian(model, data, s.q[k], tip_id, pin::LOCAL_WORLD_ALIGNED, J);
    const Eigen::JacobiSVD<MatrixXd> svd(J, Eigen::ComputeFullV);
    Z[k] = svd.matrixV().rightCols(n - 6).transpose();
  }
  const Eigen::Vector3d normal = Eigen::Vector3d(-0.3, 0.4, 1.0).normalized();  // contact normal
  Eigen::LLT<MatrixXd, Eigen::Upper> llt(n);
  Eigen::PartialPivLU<MatrixXd> lu(n);
  Eigen::RowVectorXd J_phi(n);
  VectorXd Minv_J_phi(n), Cqd(n);
  MatrixXd S(n, n), S_inv(n, n);
  pin::Motion Jdot_qd = pin::Motion::Zero();
  double Lambda_phi = 0.0;
  auto tick = [&](std::size_t k) {
    const VectorXd & q = s.q[k];
    const VectorXd & qd = s.qd[k];
    pin::forwardKinematics(model, data, q, qd, zero);                           // poses, twists, qdd = 0
    pin::computeJointJacobians(model, data);                                    // from data.oMi
    pin::getFrameJacobian(model, data, tip_id, pin::LOCAL_WORLD_ALIGNED, J);    // J (6 x n)
    Jdot_qd = pin::getFrameClassicalAcceleration(model, data, tip_id, pin::LOCAL_WORLD_ALIGNED);
    pin::crba(model, data, q);                                                  // M, upper triangle
    llt.compute(data.M);                                                        // M = U^T U
    pin::computeCoriolisMatrix(model, data, q, qd);
    Cqd.noalias() = data.C * qd;
    pin::computeGeneralizedGravity(model, data, q);
    J_phi.noalias() = normal.transpose() * J.topRows<3>();                      // n^T J_lin
    Minv_J_phi = llt.solve(J_phi.transpose());
    Lambda_phi = 1.0 / J_phi.dot(Minv_J_phi);                                   // 1 / (J_phi M^-1 J_phi^T)
    S.topRows<6>() = J;                                                         // S = [J; Z]
    S.bottomRows(n - 6) = Z[k];
    lu.compute(S);
    S_inv = lu.inverse();
  };

  // ---- self-checks on every state of the pool, before any timing: a broken build (ABI
  // mismatch, wrong macros) shows up here instead of as plausible-looking timings ----
  Check c_aba{"rnea(aba(tau)) - tau"}, c_minv{"M Minv - I"}, c_chol{"cholesky solve - Minv"},
    c_nle{"C qd + g - rnea(q, qd, 0)"}, c_all{"computeAllTerms - crba, C qd + g"},
    c_lam{"hybrid_step Lambda_phi"}, c_sinv{"hybrid_step S S^-1 - I"};
  for (std::size_t k = 0; k < kPool; ++k)
  {
    const VectorXd & q = s.q[k];
    const VectorXd & qd = s.qd[k];
    const VectorXd qdd = pin::aba(model, data, q, qd, s.tau[k]);
    c_aba.add(rel_err(pin::rnea(model, data, q, qd, qdd), s.tau[k]));

    pin::crba(model, data, q);
    MatrixXd M = data.M;
    symmetrise(M);
    pin::computeMinverse(model, data, q);
    MatrixXd Minv = data.Minv;
    symmetrise(Minv);
    c_minv.add(rel_err(M * Minv, eye));

    data.M = M;
    pin::cholesky::decompose(model, data);
    MatrixXd X = eye;
    pin::cholesky::solve(model, data, X);
    c_chol.add(rel_err(X, Minv));

    const VectorXd bias = pin::rnea(model, data, q, qd, zero);
    const VectorXd Cqd_k = pin::computeCoriolisMatrix(model, data, q, qd) * qd;
    const VectorXd g = pin::computeGeneralizedGravity(model, data, q);
    c_nle.add(rel_err(Cqd_k + g, bias));

    pin::computeAllTerms(model, data, q, qd);
    MatrixXd M_all = data.M;
    symmetrise(M_all);
    c_all.add(std::max(rel_err(M_all, M), rel_err(data.nle, bias)));

    if (with_step)
    {
      tick(k);
      c_lam.add(std::abs(Lambda_phi * J_phi.dot(Minv * J_phi.transpose()) - 1.0));
      c_sinv.add(rel_err(S * S_inv, eye));
    }
  }
  bool ok = true;
  for (const Check * c : {&c_aba, &c_minv, &c_chol, &c_nle, &c_all, &c_lam, &c_sinv})
  {
    if (!with_step && (c == &c_lam || c == &c_sinv)) continue;
    const bool pass = c->worst < 1e-8;
    ok = ok && pass;
    std::printf("# check %-34s worst rel. error %.1e %s\n", c->what, c->worst, pass ? "ok" : "FAILED");
  }
  if (ticks && !ticks->check()) ok = false;
  if (!ok)
  {
    std::printf("# self-checks failed: not timing anything\n");
    std::fflush(stdout);
    return 1;
  }

  // ---- single algorithms ----
  const Timer timer(opt);
  auto at = [](std::size_t call) { return call & (kPool - 1); };

  timer.run("fk_q", [&](std::size_t i) {
    pin::forwardKinematics(model, data, s.q[at(i)]);
    consume(data.oMi);
  });
  timer.run("computeFrameJacobian", [&](std::size_t i) {
    pin::computeFrameJacobian(model, data, s.q[at(i)], tip_id, pin::LOCAL_WORLD_ALIGNED, J);
    consume(J);
  });
  timer.run("rnea", [&](std::size_t i) {
    const std::size_t k = at(i);
    pin::rnea(model, data, s.q[k], s.qd[k], s.qdd[k]);
    consume(data.tau);
  });
  timer.run("crba", [&](std::size_t i) {
    pin::crba(model, data, s.q[at(i)]);
    consume(data.M);
  });
  timer.run("coriolis_matrix", [&](std::size_t i) {
    const std::size_t k = at(i);
    pin::computeCoriolisMatrix(model, data, s.q[k], s.qd[k]);
    consume(data.C);
  });
  timer.run("gravity", [&](std::size_t i) {
    pin::computeGeneralizedGravity(model, data, s.q[at(i)]);
    consume(data.g);
  });
  timer.run("aba", [&](std::size_t i) {
    const std::size_t k = at(i);
    pin::aba(model, data, s.q[k], s.qd[k], s.tau[k]);
    consume(data.ddq);
  });
  timer.run("minverse", [&](std::size_t i) {
    pin::computeMinverse(model, data, s.q[at(i)]);
    consume(data.Minv);
  });
  timer.run("computeAllTerms", [&](std::size_t i) {
    const std::size_t k = at(i);
    pin::computeAllTerms(model, data, s.q[k], s.qd[k]);
    consume(data.M);
    consume(data.nle);
  });

  // ---- factorisations of one fixed M (the values do not change the cost) ----
  pin::crba(model, data, s.q[0]);
  MatrixXd M0 = data.M;
  symmetrise(M0);
  data.M = M0;
  timer.run("pin_cholesky_decompose", [&](std::size_t) {
    pin::cholesky::decompose(model, data);  // reads data.M, writes data.U and data.D
    consume(data.U);
  });
  switch (n)
  {
  case 6: time_fixed_llt<6>(timer, M0); break;
  case 7: time_fixed_llt<7>(timer, M0); break;
  case 9: time_fixed_llt<9>(timer, M0); break;
  default: std::printf("# llt_eigen_fixedNxN skipped: nv=%d is not 6, 7 or 9\n", n); break;
  }

  if (with_step)
    timer.run("hybrid_step", [&](std::size_t i) {
      tick(at(i));
      consume(S_inv);
      consume(Lambda_phi);
      consume(Jdot_qd);
      consume(Cqd);
      consume(data.g);
    });
  else
    std::printf("# hybrid_step skipped: nv=%d < 6\n", n);

  // ---- the full control ticks, each through its state set tick by tick, warm starts carried ----
  if (ticks) ticks->time(timer);
  return 0;
}

}  // namespace

int main(int argc, char ** argv)
{
  Options opt;
  if (!parse(argc, argv, opt))
  {
    usage(argv[0]);
    return 2;
  }
  try
  {
    return run(opt);
  }
  catch (const std::exception & e)
  {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
