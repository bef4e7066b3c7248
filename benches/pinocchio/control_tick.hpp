// The C++ peer of our control ticks (included by bench_pinocchio.cpp): the proposed law
// (Iskandar et al., RA-L 2023, eq. 14–20) in full and lean form and the conventional law
// (eq. 5–6), on Pinocchio for the dynamics and fixed-size Eigen matrices for everything else,
// all buffers preallocated, no allocation per tick. They port, term by term, what the Rust tick
// computes:
//
//   crates/control/src/{hybrid,force_pi,force_law,task,damping,gains,reference}.rs
//   crates/nullspace/src/{extended,projector,dense}.rs
//   crates/constraints/src/{contact,plane,orientation}.rs
//
// Conventions as in rbd: the tool Jacobian J and its time derivative J̇ in LOCAL_WORLD_ALIGNED
// at the frame origin, spatial [linear; angular]; C the Christoffel-consistent Coriolis matrix
// (Ṁ = C + Cᵀ, Pinocchio's computeCoriolisMatrix). Surfaces: the plane only (the scenarios
// compared here), so ∇²φ = 0, ∂uv/∂p is constant and the desired frame does not rotate (ω_des
// = ω̇_des = 0, W = 0 in task.rs's `desired`).
//
// Every parameter of a law (gains, path, timing, force profile, null joint, yaw, plane placement)
// comes from the scenario TOML through scripts/bench_compare.py, as the parameter file read by
// `read_params`. The only numbers fixed here are the Rust library's own constants, named below.
#pragma once

#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cfloat>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hfic {

namespace pin = pinocchio;

// ------------------------------------------------------------------ the Rust library's constants
// nullspace/src/extended.rs: σ_min(J̄) threshold (ExtendedJacobian::new), power-iteration
// tolerance and iteration cap (update_inverse_and_conditioning).
constexpr double kSigmaThreshold = 1e-6;
constexpr double kPowerRtol = 1e-10;
constexpr int kPowerMaxIter = 200;
// nullspace/src/dense.rs: SPD_RTOL, the smallest Cholesky pivot² relative to the largest.
constexpr double kSpdRtol = 1e-12;
// control/src/damping.rs: ModalDamping::MAX_SWEEPS and its convergence and PSD tolerances.
constexpr int kJacobiMaxSweeps = 30;
constexpr double kJacobiOffTol = 1e-15;
// The current Rust library's cheaper exact forms, used by the lean tick: control/src/damping.rs
// OFF_RTOL (sweeps to 1e-10, then the first-order square root of the remainder) and
// nullspace/src/conditioning.rs (σ_max by repeated squaring: RTOL, MAX_SQUARINGS, FLUSH).
constexpr double kJacobiOffTolFirstOrder = 1e-10;
constexpr double kSquaringRtol = 1e-7;
constexpr int kMaxSquarings = 30;
constexpr double kSquaringFlush = 1e-150;
constexpr double kModalPsdTol = 1e-12;

// ------------------------------------------------------------------ parameters of the scenario

// A function of time given by a kind and its numbers in the order that read_params documents.
struct Spec
{
  std::string kind;
  std::vector<double> v;
};

struct LawParams
{
  std::string name, kind;               // kind: hybrid | conventional
  double k_trans = 0, k_rot = 0, zeta = 0, k_null = 0, d_null = 0;
  double kp = 0, ki = 0, kd = 0, i_limit = 0;
};

struct StateSet
{
  std::string name;
  std::vector<double> t, f_meas;
  std::vector<Eigen::VectorXd> q, qd;
  std::vector<Eigen::VectorXd> tau_ref[2];  // [0] proposed, [1] conventional (hfic tick)
};

struct Params
{
  std::string urdf, tool, plane_placement;
  std::vector<std::pair<std::string, double>> locked;
  std::vector<std::string> null_joints;
  std::vector<double> q0;
  double plane_origin[3] = {0, 0, 0}, plane_rpy[3] = {0, 0, 0};
  double yaw = 0, speed = 1;
  Spec path, timing, force;
  std::vector<LawParams> laws;
  std::vector<StateSet> sets;

  const LawParams & law(const std::string & kind) const
  {
    for (const LawParams & l : laws)
      if (l.kind == kind) return l;
    throw std::runtime_error("the parameter file has no law of kind " + kind);
  }
};

// One state file: a line per tick, `t q[0..n) qd[0..n) f_meas tau_proposed[0..n)
// tau_conventional[0..n)` (the τ of `hfic tick`).
inline void read_states(const std::string & file, int n, StateSet & s)
{
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read the state file " + file);
  std::string line;
  while (std::getline(in, line))
  {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double t, f;
    Eigen::VectorXd q(n), qd(n), th(n), tc(n);
    ls >> t;
    for (int i = 0; i < n; ++i) ls >> q[i];
    for (int i = 0; i < n; ++i) ls >> qd[i];
    ls >> f;
    for (int i = 0; i < n; ++i) ls >> th[i];
    for (int i = 0; i < n; ++i) ls >> tc[i];
    if (!ls) throw std::runtime_error("bad line in " + file + ": " + line.substr(0, 60));
    s.t.push_back(t);
    s.f_meas.push_back(f);
    s.q.push_back(q);
    s.qd.push_back(qd);
    s.tau_ref[0].push_back(th);
    s.tau_ref[1].push_back(tc);
  }
  if (s.t.empty()) throw std::runtime_error("no states in " + file);
}

