//! The run log: one row per control tick, stored as a struct of arrays, with CSV export.
//!
//! Joint quantities are flat arrays of `len() × n` entries (tick-major: entry `k * n + i` is
//! joint i at tick k; [`Log::joint_row`] slices one tick). 3-vectors are `[f64; 3]` per tick.
//! Each row is taken just before the integration of the tick's period: the state at t_k, the
//! command τ_d computed from it, and the sensors at t_k (with the input held from the previous
//! tick, which matters only for the rigid-contact λ). Capacity is reserved up front
//! ([`Log::with_capacity`]), so logging does not allocate per tick.

use std::io::Write;

use crate::error::Result;

/// One inelastic impact of the rigid contact.
#[derive(Clone, Debug, PartialEq)]
pub struct ImpactEvent {
    /// Time of touch-down \[s\] (located inside the integration step).
    pub t: f64,
    /// Normal impulse P = −Λ_Φ J_Φ q̇⁻ \[N·s\] (positive: the surface pushes).
    pub impulse: f64,
    /// Φ̇ before the impact \[m/s\] (negative: approaching).
    pub phi_dot_before: f64,
    /// Configuration at the impact.
    pub q: Vec<f64>,
    /// Joint velocities before the impact.
    pub qd_before: Vec<f64>,
    /// Joint velocities after the impact.
    pub qd_after: Vec<f64>,
}

/// Counters over a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Control ticks at which τ_d exceeded the URDF effort limit, per joint.
    pub torque_saturations: Vec<u64>,
    /// Torque-loop ticks at which τ_m hit the motor limit, per joint.
    pub motor_saturations: Vec<u64>,
    /// Control ticks at which |q̇| exceeded the URDF velocity limit, per joint.
    pub velocity_violations: Vec<u64>,
    /// Rigid-contact lift-offs (λ reached zero), with their times \[s\].
    pub liftoffs: Vec<f64>,
    /// Integration steps taken.
    pub steps: u64,
}

/// Struct-of-arrays log of a run, one entry per control tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// Number of joints n.
    pub n: usize,
    /// Joint names (model order).
    pub joint_names: Vec<String>,
    /// Name of the controller.
    pub controller: String,
    /// Time t_k \[s\].
    pub t: Vec<f64>,
    /// Link positions q (len × n) \[rad\].
    pub q: Vec<f64>,
    /// Link velocities q̇ (len × n) \[rad/s\].
    pub qd: Vec<f64>,
    /// Commanded joint torque τ_d after the limit clamp (len × n) \[Nm\].
    pub tau_d: Vec<f64>,
    /// Measured joint torque τ_J (len × n) \[Nm\].
    pub tau_j: Vec<f64>,
    /// True pressing force F_Φ^ext (f_n or λ) \[N\].
    pub f_true: Vec<f64>,
    /// True tangential contact force magnitude \[N\].
    pub f_tangential: Vec<f64>,
    /// Force fed to the controller \[N\] (NaN when the sensor is `none`).
    pub f_meas: Vec<f64>,
    /// Desired force F_des from the controller's diagnostics \[N\].
    pub f_des: Vec<f64>,
    /// F_Φ^ctrl from the controller's diagnostics, pressing positive \[N\].
    pub f_phi_ctrl: Vec<f64>,
    /// The named terms of eq. 19 besides F_des (`control::ForceTerms`, pressing positive): the
    /// control coupling, the external-force term, the velocity term and the force feedback
    /// (zero for a law without them) \[N\].
    pub f_phi_terms: Vec<[f64; 4]>,
    /// Activation of the force controller from the diagnostics.
    pub activation: Vec<f64>,
    /// Desired tool position from the diagnostics (world) \[m\].
    pub p_des: Vec<[f64; 3]>,
    /// Φ at the tool point \[m\] (+∞ where the surface reports no contact possible).
    pub phi: Vec<f64>,
    /// Tool position (world) \[m\].
    pub tool_p: Vec<[f64; 3]>,
    /// Tool velocity (world) \[m/s\].
    pub tool_v: Vec<[f64; 3]>,
    /// In contact (rigid: constraint active; compliant: f_n > 0).
    pub in_contact: Vec<bool>,
    /// Some joint's τ_d was clamped at this tick.
    pub torque_saturated: Vec<bool>,
    /// Some joint exceeded its velocity limit at this tick.
    pub velocity_exceeded: Vec<bool>,
    /// Impacts of the rigid contact during the run.
    pub impacts: Vec<ImpactEvent>,
    /// Counters.
    pub summary: RunSummary,
}

/// CSV columns of [`Log::f_phi_terms`], in order (eq. 19's terms besides F_des).
pub const FORCE_TERM_COLUMNS: [&str; 4] = ["f_phi_coupling", "f_phi_external", "f_phi_velocity", "f_phi_pi"];

