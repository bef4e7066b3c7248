//! The force-signal pipeline: from what the robot measures to the pressing force and tool
//! force the laws expect (`ControlInput::f_phi_ext`, `f_tool_ext`, `tau_ext`).
//!
//! Stages, in order, for whichever signal the input carries (first match):
//! 1. **Compensation** to the force the robot exerts on the environment at the tool, world
//!    axes (the convention of `ControlInput::f_tool_ext`):
//!    - a raw 6-axis reading in the sensor frame (`ControlInput::ft_raw`, the force the tool
//!      side exerts on the sensor): with the tool's rotation R_t, the sensor's rotation in the
//!      tool R_ts and the payload mass m, the sensor reads R_sᵀ(m g + F_env) at rest
//!      (R_s = R_t R_ts), so f = m g − R_s (f_s − b), b the tared bias in sensor axes; the
//!      payload is taken at rest (its inertial force m a is neglected: an assumption, about
//!      m·5 m/s² on the paper's fastest paths);
//!    - a tool force in world axes (`f_tool_ext`): f = f_tool − b;
//!    - a joint-torque estimate (`tau_ext`, the momentum observer's): τ̂ = τ_ext − b_τ, mapped
//!      to the pressing force P = Λ_Φ J_Φ M⁻¹ τ̂ (dynamically consistent, as eq. 14) and to
//!      f = −n P;
//!    - a pressing force alone (`f_phi_ext`): f = −n (P − b).
//! 2. **Spike rejection**: a sample further than `spike_threshold` from the filtered force is
//!    held at the filtered value, for at most `spike_max` samples in a row.
//! 3. **Low-pass**: first order, cut-off `cutoff_hz`, by the actual sample interval.
//! 4. **Dropout**: a missing or non-finite sample (after one was seen) holds the last filtered
//!    force; after `timeout` the sensor is lost.
//!
//! Taring averages `tare_samples` compensated-without-bias samples at rest in free space and
//! blends the new bias in linearly over `tare_blend`, so the force does not jump.

use nalgebra::{DVector, Matrix3, Rotation3, Vector3, Vector6};

use crate::controller::ControlInput;
use crate::robot::config::FtConfig;
use crate::robot::events::GuardFlags;

/// Which signal the pipeline read at a tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FtSource {
    /// None yet.
    #[default]
    None,
    /// A raw 6-axis reading in the sensor frame.
    Raw,
    /// A tool force in world axes.
    Tool,
    /// A joint-torque estimate (momentum observer).
    Joint,
    /// A pressing force along −n.
    Normal,
}

/// The geometry of one tick that the compensation needs, from the task.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FtFrame<'a> {
    /// Tool rotation (world ← tool).
    pub(crate) r_tool: &'a Matrix3<f64>,
    /// Outward surface normal at the tool.
    pub(crate) normal: Vector3<f64>,
    /// w = M⁻¹ J_Φᵀ (n).
    pub(crate) w: &'a DVector<f64>,
    /// Λ_Φ = 1 / (J_Φ w).
    pub(crate) lambda_phi: f64,
    /// Gravity (world) \[m/s²\].
    pub(crate) gravity: Vector3<f64>,
}

/// What the pipeline gives the laws at one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FtOutput {
    /// Filtered force of the robot on the environment at the tool, world axes \[N\].
    pub f_tool: Vector3<f64>,
    /// Pressing force along −n \[N\].
    pub f_phi: f64,
    /// True when a measurement exists (this tick's or a held one).
    pub valid: bool,
    /// Time without a usable sample \[s\].
    pub missing_for: f64,
}

/// The pipeline's state (preallocated; no allocation per tick).
#[derive(Clone, Debug)]
pub struct FtPipeline {
    cfg: FtConfig,
    r_ts: Matrix3<f64>,
    source: FtSource,
    /// Bias in the source's own terms: sensor axes (raw, 3 used), world (tool), [P, 0, 0] (normal).
    bias: Vector3<f64>,
    bias_from: Vector3<f64>,
    bias_to: Vector3<f64>,
    bias_tau: DVector<f64>,
    bias_tau_from: DVector<f64>,
    bias_tau_to: DVector<f64>,
    blend_t0: Option<f64>,
    tare: Option<(usize, Vector3<f64>)>,
    tare_tau: DVector<f64>,
    tau_hat: DVector<f64>,
    filtered: Option<Vector3<f64>>,
    rejects: usize,
    last_good: Option<f64>,
    last_t: Option<f64>,
    out: FtOutput,
}

