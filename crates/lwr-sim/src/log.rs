//! The run log: one row per control tick, stored as a struct of arrays, with CSV export.
//!
//! **One table of columns.** [`log_columns!`](crate::log_columns) lists every column once —
//! its field, kind, unit, doc and how a row fills it — in the CSV order, as MuJoCo's
//! `mjdata.h` field table does for `mjData`. The struct's fields, their capacity, the row
//! push of the simulator, the CSV header and rows, [`Log::bits`], [`COLUMNS`] (read by the
//! Python arrays and the docs) and [`Log::column`] are all generated from it: a new column is
//! one line there (and, if its value is new, a field of [`Row`]).
//!
//! Joint quantities are flat arrays of `len() × n` entries (tick-major: entry `k * n + i` is
//! joint i at tick k; [`Log::joint_row`] slices one tick). 3-vectors are `[f64; 3]` per tick.
//! Each row is taken just before the integration of the tick's period: the state at t_k, the
//! command τ_d computed from it, and the sensors at t_k (with the input held from the previous
//! tick, which matters only for the rigid-contact λ). Capacity is reserved up front
//! ([`Log::with_capacity`]), so logging does not allocate per tick.

use std::io::Write;

use control::Diagnostics;
use nalgebra::{DVector, Vector3};

use crate::error::{Result, SimError};
use crate::plant::ContactSample;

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

impl RunSummary {
    /// Zero counters for `n` joints, with room for 64 lift-offs.
    pub fn for_joints(n: usize) -> Self {
        Self {
            torque_saturations: vec![0; n],
            motor_saturations: vec![0; n],
            velocity_violations: vec![0; n],
            liftoffs: Vec::with_capacity(64),
            steps: 0,
        }
    }

    /// Zero every counter (keeping the buffers).
    pub fn clear(&mut self) {
        self.torque_saturations.fill(0);
        self.motor_saturations.fill(0);
        self.velocity_violations.fill(0);
        self.liftoffs.clear();
        self.steps = 0;
    }
}

/// What one row of the log is filled from at tick k: the sensed values, the applied command and
/// the controller's diagnostics. The fill expressions of [`log_columns!`](crate::log_columns)
/// read it.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    /// t_k \[s\].
    pub t: f64,
    /// q(t_k).
    pub q: &'a DVector<f64>,
    /// q̇(t_k).
    pub qd: &'a DVector<f64>,
    /// τ_d, the applied command.
    pub tau_d: &'a DVector<f64>,
    /// τ_J at t_k.
    pub tau_j: &'a DVector<f64>,
    /// The true contact at t_k.
    pub contact: &'a ContactSample,
    /// The force fed to the controller (None: no sensor).
    pub f_meas: Option<f64>,
    /// The controller's diagnostics of this tick.
    pub diag: &'a Diagnostics,
    /// Φ (+∞ where no contact is possible).
    pub phi: f64,
    /// Tool position (world).
    pub tool_p: Vector3<f64>,
    /// Tool velocity (world).
    pub tool_v: Vector3<f64>,
    /// In contact.
    pub in_contact: bool,
    /// Some joint's τ_d was clamped.
    pub torque_saturated: bool,
    /// Some joint exceeded its velocity limit.
    pub velocity_exceeded: bool,
}

/// CSV columns of [`Log::f_phi_terms`], in order (eq. 19's terms besides F_des).
pub const FORCE_TERM_COLUMNS: [&str; 4] = ["f_phi_coupling", "f_phi_external", "f_phi_velocity", "f_phi_pi"];
/// The axis suffixes of a 3-vector column (`tool_p_x`, …).
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// The kind of a log column: how many values a row holds and how they are named.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    /// One float per row (`name`).
    Scalar,
    /// One float per joint (`name0 … name{n−1}`), tick-major.
    Joint,
    /// A 3-vector per row (`name_x`, `name_y`, `name_z`).
    Vec3,
    /// A boolean per row, 0/1 in the CSV.
    Flag,
    /// The four eq. 19 terms per row, named by [`FORCE_TERM_COLUMNS`].
    Terms,
}

