//! One integration step of the plant with the contact events located inside it: the
//! semi-implicit step ([`semi_implicit`]) and RK4 with touch-down and lift-off of the rigid
//! contact found by regula falsi on Φ or λ along the step and an inelastic impact at
//! touch-down. The simulator's integrate stage calls [`Simulator`]'s `semi_implicit` or `step`
//! per integrator step.

use constraints::Surface;
use nalgebra::DVector;

use super::{OdeSystem, semi_implicit};
use crate::error::Result;
use crate::log::ImpactEvent;
use crate::plant::{ContactParams, Mode, Plant};
use crate::sim::Simulator;

/// Most contact events handled inside one integration step.
const MAX_EVENTS_PER_STEP: usize = 8;
/// Iterations of the regula falsi that locates an event.
const ROOT_ITERATIONS: usize = 60;

/// Which function the event locator finds the zero of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Event {
    /// Φ (touch-down, free dynamics).
    TouchDown,
    /// λ (lift-off, constrained dynamics).
    LiftOff,
}

/// Where an RK4 step writes its end state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    /// x1, the step's result.
    Next,
    /// x_try, a trial step of the event locator.
    Trial,
}

/// The plant as an ODE for one step: input held, contact mode fixed.
struct Step<'a, S: Surface> {
    plant: &'a mut Plant<S>,
    tau: &'a DVector<f64>,
    tau_dist: &'a DVector<f64>,
    mode: Mode,
}

impl<S: Surface> OdeSystem for Step<'_, S> {
    fn derivative(&mut self, x: &DVector<f64>, xdot: &mut DVector<f64>) -> Result<()> {
        self.plant.derivative(x, self.tau, self.tau_dist, self.mode, xdot)
    }
}

impl<S: Surface> Simulator<S> {
    /// One semi-implicit step of `h` from x (the first of a tick reuses the sensing pass).
    pub(crate) fn semi_implicit(&mut self, h: f64, t: f64) -> Result<()> {
        let pass = if std::mem::replace(&mut self.terms_at_x, false) {
            semi_implicit::PassAtX::Reuse
        } else {
            semi_implicit::PassAtX::Compute
        };
        self.plant.semi_implicit_step(&self.x, &self.input, &self.tau_dist, h, pass, &mut self.x1)?;
        std::mem::swap(&mut self.x, &mut self.x1);
        self.plant.check_finite(&self.x, t + h)
    }

    /// RK4 step of `h` from x in `mode`, into x1 or x_try (`target`).
    fn rk4(&mut self, h: f64, mode: Mode, target: Target) -> Result<()> {
        let mut sys = Step { plant: &mut self.plant, tau: &self.input, tau_dist: &self.tau_dist, mode };
        let out = match target {
            Target::Next => &mut self.x1,
            Target::Trial => &mut self.x_try,
        };
        self.rk4.step(&mut sys, h, &self.x, out)
    }

    /// The event function at `x_try`: Φ (touch-down) or λ (lift-off).
    fn event_value(&mut self, event: Event) -> Result<f64> {
        match event {
            Event::TouchDown => Ok(self.plant.phi(&self.x_try)?.unwrap_or(f64::INFINITY)),
            Event::LiftOff => {
                self.plant.derivative(
                    &self.x_try,
                    &self.input,
                    &self.tau_dist,
                    Mode::Constrained,
                    &mut self.xdot,
                )?;
                let o = self.plant.ws.out;
                Ok(if o.valid { o.f_normal } else { -1.0 })
            }
        }
    }

    /// Regula falsi (Illinois) for the step length s ∈ (0, h] at which the event function
    /// changes sign, given g(0) = g0 ≥ 0 > g(h) = g1; leaves x_try = RK4(x, s).
    fn locate(&mut self, event: Event, h: f64, g0: f64, g1: f64) -> Result<f64> {
        let mode = if event == Event::TouchDown { Mode::Free } else { Mode::Constrained };
        let (mut a, mut ga, mut b, mut gb) = (0.0, g0, h, g1);
        let mut side = 0;
        let mut s = h;
        for _ in 0..ROOT_ITERATIONS {
            s = if ga.is_finite() && gb.is_finite() && ga != gb {
                (a * gb - b * ga) / (gb - ga)
            } else {
                0.5 * (a + b)
            };
            if !(s > a && s < b) {
                s = 0.5 * (a + b);
            }
            self.rk4(s, mode, Target::Trial)?;
            let gs = self.event_value(event)?;
            if gs.abs() < 1e-12 || (b - a) < 1e-12 * h {
                return Ok(s);
            }
            if gs >= 0.0 {
                a = s;
                ga = gs;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            } else {
                b = s;
                gb = gs;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            }
        }
        // not converged to tolerance: x_try holds the last iterate
        Ok(s)
    }

