//! Reference trajectories with analytic first and second derivatives: 2-D paths in the surface
//! coordinates (lengths, see `constraints::Surface::coordinate_scale`), time scalings, and
//! desired-force profiles F_des(t).
//!
//! A path p(s) is composed with a time scaling s(t): x = p(s), ẋ = p′ ṡ, ẍ = p″ ṡ² + p′ s̈.

use serde::{Deserialize, Serialize};

/// Value and first two time derivatives of a scalar signal.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Scalar3 {
    /// Value.
    pub x: f64,
    /// First derivative.
    pub dx: f64,
    /// Second derivative.
    pub ddx: f64,
}

/// Value and first two derivatives of a 2-D signal.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point3 {
    /// Position.
    pub x: [f64; 2],
    /// Velocity.
    pub dx: [f64; 2],
    /// Acceleration.
    pub ddx: [f64; 2],
}

/// A planar path p(s) in surface coordinates \[m\], parameter s dimensionless (an angle for the
/// closed curves).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Path {
    /// Circle of radius `radius` around `center`, starting at angle `phase`: c + r(cos(s+φ), sin(s+φ)).
    Circle {
        /// Centre \[m\].
        center: [f64; 2],
        /// Radius \[m\].
        radius: f64,
        /// Start angle \[rad\].
        #[serde(default)]
        phase: f64,
    },
    /// Eight (lemniscate of Gerono): c + (a sin s, b sin s cos s); one loop per 2π of s.
    Eight {
        /// Centre \[m\].
        center: [f64; 2],
        /// Half width along u \[m\].
        a: f64,
        /// Half height scale along v \[m\] (the lobes reach ±b/2).
        b: f64,
    },
    /// Arc of radius `radius` around `center` through the angle phase + s.
    Arc {
        /// Centre \[m\].
        center: [f64; 2],
        /// Radius \[m\].
        radius: f64,
        /// Angle at s = 0 \[rad\].
        phase: f64,
    },
    /// Lissajous curve c + (a sin(s + φ), b sin(ω s)): paths in (β, x) on a cylinder (Exp. 4).
    Lissajous {
        /// Centre \[m\].
        center: [f64; 2],
        /// Amplitude along u \[m\].
        a: f64,
        /// Amplitude along v \[m\].
        b: f64,
        /// Frequency ratio of v to u.
        ratio: f64,
        /// Phase of u \[rad\].
        #[serde(default)]
        phase: f64,
    },
    /// Straight segment from `from` (s = 0) to `to` (s = 1).
    Line {
        /// Start \[m\].
        from: [f64; 2],
        /// End \[m\].
        to: [f64; 2],
    },
}

impl Path {
    /// p(s), p′(s), p″(s).
    pub fn eval(&self, s: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        match *self {
            Path::Circle { center: c, radius: r, phase } | Path::Arc { center: c, radius: r, phase } => {
                let (sn, cs) = (s + phase).sin_cos();
                ([c[0] + r * cs, c[1] + r * sn], [-r * sn, r * cs], [-r * cs, -r * sn])
            }
            Path::Eight { center: c, a, b } => {
                let (sn, cs) = s.sin_cos();
                let (s2, c2) = (2.0 * s).sin_cos();
                // b sin s cos s = (b/2) sin 2s
                ([c[0] + a * sn, c[1] + 0.5 * b * s2], [a * cs, b * c2], [-a * sn, -2.0 * b * s2])
            }
            Path::Lissajous { center: c, a, b, ratio: w, phase } => {
                let (s1, c1) = (s + phase).sin_cos();
                let (s2, c2) = (w * s).sin_cos();
                ([c[0] + a * s1, c[1] + b * s2], [a * c1, b * w * c2], [-a * s1, -b * w * w * s2])
            }
            Path::Line { from, to } => {
                let d = [to[0] - from[0], to[1] - from[1]];
                ([from[0] + s * d[0], from[1] + s * d[1]], d, [0.0, 0.0])
            }
        }
    }
}

/// C² smoothstep σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] with σ′ and σ″ (quintic, zero velocity and
/// acceleration at both ends).
pub fn smoothstep(tau: f64) -> Scalar3 {
    if tau <= 0.0 {
        return Scalar3 { x: 0.0, dx: 0.0, ddx: 0.0 };
    }
    if tau >= 1.0 {
        return Scalar3 { x: 1.0, dx: 0.0, ddx: 0.0 };
    }
    let t2 = tau * tau;
    Scalar3 {
        x: t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
        dx: 30.0 * t2 * (1.0 - tau) * (1.0 - tau),
        ddx: 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau),
    }
}

