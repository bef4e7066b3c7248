//! Validation of the plant configuration: every check names the key it rejects.

use super::*;

impl PlantConfig {
    /// The rigid-joint, rigid-contact plant of the paper's Simulation #1 (true force feedback).
    pub fn simulation1() -> Self {
        Self {
            joints: JointsConfig::Rigid {},
            contact: ContactConfig::Rigid(RigidContact::default()),
            ..Self::default()
        }
    }

    /// The integration scheme used: `rates.integrator` with `auto` resolved (RK4 with the rigid
    /// contact, semi-implicit otherwise). Never returns [`Integrator::Auto`].
    pub fn integrator(&self) -> Integrator {
        match self.rates.integrator {
            Integrator::Auto if matches!(self.contact, ContactConfig::Rigid(_)) => Integrator::Rk4,
            Integrator::Auto => Integrator::SemiImplicit,
            s => s,
        }
    }

    /// The step rate \[Hz\] of the scheme in use: `rates.integrator_hz`, or by default 6 kHz for
    /// RK4, and for the semi-implicit scheme the torque-loop rate with flexible joints (one step
    /// per torque tick) and twice it with rigid joints (no torque loop; measured: at one step
    /// per 3 kHz tick the rigid-joint Exp. 3 sweep at 2.5× the path speed differs from RK4 by
    /// 6 % (0.024 N) in the force-error max, at 6 kHz by 3 % (0.012 N)).
    pub fn integrator_hz(&self) -> u32 {
        match (self.rates.integrator_hz, self.integrator()) {
            (Some(hz), _) => hz,
            (None, Integrator::SemiImplicit) if matches!(self.joints, JointsConfig::Rigid {}) => {
                self.rates.torque_loop_hz.saturating_mul(2)
            }
            (None, Integrator::SemiImplicit) => self.rates.torque_loop_hz,
            (None, _) => RK4_DEFAULT_HZ,
        }
    }

    /// The integrator step \[s\] of the scheme in use (1 / [`PlantConfig::integrator_hz`]).
    pub fn integrator_dt(&self) -> f64 {
        1.0 / f64::from(self.integrator_hz())
    }

    /// Integrator steps per torque-loop tick of the scheme in use.
    pub fn steps_per_torque_tick(&self) -> u32 {
        self.integrator_hz() / self.rates.torque_loop_hz
    }