impl FtPipeline {
    /// A pipeline for `n` joints.
    pub fn new(cfg: &FtConfig, n: usize) -> Self {
        let [r, p, y] = cfg.sensor_rpy;
        let z = || DVector::zeros(n);
        Self {
            cfg: cfg.clone(),
            r_ts: *Rotation3::from_euler_angles(r, p, y).matrix(),
            source: FtSource::None,
            bias: Vector3::zeros(),
            bias_from: Vector3::zeros(),
            bias_to: Vector3::zeros(),
            bias_tau: z(),
            bias_tau_from: z(),
            bias_tau_to: z(),
            blend_t0: None,
            tare: None,
            tare_tau: z(),
            tau_hat: z(),
            filtered: None,
            rejects: 0,
            last_good: None,
            last_t: None,
            out: FtOutput::default(),
        }
    }

    /// Start a tare: the next `tare_samples` samples are averaged into the new bias.
    pub fn start_tare(&mut self) {
        self.tare = Some((0, Vector3::zeros()));
        self.tare_tau.fill(0.0);
    }

    /// True while a tare is collecting samples.
    pub fn taring(&self) -> bool {
        self.tare.is_some()
    }

    /// The signal read last.
    pub fn source(&self) -> FtSource {
        self.source
    }

    /// The output of the last tick.
    pub fn output(&self) -> &FtOutput {
        &self.out
    }

    /// The bias-corrected joint-torque estimate of the last tick (observer source), n.
    pub fn tau_ext(&self) -> &DVector<f64> {
        &self.tau_hat
    }

    /// One tick at time `t`: reads the input's measurement, sets the guard bits it raised
    /// (spike, dropout) in `flags`, returns the number of tare samples when a tare completed.
    pub(crate) fn process(
        &mut self,
        t: f64,
        inp: &ControlInput<'_>,
        fr: &FtFrame<'_>,
        flags: &mut GuardFlags,
    ) -> Option<usize> {
        let dt = self.last_t.map_or(0.0, |t0| (t - t0).max(0.0));
        self.last_t = Some(t);
        self.blend_bias(t);
        let (source, raw) = self.read(inp, fr);
        let mut tared = None;
        let sample = match raw {
            Some(unbiased) if unbiased.iter().all(|v| v.is_finite()) => {
                self.source = source;
                tared = self.collect_tare(t, &unbiased);
                Some(self.apply_bias(source, &unbiased, fr))
            }
            _ => None,
        };
        match sample {
            Some(f) => self.accept(t, dt, f, flags),
            None if self.filtered.is_some() => flags.insert(GuardFlags::DROPOUT),
            None => {}
        }
        let f = self.filtered.unwrap_or_else(Vector3::zeros);
        self.out = FtOutput {
            f_tool: f,
            f_phi: -fr.normal.dot(&f),
            valid: self.filtered.is_some(),
            missing_for: self.last_good.map_or(0.0, |tg| t - tg),
        };
        tared
    }

    /// The sample in the source's own terms before the bias (raw: the expected-free reading
    /// R_sᵀ m g removed, sensor axes; normal: [P, 0, 0]); joint: τ_ext into `tau_hat` first.
    fn read(&mut self, inp: &ControlInput<'_>, fr: &FtFrame<'_>) -> (FtSource, Option<Vector3<f64>>) {
        if let Some(w) = inp.ft_raw {
            let r_s = fr.r_tool * self.r_ts;
            let f_s: Vector3<f64> = w.fixed_rows::<3>(0).into_owned();
            return (FtSource::Raw, Some(f_s - r_s.transpose() * (fr.gravity * self.cfg.payload_mass)));
        }
        if let Some(f) = inp.f_tool_ext {
            return (FtSource::Tool, Some(f));
        }
        if let Some(tau) = inp.tau_ext {
            if tau.len() == self.tau_hat.len() && tau.iter().all(|v| v.is_finite()) {
                self.tau_hat.copy_from(tau);
                return (FtSource::Joint, Some(Vector3::zeros()));
            }
            return (FtSource::Joint, None);
        }
        if let Some(p) = inp.f_phi_ext {
            return (FtSource::Normal, Some(Vector3::new(p, 0.0, 0.0)));
        }
        (self.source, None)
    }