/// A time scaling s(t) with ṡ, s̈.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeScaling {
    /// Rest to rest from s0 to s1 over [t0, t0 + duration] by the quintic smoothstep.
    Quintic {
        /// Start time \[s\].
        t0: f64,
        /// Duration \[s\].
        duration: f64,
        /// Start parameter.
        s0: f64,
        /// End parameter.
        s1: f64,
    },
    /// At rest until t0, then a C² ramp of the rate ṡ from 0 to `rate` over `ramp` seconds,
    /// then cruise at `rate` [1/s] (for closed paths: `rate` = 2π/period).
    Cruise {
        /// Start time \[s\].
        t0: f64,
        /// Ramp duration \[s\].
        ramp: f64,
        /// Cruise rate ṡ \[1/s\].
        rate: f64,
    },
    /// Back and forth: s = amplitude · sin(2π t / period) after t0, entered smoothly: the
    /// amplitude is multiplied by a smoothstep over `ramp` seconds.
    Oscillate {
        /// Start time \[s\].
        t0: f64,
        /// Ramp of the amplitude \[s\].
        ramp: f64,
        /// Amplitude of s.
        amplitude: f64,
        /// Period \[s\].
        period: f64,
    },
}

impl TimeScaling {
    /// s(t), ṡ(t), s̈(t).
    pub fn eval(&self, t: f64) -> Scalar3 {
        match *self {
            TimeScaling::Quintic { t0, duration, s0, s1 } => {
                let d = duration.max(f64::MIN_POSITIVE);
                let sg = smoothstep((t - t0) / d);
                let ds = s1 - s0;
                Scalar3 { x: s0 + ds * sg.x, dx: ds * sg.dx / d, ddx: ds * sg.ddx / (d * d) }
            }
            TimeScaling::Cruise { t0, ramp, rate } => {
                let tr = t - t0;
                if tr <= 0.0 {
                    return Scalar3::default();
                }
                let r = ramp.max(f64::MIN_POSITIVE);
                // ṡ = rate σ(τ), τ = tr/r; s = rate r ∫σ = rate r (2.5τ⁴ − 3τ⁵ + τ⁶) while ramping
                if tr < r {
                    let tau = tr / r;
                    let sg = smoothstep(tau);
                    let integral = tau.powi(4) * (2.5 - 3.0 * tau + tau * tau);
                    Scalar3 { x: rate * r * integral, dx: rate * sg.x, ddx: rate * sg.dx / r }
                } else {
                    // ∫₀¹σ = 1/2
                    Scalar3 { x: rate * (0.5 * r + (tr - r)), dx: rate, ddx: 0.0 }
                }
            }
            TimeScaling::Oscillate { t0, ramp, amplitude, period } => {
                let tr = t - t0;
                if tr <= 0.0 {
                    return Scalar3::default();
                }
                let r = ramp.max(f64::MIN_POSITIVE);
                let w = 2.0 * std::f64::consts::PI / period;
                let env = smoothstep(tr / r);
                let (e, de, dde) = (env.x, env.dx / r, env.ddx / (r * r));
                let (sn, cs) = (w * tr).sin_cos();
                Scalar3 {
                    x: amplitude * e * sn,
                    dx: amplitude * (de * sn + e * w * cs),
                    ddx: amplitude * (dde * sn + 2.0 * de * w * cs - e * w * w * sn),
                }
            }
        }
    }
}

/// A desired-force profile F_des(t) \[N\] with its derivatives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ForceProfile {
    /// Constant F.
    Constant {
        /// Force \[N\].
        value: f64,
    },
    /// C² ramp from `from` to `to` over [t0, t0 + duration].
    Ramp {
        /// Start time \[s\].
        t0: f64,
        /// Duration \[s\].
        duration: f64,
        /// Start force \[N\].
        from: f64,
        /// End force \[N\].
        to: f64,
    },
    /// Piecewise-constant levels joined by C² transitions of `transition` seconds: level i holds
    /// from `times[i]`; before `times[0]` the first level holds (e.g. 5 ↔ 10 N in Exp. 4).
    Steps {
        /// Switching times \[s\], increasing.
        times: Vec<f64>,
        /// Levels \[N\], one per switching time.
        levels: Vec<f64>,
        /// Duration of each transition \[s\].
        transition: f64,
    },
    /// Sinusoid around `mean`: mean + amplitude sin(2π t/period).
    Sine {
        /// Mean \[N\].
        mean: f64,
        /// Amplitude \[N\].
        amplitude: f64,
        /// Period \[s\].
        period: f64,
    },
}