// The parameter file written by scripts/bench_compare.py from the scenario TOML, one key a line:
//   urdf PATH | tool FRAME | lock JOINT VALUE | null JOINT | q0 Q...
//   plane PLACEMENT OX OY OZ ROLL PITCH YAW      (placement tool_start | world)
//   yaw PSI | speed FACTOR
//   path circle|arc CX CY R PHASE | eight CX CY A B | lissajous CX CY A B RATIO PHASE
//        | line X0 Y0 X1 Y1
//   timing cruise T0 RAMP RATE | quintic T0 DURATION S0 S1 | oscillate T0 RAMP AMPLITUDE PERIOD
//   force constant F | ramp T0 DURATION FROM TO | sine MEAN AMPLITUDE PERIOD
//         | steps TRANSITION T1 F1 T2 F2 ...
//   law NAME KIND K_TRANS K_ROT ZETA K_NULL D_NULL KP KI KD I_LIMIT   (NAME without spaces)
//   states SET FILE N                                                  (N = nv)
inline Params read_params(const std::string & file)
{
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read the parameter file " + file);
  Params p;
  std::string line;
  auto numbers = [](std::istringstream & ls) {
    std::vector<double> v;
    double x;
    while (ls >> x) v.push_back(x);
    return v;
  };
  while (std::getline(in, line))
  {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "urdf") ls >> p.urdf;
    else if (key == "tool") ls >> p.tool;
    else if (key == "lock") { std::string j; double v; ls >> j >> v; p.locked.emplace_back(j, v); }
    else if (key == "null") { std::string j; ls >> j; p.null_joints.push_back(j); }
    else if (key == "q0") p.q0 = numbers(ls);
    else if (key == "plane")
    {
      ls >> p.plane_placement;
      for (double & x : p.plane_origin) ls >> x;
      for (double & x : p.plane_rpy) ls >> x;
    }
    else if (key == "yaw") ls >> p.yaw;
    else if (key == "speed") ls >> p.speed;
    else if (key == "path" || key == "timing" || key == "force")
    {
      Spec & s = key == "path" ? p.path : key == "timing" ? p.timing : p.force;
      ls >> s.kind;
      s.v = numbers(ls);
    }
    else if (key == "law")
    {
      LawParams l;
      ls >> l.name >> l.kind >> l.k_trans >> l.k_rot >> l.zeta >> l.k_null >> l.d_null >> l.kp >> l.ki
        >> l.kd >> l.i_limit;
      p.laws.push_back(l);
    }
    else if (key == "states")
    {
      StateSet s;
      std::string f;
      int n = 0;
      ls >> s.name >> f >> n;
      if (!ls || n <= 0) throw std::runtime_error("bad states line: " + line);
      read_states(f, n, s);
      p.sets.push_back(std::move(s));
      continue;
    }
    else throw std::runtime_error("unknown key in " + file + ": " + key);
    if (!ls && !ls.eof()) throw std::runtime_error("bad line in " + file + ": " + line);
  }
  return p;
}

// ------------------------------------------------------------------ reference (reference.rs)

struct Scalar3
{
  double x = 0, dx = 0, ddx = 0;
};

struct Point3
{
  double x[2] = {0, 0}, dx[2] = {0, 0}, ddx[2] = {0, 0};
};

inline Scalar3 smoothstep(double tau)
{
  if (tau <= 0.0) return {0.0, 0.0, 0.0};
  if (tau >= 1.0) return {1.0, 0.0, 0.0};
  const double t2 = tau * tau;
  return {t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - tau) * (1.0 - tau),
          60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)};
}

// TimeScaling::eval, with build.rs's scale_speed applied (the path-speed factor).
inline Scalar3 timing_eval(const Spec & s, double speed, double t)
{
  const std::vector<double> & v = s.v;
  if (s.kind == "quintic")
  {
    const double t0 = v[0], duration = v[1] / speed, s0 = v[2], s1 = v[3];
    const double d = std::max(duration, DBL_MIN);
    const Scalar3 sg = smoothstep((t - t0) / d);
    const double ds = s1 - s0;
    return {s0 + ds * sg.x, ds * sg.dx / d, ds * sg.ddx / (d * d)};
  }
  if (s.kind == "cruise")
  {
    const double t0 = v[0], ramp = v[1], rate = v[2] * speed;
    const double tr = t - t0;
    if (tr <= 0.0) return {};
    const double r = std::max(ramp, DBL_MIN);
    if (tr < r)
    {
      const double tau = tr / r;
      const Scalar3 sg = smoothstep(tau);
      const double integral = std::pow(tau, 4) * (2.5 - 3.0 * tau + tau * tau);
      return {rate * r * integral, rate * sg.x, rate * sg.dx / r};
    }
    return {rate * (0.5 * r + (tr - r)), rate, 0.0};
  }
  if (s.kind == "oscillate")
  {
    const double t0 = v[0], ramp = v[1], amplitude = v[2], period = v[3] / speed;
    const double tr = t - t0;
    if (tr <= 0.0) return {};
    const double r = std::max(ramp, DBL_MIN);
    const double w = 2.0 * M_PI / period;
    const Scalar3 env = smoothstep(tr / r);
    const double e = env.x, de = env.dx / r, dde = env.ddx / (r * r);
    const double sn = std::sin(w * tr), cs = std::cos(w * tr);
    return {amplitude * e * sn, amplitude * (de * sn + e * w * cs),
            amplitude * (dde * sn + 2.0 * de * w * cs - e * w * w * sn)};
  }
  throw std::runtime_error("unknown timing " + s.kind);
}

// Path::eval: p(s), p'(s), p''(s).
inline void path_eval(const Spec & s, double a, double p[2], double dp[2], double ddp[2])
{
  const std::vector<double> & v = s.v;
  if (s.kind == "circle" || s.kind == "arc")
  {
    const double sn = std::sin(a + v[3]), cs = std::cos(a + v[3]), r = v[2];
    p[0] = v[0] + r * cs; p[1] = v[1] + r * sn;
    dp[0] = -r * sn; dp[1] = r * cs;
    ddp[0] = -r * cs; ddp[1] = -r * sn;
  }
  else if (s.kind == "eight")
  {
    const double sn = std::sin(a), cs = std::cos(a), s2 = std::sin(2 * a), c2 = std::cos(2 * a);
    p[0] = v[0] + v[2] * sn; p[1] = v[1] + 0.5 * v[3] * s2;
    dp[0] = v[2] * cs; dp[1] = v[3] * c2;
    ddp[0] = -v[2] * sn; ddp[1] = -2.0 * v[3] * s2;
  }
  else if (s.kind == "lissajous")
  {
    const double w = v[4];
    const double s1 = std::sin(a + v[5]), c1 = std::cos(a + v[5]), s2 = std::sin(w * a), c2 = std::cos(w * a);
    p[0] = v[0] + v[2] * s1; p[1] = v[1] + v[3] * s2;
    dp[0] = v[2] * c1; dp[1] = v[3] * w * c2;
    ddp[0] = -v[2] * s1; ddp[1] = -v[3] * w * w * s2;
  }
  else if (s.kind == "line")
  {
    const double d0 = v[2] - v[0], d1 = v[3] - v[1];
    p[0] = v[0] + a * d0; p[1] = v[1] + a * d1;
    dp[0] = d0; dp[1] = d1;
    ddp[0] = 0; ddp[1] = 0;
  }
  else throw std::runtime_error("unknown path " + s.kind);
}