    /// Compensated force on the environment (world) from the unbiased sample.
    fn apply_bias(&mut self, source: FtSource, s: &Vector3<f64>, fr: &FtFrame<'_>) -> Vector3<f64> {
        match source {
            FtSource::Raw => -(fr.r_tool * self.r_ts) * (s - self.bias),
            FtSource::Tool => s - self.bias,
            FtSource::Joint => {
                self.tau_hat -= &self.bias_tau;
                let p = fr.lambda_phi * fr.w.dot(&self.tau_hat);
                -fr.normal * p
            }
            FtSource::Normal => -fr.normal * (s.x - self.bias.x),
            FtSource::None => Vector3::zeros(),
        }
    }

    fn accept(&mut self, t: f64, dt: f64, f: Vector3<f64>, flags: &mut GuardFlags) {
        let Some(prev) = self.filtered else {
            self.filtered = Some(f);
            self.last_good = Some(t);
            return;
        };
        if (f - prev).norm() > self.cfg.spike_threshold && self.rejects < self.cfg.spike_max {
            self.rejects += 1;
            flags.insert(GuardFlags::SPIKE);
            return;
        }
        self.rejects = 0;
        self.last_good = Some(t);
        let alpha = if self.cfg.cutoff_hz > 0.0 {
            let tc = 1.0 / (2.0 * std::f64::consts::PI * self.cfg.cutoff_hz);
            dt / (dt + tc)
        } else {
            1.0
        };
        self.filtered = Some(prev + (f - prev) * alpha);
    }

    fn collect_tare(&mut self, t: f64, s: &Vector3<f64>) -> Option<usize> {
        let (k, sum) = self.tare.as_mut()?;
        *k += 1;
        *sum += s;
        if self.source == FtSource::Joint {
            self.tare_tau += &self.tau_hat;
        }
        if *k < self.cfg.tare_samples {
            return None;
        }
        let k = *k;
        self.bias_from = self.bias;
        self.bias_to = *sum / k as f64;
        self.bias_tau_from.copy_from(&self.bias_tau);
        self.bias_tau_to.copy_from(&self.tare_tau);
        self.bias_tau_to /= k as f64;
        self.blend_t0 = Some(t);
        self.tare = None;
        self.blend_bias(t);
        Some(k)
    }

    /// The bias between the old and the new tare, linear over `tare_blend`.
    fn blend_bias(&mut self, t: f64) {
        let Some(t0) = self.blend_t0 else { return };
        let s =
            if self.cfg.tare_blend > 0.0 { ((t - t0) / self.cfg.tare_blend).clamp(0.0, 1.0) } else { 1.0 };
        self.bias = self.bias_from + (self.bias_to - self.bias_from) * s;
        for i in 0..self.bias_tau.len() {
            self.bias_tau[i] = self.bias_tau_from[i] + (self.bias_tau_to[i] - self.bias_tau_from[i]) * s;
        }
        if s >= 1.0 {
            self.blend_t0 = None;
        }
    }
}

