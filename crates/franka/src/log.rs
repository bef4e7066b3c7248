//! The run's log: one row per torque callback, written as CSV with the project's column names
//! and units (`lwr_sim::COLUMNS`: `t [s]`, `q0 [rad]`, `tau_d0 [Nm]`, `f_meas [N]`, …, floats in
//! the shortest form that reads back bit for bit) for every quantity the simulator logs too,
//! plus the robot's own (`robot_time`, `tau_cmd`, `tick`, `success_rate`). There is no `f_true`:
//! on a robot the true force is not known (franka-sim's contact force is logged by its
//! launcher, `scripts/franka_sim/launch.py`).

use std::path::Path;

use crate::error::{Result, RobotError};

/// Joints of the FR3.
pub const N: usize = 7;

/// One callback.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotRow {
    /// Run time t (robot time since the first state of the run) \[s\].
    pub t: f64,
    /// The robot's own time of the state (`RobotState::time`) \[s\].
    pub robot_time: f64,
    /// q \[rad\].
    pub q: [f64; N],
    /// q̇ \[rad/s\].
    pub qd: [f64; N],
    /// τ_d, the law's torque, gravity included (as lwr-sim logs it) \[Nm\].
    pub tau_d: [f64; N],
    /// τ sent: τ_d − g(q), rate limited \[Nm\].
    pub tau_cmd: [f64; N],
    /// τ_J as measured \[Nm\].
    pub tau_j: [f64; N],
    /// F̂_Φ fed to the law \[N\].
    pub f_meas: f64,
    /// F_des \[N\].
    pub f_des: f64,
    /// F_Φ^ctrl \[N\].
    pub f_phi_ctrl: f64,
    /// Activation \[1\].
    pub activation: f64,
    /// Desired tool position \[m\].
    pub p_des: [f64; 3],
    /// Tool position \[m\].
    pub tool_p: [f64; 3],
    /// Tool velocity \[m/s\].
    pub tool_v: [f64; 3],
    /// Φ \[m\].
    pub phi: f64,
    /// The eq. 19 terms (coupling, external, velocity, PI) \[N\].
    pub f_phi_terms: [f64; 4],
    /// Some joint's command was rate limited.
    pub rate_limited: bool,
    /// Wall time of this callback's work \[s\].
    pub tick: f64,
    /// The robot's `control_command_success_rate` \[1\].
    pub success_rate: f64,
    /// The supervisor's task phase (`control::robot::Phase` code, as lwr-sim's `phase`).
    pub phase: u8,
    /// The supervisor's guard bits (`control::robot::GuardFlags`, as lwr-sim's `guard_flags`).
    pub guard_flags: u32,
    /// The supervisor's path time \[s\] (as lwr-sim's `path_time`).
    pub path_time: f64,
}

/// The shortest float text that reads back to the same f64 (as lwr-sim writes its CSV).
fn float(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() { x.to_string() } else { format!("{x:e}") }
}

/// The CSV header cells, in column order.
pub fn headers() -> Vec<String> {
    let mut h = vec!["t [s]".to_owned(), "robot_time [s]".to_owned()];
    let joint = |h: &mut Vec<String>, name: &str, unit: &str| {
        for i in 0..N {
            h.push(format!("{name}{i} [{unit}]"));
        }
    };
    let vec3 = |h: &mut Vec<String>, name: &str, unit: &str| {
        for a in ["x", "y", "z"] {
            h.push(format!("{name}_{a} [{unit}]"));
        }
    };
    joint(&mut h, "q", "rad");
    joint(&mut h, "qd", "rad/s");
    joint(&mut h, "tau_d", "Nm");
    joint(&mut h, "tau_cmd", "Nm");
    joint(&mut h, "tau_j", "Nm");
    for (name, unit) in [("f_meas", "N"), ("f_des", "N"), ("f_phi_ctrl", "N"), ("activation", "1")] {
        h.push(format!("{name} [{unit}]"));
    }
    vec3(&mut h, "p_des", "m");
    vec3(&mut h, "tool_p", "m");
    vec3(&mut h, "tool_v", "m/s");
    h.push("phi [m]".into());
    for t in ["f_phi_coupling", "f_phi_external", "f_phi_velocity", "f_phi_pi"] {
        h.push(format!("{t} [N]"));
    }
    h.extend(["rate_limited [0/1]".into(), "tick [s]".into(), "success_rate [1]".into()]);
    h.extend(["phase [1]".into(), "guard_flags [1]".into(), "path_time [s]".into()]);
    h
}

/// Write `rows` as CSV to `path`, atomically ([`hfic_io::write_atomic_with`]).
pub fn write_csv(path: &Path, rows: &[RobotRow]) -> Result<()> {
    let io = |e: hfic_io::WriteError| RobotError::Io { path: path.to_owned(), source: e.source };
    hfic_io::write_atomic_with(path, |w| {
        writeln!(w, "{}", headers().join(","))?;
        let mut cells: Vec<String> = Vec::with_capacity(headers().len());
        for r in rows {
            cells.clear();
            cells.push(float(r.t));
            cells.push(float(r.robot_time));
            for a in [&r.q, &r.qd, &r.tau_d, &r.tau_cmd, &r.tau_j] {
                cells.extend(a.iter().map(|x| float(*x)));
            }
            cells.extend([r.f_meas, r.f_des, r.f_phi_ctrl, r.activation].iter().map(|x| float(*x)));
            for a in [&r.p_des, &r.tool_p, &r.tool_v] {
                cells.extend(a.iter().map(|x| float(*x)));
            }
            cells.push(float(r.phi));
            cells.extend(r.f_phi_terms.iter().map(|x| float(*x)));
            cells.push(u8::from(r.rate_limited).to_string());
            cells.push(float(r.tick));
            cells.push(float(r.success_rate));
            cells.push(r.phase.to_string());
            cells.push(r.guard_flags.to_string());
            cells.push(float(r.path_time));
            writeln!(w, "{}", cells.join(","))?;
        }
        Ok(())
    })
    .map_err(io)
}

/// The p-quantile (0 ≤ p ≤ 1, nearest rank) of `sorted` (ascending); NaN when empty.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}