impl ForceProfile {
    /// A constant force.
    pub fn constant(value: f64) -> Self {
        ForceProfile::Constant { value }
    }

    /// F_des(t), Ḟ_des, F̈_des.
    pub fn eval(&self, t: f64) -> Scalar3 {
        match self {
            ForceProfile::Constant { value } => Scalar3 { x: *value, dx: 0.0, ddx: 0.0 },
            ForceProfile::Ramp { t0, duration, from, to } => {
                let d = duration.max(f64::MIN_POSITIVE);
                let sg = smoothstep((t - t0) / d);
                let df = to - from;
                Scalar3 { x: from + df * sg.x, dx: df * sg.dx / d, ddx: df * sg.ddx / (d * d) }
            }
            ForceProfile::Steps { times, levels, transition } => {
                let mut out = Scalar3 { x: levels.first().copied().unwrap_or(0.0), dx: 0.0, ddx: 0.0 };
                let d = transition.max(f64::MIN_POSITIVE);
                for i in 1..levels.len().min(times.len()) {
                    let sg = smoothstep((t - times[i]) / d);
                    let df = levels[i] - levels[i - 1];
                    out.x += df * sg.x;
                    out.dx += df * sg.dx / d;
                    out.ddx += df * sg.ddx / (d * d);
                }
                out
            }
            ForceProfile::Sine { mean, amplitude, period } => {
                let w = 2.0 * std::f64::consts::PI / period;
                let (sn, cs) = (w * t).sin_cos();
                Scalar3 { x: mean + amplitude * sn, dx: amplitude * w * cs, ddx: -amplitude * w * w * sn }
            }
        }
    }

    /// Check the profile's parameters: every number finite, durations and transitions ≥ 0,
    /// periods > 0, step times increasing and as many as the levels.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |why: String| Err(crate::ControlError::InvalidParameter { what: "force profile", why });
        let positive = |name: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                bad(format!("{name} {x} s must be positive and finite"))
            }
        };
        // 0 is a jump (the C² blend collapses to a step)
        let non_negative = |name: &str, x: f64| {
            if x.is_finite() && x >= 0.0 {
                Ok(())
            } else {
                bad(format!("{name} {x} s must be finite and ≥ 0"))
            }
        };
        match self {
            ForceProfile::Constant { value } => crate::error::finite("force value", &[*value])?,
            ForceProfile::Ramp { t0, duration, from, to } => {
                crate::error::finite("ramp start time", &[*t0])?;
                non_negative("ramp duration", *duration)?;
                crate::error::finite("ramp forces", &[*from, *to])?;
            }
            ForceProfile::Steps { times, levels, transition } => {
                if times.len() != levels.len() || times.is_empty() {
                    return bad(format!(
                        "steps need as many times as levels (got {} and {})",
                        times.len(),
                        levels.len()
                    ));
                }
                crate::error::finite("step times", times)?;
                non_negative("transition", *transition)?;
                if times.windows(2).any(|w| w[1] <= w[0]) {
                    return bad("step times must increase".into());
                }
                if times.windows(2).any(|w| w[1] - w[0] < *transition) {
                    return bad(format!("steps closer than the transition time {transition} s"));
                }
                crate::error::finite("force levels", levels)?;
            }
            ForceProfile::Sine { mean, amplitude, period } => {
                crate::error::finite("sine mean and amplitude", &[*mean, *amplitude])?;
                positive("period", *period)?;
            }
        }
        Ok(())
    }
}

/// A path on the surface with its timing: x_des(t) = path(s(t)) with derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceTrajectory {
    /// The path in surface coordinates.
    pub path: Path,
    /// Its timing.
    pub timing: TimeScaling,
}