    /// One integration step of length h from time `t` (rigid-contact events inside the step).
    pub(crate) fn step(&mut self, h: f64, t: f64) -> Result<()> {
        if !matches!(self.plant.params.contact, ContactParams::Rigid { .. }) {
            self.rk4(h, Mode::Free, Target::Next)?;
            std::mem::swap(&mut self.x, &mut self.x1);
            return self.plant.check_finite(&self.x, t + h);
        }
        let mut remaining = h;
        let mut t_now = t;
        for _ in 0..MAX_EVENTS_PER_STEP {
            if remaining <= 1e-15 * h {
                break;
            }
            match self.mode {
                Mode::Constrained => {
                    // λ with the held input at the start: open when it would pull
                    self.plant.derivative(
                        &self.x,
                        &self.input,
                        &self.tau_dist,
                        Mode::Constrained,
                        &mut self.xdot,
                    )?;
                    let o = self.plant.ws.out;
                    if !o.valid || o.f_normal < 0.0 {
                        self.mode = Mode::Free;
                        self.summary.liftoffs.push(t_now);
                        continue;
                    }
                    let lambda0 = o.f_normal;
                    self.rk4(remaining, Mode::Constrained, Target::Next)?;
                    self.plant.derivative(
                        &self.x1,
                        &self.input,
                        &self.tau_dist,
                        Mode::Constrained,
                        &mut self.xdot,
                    )?;
                    let o1 = self.plant.ws.out;
                    let lambda1 = if o1.valid { o1.f_normal } else { -1.0 };
                    if lambda1 >= 0.0 {
                        std::mem::swap(&mut self.x, &mut self.x1);
                        remaining = 0.0;
                        continue;
                    }
                    // lift-off inside the step
                    let s = self.locate(Event::LiftOff, remaining, lambda0, lambda1)?;
                    std::mem::swap(&mut self.x, &mut self.x_try);
                    self.mode = Mode::Free;
                    remaining -= s;
                    t_now += s;
                    self.summary.liftoffs.push(t_now);
                }
                Mode::Free => {
                    self.rk4(remaining, Mode::Free, Target::Next)?;
                    let phi1 = self.plant.phi(&self.x1)?;
                    let phi0 = self.plant.phi(&self.x)?;
                    let (Some(p1), p0) = (phi1, phi0.unwrap_or(f64::INFINITY)) else {
                        std::mem::swap(&mut self.x, &mut self.x1);
                        remaining = 0.0;
                        continue;
                    };
                    if p1 >= 0.0 || (p0 <= 0.0 && p1 >= p0) {
                        std::mem::swap(&mut self.x, &mut self.x1);
                        remaining = 0.0;
                        continue;
                    }
                    // touch-down inside the step (or at its start when already at the surface)
                    let s = if p0 > 0.0 {
                        let s = self.locate(Event::TouchDown, remaining, p0, p1)?;
                        std::mem::swap(&mut self.x, &mut self.x_try);
                        s
                    } else {
                        0.0
                    };
                    remaining -= s;
                    t_now += s;
                    self.impact_at(t_now)?;
                    self.mode = Mode::Constrained;
                }
            }
        }
        // events exhausted: finish the step in the current mode
        if remaining > 1e-15 * h {
            self.rk4(remaining, self.mode, Target::Next)?;
            std::mem::swap(&mut self.x, &mut self.x1);
        }
        self.plant.check_finite(&self.x, t + h)
    }

    /// Apply the inelastic impact at x and record it.
    fn impact_at(&mut self, t: f64) -> Result<()> {
        let l = self.plant.params.layout();
        let before: Vec<f64> = l.qd(&self.x).iter().copied().collect();
        if let Some((impulse, phi_dot)) = self.plant.impact(&mut self.x)?
            && impulse > 0.0
        {
            self.impacts.push(ImpactEvent {
                t,
                impulse,
                phi_dot_before: phi_dot,
                q: l.q(&self.x).iter().copied().collect(),
                qd_before: before,
                qd_after: l.qd(&self.x).iter().copied().collect(),
            });
        }
        Ok(())
    }
}
