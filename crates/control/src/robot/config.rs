//! The supervisor's settings, every one with a documented default (every guard is on by
//! default). In a scenario file they are the `[supervisor]` table with the sub-tables
//! `guards`, `ft`, `phases` and `tuning`.

use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};

/// All settings of [`crate::robot::Supervisor`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorConfig {
    /// Limits on the command and checks of the input.
    pub guards: GuardConfig,
    /// The force-signal pipeline.
    pub ft: FtConfig,
    /// The task phases.
    pub phases: PhaseConfig,
    /// Ramps of online changes.
    pub tuning: RampConfig,
}

/// Limits on the command and checks of the input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuardConfig {
    /// |τ_i| ≤ this fraction of joint i's effort limit (the URDF's). Default 1.
    pub torque_fraction: f64,
    /// |τ_i(k) − τ_i(k−1)| ≤ this × Δt \[Nm/s\]. Default 1000 Nm/s: the FR3's limit on the rate
    /// of the commanded torque (Franka's FCI documentation, "limits for Franka Research 3";
    /// beyond it the robot stops with `controller_torque_discontinuity`).
    pub torque_rate: f64,
    /// Width of the braking zone inside each position limit \[rad or m\]. Default 0.1 rad.
    pub position_margin: f64,
    /// The braking zone grows by (this time + the time the torque-rate limit needs to take
    /// the command's push away) × the joint's speed towards the limit \[s\]. Default 0.05 s.
    pub brake_horizon: f64,
    /// Stiffness of the braking wall in that zone \[Nm/rad\]: τ_i gains k (margin − distance)
    /// away from the limit. Default 200 Nm/rad (an assumption: about 20 Nm at the limit).
    pub position_stiffness: f64,
    /// Braking starts above this fraction of a joint's velocity limit. Default 0.9.
    pub velocity_fraction: f64,
    /// Joint damping of the braking (position and velocity guards) \[Nm s/rad\]. Default 20.
    pub brake_damping: f64,
    /// A measured contact force above this is a fault answered by a retreat \[N\]. Default 40 N
    /// (four times the paper's F_des of 10 N).
    pub f_max: f64,
    /// An input whose time advanced by more than this since the last tick is stale \[s\]
    /// (missed ticks, a stalled loop). Default 0.01 s: ten 1 kHz ticks.
    pub stale_after: f64,
    /// Joint damping of the safe command τ = g(q) − d q̇ \[Nm s/rad\]. Default 10.
    pub hold_damping: f64,
}

impl Default for GuardConfig {
    fn default() -> Self {
        Self {
            torque_fraction: 1.0,
            torque_rate: 1000.0,
            position_margin: 0.1,
            brake_horizon: 0.05,
            position_stiffness: 200.0,
            velocity_fraction: 0.9,
            brake_damping: 20.0,
            f_max: 40.0,
            stale_after: 0.01,
            hold_damping: 10.0,
        }
    }
}

/// The force-signal pipeline: sensor frame → tool, payload compensation, taring, spike
/// rejection, a low-pass filter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FtConfig {
    /// Rotation of the F/T sensor's axes relative to the tool frame, roll-pitch-yaw \[rad\]
    /// (f_tool = R f_sensor). Default none (sensor axes = tool axes).
    pub sensor_rpy: [f64; 3],
    /// Mass of the payload between the sensor and the contact (the tool) \[kg\]. Default 0.
    pub payload_mass: f64,
    /// Cut-off frequency of the first-order low-pass \[Hz\]; 0 turns it off. Default 100 Hz (the
    /// filtered F/T of the paper's experiments is not specified; 100 Hz is an assumption that
    /// passes the Exp. 3 lift-off dynamics).
    pub cutoff_hz: f64,
    /// A sample further than this from the filtered force is a spike and is rejected \[N\].
    /// Default 30 N.
    pub spike_threshold: f64,
    /// At most this many consecutive samples are rejected as spikes; then the new level is
    /// accepted (it is a real step). Default 3.
    pub spike_max: usize,
    /// Without a usable measurement for longer than this the sensor is lost (a retreat) \[s\];
    /// meanwhile the last good value is held. Default 0.005 s.
    pub timeout: f64,
    /// Samples averaged by a tare. Default 100 (0.1 s at 1 kHz).
    pub tare_samples: usize,
    /// A new bias is blended in over this time, so the force does not jump \[s\]. Default 0.1.
    pub tare_blend: f64,
    /// Tare at the start of the approach when the tool is at least `tare_clearance` from the
    /// surface. Default true.
    pub tare_at_start: bool,
    /// See `tare_at_start` \[m\]. Default 0.005 m.
    pub tare_clearance: f64,
}