impl Log {
    /// An empty log for `n` joints with room for `ticks` rows.
    pub fn with_capacity(n: usize, ticks: usize) -> Self {
        // the reservation is capped (checked arithmetic: a huge `ticks` cannot overflow or
        // abort here; runs are bounded by `Simulator::ticks_for`)
        let cap = crate::error::MAX_LOG_VALUES as usize;
        let ticks = ticks.min(cap / n.max(1));
        let v = |m: usize| Vec::with_capacity(ticks.saturating_mul(m).min(cap));
        Self {
            n,
            joint_names: Vec::new(),
            controller: String::new(),
            t: v(1),
            q: v(n),
            qd: v(n),
            tau_d: v(n),
            tau_j: v(n),
            f_true: v(1),
            f_tangential: v(1),
            f_meas: v(1),
            f_des: v(1),
            f_phi_ctrl: v(1),
            f_phi_terms: Vec::with_capacity(ticks),
            activation: v(1),
            p_des: Vec::with_capacity(ticks),
            phi: v(1),
            tool_p: Vec::with_capacity(ticks),
            tool_v: Vec::with_capacity(ticks),
            in_contact: Vec::with_capacity(ticks),
            torque_saturated: Vec::with_capacity(ticks),
            velocity_exceeded: Vec::with_capacity(ticks),
            impacts: Vec::with_capacity(64),
            summary: RunSummary {
                torque_saturations: vec![0; n],
                motor_saturations: vec![0; n],
                velocity_violations: vec![0; n],
                liftoffs: Vec::with_capacity(64),
                steps: 0,
            },
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Row `k` of a joint array (`&log.q`, `&log.tau_d`, …).
    pub fn joint_row<'a>(&self, array: &'a [f64], k: usize) -> &'a [f64] {
        &array[k * self.n..(k + 1) * self.n]
    }

    /// Every floating-point value of the log as raw bits, in a fixed order (for bit-identity
    /// checks of determinism).
    pub fn bits(&self) -> Vec<u64> {
        let mut out = Vec::new();
        let scalars = [
            &self.t,
            &self.q,
            &self.qd,
            &self.tau_d,
            &self.tau_j,
            &self.f_true,
            &self.f_tangential,
            &self.f_meas,
            &self.f_des,
            &self.f_phi_ctrl,
            &self.activation,
            &self.phi,
        ];
        for a in scalars {
            out.extend(a.iter().map(|v| v.to_bits()));
        }
        for a in [&self.p_des, &self.tool_p, &self.tool_v] {
            out.extend(a.iter().flat_map(|v| v.iter().map(|x| x.to_bits())));
        }
        out.extend(self.f_phi_terms.iter().flat_map(|v| v.iter().map(|x| x.to_bits())));
        for a in [&self.in_contact, &self.torque_saturated, &self.velocity_exceeded] {
            out.extend(a.iter().map(|&b| u64::from(b)));
        }
        for e in &self.impacts {
            out.push(e.t.to_bits());
            out.push(e.impulse.to_bits());
        }
        out
    }

    /// Column names of [`Log::write_csv`].
    pub fn csv_header(&self) -> Vec<String> {
        let mut h = vec!["t [s]".to_string()];
        for (name, unit) in [("q", "rad"), ("qd", "rad/s"), ("tau_d", "Nm"), ("tau_j", "Nm")] {
            h.extend((0..self.n).map(|i| format!("{name}{i} [{unit}]")));
        }
        for name in ["f_true", "f_tangential", "f_meas", "f_des", "f_phi_ctrl"] {
            h.push(format!("{name} [N]"));
        }
        h.push("activation [1]".to_string());
        for (name, unit) in [("p_des", "m"), ("tool_p", "m"), ("tool_v", "m/s")] {
            h.extend(["x", "y", "z"].iter().map(|a| format!("{name}_{a} [{unit}]")));
        }
        h.push("phi [m]".to_string());
        for name in ["in_contact", "torque_saturated", "velocity_exceeded"] {
            h.push(format!("{name} [0/1]"));
        }
        for name in FORCE_TERM_COLUMNS {
            h.push(format!("{name} [N]"));
        }
        h
    }

    /// Write the log as CSV: a header row naming each column with its unit in brackets
    /// (`t [s]`, `q0 [rad]`, `f_true [N]`, …; a prismatic joint's columns are in m, m/s and N
    /// although labelled for the revolute case), then one row per tick; floats in the shortest
    /// form that reads back to the same `f64` ([`csv_float`]), flags as 0/1.
    pub fn write_csv<W: Write>(&self, w: W) -> Result<()> {
        let mut wr = csv::Writer::from_writer(w);
        wr.write_record(self.csv_header())?;
        let mut row: Vec<String> = Vec::new();
        let f = |x: &f64| csv_float(*x);
        for k in 0..self.len() {
            row.clear();
            row.push(f(&self.t[k]));
            for a in [&self.q, &self.qd, &self.tau_d, &self.tau_j] {
                row.extend(self.joint_row(a, k).iter().map(f));
            }
            for a in [
                &self.f_true,
                &self.f_tangential,
                &self.f_meas,
                &self.f_des,
                &self.f_phi_ctrl,
                &self.activation,
            ] {
                row.push(f(&a[k]));
            }
            for a in [&self.p_des, &self.tool_p, &self.tool_v] {
                row.extend(a[k].iter().map(f));
            }
            row.push(f(&self.phi[k]));
            for a in [&self.in_contact, &self.torque_saturated, &self.velocity_exceeded] {
                row.push(u8::from(a[k]).to_string());
            }
            row.extend(self.f_phi_terms[k].iter().map(f));
            wr.write_record(&row)?;
        }
        wr.flush()?;
        Ok(())
    }

    /// Write the log as a CSV file at `path`.
    pub fn write_csv_file(&self, path: impl AsRef<std::path::Path>) -> Result<()> {
        let f = std::fs::File::create(path)?;
        self.write_csv(std::io::BufWriter::new(f))
    }
}

/// A float as CSV text: the shortest digits that read back to the same `f64`, in positional
/// notation for 1e-4 ≤ |x| < 1e15 (and 0) and in exponent notation otherwise, so that
/// `5.56e-19` is not written as twenty zeros and a digit string.
pub fn csv_float(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() { x.to_string() } else { format!("{x:e}") }
}