// SurfaceTrajectory::eval.
inline Point3 trajectory_eval(const Params & prm, double t)
{
  const Scalar3 s = timing_eval(prm.timing, prm.speed, t);
  double p[2], dp[2], ddp[2];
  path_eval(prm.path, s.x, p, dp, ddp);
  Point3 out;
  for (int k = 0; k < 2; ++k)
  {
    out.x[k] = p[k];
    out.dx[k] = dp[k] * s.dx;
    out.ddx[k] = ddp[k] * s.dx * s.dx + dp[k] * s.ddx;
  }
  return out;
}

// ForceProfile::eval(t).x.
inline double force_eval(const Spec & f, double t)
{
  const std::vector<double> & v = f.v;
  if (f.kind == "constant") return v[0];
  if (f.kind == "ramp")
  {
    const double d = std::max(v[1], DBL_MIN);
    return v[2] + (v[3] - v[2]) * smoothstep((t - v[0]) / d).x;
  }
  if (f.kind == "sine") return v[0] + v[1] * std::sin(2.0 * M_PI / v[2] * t);
  if (f.kind == "steps")
  {
    const double d = std::max(v[0], DBL_MIN);
    const std::size_t levels = (v.size() - 1) / 2;
    double x = levels ? v[2] : 0.0;
    for (std::size_t i = 1; i < levels; ++i)
      x += (v[2 + 2 * i] - v[2 * i]) * smoothstep((t - v[1 + 2 * i]) / d).x;
    return x;
  }
  throw std::runtime_error("unknown force profile " + f.kind);
}

// ------------------------------------------------------------------ force loop (gains.rs)

struct ForceLoop
{
  double integral = 0.0, last_t = 0.0, last_e = 0.0;
  bool has_last = false;

  double update(const LawParams & g, double t, double err)
  {
    double dt = 0.0, derr = 0.0;
    if (has_last && t > last_t)
    {
      dt = t - last_t;
      derr = (err - last_e) / dt;
    }
    has_last = true;
    last_t = t;
    last_e = err;
    integral += err * dt;
    if (g.ki > 0.0)
    {
      const double lim = g.i_limit / g.ki;
      integral = std::min(std::max(integral, -lim), lim);
    }
    return -g.kp * err - g.kd * derr - g.ki * integral;
  }
};

// force_law::feedback: the PI(D) on the measured pressing force, 0 with all gains zero.
inline double force_feedback(ForceLoop & loop, const LawParams & g, double t, double f_meas, double f_des)
{
  const bool active = g.kp != 0.0 || g.ki != 0.0 || g.kd != 0.0;
  return active ? loop.update(g, t, f_meas - f_des) : 0.0;
}

// ------------------------------------------------------------------ modal damping (damping.rs)

// D = 2 L V diag(ζ √k₀) Vᵀ Lᵀ for Λ = L Lᵀ, L⁻¹ K L⁻ᵀ = V K₀ Vᵀ by cyclic Jacobi warm-started
// from the last call's V (re-orthonormalised by modified Gram–Schmidt first).
template<int K>
struct ModalDamping
{
  using Mat = Eigen::Matrix<double, K, K>;
  Mat V = Mat::Identity();
  int sweeps = 0;  // Jacobi sweeps of the last call (a diagnostic)
  // false: sweep B to kJacobiOffTol and use diag(√k₀) (the Rust design at the time of the port);
  // true: round-robin sweeps to kJacobiOffTolFirstOrder and the first-order off-diagonal term of
  // B^{1/2} (the current Rust design)
  bool first_order = false;

  bool compute(const Mat & lambda, const Mat & stiff, double zeta, Mat & D)
  {
    const Mat ls = 0.5 * (lambda + lambda.transpose());
    const Eigen::LLT<Mat> llt(ls);
    if (llt.info() != Eigen::Success) return false;
    const Mat L = llt.matrixL();
    const Mat Linv = llt.matrixL().solve(Mat::Identity());
    const Mat a0 = Linv * stiff * Linv.transpose();
    const Mat a = 0.5 * (a0 + a0.transpose());
    if (!a.allFinite()) return false;
    orthonormalize();
    Mat b = V.transpose() * a * V;
    const double scale = std::max(a.norm(), DBL_MIN);
    for (sweeps = 0; sweeps < kJacobiMaxSweeps; ++sweeps)
    {
      double off = 0.0;
      for (int i = 0; i < K; ++i)
        for (int j = 0; j < i; ++j) off += b(i, j) * b(i, j);
      if (std::sqrt(off) <= (first_order ? kJacobiOffTolFirstOrder : kJacobiOffTol) * scale) break;
      if (first_order) sweep_round_robin(b);
      else
        for (int p = 0; p < K; ++p)
          for (int q = p + 1; q < K; ++q) rotate(b, p, q);
    }
    Mat root = Mat::Zero();
    for (int i = 0; i < K; ++i)
    {
      const double k0 = b(i, i);
      if (std::isnan(k0) || k0 < -kModalPsdTol * scale) return false;
      root(i, i) = std::sqrt(std::max(k0, 0.0));
    }
    if (first_order)
      for (int i = 0; i < K; ++i)
        for (int j = 0; j < i; ++j)
        {
          const double sum = root(i, i) + root(j, j);
          const double e = sum > 0.0 ? 0.5 * (b(i, j) + b(j, i)) / sum : 0.0;
          root(i, j) = e;
          root(j, i) = e;
        }
    const Mat lv = L * V;
    const Mat d = lv * root * lv.transpose();
    D = zeta * (d + d.transpose());  // 2ζ · the symmetric part
    return true;
  }

