//! Sensor models: the true contact force, an F/T sensor (bias, seeded Gaussian noise,
//! first-order low-pass), the momentum observer (in [`crate::observer`]) and the joint torque
//! sensor τ_J.
//!
//! - **Joint torque sensor.** The strain-gauge sensor after the gear (sheet §3, P16) measures
//!   τ_J = K(θ − q) + D(θ̇ − q̇); for rigid joints τ_J is the applied τ. It is sampled noise-free
//!   by the torque loop and logged at each control tick.
//! - **F/T sensor.** Force channels of a wrist sensor whose frame is the tool frame. With f the
//!   force of the surface on the tool (world) and R the tool rotation, each control tick draws
//!   f_s = Rᵀf + b + w, w ~ N(0, σ²I) (ChaCha8 seeded), and low-passes it,
//!   y_k = y_{k−1} + a (f_s − y_{k−1}), a = 1 − exp(−2π f_c Δt) (exact discretisation of a
//!   first-order lag sampled with hold). The pressing force is F̂_Φ = nᵀ R y_k. Moments are not
//!   modelled (the controllers use the normal force only).
//! - **Measurement delay.** Any of the force measurements (pressing force, 3-D tool force, the
//!   observer's residual) can reach the controller a whole number of control ticks late
//!   ([`MeasurementDelay`]; `plant.measurement_delay`), as a bus or a filter's group delay would.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::config::{ForceTorqueSensor, ObserverMapping, SensorConfig};
use crate::error::{Result, SimError};
use crate::observer::{self, MomentumObserver};
use crate::plant::ContactSample;

/// The F/T sensor model's state.
#[derive(Clone, Debug)]
pub struct ForceTorqueModel {
    bias: Vector3<f64>,
    noise: Normal<f64>,
    seed: u64,
    rng: ChaCha8Rng,
    alpha: f64,
    y: Vector3<f64>,
    started: bool,
}

impl ForceTorqueModel {
    /// A sensor sampled every `dt` \[s\] with the parameters of `cfg`.
    pub fn new(cfg: &ForceTorqueSensor, dt: f64) -> Result<Self> {
        let noise = Normal::new(0.0, cfg.noise)
            .map_err(|e| SimError::config("sensor.noise", format!("value {}: {e}", cfg.noise)))?;
        Ok(Self {
            bias: Vector3::from(cfg.bias),
            noise,
            seed: cfg.seed,
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            alpha: 1.0 - (-2.0 * std::f64::consts::PI * cfg.cutoff * dt).exp(),
            y: Vector3::zeros(),
            started: false,
        })
    }

    /// Restart: the noise sequence from the seed, the filter from the next sample.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.y = Vector3::zeros();
        self.started = false;
    }

    /// Low-pass coefficient a = 1 − exp(−2π f_c Δt).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// One sample of the force `f_world` of the surface on the tool (world axes) with the tool
    /// rotation `r_tool`; returns the filtered sensor-frame force y. The filter starts at the
    /// first sample (no start-up transient).
    pub fn sample(&mut self, f_world: &Vector3<f64>, r_tool: &Matrix3<f64>) -> Vector3<f64> {
        // sensor-frame force with bias and noise
        let mut f_s = r_tool.transpose() * f_world + self.bias;
        for i in 0..3 {
            f_s[i] += self.noise.sample(&mut self.rng);
        }
        // first-order low-pass
        if self.started {
            self.y += (f_s - self.y) * self.alpha;
        } else {
            self.y = f_s;
            self.started = true;
        }
        self.y
    }
}

/// A pure delay of the force measurement by `ticks` control ticks: a ring of the last
/// `ticks + 1` samples (allocated once). The first sample after [`MeasurementDelay::reset`]
/// fills the ring, so the controller sees the first measurement until the delay has passed
/// (no start-up transient of its own).
#[derive(Clone, Debug)]
pub struct MeasurementDelay {
    ticks: usize,
    force: Vec<(Option<f64>, Option<Vector3<f64>>)>,
    residual: Vec<DVector<f64>>,
    head: usize,
    filled: bool,
}

impl MeasurementDelay {
    /// A delay of `ticks` control ticks for measurements of an `n`-joint robot.
    pub fn new(ticks: usize, n: usize) -> Self {
        Self {
            ticks,
            force: vec![(None, None); ticks + 1],
            residual: vec![DVector::zeros(n); ticks + 1],
            head: 0,
            filled: false,
        }
    }

    /// The delay in control ticks.
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// Forget the stored samples (the next [`MeasurementDelay::push`] fills the ring).
    pub fn reset(&mut self) {
        self.filled = false;
        self.head = 0;
    }

    /// Store this tick's pressing force, tool force and (observer) residual; returns the
    /// forces of `ticks` ticks ago, whose residual [`MeasurementDelay::residual`] then gives.
    pub fn push(
        &mut self,
        f_meas: Option<f64>,
        f_tool: Option<Vector3<f64>>,
        residual: Option<&DVector<f64>>,
    ) -> (Option<f64>, Option<Vector3<f64>>) {
        let len = self.ticks + 1;
        let slots = if self.filled { self.head..self.head + 1 } else { 0..len };
        for k in slots {
            self.force[k] = (f_meas, f_tool);
            if let Some(r) = residual {
                self.residual[k].copy_from(r);
            }
        }
        self.filled = true;
        // the oldest sample is the next one to be overwritten
        self.head = (self.head + 1) % len;
        self.force[self.head]
    }

    /// The residual of the sample [`MeasurementDelay::push`] returned last.
    pub fn residual(&self) -> &DVector<f64> {
        &self.residual[self.head]
    }
}