impl SurfaceTrajectory {
    /// x_des(t), ẋ_des(t), ẍ_des(t).
    pub fn eval(&self, t: f64) -> Point3 {
        let s = self.timing.eval(t);
        let (p, dp, ddp) = self.path.eval(s.x);
        Point3 {
            x: p,
            dx: [dp[0] * s.dx, dp[1] * s.dx],
            ddx: [ddp[0] * s.dx * s.dx + dp[0] * s.ddx, ddp[1] * s.dx * s.dx + dp[1] * s.ddx],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(f: impl Fn(f64) -> Scalar3, t: f64) {
        let h = 1e-5;
        let (a, b, c) = (f(t), f(t + h), f(t - h));
        assert!(((b.x - c.x) / (2.0 * h) - a.dx).abs() < 1e-6 * (1.0 + a.dx.abs()), "d/dt at {t}");
        assert!(((b.dx - c.dx) / (2.0 * h) - a.ddx).abs() < 1e-5 * (1.0 + a.ddx.abs()), "d²/dt² at {t}");
    }

    #[test]
    fn derivatives_are_consistent() {
        let scalings = [
            TimeScaling::Quintic { t0: 0.2, duration: 1.3, s0: 0.5, s1: 2.0 },
            TimeScaling::Cruise { t0: 0.1, ramp: 0.8, rate: 3.0 },
            TimeScaling::Oscillate { t0: 0.0, ramp: 0.5, amplitude: 0.7, period: 1.1 },
        ];
        let forces = [
            ForceProfile::Ramp { t0: 0.2, duration: 0.5, from: 2.0, to: 10.0 },
            ForceProfile::Steps { times: vec![0.0, 0.6, 1.4], levels: vec![5.0, 10.0, 5.0], transition: 0.3 },
            ForceProfile::Sine { mean: 7.0, amplitude: 2.0, period: 0.8 },
        ];
        for t in [0.05, 0.3, 0.55, 0.77, 1.0, 1.35, 2.2] {
            for s in &scalings {
                fd_check(|t| s.eval(t), t);
            }
            for f in &forces {
                fd_check(|t| f.eval(t), t);
            }
            let paths = [
                Path::Circle { center: [0.1, 0.2], radius: 0.05, phase: 0.3 },
                Path::Eight { center: [0.0, 0.0], a: 0.1, b: 0.08 },
                Path::Lissajous { center: [0.0, 0.1], a: 0.1, b: 0.05, ratio: 2.0, phase: 0.2 },
                Path::Line { from: [0.0, 0.0], to: [0.1, -0.2] },
            ];
            for p in paths {
                let tr = SurfaceTrajectory { path: p, timing: scalings[1] };
                for k in 0..2 {
                    fd_check(
                        |t| {
                            let e = tr.eval(t);
                            Scalar3 { x: e.x[k], dx: e.dx[k], ddx: e.ddx[k] }
                        },
                        t,
                    );
                }
            }
        }
        // cruise reaches its rate; steps reach their levels
        assert!((scalings[1].eval(5.0).dx - 3.0).abs() < 1e-12);
        assert!((forces[1].eval(1.0).x - 10.0).abs() < 1e-12 && (forces[1].eval(3.0).x - 5.0).abs() < 1e-12);
    }

    #[test]
    fn bad_profiles_are_rejected() {
        let p = ForceProfile::Steps { times: vec![0.0, 0.1], levels: vec![5.0, 10.0], transition: 0.3 };
        assert!(p.validate().is_err());
        let p = ForceProfile::Steps { times: vec![0.0], levels: vec![5.0, 10.0], transition: 0.3 };
        assert!(p.validate().is_err());
    }

    #[test]
    fn non_finite_parameters_are_rejected() {
        let nan = f64::NAN;
        let bad = [
            ForceProfile::Sine { mean: 5.0, amplitude: 1.0, period: nan },
            ForceProfile::Sine { mean: nan, amplitude: 1.0, period: 1.0 },
            ForceProfile::Steps { times: vec![0.0, 1.0], levels: vec![5.0, 10.0], transition: nan },
            ForceProfile::Steps { times: vec![0.0, nan], levels: vec![5.0, 10.0], transition: 0.1 },
            ForceProfile::Ramp { t0: 0.0, duration: nan, from: 2.0, to: 10.0 },
            ForceProfile::Ramp { t0: 0.0, duration: -1.0, from: 2.0, to: 10.0 },
            ForceProfile::Constant { value: f64::INFINITY },
        ];
        for p in bad {
            let e = p.validate().expect_err(&format!("{p:?}"));
            assert!(
                matches!(
                    e,
                    crate::ControlError::InvalidParameter { .. } | crate::ControlError::NonFinite { .. }
                ),
                "{p:?}: {e:?}"
            );
        }
        // a zero transition is a jump, and valid
        let jump = ForceProfile::Steps { times: vec![0.0, 1.0], levels: vec![5.0, 10.0], transition: 0.0 };
        assert!(jump.validate().is_ok() && jump.eval(1.5).x == 10.0);
    }
}