  // damping.rs's sweep: the round-robin order, a round's disjoint rotations computed first
  void sweep_round_robin(Mat & b)
  {
    constexpr int m = K + K % 2;
    for (int round = 0; round < m - 1; ++round)
    {
      int ps[K], qs[K], count = 0;
      double cs[K], ss[K];
      for (int k = 0; k < m / 2; ++k)
      {
        const int x = k == 0 ? round : (round + k) % (m - 1);
        const int y = k == 0 ? m - 1 : (round + m - 1 - k) % (m - 1);
        const int p = std::min(x, y), q = std::max(x, y);
        if (q < K && rotation(b, p, q, cs[count], ss[count]))
        {
          ps[count] = p;
          qs[count] = q;
          ++count;
        }
      }
      for (int i = 0; i < count; ++i) apply(b, ps[i], qs[i], cs[i], ss[i]);
    }
  }

  static bool rotation(const Mat & b, int p, int q, double & c, double & s)
  {
    const double bpq = b(p, q);
    if (bpq == 0.0) return false;
    const double tau = (b(q, q) - b(p, p)) / (2.0 * bpq);
    const double t = std::copysign(1.0, tau) / (std::abs(tau) + std::sqrt(1.0 + tau * tau));
    c = 1.0 / std::sqrt(1.0 + t * t);
    s = t * c;
    return true;
  }

  void rotate(Mat & b, int p, int q)
  {
    double c, s;
    if (rotation(b, p, q, c, s)) apply(b, p, q, c, s);
  }

  void apply(Mat & b, int p, int q, double c, double s)
  {
    for (int r = 0; r < K; ++r)
    {
      const double brp = b(r, p), brq = b(r, q);
      b(r, p) = c * brp - s * brq;
      b(r, q) = s * brp + c * brq;
    }
    for (int r = 0; r < K; ++r)
    {
      const double bpr = b(p, r), bqr = b(q, r);
      b(p, r) = c * bpr - s * bqr;
      b(q, r) = s * bpr + c * bqr;
    }
    for (int r = 0; r < K; ++r)
    {
      const double vrp = V(r, p), vrq = V(r, q);
      V(r, p) = c * vrp - s * vrq;
      V(r, q) = s * vrp + c * vrq;
    }
  }

  void orthonormalize()
  {
    for (int j = 0; j < K; ++j)
    {
      for (int i = 0; i < j; ++i) V.col(j) -= V.col(i) * V.col(i).dot(V.col(j));
      const double nrm = V.col(j).norm();
      if (std::isfinite(nrm) && nrm > 1e-8) V.col(j) /= nrm;
      else
      {
        V.setIdentity();
        return;
      }
    }
  }
};

// ------------------------------------------------------------------ dense helpers (dense.rs)

// σ_max(a) by power iteration on aᵀa from the unit vector v (kept for the next call); the
// iterations it took into `iters` (a diagnostic).
template<int N>
double power_sigma_max(const Eigen::Matrix<double, N, N> & a, Eigen::Matrix<double, N, 1> & v,
                       Eigen::Matrix<double, N, 1> & w, int & iters)
{
  const double norm = v.norm();
  if (!(std::isfinite(norm) && norm > 0.0)) v.setConstant(1.0 / std::sqrt(double(N)));
  else v /= norm;
  double sigma = 0.0;
  for (int it = 1; it <= kPowerMaxIter; ++it)
  {
    iters = it;
    w.noalias() = a * v;
    const double s = w.norm();
    v.noalias() = a.transpose() * w;
    const double nv = v.norm();
    if (!(std::isfinite(s) && std::isfinite(nv) && nv > 0.0)) return s;
    v /= nv;
    if (std::abs(s - sigma) <= kPowerRtol * s) return s;
    sigma = s;
  }
  return sigma;
}

// σ_max(a) by repeated squaring of B = a aᵀ (conditioning.rs): X = B^m / tr(B^m), ρ = ⟨X, B⟩,
// m doubled until ρ changes by less than kSquaringRtol; the squarings into `squarings`.
template<int N>
double squaring_sigma_max(const Eigen::Matrix<double, N, N> & a, Eigen::Matrix<double, N, N> & B,
                          Eigen::Matrix<double, N, N> & X, Eigen::Matrix<double, N, N> & Y, int & squarings)
{
  squarings = 0;
  B.noalias() = a * a.transpose();
  const double tb = B.trace();
  if (!(std::isfinite(tb) && tb > 0.0)) return std::sqrt(tb);
  X = B / tb;
  double rho = X.cwiseProduct(B).sum();
  for (int k = 0; k < kMaxSquarings; ++k)
  {
    Y.noalias() = X * X;  // X is symmetric: X Xᵀ = X²
    X = Y / Y.trace();
    X = (X.array().abs() < kSquaringFlush).select(0.0, X);
    ++squarings;
    const double next = X.cwiseProduct(B).sum();
    const bool converged = std::abs(next - rho) <= kSquaringRtol * next;
    rho = next;
    if (converged || !std::isfinite(rho)) break;
  }
  return std::sqrt(std::max(rho, 0.0));
}

// Inverse of an SPD matrix by Cholesky with dense.rs's pivot-ratio test (false: singular).
template<int K>
bool spd_inverse(const Eigen::Matrix<double, K, K> & a, Eigen::LLT<Eigen::Matrix<double, K, K>> & llt,
                 Eigen::Matrix<double, K, K> & out)
{
  llt.compute(a);
  if (llt.info() != Eigen::Success) return false;
  const auto d = llt.matrixLLT().diagonal();
  const double lo = d.minCoeff(), hi = d.maxCoeff();
  if (!(lo > 0.0) || lo * lo < kSpdRtol * hi * hi) return false;
  out.setIdentity();
  llt.solveInPlace(out);
  return true;
}

// ------------------------------------------------------------------ the contact task (task.rs)

// What every law reads at a tick: the dynamics from Pinocchio, the tool kinematics and the
// plane contact (contact.rs's `fill` for ∇²φ = 0), the free errors and F_des.
template<int N>
struct Task
{
  static constexpr int P = N - 6;
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  using RowN = Eigen::Matrix<double, 1, N>;
  using Mat6N = Eigen::Matrix<double, 6, N>;
  using Mat5N = Eigen::Matrix<double, 5, N>;
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;

  const pin::Model & model;
  pin::Data data;
  const Params & prm;
  pin::FrameIndex tool;
  int null_idx[P > 0 ? P : 1];
  // the plane (plane.rs): placement R_s, t_s; n = R_s e_z, t_u = R_s e_x, t_v = R_s e_y
  Eigen::Matrix3d plane_R;
  Eigen::Vector3d plane_t;
  Eigen::Matrix3d r_des;  // desired tool rotation (constant on a plane)
  // q_v,d: the null joints' posture at the first tick (ContactTask::update)
  Eigen::Matrix<double, P, 1> q_null_des;
  bool have_null_des = false;