impl Default for FtConfig {
    fn default() -> Self {
        Self {
            sensor_rpy: [0.0; 3],
            payload_mass: 0.0,
            cutoff_hz: 100.0,
            spike_threshold: 30.0,
            spike_max: 3,
            timeout: 0.005,
            tare_samples: 100,
            tare_blend: 0.1,
            tare_at_start: true,
            tare_clearance: 0.005,
        }
    }
}

/// What the supervisor does when contact is lost during tracking.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LostContact {
    /// Approach again at the approach speed from where the tool is, the path held
    /// (at most `max_reapproaches` times, then retreat).
    #[default]
    Reapproach,
    /// Retreat and stop.
    Retreat,
}

/// The task phases: approach, contact, blend, track, lift-off, retreat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhaseConfig {
    /// Speed of the approach along the normal \[m/s\]. Default 0.02 m/s.
    pub approach_speed: f64,
    /// The approach gives up this far past the model's surface without contact \[m\]. Default
    /// 0.01 m.
    pub approach_depth: f64,
    /// Contact is detected above this measured pressing force \[N\] (without a measurement:
    /// at Φ ≤ 0.5 mm). Default 2 N.
    pub f_contact: f64,
    /// A force is taken for the contact only within this distance of the model's surface,
    /// Φ ≤ `contact_window` \[m\]; farther away it is a disturbance (joint friction reaching
    /// the observer while the arm starts to move, a bump on the way), and the approach goes
    /// on. Default 0.005 m (how far the part may sit off its model: an assumption).
    pub contact_window: f64,
    /// Duration of the impedance → force-law blend (and back at the lift-off) \[s\]. Default 0.2.
    pub blend_duration: f64,
    /// During tracking, contact is lost when the pressing force stays below this \[N\] …
    /// Default 0.5 N.
    pub f_lost: f64,
    /// … for longer than this \[s\]. Default 0.05 s.
    pub lost_after: f64,
    /// The reaction to a lost contact. Default `reapproach`.
    pub on_lost: LostContact,
    /// Re-approaches allowed before the task is abandoned. Default 3.
    pub max_reapproaches: u32,
    /// Path time tracked before the lift-off \[s\]; none: until told to stop. Default none.
    pub track_duration: Option<f64>,
    /// Retreat to this height above the surface \[m\]. Default 0.05 m.
    pub retreat_height: f64,
    /// Speed of the retreat \[m/s\]. Default 0.05 m/s.
    pub retreat_speed: f64,
}

impl Default for PhaseConfig {
    fn default() -> Self {
        Self {
            approach_speed: 0.02,
            approach_depth: 0.01,
            f_contact: 2.0,
            contact_window: 0.005,
            blend_duration: 0.2,
            f_lost: 0.5,
            lost_after: 0.05,
            on_lost: LostContact::Reapproach,
            max_reapproaches: 3,
            track_duration: None,
            retreat_height: 0.05,
            retreat_speed: 0.05,
        }
    }
}