/// What one sensing pass gives a force sensor: the true contact at x(t_k) and the fused rbd
/// pass it came from (M, C, g for the observer), read by [`ForceSensor::measure`].
#[derive(Debug)]
pub(crate) struct SensingPass<'a> {
    pub(crate) model: &'a rbd::Model,
    pub(crate) rbd: &'a mut rbd::Workspace,
    /// The true contact at x(t_k) with the held input.
    pub(crate) contact: &'a ContactSample,
    /// The surface query succeeded at the tool point.
    pub(crate) valid: bool,
    /// J_Φ = nᵀJ_p at x(t_k).
    pub(crate) j_phi: &'a DMatrix<f64>,
    /// The tool frame's rotation (world).
    pub(crate) tool_rotation: &'a Matrix3<f64>,
    /// The last valid surface normal (world).
    pub(crate) normal: &'a Vector3<f64>,
    /// q̇(t_k).
    pub(crate) qd: &'a DVector<f64>,
    /// ∫τ_J dt over the last control period (the observer's input).
    pub(crate) tau_integral: &'a DVector<f64>,
    /// The first tick of a run (the observer was started at this state).
    pub(crate) first: bool,
    /// Scratch of length n.
    pub(crate) scratch: &'a mut DVector<f64>,
}

/// The selected force measurement with its state (`sensor` in the plant configuration): the
/// one place that dispatches on the sensor kind.
#[derive(Clone, Debug)]
pub(crate) enum ForceSensor {
    /// The true pressing force and tool force.
    True,
    /// The F/T sensor model.
    ForceTorque(ForceTorqueModel),
    /// The momentum observer, mapped to F_Φ.
    Observer(MomentumObserver, ObserverMapping),
    /// No force measurement.
    None,
}

impl ForceSensor {
    /// The sensor of `cfg` for an `n`-joint robot sampled every `dt` seconds.
    pub(crate) fn new(cfg: &SensorConfig, n: usize, dt: f64) -> Result<Self> {
        Ok(match cfg {
            SensorConfig::True {} => Self::True,
            SensorConfig::None {} => Self::None,
            SensorConfig::ForceTorque(f) => Self::ForceTorque(ForceTorqueModel::new(f, dt)?),
            SensorConfig::Observer(o) => {
                // the same checks as the observer's own, reported by the configuration key
                if !(o.gain.is_finite() && o.gain > 0.0) {
                    return Err(SimError::config(
                        "sensor.gain",
                        format!("value {} must be positive and finite", o.gain),
                    ));
                }
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(SimError::config(
                        "rates.control_hz",
                        format!("sample period {dt} s must be positive"),
                    ));
                }
                Self::Observer(MomentumObserver::new(n, o.gain, dt).map_err(observer_error)?, o.mapping)
            }
        })
    }

    /// The momentum observer, if it is the selected sensor.
    pub(crate) fn observer(&self) -> Option<&MomentumObserver> {
        match self {
            Self::Observer(o, _) => Some(o),
            _ => None,
        }
    }

    /// Restart the F/T filter (the other kinds have no filter state).
    pub(crate) fn reset_filter(&mut self) {
        if let Self::ForceTorque(f) = self {
            f.reset();
        }
    }

    /// Start a run: the F/T filter restarts; the observer starts from the fused pass in `ws`
    /// at (q, q̇) and, when the run starts at rest pressed on the pad, at that contact's
    /// residual `steady` (τ^ext = J_pᵀ f).
    pub(crate) fn start(
        &mut self,
        model: &rbd::Model,
        ws: &mut rbd::Workspace,
        qd: &DVector<f64>,
        steady: Option<&DVector<f64>>,
    ) -> Result<()> {
        match self {
            Self::ForceTorque(f) => f.reset(),
            Self::Observer(o, _) => {
                o.reset_from_pass(model, ws, qd).map_err(observer_error)?;
                if let Some(tau_ext) = steady {
                    o.assume_steady(tau_ext);
                }
            }
            Self::True | Self::None => {}
        }
        Ok(())
    }

    /// This tick's measurement: the pressing force fed to the controller and, where the sensor
    /// gives it, the 3-D force the tool exerts on the surface (world; −force of the surface on
    /// the tool).
    pub(crate) fn measure(&mut self, pass: SensingPass<'_>) -> Result<(Option<f64>, Option<Vector3<f64>>)> {
        let out = pass.contact;
        Ok(match self {
            Self::True => (Some(out.f_normal), Some(-out.force)),
            Self::None => (None, None),
            Self::ForceTorque(ft) => {
                let y = ft.sample(&out.force, pass.tool_rotation);
                let w = pass.tool_rotation * y;
                (Some(pass.normal.dot(&w)), Some(-w))
            }
            Self::Observer(obs, mapping) => {
                if !pass.first {
                    obs.update_from_pass(pass.model, pass.rbd, pass.qd, pass.tau_integral)
                        .map_err(observer_error)?;
                }
                let f = if pass.valid {
                    observer::constraint_force_from_pass(
                        *mapping,
                        pass.model,
                        pass.rbd,
                        pass.j_phi,
                        obs.residual(),
                        pass.scratch,
                    )
                    .map_err(observer_error)?
                } else {
                    0.0
                };
                (Some(f), None)
            }
        })
    }
}

/// The observer (in `control`) fails only in the dynamics layer once it is built; that error
/// is reported as the simulator's own, as before the observer moved.
fn observer_error(e: control::ControlError) -> SimError {
    match e {
        control::ControlError::Rbd(e) => SimError::Rbd(e),
        other => SimError::Control { t: f64::NAN, source: other },
    }
}