  // per tick
  MatN M, Minv, C;
  VecN g, cqd;
  Mat6N J, dJ;
  RowN J_phi, J_phi_dot;
  Mat5N J_x, J_x_dot;
  double j_phi_dot_qd = 0, f_des = 0;
  Vec5 x_err, xd_err, xd_des, xdd_des;

  Task(const pin::Model & m, const Params & p) : model(m), data(m), prm(p)
  {
    if (!model.existFrame(p.tool)) throw std::runtime_error("no frame " + p.tool);
    tool = model.getFrameId(p.tool);
    if (int(p.null_joints.size()) != P) throw std::runtime_error("need n - 6 null joints");
    for (int i = 0; i < P; ++i)
    {
      if (!model.existJointName(p.null_joints[i])) throw std::runtime_error("no joint " + p.null_joints[i]);
      null_idx[i] = model.joints[model.getJointId(p.null_joints[i])].idx_v();
    }
    place_plane();
    const double s = std::sin(prm.yaw), c = std::cos(prm.yaw);
    const Eigen::Vector3d z = -plane_R.col(2);
    const Eigen::Vector3d x = plane_R.col(0) * c + plane_R.col(1) * s;
    r_des.col(0) = x;
    r_des.col(1) = z.cross(x);
    r_des.col(2) = z;
    M.setZero();
    Minv.setZero();
    C.setZero();
    J.setZero();
    dJ.setZero();
  }

  // build.rs: the tool-start frame (x = tool x, z = −tool z, origin at the tool point at q0)
  // composed with the scenario's origin and rpy; or the world placement.
  void place_plane()
  {
    Eigen::Matrix3d rpy;
    rpy = Eigen::AngleAxisd(prm.plane_rpy[2], Eigen::Vector3d::UnitZ())
          * Eigen::AngleAxisd(prm.plane_rpy[1], Eigen::Vector3d::UnitY())
          * Eigen::AngleAxisd(prm.plane_rpy[0], Eigen::Vector3d::UnitX());
    const Eigen::Vector3d origin(prm.plane_origin[0], prm.plane_origin[1], prm.plane_origin[2]);
    if (prm.plane_placement == "world")
    {
      plane_R = rpy;
      plane_t = origin;
      return;
    }
    if (prm.plane_placement != "tool_start") throw std::runtime_error("unknown placement " + prm.plane_placement);
    if (int(prm.q0.size()) != model.nq) throw std::runtime_error("q0 has the wrong size");
    const Eigen::VectorXd q0 = Eigen::Map<const Eigen::VectorXd>(prm.q0.data(), model.nq);
    pin::forwardKinematics(model, data, q0);
    const pin::SE3 x0 = pin::updateFramePlacement(model, data, tool);
    const Eigen::Vector3d xt = x0.rotation().col(0);
    const Eigen::Vector3d n = -x0.rotation().col(2);
    Eigen::Matrix3d f0;
    f0.col(0) = xt;
    f0.col(1) = n.cross(xt);
    f0.col(2) = n;
    plane_R = f0 * rpy;
    plane_t = x0.translation() + f0 * origin;
  }

  // the dynamics and kinematics the proposed law reads: M, M⁻¹ (Pinocchio's sparse Cholesky),
  // C, g, C q̇ and the tool's J, J̇ (LWA)
  void dynamics_full(const VecN & q, const VecN & qd)
  {
    pin::crba(model, data, q, pin::Convention::LOCAL);                  // M, upper triangle
    pin::cholesky::decompose(model, data);                              // M = U D Uᵀ
    pin::cholesky::computeMinv(model, data, Minv);                     // full M⁻¹
    M = data.M.template selfadjointView<Eigen::Upper>();
    pin::computeCoriolisMatrix(model, data, q, qd);                     // C; oMi, ov, J, J̇ (world)
    C = data.C;
    cqd.noalias() = C * qd;
    pin::computeGeneralizedGravity(model, data, q);
    g = data.g;
    pin::getFrameJacobian(model, data, tool, pin::LOCAL_WORLD_ALIGNED, J);
    pin::getFrameJacobianTimeVariation(model, data, tool, pin::LOCAL_WORLD_ALIGNED, dJ);  // and oMf
  }

  // the conventional law's: M, M⁻¹, g and the tool's J (no C, no J̇)
  void dynamics_static(const VecN & q)
  {
    pin::crba(model, data, q, pin::Convention::WORLD);                  // M; oMi and J as well
    pin::cholesky::decompose(model, data);
    pin::cholesky::computeMinv(model, data, Minv);                     // full M⁻¹
    pin::computeGeneralizedGravity(model, data, q);
    g = data.g;
    pin::getFrameJacobian(model, data, tool, pin::LOCAL_WORLD_ALIGNED, J);
    pin::updateFramePlacement(model, data, tool);                       // data.oMf[tool]
  }