/// A raw 6-axis reading that a sensor in `r_sensor` (world ← sensor) carrying `payload_mass`
/// reads at rest under gravity `gravity` while the tool presses on the environment with
/// `f_on_env` (world) — the forward model of the compensation, for tests and simulators.
pub fn raw_reading(
    r_sensor: &Matrix3<f64>,
    payload_mass: f64,
    gravity: &Vector3<f64>,
    f_on_env: &Vector3<f64>,
) -> Vector6<f64> {
    let f_s = r_sensor.transpose() * (gravity * payload_mass - f_on_env);
    Vector6::new(f_s.x, f_s.y, f_s.z, 0.0, 0.0, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn frame<'a>(r: &'a Matrix3<f64>, w: &'a DVector<f64>) -> FtFrame<'a> {
        FtFrame {
            r_tool: r,
            normal: Vector3::z(),
            w,
            lambda_phi: 1.0,
            gravity: Vector3::new(0.0, 0.0, -9.81),
        }
    }

    fn cfg() -> FtConfig {
        FtConfig { sensor_rpy: [0.3, -0.2, 1.1], payload_mass: 1.2, cutoff_hz: 0.0, ..FtConfig::default() }
    }

    #[test]
    fn the_payload_is_compensated_in_any_orientation() {
        let c = cfg();
        let r_ts = *Rotation3::from_euler_angles(0.3, -0.2, 1.1).matrix();
        let w = DVector::zeros(7);
        let f_env = Vector3::new(1.0, -2.0, -10.0); // pressing 10 N down, with friction
        for (k, rpy) in [[0.0, 0.0, 0.0], [3.0, 0.1, -0.4], [-1.2, 0.7, 2.5]].iter().enumerate() {
            let mut p = FtPipeline::new(&c, 7);
            let r_tool = *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix();
            let raw = raw_reading(&(r_tool * r_ts), c.payload_mass, &Vector3::new(0.0, 0.0, -9.81), &f_env);
            let inp_q = DVector::zeros(7);
            let inp = ControlInput::new(k as f64, &inp_q, &inp_q).with_ft_raw(raw);
            let mut flags = GuardFlags::default();
            p.process(0.0, &inp, &frame(&r_tool, &w), &mut flags);
            let out = p.output();
            assert!((out.f_tool - f_env).norm() < 1e-12, "{rpy:?}: {} vs {f_env}", out.f_tool);
            assert!((out.f_phi - 10.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_tare_removes_the_bias_without_a_jump() {
        let c = FtConfig { tare_samples: 10, tare_blend: 0.1, ..cfg() };
        let r_ts = *Rotation3::from_euler_angles(0.3, -0.2, 1.1).matrix();
        let r_tool = Matrix3::identity();
        let w = DVector::zeros(7);
        let bias = Vector3::new(0.5, 3.0, -2.0); // sensor axes
        let mut raw =
            raw_reading(&(r_tool * r_ts), c.payload_mass, &Vector3::new(0.0, 0.0, -9.81), &Vector3::zeros());
        for i in 0..3 {
            raw[i] += bias[i];
        }
        let mut p = FtPipeline::new(&c, 7);
        let q = DVector::zeros(7);
        let mut flags = GuardFlags::default();
        let mut last: Option<Vector3<f64>> = None;
        let mut max_step = 0.0_f64;
        p.start_tare();
        for k in 0..300 {
            let t = k as f64 * 1e-3;
            let inp = ControlInput::new(t, &q, &q).with_ft_raw(raw);
            p.process(t, &inp, &frame(&r_tool, &w), &mut flags);
            let f = p.output().f_tool;
            if let Some(l) = last {
                max_step = max_step.max((f - l).norm());
            }
            last = Some(f);
        }
        assert!(last.unwrap().norm() < 1e-12, "after the tare: {}", last.unwrap());
        // |b| = 3.64 N blended over 100 ticks: at most |b|/100 per tick
        assert!(max_step <= bias.norm() / 100.0 + 1e-12, "the force jumped by {max_step} N");
        assert!(max_step > 0.0);
    }

    #[test]
    fn a_spike_is_rejected_and_a_real_step_accepted() {
        let c = FtConfig { cutoff_hz: 0.0, spike_threshold: 30.0, spike_max: 3, ..FtConfig::default() };
        let mut p = FtPipeline::new(&c, 7);
        let (r, w, q) = (Matrix3::identity(), DVector::zeros(7), DVector::zeros(7));
        let mut flags = GuardFlags::default();
        let f_at = |p: &mut FtPipeline, k: usize, f: f64, flags: &mut GuardFlags| {
            let inp = ControlInput::new(k as f64, &q, &q).with_f_tool_ext(Vector3::new(0.0, 0.0, -f));
            p.process(k as f64 * 1e-3, &inp, &frame(&r, &w), flags);
            p.output().f_phi
        };
        assert_eq!(f_at(&mut p, 0, 10.0, &mut flags), 10.0);
        assert_eq!(f_at(&mut p, 1, 500.0, &mut flags), 10.0, "a single spike passed");
        assert!(flags.contains(GuardFlags::SPIKE));
        assert_eq!(f_at(&mut p, 2, 10.0, &mut flags), 10.0);
        // a real step to 60 N: held for spike_max samples, then accepted
        let seen: Vec<f64> = (3..8).map(|k| f_at(&mut p, k, 60.0, &mut flags)).collect();
        assert_eq!(seen, vec![10.0, 10.0, 10.0, 60.0, 60.0]);
    }
}