/// Ramps of online changes (bumpless tuning).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RampConfig {
    /// A requested [`crate::Tuning`] is reached linearly over this time \[s\]. Default 0.5 s.
    pub duration: f64,
    /// The path speed factor changes by at most this per second \[1/s\]. Default 0.5.
    pub speed_rate: f64,
}

impl Default for RampConfig {
    fn default() -> Self {
        Self { duration: 0.5, speed_rate: 0.5 }
    }
}

fn check(what: &'static str, v: f64, ok: bool, rule: &str) -> Result<()> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(ControlError::InvalidParameter { what, why: format!("{v} must be {rule}") })
    }
}

impl SupervisorConfig {
    /// Every value checked, the error naming its key (`guards.torque_rate`, …).
    pub fn validate(&self) -> Result<()> {
        let g = &self.guards;
        check(
            "guards.torque_fraction",
            g.torque_fraction,
            g.torque_fraction > 0.0 && g.torque_fraction <= 1.0,
            "in (0, 1]",
        )?;
        for (what, v) in [
            ("guards.torque_rate", g.torque_rate),
            ("guards.f_max", g.f_max),
            ("guards.stale_after", g.stale_after),
        ] {
            check(what, v, v > 0.0, "positive")?;
        }
        for (what, v) in [
            ("guards.position_margin", g.position_margin),
            ("guards.brake_horizon", g.brake_horizon),
            ("guards.position_stiffness", g.position_stiffness),
            ("guards.brake_damping", g.brake_damping),
            ("guards.hold_damping", g.hold_damping),
        ] {
            check(what, v, v >= 0.0, "≥ 0")?;
        }
        check(
            "guards.velocity_fraction",
            g.velocity_fraction,
            g.velocity_fraction > 0.0 && g.velocity_fraction <= 1.0,
            "in (0, 1]",
        )?;
        let f = &self.ft;
        for (i, v) in f.sensor_rpy.iter().enumerate() {
            check(["ft.sensor_rpy[0]", "ft.sensor_rpy[1]", "ft.sensor_rpy[2]"][i], *v, true, "finite")?;
        }
        for (what, v) in [
            ("ft.payload_mass", f.payload_mass),
            ("ft.cutoff_hz", f.cutoff_hz),
            ("ft.tare_blend", f.tare_blend),
            ("ft.tare_clearance", f.tare_clearance),
        ] {
            check(what, v, v >= 0.0, "≥ 0")?;
        }
        for (what, v) in [("ft.spike_threshold", f.spike_threshold), ("ft.timeout", f.timeout)] {
            check(what, v, v > 0.0, "positive")?;
        }
        if f.tare_samples == 0 {
            return Err(ControlError::InvalidParameter {
                what: "ft.tare_samples",
                why: "0 must be at least 1".into(),
            });
        }
        let p = &self.phases;
        for (what, v) in [
            ("phases.approach_speed", p.approach_speed),
            ("phases.blend_duration", p.blend_duration),
            ("phases.lost_after", p.lost_after),
            ("phases.retreat_speed", p.retreat_speed),
        ] {
            check(what, v, v > 0.0, "positive")?;
        }
        for (what, v) in [
            ("phases.approach_depth", p.approach_depth),
            ("phases.contact_window", p.contact_window),
            ("phases.f_lost", p.f_lost),
            ("phases.retreat_height", p.retreat_height),
        ] {
            check(what, v, v >= 0.0, "≥ 0")?;
        }
        check("phases.f_contact", p.f_contact, p.f_contact > p.f_lost, "above phases.f_lost")?;
        check("phases.f_contact", p.f_contact, p.f_contact < g.f_max, "below guards.f_max")?;
        if let Some(d) = p.track_duration {
            check("phases.track_duration", d, d >= 0.0, "≥ 0")?;
        }
        check("tuning.duration", self.tuning.duration, self.tuning.duration > 0.0, "positive")?;
        check("tuning.speed_rate", self.tuning.speed_rate, self.tuning.speed_rate > 0.0, "positive")?;
        Ok(())
    }
}