    /// Check value ranges and combinations; the error names the key. Lengths of per-joint
    /// lists are checked against the model when the simulator is built.
    pub fn validate(&self) -> Result<()> {
        let d = self.measurement_delay;
        if !(d.is_finite() && (0.0..=MAX_MEASUREMENT_DELAY).contains(&d)) {
            return Err(SimError::config(
                "measurement_delay",
                format!("{d} s must be between 0 and {MAX_MEASUREMENT_DELAY} s"),
            ));
        }
        // rates: the step divides both periods
        let r = &self.rates;
        if r.control_hz == 0 {
            return Err(SimError::config("rates.control_hz", "must be positive".into()));
        }
        for (key, hz) in [
            ("rates.control_hz", r.control_hz),
            ("rates.torque_loop_hz", r.torque_loop_hz),
            ("rates.integrator_hz", self.integrator_hz()),
        ] {
            if hz > MAX_RATE_HZ {
                return Err(SimError::config(
                    key,
                    format!("{hz} Hz exceeds the limit of {MAX_RATE_HZ} Hz (a step below 1 µs)"),
                ));
            }
        }
        if r.torque_loop_hz == 0 || !r.torque_loop_hz.is_multiple_of(r.control_hz) {
            return Err(SimError::config(
                "rates.torque_loop_hz",
                format!(
                    "{} must be a positive multiple of rates.control_hz = {}",
                    r.torque_loop_hz, r.control_hz
                ),
            ));
        }
        let hz = self.integrator_hz();
        if hz == 0 || !hz.is_multiple_of(r.torque_loop_hz) {
            return Err(SimError::config(
                "rates.integrator_hz",
                format!("{hz} must be a positive multiple of rates.torque_loop_hz = {}", r.torque_loop_hz),
            ));
        }
        // the plant's stiff modes need a fine enough step (J7's link mode ≈ 3.8e3 rad/s with
        // the default flexible joints; RK4 is stable for h·ω ≲ 2.8) and the discrete torque
        // loop (60–80 Hz bandwidth) a fast enough sampling
        let flexible = matches!(self.joints, JointsConfig::Flexible(_));
        if flexible && hz < MIN_INTEGRATOR_HZ {
            return Err(SimError::config(
                "rates.integrator_hz",
                format!(
                    "{hz} Hz is below the minimum of {MIN_INTEGRATOR_HZ} Hz for the flexible joints \
                     (too coarse a step for the joint springs)"
                ),
            ));
        }
        if flexible && self.integrator() == Integrator::Rk4 && hz < MIN_RK4_FLEXIBLE_HZ {
            return Err(SimError::config(
                "rates.integrator_hz",
                format!(
                    "{hz} Hz: RK4 on the flexible joints needs at least {MIN_RK4_FLEXIBLE_HZ} Hz \
                     (the stiffest joint mode is unstable at a coarser step)"
                ),
            ));
        }
        if flexible && self.torque_loop.enabled && r.torque_loop_hz < MIN_TORQUE_LOOP_HZ {
            return Err(SimError::config(
                "rates.torque_loop_hz",
                format!(
                    "{} Hz: the joint torque loop of the flexible joints needs at least \
                     {MIN_TORQUE_LOOP_HZ} Hz (unstable at a coarser sampling)",
                    r.torque_loop_hz
                ),
            ));
        }
        if r.integrator == Integrator::SemiImplicit && matches!(self.contact, ContactConfig::Rigid(_)) {
            return Err(SimError::config(
                "rates.integrator",
                "\"semi_implicit\" does not handle the rigid contact (contact.kind = \"rigid\"); \
                 use \"rk4\" or \"auto\""
                    .into(),
            ));
        }
        // joints
        if let JointsConfig::Flexible(f) = &self.joints {
            f.k.check("joints.k", "positive and finite", positive)?;
            f.d.check("joints.d", "non-negative and finite", non_negative)?;
            f.b.check("joints.b", "positive and finite", positive)?;
        }
        // torque loop
        let t = &self.torque_loop;
        t.k_t.check("torque_loop.k_t", "non-negative and finite", non_negative)?;
        if let Some(ks) = &t.k_s {
            ks.check("torque_loop.k_s", "non-negative and finite", non_negative)?;
        }
        if !non_negative(t.damping_ratio) {
            return Err(SimError::config(
                "torque_loop.damping_ratio",
                format!("value {} must be non-negative and finite", num(t.damping_ratio)),
            ));
        }
        // friction
        let f = &self.friction;
        f.coulomb.check("friction.coulomb", "non-negative and finite", non_negative)?;
        f.viscous.check("friction.viscous", "non-negative and finite", non_negative)?;
        if !positive(f.v_s) {
            return Err(SimError::config(
                "friction.v_s",
                format!("value {} must be positive and finite", num(f.v_s)),
            ));
        }
        // contact
        match &self.contact {
            ContactConfig::None {} => {}
            ContactConfig::Rigid(c) => {
                if !matches!(self.joints, JointsConfig::Rigid {}) {
                    return Err(SimError::config(
                        "contact.kind",
                        "rigid contact needs rigid joints (joints.kind = \"rigid\")".into(),
                    ));
                }
                if !non_negative(c.baumgarte) {
                    return Err(SimError::config(
                        "contact.baumgarte",
                        format!("value {} must be non-negative and finite", num(c.baumgarte)),
                    ));
                }
                if !non_negative(c.tolerance) {
                    return Err(SimError::config(
                        "contact.tolerance",
                        format!("value {} must be non-negative and finite", num(c.tolerance)),
                    ));
                }
            }
            ContactConfig::Compliant(c) => {
                let checks: [(&str, f64, bool); 7] = [
                    ("contact.stiffness", c.stiffness, positive(c.stiffness)),
                    ("contact.damping", c.damping, non_negative(c.damping)),
                    ("contact.exponent", c.exponent, c.exponent.is_finite() && c.exponent >= 1.0),
                    ("contact.mu", c.mu, non_negative(c.mu)),
                    ("contact.viscous", c.viscous, non_negative(c.viscous)),
                    ("contact.v_s", c.v_s, positive(c.v_s)),
                    ("contact.depth", c.depth, positive(c.depth)),
                ];
                for (key, v, ok) in checks {
                    if !ok {
                        let what = match key {
                            "contact.exponent" => "finite and at least 1",
                            "contact.stiffness" | "contact.v_s" | "contact.depth" => "positive and finite",
                            _ => "non-negative and finite",
                        };
                        return Err(SimError::config(key, format!("value {} must be {what}", num(v))));
                    }
                }
            }
        }
        // sensor
        match &self.sensor {
            SensorConfig::ForceTorque(s) => {
                if !non_negative(s.noise) {
                    return Err(SimError::config(
                        "sensor.noise",
                        format!("value {} must be non-negative and finite", num(s.noise)),
                    ));
                }
                if let Some(b) = s.bias.iter().find(|b| !b.is_finite()) {
                    return Err(SimError::config("sensor.bias", format!("value {} must be finite", num(*b))));
                }
                if !positive(s.cutoff) {
                    return Err(SimError::config(
                        "sensor.cutoff",
                        format!("value {} must be positive and finite", num(s.cutoff)),
                    ));
                }
            }
            SensorConfig::Observer(o) => {
                if !positive(o.gain) {
                    return Err(SimError::config(
                        "sensor.gain",
                        format!("value {} must be positive and finite", num(o.gain)),
                    ));
                }
            }
            SensorConfig::True {} | SensorConfig::None {} => {}
        }
        // limits
        if let Some(m) = &self.limits.motor_torque {
            m.check("limits.motor_torque", "positive (not NaN)", |v| v > 0.0)?;
        }
        Ok(())
    }

    /// The same configuration for a model reduced to the joints `kept` (indices into the
    /// current joint order, e.g. after locking joints): every per-joint list keeps those entries.
    pub fn select_joints(&self, kept: &[usize]) -> Result<PlantConfig> {
        let mut c = self.clone();
        if let JointsConfig::Flexible(f) = &mut c.joints {
            f.k = f.k.select(kept, "joints.k")?;
            f.d = f.d.select(kept, "joints.d")?;
            f.b = f.b.select(kept, "joints.b")?;
        }
        c.torque_loop.k_t = c.torque_loop.k_t.select(kept, "torque_loop.k_t")?;
        if let Some(ks) = &c.torque_loop.k_s {
            c.torque_loop.k_s = Some(ks.select(kept, "torque_loop.k_s")?);
        }
        c.friction.coulomb = c.friction.coulomb.select(kept, "friction.coulomb")?;
        c.friction.viscous = c.friction.viscous.select(kept, "friction.viscous")?;
        if let Some(m) = &c.limits.motor_torque {
            c.limits.motor_torque = Some(m.select(kept, "limits.motor_torque")?);
        }
        Ok(c)
    }
}