  // contact.rs `fill` on the plane, then task.rs `desired` and `free_errors` and F_des;
  // `with_rates`: J̇_Φ, J̇_x, J̇_Φ q̇ too (the proposed law)
  void contact(double t, const VecN & q, const VecN & qd, bool with_rates)
  {
    if (!have_null_des)
    {
      for (int i = 0; i < P; ++i) q_null_des[i] = q[null_idx[i]];
      have_null_des = true;
    }
    const pin::SE3 & x = data.oMf[tool];  // set by dynamics_*
    const Eigen::Vector3d n = plane_R.col(2), tu = plane_R.col(0), tv = plane_R.col(1);
    const Eigen::Vector3d pl = plane_R.transpose() * (x.translation() - plane_t);
    J_phi.noalias() = n.transpose() * J.template topRows<3>();
    J_x.row(0).noalias() = tu.transpose() * J.template topRows<3>();
    J_x.row(1).noalias() = tv.transpose() * J.template topRows<3>();
    J_x.template bottomRows<3>() = J.template bottomRows<3>();
    if (with_rates)
    {
      J_phi_dot.noalias() = n.transpose() * dJ.template topRows<3>();
      J_x_dot.row(0).noalias() = tu.transpose() * dJ.template topRows<3>();
      J_x_dot.row(1).noalias() = tv.transpose() * dJ.template topRows<3>();
      J_x_dot.template bottomRows<3>() = dJ.template bottomRows<3>();
      j_phi_dot_qd = J_phi_dot.dot(qd);  // nᵀ J̇_p q̇ (+ ṗᵀ ∇²φ ṗ = 0)
    }
    // orientation.rs: e_o = 2 sgn(η) ε of the quaternion of R R_desᵀ
    const Eigen::Matrix3d rel = x.rotation() * r_des.transpose();
    const Eigen::Quaterniond quat(rel);
    const Eigen::Vector3d e_o = (quat.w() < 0.0 ? -2.0 : 2.0) * quat.vec();
    // desired motion and free errors (ω_des = ω̇_des = 0 on a plane)
    const Point3 xr = trajectory_eval(prm, t);
    const Vec5 xdot = J_x * qd;
    x_err << pl.x() - xr.x[0], pl.y() - xr.x[1], e_o;
    xd_err << xdot[0] - xr.dx[0], xdot[1] - xr.dx[1], xdot[2], xdot[3], xdot[4];
    xd_des << xr.dx[0], xr.dx[1], 0.0, 0.0, 0.0;
    xdd_des << xr.ddx[0], xr.ddx[1], 0.0, 0.0, 0.0;
    f_des = force_eval(prm.force, t);
  }

  // q_v − q_v,d of null joint i
  double null_error(const VecN & q, int i) const { return q[null_idx[i]] - q_null_des[i]; }
};

inline Eigen::Matrix<double, 5, 5> free_stiffness(const LawParams & g)
{
  Eigen::Matrix<double, 5, 1> d;
  d << g.k_trans, g.k_trans, g.k_rot, g.k_rot, g.k_rot;
  return d.asDiagonal();
}

// ------------------------------------------------------------------ the proposed law (hybrid.rs)

// The proposed law's tick. `lean == false`: extended.rs as it is (J̄ = [J_Φ; J_x; J_v], A = J̄⁻¹
// by LU, Ȧ = −A J̄̇ A with J̇_v analytic, M̄ = AᵀMA, C̄ = AᵀMȦ + AᵀCA). `lean == true`: the
// same τ through dynamic consistency (J M⁻¹ J_vᵀ = 0): M_x and C_x are the free blocks of Λ and
// Λ (J M⁻¹ C − J̇) J^{M+}, A = [J^{M+}, M⁻¹J_vᵀ (J_v M⁻¹ J_vᵀ)⁻¹] without an LU (for the
// conditioning check only), no J̇_v, Ȧ, M̄ or C̄; and the current Rust library's cheaper exact
// forms: σ_min by repeated squaring (no σ_max per tick), the damping swept to 1e-10 with the
// first-order square root. The full tick keeps the warm-started power iterations and the
// damping swept to 1e-15, as the Rust tick was when this peer was written (issue #24's baseline).
// The same algorithms as the Rust tick of today: the lean one.
template<int N>
struct Proposed
{
  using T = Task<N>;
  static constexpr int P = T::P;
  using MatN = typename T::MatN;
  using VecN = typename T::VecN;
  using RowN = typename T::RowN;
  using Mat6N = typename T::Mat6N;
  using Mat5N = typename T::Mat5N;
  using Mat5 = typename T::Mat5;
  using Vec5 = typename T::Vec5;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using MatN6 = Eigen::Matrix<double, N, 6>;
  using MatPN = Eigen::Matrix<double, P, N>;
  using MatNP = Eigen::Matrix<double, N, P>;
  using MatP6 = Eigen::Matrix<double, P, 6>;
  using MatP = Eigen::Matrix<double, P, P>;
  using VecP = Eigen::Matrix<double, P, 1>;

  T task;
  const LawParams & gains;
  const bool lean;
  Mat5 K_x;
  ModalDamping<5> damping;
  ForceLoop pi;

  // extended.rs (full) and its lean replacement
  Mat6N Jt, Jt_dot, JMinv;
  Mat6 JMinvJt, Lambda, Lambda_dot, ild;
  Eigen::LLT<Mat6> llt6;
  MatN6 Jmp;
  MatN Nv, Jbar, Jbar_dot, A, A_dot, Mdot, JbdA, MA, Mbar, CA, Cbar;
  MatPN J_v, J_v_dot, j2_minv, j2_minv_mdot;
  MatP6 j2_dminv_jt, j2_minv_jt, j2_d_jmplus;
  Eigen::PartialPivLU<MatN> lu;
  VecN dir_min, dir_max, t_n;
  double sigma_min = 0, sigma_max = 0, lambda_phi = 0;
  int iters_min = 0, iters_max = 0;  // power iterations (lean: squarings) of the last tick (a diagnostic)
  // lean only
  MatN sqB, sqX, sqY;
  MatNP Minv_Jvt;
  MatP S;
  Mat6N B6;
  Eigen::Matrix<double, 6, 5> BJmp;
  // the law
  Mat5 m_x, c_x, D_x;
  Vec5 f_x;
  VecP f_v;
  VecN t_xv, w;
  double pressing = 0;

  Proposed(const pin::Model & m, const Params & p, const LawParams & l, bool lean_)
  : task(m, p), gains(l), lean(lean_), K_x(free_stiffness(l))
  {
    damping.first_order = lean;
    dir_min.setZero();
    dir_max.setZero();
    Jbar.setZero();
    A.setZero();
  }

  // point-contact Λ_Φ = 1/(J_Φ M⁻¹ J_Φᵀ) with extended.rs's relative positivity test
  bool set_lambda_phi(double inv_lambda)
  {
    const double scale = task.Minv.diagonal().maxCoeff() * task.J_phi.squaredNorm();
    if (!(inv_lambda > std::sqrt(kSpdRtol) * scale)) return false;
    lambda_phi = 1.0 / inv_lambda;
    return true;
  }