/// One column of the log: its field name, kind, unit and meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    /// The field of [`Log`] and the stem of the CSV header and Python keys.
    pub name: &'static str,
    /// How many values a row holds.
    pub kind: ColumnKind,
    /// SI unit (`1` dimensionless, `0/1` flags).
    pub unit: &'static str,
    /// What the column holds.
    pub doc: &'static str,
}

impl Column {
    /// The CSV header cells of this column for `n` joints (`q0 [rad]`, `tool_p_x [m]`, …).
    pub fn headers(&self, n: usize) -> Vec<String> {
        let (name, unit) = (self.name, self.unit);
        match self.kind {
            ColumnKind::Scalar | ColumnKind::Flag => vec![format!("{name} [{unit}]")],
            ColumnKind::Joint => (0..n).map(|i| format!("{name}{i} [{unit}]")).collect(),
            ColumnKind::Vec3 => AXES.iter().map(|a| format!("{name}_{a} [{unit}]")).collect(),
            ColumnKind::Terms => FORCE_TERM_COLUMNS.iter().map(|t| format!("{t} [{unit}]")).collect(),
        }
    }
}

/// The values of one column (see [`Log::column`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColumnData<'a> {
    /// [`ColumnKind::Scalar`]: one value per row.
    Scalar(&'a [f64]),
    /// [`ColumnKind::Joint`]: `n` values per row, tick-major.
    Joint(&'a [f64]),
    /// [`ColumnKind::Vec3`].
    Vec3(&'a [[f64; 3]]),
    /// [`ColumnKind::Flag`].
    Flag(&'a [bool]),
    /// [`ColumnKind::Terms`].
    Terms(&'a [[f64; 4]]),
}

/// The storage type of a column kind.
macro_rules! column_storage {
    (Scalar) => { Vec<f64> };
    (Joint) => { Vec<f64> };
    (Vec3) => { Vec<[f64; 3]> };
    (Flag) => { Vec<bool> };
    (Terms) => { Vec<[f64; 4]> };
}

/// Values per row of a column kind (`n` joints).
macro_rules! column_width {
    (Joint, $n:expr) => {
        $n
    };
    ($kind:ident, $n:expr) => {
        1
    };
}

/// Push one row's value of a column kind.
macro_rules! column_push {
    (Joint, $v:expr, $value:expr) => {
        $v.extend($value.iter())
    };
    ($kind:ident, $v:expr, $value:expr) => {
        $v.push($value)
    };
}

/// The log's columns, in CSV order: `field: Kind [unit] "doc" = |row| value;` — the one source
/// of the struct, the row push, the CSV, [`COLUMNS`] and [`Log::column`] (see the module doc).
/// Invoked with a macro name, it passes the table to it.
#[macro_export]
#[doc(hidden)]
macro_rules! log_columns {
    ($then:ident) => {
        $then! {
            t: Scalar ["s"] "Time t_k" = |r| r.t;
            q: Joint ["rad"] "Link positions q" = |r| r.q;
            qd: Joint ["rad/s"] "Link velocities q̇" = |r| r.qd;
            tau_d: Joint ["Nm"] "Commanded joint torque τ_d after the limit clamp" = |r| r.tau_d;
            tau_j: Joint ["Nm"] "Measured joint torque τ_J" = |r| r.tau_j;
            f_true: Scalar ["N"] "True pressing force F_Φ^ext (f_n or λ)" = |r| r.contact.f_normal;
            f_tangential: Scalar ["N"] "True tangential contact force magnitude" = |r| r.contact.f_tangential.norm();
            f_meas: Scalar ["N"] "Force fed to the controller (NaN when the sensor is `none`)" = |r| r.f_meas.unwrap_or(f64::NAN);
            f_des: Scalar ["N"] "Desired force F_des from the controller's diagnostics" = |r| r.diag.f_des;
            f_phi_ctrl: Scalar ["N"] "F_Φ^ctrl from the controller's diagnostics, pressing positive" = |r| r.diag.f_phi_ctrl;
            activation: Scalar ["1"] "Activation of the force controller from the diagnostics" = |r| r.diag.activation;
            p_des: Vec3 ["m"] "Desired tool position from the diagnostics (world)" = |r| [r.diag.p_des.x, r.diag.p_des.y, r.diag.p_des.z];
            tool_p: Vec3 ["m"] "Tool position (world)" = |r| [r.tool_p.x, r.tool_p.y, r.tool_p.z];
            tool_v: Vec3 ["m/s"] "Tool velocity (world)" = |r| [r.tool_v.x, r.tool_v.y, r.tool_v.z];
            phi: Scalar ["m"] "Φ at the tool point (+∞ where the surface reports no contact possible)" = |r| r.phi;
            in_contact: Flag ["0/1"] "In contact (rigid: constraint active; compliant: f_n > 0)" = |r| r.in_contact;
            torque_saturated: Flag ["0/1"] "Some joint's τ_d was clamped at this tick" = |r| r.torque_saturated;
            velocity_exceeded: Flag ["0/1"] "Some joint exceeded its velocity limit at this tick" = |r| r.velocity_exceeded;
            f_phi_terms: Terms ["N"] "The named terms of eq. 19 besides F_des (`control::ForceTerms`, pressing positive): the control coupling, the external-force term, the velocity term and the force feedback (zero for a law without them)" = |r| [r.diag.terms.coupling, r.diag.terms.external, r.diag.terms.velocity, r.diag.terms.pi];
            phase: Scalar ["1"] "Task phase of a supervised law (`control::robot::Phase` code: 0 unsupervised, 1 approach, 2 blend, 3 track, 4 lift-off, 5 retreat, 6 done, 7 fault)" = |r| r.diag.robot.phase as u8 as f64;
            guard_flags: Scalar ["1"] "Guard bits of a supervised law (`control::robot::GuardFlags`): the guards that acted at this tick and the faults raised so far" = |r| r.diag.robot.flags.0 as f64;
            path_time: Scalar ["s"] "Path time of a supervised law (its clock: frozen during the approach and the blend, running while tracking); 0 for a bare law" = |r| r.diag.robot.path_time;
        }
    };
}

/// Generates [`Log`] and its column-wise methods from [`log_columns!`](crate::log_columns).
macro_rules! define_log {
    ($($field:ident: $kind:ident [$unit:literal] $doc:literal = |$r:ident| $fill:expr;)*) => {
        /// Struct-of-arrays log of a run, one entry per control tick; its columns are the
        /// table [`COLUMNS`] (joint columns hold `len() × n` entries, tick-major).
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Log {
            /// Number of joints n.
            pub n: usize,
            /// Joint names (model order).
            pub joint_names: Vec<String>,
            /// Name of the controller.
            pub controller: String,
            $(
                #[doc = concat!($doc, " \\[", $unit, "\\].")]
                pub $field: column_storage!($kind),
            )*
            /// Impacts of the rigid contact during the run.
            pub impacts: Vec<ImpactEvent>,
            /// Counters.
            pub summary: RunSummary,
        }

        /// Every column of [`Log`], in CSV order.
        pub const COLUMNS: &[Column] = &[
            $(Column { name: stringify!($field), kind: ColumnKind::$kind, unit: $unit, doc: $doc },)*
        ];

        impl Log {
            /// An empty log for `n` joints with room for `ticks` rows.
            pub fn with_capacity(n: usize, ticks: usize) -> Self {
                // the reservation is capped (checked arithmetic: a huge `ticks` cannot overflow
                // or abort here; runs are bounded by `Simulator::ticks_for`)
                let cap = crate::error::MAX_LOG_VALUES as usize;
                let ticks = ticks.min(cap / n.max(1));
                Self {
                    n,
                    joint_names: Vec::new(),
                    controller: String::new(),
                    $($field: Vec::with_capacity(ticks.saturating_mul(column_width!($kind, n)).min(cap)),)*
                    impacts: Vec::with_capacity(64),
                    summary: RunSummary::for_joints(n),
                }
            }

            /// Append the row of one tick (no allocation within the reserved capacity).
            pub fn push_row(&mut self, row: &Row<'_>) {
                $({
                    let $r = row;
                    column_push!($kind, self.$field, $fill);
                })*
            }

            /// The values of every column, in the order of [`COLUMNS`].
            pub fn columns(&self) -> [ColumnData<'_>; COLUMNS.len()] {
                [$(ColumnData::$kind(&self.$field),)*]
            }

            /// The column named `name` (a field of [`COLUMNS`]), if there is one.
            pub fn column(&self, name: &str) -> Option<ColumnData<'_>> {
                match name {
                    $(stringify!($field) => Some(ColumnData::$kind(&self.$field)),)*
                    _ => None,
                }
            }
        }
    };
}

log_columns!(define_log);

impl Log {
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

    /// Every value of the log as raw bits, column by column in the order of [`COLUMNS`], then
    /// the impacts' times and impulses (for bit-identity checks of determinism).
    pub fn bits(&self) -> Vec<u64> {
        let mut out = Vec::new();
        for data in self.columns() {
            match data {
                ColumnData::Scalar(v) | ColumnData::Joint(v) => out.extend(v.iter().map(|x| x.to_bits())),
                ColumnData::Vec3(v) => out.extend(v.iter().flatten().map(|x| x.to_bits())),
                ColumnData::Terms(v) => out.extend(v.iter().flatten().map(|x| x.to_bits())),
                ColumnData::Flag(v) => out.extend(v.iter().map(|&b| u64::from(b))),
            }
        }
        for e in &self.impacts {
            out.push(e.t.to_bits());
            out.push(e.impulse.to_bits());
        }
        out
    }

    /// Column names of [`Log::write_csv`]: each column of [`COLUMNS`] with its unit.
    pub fn csv_header(&self) -> Vec<String> {
        COLUMNS.iter().flat_map(|c| c.headers(self.n)).collect()
    }

    /// Write the log as CSV: a header row naming each column with its unit in brackets
    /// (`t [s]`, `q0 [rad]`, `f_true [N]`, …; a prismatic joint's columns are in m, m/s and N
    /// although labelled for the revolute case), then one row per tick; floats in the shortest
    /// form that reads back to the same `f64` ([`csv_float`]), flags as 0/1.
    pub fn write_csv<W: Write>(&self, w: W) -> Result<()> {
        let mut wr = csv::Writer::from_writer(w);
        wr.write_record(self.csv_header())?;
        let columns = self.columns();
        let mut row: Vec<String> = Vec::new();
        let f = |x: &f64| csv_float(*x);
        for k in 0..self.len() {
            row.clear();
            for data in &columns {
                match data {
                    ColumnData::Scalar(v) => row.push(f(&v[k])),
                    ColumnData::Joint(v) => row.extend(self.joint_row(v, k).iter().map(f)),
                    ColumnData::Vec3(v) => row.extend(v[k].iter().map(f)),
                    ColumnData::Terms(v) => row.extend(v[k].iter().map(f)),
                    ColumnData::Flag(v) => row.push(u8::from(v[k]).to_string()),
                }
            }
            wr.write_record(&row)?;
        }
        wr.flush()?;
        Ok(())
    }

    /// Write the log as a CSV file at `path`, atomically ([`hfic_io::write_atomic_with`]): a
    /// failed write (a full disk) leaves the previous file, never a truncated log.
    pub fn write_csv_file(&self, path: impl AsRef<std::path::Path>) -> Result<()> {
        hfic_io::write_atomic_with(path.as_ref(), |w| {
            self.write_csv(w).map_err(|e| match e {
                SimError::Io(e) => e,
                SimError::Csv(e) => e.into(),
                e => std::io::Error::other(e.to_string()),
            })
        })?;
        Ok(())
    }
}

/// A float as CSV text: the shortest digits that read back to the same `f64`, in positional
/// notation for 1e-4 ≤ |x| < 1e15 (and 0) and in exponent notation otherwise, so that
/// `5.56e-19` is not written as twenty zeros and a digit string.
pub fn csv_float(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() { x.to_string() } else { format!("{x:e}") }
}
