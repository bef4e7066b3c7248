//! The task phases of [`Supervisor`] as a small state machine, one call a tick:
//! - **approach**: the impedance's set point moves along the normal at `approach_speed` from
//!   where the tool starts (held while a tare collects), the path clock frozen at its start;
//!   contact (the pressing force above `f_contact` within `contact_window` of the model's
//!   surface; without a measurement Φ ≤ 0.5 mm) → blend;
//!   `approach_depth` past the model's surface without contact → [`Fault::NoContact`];
//! - **blend**: the force law's activation rises over `blend_duration` (the paper's
//!   activation) → track;
//! - **track**: the path clock runs at the (ramped) speed factor; the pressing force below
//!   `f_lost` for `lost_after` → re-approach from where the tool is (`on_lost = reapproach`, at
//!   most `max_reapproaches` times) or [`Fault::ContactLost`]; the end of `track_duration` or
//!   [`Supervisor::stop`] → lift-off;
//! - **lift-off**: the activation falls over `blend_duration`, the impedance's set point on
//!   the surface → retreat;
//! - **retreat**: the set point rises at `retreat_speed` to `retreat_height` → done.

use crate::robot::config::LostContact;
use crate::robot::events::{Fault, Phase};
use crate::robot::ft::FtSource;
use crate::robot::supervisor::Supervisor;

impl Supervisor {
    /// The phase machine and the clocks for one tick of length `dt`.
    pub(super) fn advance(&mut self, t: f64, dt: f64, phi: f64, measured: Option<f64>) {
        let p = self.cfg.phases.clone();
        let touching = match measured {
            Some(f) => f > p.f_contact && phi <= p.contact_window,
            None => self.ft.source() == FtSource::None && phi <= 5e-4,
        };
        let low = match measured {
            Some(f) => f < p.f_lost,
            None => self.ft.source() != FtSource::None || phi > 3e-3,
        };
        match self.phase {
            Phase::Approach if self.stop => self.set_phase(t, Phase::Retreat),
            Phase::Approach if touching => {
                self.blend = 0.0;
                if let Some(f) = self.force.as_mut() {
                    f.reset();
                }
                self.set_phase(t, Phase::Blend);
            }
            Phase::Approach if !self.ft.taring() => {
                self.offset -= p.approach_speed * dt;
                if self.offset < -p.approach_depth {
                    self.raise(t, Fault::NoContact);
                }
            }
            Phase::Blend | Phase::Track => {
                if self.force.is_none() {
                    // the impedance alone: its set point moves to its own pressing offset
                    let step = p.approach_speed * dt;
                    self.offset += (self.track_offset - self.offset).clamp(-step, step);
                }
                if self.phase == Phase::Blend {
                    self.blend = (self.blend + dt / p.blend_duration).min(1.0);
                    if self.blend >= 1.0 {
                        self.set_phase(t, Phase::Track);
                    }
                } else {
                    self.advance_clock(dt);
                }
                if low {
                    let since = *self.low_since.get_or_insert(t);
                    if t - since > p.lost_after {
                        self.contact_lost(t, phi);
                    }
                } else {
                    self.low_since = None;
                }
                let done = p.track_duration.is_some_and(|d| self.clock >= d);
                if self.phase == Phase::Track && (self.stop || done) {
                    self.offset = if self.force.is_some() { 0.0 } else { phi.max(0.0) };
                    self.set_phase(t, Phase::LiftOff);
                }
            }
            Phase::LiftOff => {
                self.blend = (self.blend - dt / p.blend_duration).max(0.0);
                if self.blend <= 0.0 {
                    self.offset = phi.max(0.0);
                    self.set_phase(t, Phase::Retreat);
                }
            }
            Phase::Retreat => {
                self.blend = 0.0;
                self.offset = (self.offset + p.retreat_speed * dt).min(p.retreat_height);
                if self.offset >= p.retreat_height {
                    self.set_phase(t, Phase::Done);
                }
            }
            _ => {}
        }
    }

    fn advance_clock(&mut self, dt: f64) {
        let step = self.cfg.tuning.speed_rate * dt;
        self.speed += (self.speed_target - self.speed).clamp(-step, step);
        self.clock += self.speed * dt;
    }

    fn contact_lost(&mut self, t: f64, phi: f64) {
        if self.cfg.phases.on_lost == LostContact::Reapproach
            && self.reapproaches < self.cfg.phases.max_reapproaches
        {
            self.reapproaches += 1;
            self.offset = phi.max(0.0);
            self.blend = 0.0;
            self.set_phase(t, Phase::Approach);
        } else {
            self.raise(t, Fault::ContactLost);
        }
    }
}