  bool extended_full(const VecN & /*qd*/)
  {
    const MatN & M = task.M;
    const MatN & Minv = task.Minv;
    const MatN & C = task.C;
    // task J = [J_Φ; J_x], its projector (projector.rs), J_v = J₂ N
    Jt.row(0) = task.J_phi;
    Jt.template bottomRows<5>() = task.J_x;
    Jt_dot.row(0) = task.J_phi_dot;
    Jt_dot.template bottomRows<5>() = task.J_x_dot;
    JMinv.noalias() = Jt * Minv;
    JMinvJt.noalias() = JMinv * Jt.transpose();
    if (!spd_inverse<6>(JMinvJt, llt6, Lambda)) return false;
    Jmp.noalias() = JMinv.transpose() * Lambda;
    Nv.noalias() = -Jmp * Jt;
    Nv.diagonal().array() += 1.0;
    for (int i = 0; i < P; ++i) J_v.row(i) = Nv.row(task.null_idx[i]);
    // J̄, A = J̄⁻¹ by LU, σ_min = 1/σ_max(A), σ_max(J̄)
    Jbar.template topRows<6>() = Jt;
    Jbar.template bottomRows<P>() = J_v;
    lu.compute(Jbar);
    A = lu.inverse();
    if (!A.allFinite()) return false;
    sigma_min = 1.0 / power_sigma_max<N>(A, dir_min, t_n, iters_min);
    sigma_max = power_sigma_max<N>(Jbar, dir_max, t_n, iters_max);
    if (!(sigma_min >= kSigmaThreshold)) return false;
    // J̇_v = J̇₂ N + J₂ Ṅ (J̇₂ = 0 for a joint selection)
    Mdot = C + C.transpose();
    ild.noalias() = Jt_dot * JMinv.transpose();
    const Mat6 sym = ild + ild.transpose();
    ild = sym;
    ild.noalias() -= JMinv * Mdot * JMinv.transpose();
    Lambda_dot.noalias() = -Lambda * ild * Lambda;
    for (int i = 0; i < P; ++i) j2_minv.row(i) = Minv.row(task.null_idx[i]);
    j2_minv_mdot.noalias() = j2_minv * Mdot;
    j2_dminv_jt.noalias() = -j2_minv_mdot * JMinv.transpose();
    j2_dminv_jt.noalias() += j2_minv * Jt_dot.transpose();
    j2_minv_jt.noalias() = j2_minv * Jt.transpose();
    j2_d_jmplus.noalias() = j2_dminv_jt * Lambda;
    j2_d_jmplus.noalias() += j2_minv_jt * Lambda_dot;
    J_v_dot.noalias() = -j2_d_jmplus * Jt;
    J_v_dot.noalias() -= (j2_minv_jt * Lambda) * Jt_dot;
    // J̄̇, Ȧ = −A J̄̇ A, M̄ = AᵀMA, C̄ = AᵀMȦ + AᵀCA = −M̄ (J̄̇A) + Aᵀ(CA)
    Jbar_dot.template topRows<6>() = Jt_dot;
    Jbar_dot.template bottomRows<P>() = J_v_dot;
    JbdA.noalias() = Jbar_dot * A;
    A_dot.noalias() = -A * JbdA;
    MA.noalias() = M * A;
    Mbar.noalias() = A.transpose() * MA;
    Cbar.noalias() = -Mbar * JbdA;
    CA.noalias() = C * A;
    Cbar.noalias() += A.transpose() * CA;
    // Λ_Φ (eq. 14)
    if (!set_lambda_phi(JMinvJt(0, 0))) return false;
    m_x = Mbar.template block<5, 5>(1, 1);
    c_x = Cbar.template block<5, 5>(1, 1);
    return true;
  }

  bool extended_lean()
  {
    const MatN & Minv = task.Minv;
    Jt.row(0) = task.J_phi;
    Jt.template bottomRows<5>() = task.J_x;
    Jt_dot.row(0) = task.J_phi_dot;
    Jt_dot.template bottomRows<5>() = task.J_x_dot;
    JMinv.noalias() = Jt * Minv;
    JMinvJt.noalias() = JMinv * Jt.transpose();
    if (!spd_inverse<6>(JMinvJt, llt6, Lambda)) return false;
    Jmp.noalias() = JMinv.transpose() * Lambda;
    // J_v = J₂ N = J₂ − (J₂ J^{M+}) J, only its p rows
    for (int i = 0; i < P; ++i)
    {
      J_v.row(i).noalias() = -Jmp.row(task.null_idx[i]) * Jt;
      J_v(i, task.null_idx[i]) += 1.0;
    }
    // A = [J^{M+}, M⁻¹J_vᵀ (J_v M⁻¹ J_vᵀ)⁻¹] (J̄ A = I by J M⁻¹ J_vᵀ = 0); σ_min, σ_max
    Minv_Jvt.noalias() = Minv * J_v.transpose();
    S.noalias() = J_v * Minv_Jvt;
    A.template leftCols<6>() = Jmp;
    A.template rightCols<P>().noalias() = Minv_Jvt * S.inverse();
    Jbar.template topRows<6>() = Jt;
    Jbar.template bottomRows<P>() = J_v;
    // σ_min = 1/σ_max(A) by repeated squaring (σ_max(J̄) is not needed per tick)
    sigma_min = 1.0 / squaring_sigma_max<N>(A, sqB, sqX, sqY, iters_min);
    iters_max = 0;
    if (!(sigma_min >= kSigmaThreshold)) return false;
    if (!set_lambda_phi(JMinvJt(0, 0))) return false;
    // M_x = free block of Λ; C_x = free block of Λ (J M⁻¹ C − J̇) J^{M+}
    m_x = Lambda.template block<5, 5>(1, 1);
    B6.noalias() = JMinv * task.C;
    B6 -= Jt_dot;
    BJmp.noalias() = B6 * Jmp.template rightCols<5>();
    c_x.noalias() = Lambda.template middleRows<5>(1) * BJmp;
    return true;
  }

  // one tick: τ into `tau`; false where the Rust law returns an error
  bool step(double t, const VecN & q, const VecN & qd, double f_meas, VecN & tau)
  {
    task.dynamics_full(q, qd);
    task.contact(t, q, qd, true);
    if (!(lean ? extended_lean() : extended_full(qd))) return false;
    // F_ẋ = M_x ẍ_des + C_x ẋ_des − K_x x̃ − D_x x̃̇ (eq. 16), D_x modal (footnote 6)
    if (!damping.compute(m_x, K_x, gains.zeta, D_x)) return false;
    f_x.noalias() = m_x * task.xdd_des;
    f_x.noalias() += c_x * task.xd_des;
    f_x.noalias() -= K_x * task.x_err;
    f_x.noalias() -= D_x * task.xd_err;
    // F_v = −k (q_v − q_v,d) − d J_v q̇ (footnote 5)
    for (int i = 0; i < P; ++i)
      f_v[i] = -gains.k_null * task.null_error(q, i) - gains.d_null * J_v.row(i).dot(qd);
    // J_xᵀ F_x + J_vᵀ F_v; w = M⁻¹ J_Φᵀ (the first row of J M⁻¹, M⁻¹ symmetric)
    t_xv.noalias() = task.J_x.transpose() * f_x;
    t_xv.noalias() += J_v.transpose() * f_v;
    w = JMinv.row(0).transpose();
    // eq. 19 pressing-positive: F_des + coupling (+ external = 0: no free-force measurement)
    // + velocity, and the optional PI (eq. 20)
    const double coupling = lambda_phi * w.dot(t_xv);
    const double velocity = -lambda_phi * (w.dot(task.cqd) - task.j_phi_dot_qd);
    const double fb = force_feedback(pi, gains, t, f_meas, task.f_des);
    pressing = task.f_des + coupling + 0.0 + velocity + fb;
    // τ = g + J_Φᵀ F_Φ + J_xᵀ F_x + J_vᵀ F_v (eq. 15), F_Φ = −pressing
    tau = task.g - task.J_phi.transpose() * pressing + t_xv;
    return tau.allFinite();
  }
};

// ------------------------------------------------------------------ the conventional law (force_pi.rs)

template<int N>
struct Conventional
{
  using T = Task<N>;
  static constexpr int P = T::P;
  using MatN = typename T::MatN;
  using VecN = typename T::VecN;
  using Mat6N = typename T::Mat6N;
  using Mat5 = typename T::Mat5;
  using Vec5 = typename T::Vec5;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using MatN6 = Eigen::Matrix<double, N, 6>;
  using VecP = Eigen::Matrix<double, P, 1>;

  T task;
  const LawParams & gains;
  Mat5 K_x;
  ModalDamping<5> damping;
  ForceLoop pid;

  Mat6N J6, JMinv;
  Mat6 JMinvJt, Lambda;
  Eigen::LLT<Mat6> llt6;
  Eigen::LLT<Mat5> llt5;
  MatN6 Jmp;
  Mat5 inv_lambda_x, lambda_x, D_x;
  Vec5 f_imp;
  VecP f_v;
  Eigen::Matrix<double, 6, 1> y6;
  double pressing = 0;

  Conventional(const pin::Model & m, const Params & p, const LawParams & l)
  : task(m, p), gains(l), K_x(free_stiffness(l))
  {
  }

  bool step(double t, const VecN & q, const VecN & qd, double f_meas, VecN & tau)
  {
    task.dynamics_static(q);
    task.contact(t, q, qd, false);
    // the projector of [J_Φ; J_x] and Λ_x = (J_x M⁻¹ J_xᵀ)⁻¹ from its free block (ensure_projectors)
    J6.row(0) = task.J_phi;
    J6.template bottomRows<5>() = task.J_x;
    JMinv.noalias() = J6 * task.Minv;
    JMinvJt.noalias() = JMinv * J6.transpose();
    if (!spd_inverse<6>(JMinvJt, llt6, Lambda)) return false;
    Jmp.noalias() = JMinv.transpose() * Lambda;
    inv_lambda_x = JMinvJt.template block<5, 5>(1, 1);
    llt5.compute(inv_lambda_x);
    if (llt5.info() != Eigen::Success) return false;
    lambda_x.setIdentity();
    llt5.solveInPlace(lambda_x);
    // F_imp = −K x̃ − D x̃̇, D modal with Λ_x (eq. 4 on the free coordinates)
    if (!damping.compute(lambda_x, K_x, gains.zeta, D_x)) return false;
    f_imp.noalias() = -K_x * task.x_err;
    f_imp.noalias() -= D_x * task.xd_err;
    // F_des + PID on F̃ (eq. 5–6)
    const double fb = force_feedback(pid, gains, t, f_meas, task.f_des);
    pressing = task.f_des + fb;
    // τ = g − J_Φᵀ f + J_xᵀ F_imp + Nᵀ J₂ᵀ F_v, Nᵀ = I − Jᵀ (J^{M+})ᵀ applied without forming it:
    // Nᵀ J₂ᵀ F_v = J₂ᵀ F_v − Jᵀ ((J₂ J^{M+})ᵀ F_v)
    tau = task.g - task.J_phi.transpose() * pressing;
    tau.noalias() += task.J_x.transpose() * f_imp;
    y6.setZero();
    for (int i = 0; i < P; ++i)
    {
      f_v[i] = -gains.k_null * task.null_error(q, i) - gains.d_null * qd[task.null_idx[i]];
      tau[task.null_idx[i]] += f_v[i];
      y6.noalias() += Jmp.row(task.null_idx[i]).transpose() * f_v[i];
    }
    tau.noalias() -= J6.transpose() * y6;
    return tau.allFinite();
  }
};

// ------------------------------------------------------------------ the model of the scenario

// The URDF with the scenario's locked joints at their values (Model::reduced), gravity −9.81 z
// as rbd's; mimic joints load as independent joints (Pinocchio's default, the scenario's
// mimic_as_independent = true).
inline pin::Model scenario_model(const Params & p)
{
  pin::Model full, reduced;
  pin::urdf::buildModel(p.urdf, full);
  if (p.locked.empty()) reduced = full;
  else
  {
    Eigen::VectorXd qref = pin::neutral(full);
    std::vector<pin::JointIndex> ids;
    for (const auto & l : p.locked)
    {
      if (!full.existJointName(l.first)) throw std::runtime_error("no joint " + l.first);
      const pin::JointIndex id = full.getJointId(l.first);
      ids.push_back(id);
      if (full.joints[id].nq() != 1) throw std::runtime_error("locked joint " + l.first + " is not 1-dof");
      qref[full.joints[id].idx_q()] = l.second;
    }
    pin::buildReducedModel(full, ids, qref, reduced);
  }
  reduced.gravity.linear(Eigen::Vector3d(0.0, 0.0, -9.81));
  reduced.gravity.angular().setZero();
  return reduced;
}

}  // namespace hfic
