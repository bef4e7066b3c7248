//! The checks of a scenario's values, one function per type of `schema.rs` (in its order):
//! every value finite and within its documented range ([`limits`]), every error naming its
//! key. A new key is checked in the function of its type.

use control::reference::{ForceProfile, Path as P, TimeScaling as T};
use nalgebra::DVector;

use super::check::Check;
use super::{
    ControllerArmature, LawKind, LawSpec, MapParameter, MapSpec, MetricsSpec, ModelSpec, REFLECTED_MOTOR,
    ReferenceSpec, RobotSpec, Scenario, ScenarioError, SurfaceSpec, SweepSpec, limits, num,
};

impl Scenario {
    /// The whole case, as a loaded file must be; `path` names the file in messages.
    pub(super) fn validate(&self, path: &str) -> Result<(), ScenarioError> {
        let v = Check::new(path);
        // quantities that size memory and time
        v.positive("duration", self.duration)?;
        v.at_most("duration", self.duration, limits::MAX_DURATION, "s of simulated time per run")?;
        v.count("laws", self.laws.len(), limits::MAX_LAWS)?;
        self.sweep.validate(&v)?;
        v.plant("plant", &self.plant)?;
        // the run's ticks, steps and log size (joints counted from q0; the model checks its length)
        if let Err(e) = lwr_sim::run_ticks(&self.plant, self.q0.len(), self.duration) {
            return match e {
                lwr_sim::SimError::TooLarge { what, value, limit, why } => Err(ScenarioError::TooLarge {
                    path: path.into(),
                    key: "duration".into(),
                    value,
                    limit,
                    why: format!("{what}: {why}"),
                }),
                lwr_sim::SimError::Config { message, .. } => v.invalid("duration", message),
                e => v.invalid("duration", e.to_string()),
            };
        }
        if self.laws.is_empty() {
            return v.invalid("laws", "at least one law".into());
        }
        if self.metrics.seeds > 1
            && !matches!(self.plant.sensor, lwr_sim::config::SensorConfig::ForceTorque(_))
        {
            return v.invalid(
                "metrics.seeds",
                format!(
                    "{} seeds need the `force_torque` sensor (plant.sensor), the only one with noise to seed",
                    self.metrics.seeds
                ),
            );
        }
        // the controller armature on this case's plant (before the maps, which vary it)
        self.controller_armature(self.q0.len(), path)?;
        self.robot_armature(&v)?;
        for (m, map) in self.maps.iter().enumerate() {
            self.validate_map(&v, m, map)?;
        }
        self.validate_total_steps(&v)?;
        if let Some(i) = self.q0.iter().position(|v| !v.is_finite()) {
            return v.invalid(&format!("q0[{i}]"), "not finite".into());
        }
        for (i, &q) in self.q0.iter().enumerate() {
            v.abs_at_most(&format!("q0[{i}]"), q, limits::MAX_ANGLE, "rad")?;
        }
        self.model.validate(&v)?;
        if self.model.controller_surface_radius_scale != 1.0
            && !matches!(self.surface, SurfaceSpec::Cylinder { .. } | SurfaceSpec::Sphere { .. })
        {
            return v.invalid(
                "model.controller_surface_radius_scale",
                "a radius error needs a cylinder or sphere surface".into(),
            );
        }
        self.surface.validate(&v)?;
        self.reference.validate(&v)?;
        self.metrics.validate(&v, self.duration)?;
        for (i, l) in self.laws.iter().enumerate() {
            l.validate(&v, i)?;
        }
        if let Some(sup) = &self.supervisor {
            match sup.validate() {
                Err(control::ControlError::InvalidParameter { what, why }) => {
                    return v.invalid(&format!("supervisor.{what}"), why);
                }
                Err(e) => return v.invalid("supervisor", e.to_string()),
                Ok(()) => {}
            }
        }
        if let Some(r) = &self.robot {
            r.validate(&v)?;
        }
        // last: a study's cases are this one with a change, so this case's own errors come first
        self.validate_studies(&v, path)
    }

    /// Map `m`: its sizes, its laws, its plant and robot, and the case at every one of its
    /// values (errors under `maps[m]`).
    fn validate_map(&self, v: &Check<'_>, m: usize, map: &MapSpec) -> Result<(), ScenarioError> {
        let path = v.source();
        v.count(&format!("maps[{m}].values"), map.values.len(), limits::MAX_SWEEP_POINTS)?;
        v.count(&format!("maps[{m}].speeds"), map.speeds.len(), limits::MAX_SWEEP_POINTS)?;
        if map.values.is_empty() || map.speeds.is_empty() {
            return v.invalid(&format!("maps[{m}]"), "needs at least one value and one speed".into());
        }
        for (i, &f) in map.speeds.iter().enumerate() {
            v.speed_factor(&format!("maps[{m}].speeds[{i}]"), f)?;
        }
        for l in &map.laws {
            if !self.laws.iter().any(|x| &x.name == l) {
                let names: Vec<&str> = self.laws.iter().map(|x| x.name.as_str()).collect();
                return v.invalid(
                    &format!("maps[{m}].laws"),
                    format!("no law named `{l}` (laws: {})", names.join(", ")),
                );
            }
        }
        if map.parameter.of_a_link() == map.link.trim().is_empty() {
            let why = if map.parameter.of_a_link() {
                "empty: a link parameter needs the URDF link it changes"
            } else {
                "only a `link_mass` or `link_com_offset` map names a link"
            };
            return v.invalid(&format!("maps[{m}].link"), why.into());
        }
        if let Some(d) = map.com_direction {
            if map.parameter != MapParameter::LinkComOffset {
                return v.invalid(
                    &format!("maps[{m}].com_direction"),
                    "only a `link_com_offset` map moves a CoM along a direction".into(),
                );
            }
            let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(n.is_finite() && n > 1e-9) {
                return v.invalid(
                    &format!("maps[{m}].com_direction"),
                    "must be a finite, non-zero vector (the link-frame direction of the CoM shift)".into(),
                );
            }
        }
        let mut base = self.clone();
        // a map's runs are one seed each
        base.metrics.seeds = 0;
        if let Some(p) = &map.plant {
            v.plant(&format!("maps[{m}].plant"), p)?;
            base.plant = p.clone();
        }
        if let Some(mm) = &map.model {
            base.model = mm.clone();
            // the whole case with this robot (and plant), its errors under maps[m]
            let mut one = base.clone();
            one.maps.clear();
            one.validate(path).map_err(|e| match e {
                ScenarioError::Invalid { path, key, why } => {
                    ScenarioError::Invalid { path, key: format!("maps[{m}].{key}"), why }
                }
                ScenarioError::TooLarge { path, key, value, limit, why } => {
                    ScenarioError::TooLarge { path, key: format!("maps[{m}].{key}"), value, limit, why }
                }
                e => e,
            })?;
        }
        if !map.laws.is_empty() {
            base.laws.retain(|l| map.laws.contains(&l.name));
        }
        for &x in &map.values {
            let point = base.with_map_value(map, x).map_err(|e| match e {
                ScenarioError::Invalid { why, .. } => {
                    ScenarioError::Invalid { path: path.into(), key: format!("maps[{m}].values"), why }
                }
                e => e,
            })?;
            // the controller armature at this point (e.g. B / (1 + K_T) at the map's K_T)
            point.controller_armature(self.q0.len(), path).map_err(|e| match e {
                ScenarioError::Invalid { key, why, .. } => ScenarioError::Invalid {
                    path: path.into(),
                    key: format!("maps[{m}].{key}"),
                    why: format!("{why} (at value {})", num(x)),
                },
                e => e,
            })?;
        }
        Ok(())
    }

    /// The studies (`[[ablations]]`, `[configurations]`, `[[tuning]]`): their sizes, speeds and
    /// names, and every case they derive validated whole, its errors under the study's key.
    fn validate_studies(&self, v: &Check<'_>, path: &str) -> Result<(), ScenarioError> {
        for (i, a) in self.ablations.iter().enumerate() {
            let key = format!("ablations[{i}]");
            if a.label.trim().is_empty() {
                return v.invalid(
                    &format!("{key}.label"),
                    "empty (it titles the section and names its files)".into(),
                );
            }
            if self.ablations[..i].iter().any(|b| b.label == a.label) {
                return v.invalid(
                    &format!("{key}.label"),
                    format!("`{}` is the label of an earlier ablation", a.label),
                );
            }
            study_speeds(v, &format!("{key}.speeds"), &a.speeds)?;
            v.count(&format!("{key}.laws"), a.laws.len(), limits::MAX_LAWS)?;
            self.ablation_case(a).validate(path).map_err(|e| rekey(e, |k| format!("{key}.{k}")))?;
        }
        if let Some(c) = &self.configurations {
            v.count("configurations.q0", c.q0.len(), limits::MAX_SWEEP_POINTS)?;
            if c.q0.len() < 2 {
                return v.invalid(
                    "configurations.q0",
                    "needs at least two start configurations to compare".into(),
                );
            }
            study_speeds(v, "configurations.speeds", &c.speeds)?;
            for name in &c.laws {
                self.study_law(name, "configurations.laws")?;
            }
            for (k, q0) in c.q0.iter().enumerate() {
                if q0.len() != self.q0.len() {
                    return v.invalid(
                        &format!("configurations.q0[{k}]"),
                        format!("has {} values; q0 has {}", q0.len(), self.q0.len()),
                    );
                }
                self.configuration_case(c, q0).validate(path).map_err(|e| {
                    rekey(e, |key| match key.strip_prefix("q0") {
                        Some(rest) => format!("configurations.q0[{k}]{rest}"),
                        None => format!("configurations.q0[{k}]: {key}"),
                    })
                })?;
            }
        }
        for (t, spec) in self.tuning.iter().enumerate() {
            let key = format!("tuning[{t}]");
            study_speeds(v, &format!("{key}.speeds"), &spec.speeds)?;
            for (name, list) in [("kp", &spec.kp), ("ki", &spec.ki)] {
                v.count(&format!("{key}.{name}"), list.len(), limits::MAX_SWEEP_POINTS)?;
                if list.is_empty() {
                    return v.invalid(&format!("{key}.{name}"), "needs at least one gain".into());
                }
            }
            let law = self.study_law(&spec.law, &format!("{key}.law"))?;
            if law.laws[0].kind == LawKind::Impedance {
                return v.invalid(
                    &format!("{key}.law"),
                    format!("`{}` is an impedance law: it has no force feedback to tune", spec.law),
                );
            }
            if !spec.against.is_empty() {
                self.study_law(&spec.against, &format!("{key}.against"))?;
            }
            for &kp in &spec.kp {
                for &ki in &spec.ki {
                    self.tuning_case(spec, kp, ki)?.validate(path).map_err(|e| {
                        rekey(e, |k| format!("{key} at (k_P, k_I) = ({}, {}): {k}", num(kp), num(ki)))
                    })?;
                }
            }
        }
        Ok(())
    }

    /// The whole scenario: every law at 1×, at every sweep speed and every map point.
    fn validate_total_steps(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        let map_runs: usize = self
            .maps
            .iter()
            .map(|m| {
                m.values.len()
                    * m.speeds.len()
                    * if m.laws.is_empty() { self.laws.len() } else { m.laws.len() }
            })
            .sum();
        let seeds = self.metrics.seeds.max(1) as usize;
        let runs =
            (self.laws.len() * (seeds + self.sweep.speeds.len()) + map_runs + self.study_runs()) as f64;
        let total = runs * self.duration * f64::from(self.plant.integrator_hz());
        if total > limits::MAX_TOTAL_STEPS {
            return Err(ScenarioError::TooLarge {
                path: v.source().into(),
                key: "duration".into(),
                value: total,
                limit: limits::MAX_TOTAL_STEPS,
                why: format!(
                    "integrator steps of the whole scenario ({runs} runs: laws × (metrics.seeds + sweep.speeds) + maps + studies); \
                     shorten the duration, the seeds, the sweep, the maps or the studies"
                ),
            });
        }
        Ok(())
    }

    /// The controller model's joint armature for `n` joints ([`ModelSpec::controller_armature`]):
    /// `None` without one; `"reflected_motor"` is B / (1 + K_T) per joint from this case's
    /// `[plant]` (B without the torque loop). Errors name `model.controller_armature` (rigid
    /// joints, an unknown name, a wrong length, a negative, non-finite or too large value) or
    /// the plant key whose list does not fit `n` joints.
    pub fn controller_armature(&self, n: usize, path: &str) -> Result<Option<Vec<f64>>, ScenarioError> {
        const KEY: &str = "model.controller_armature";
        let bad = |key: &str, why: String| ScenarioError::Invalid { path: path.into(), key: key.into(), why };
        let a = match &self.model.controller_armature {
            None => return Ok(None),
            Some(ControllerArmature::Named(name)) if name == REFLECTED_MOTOR => {
                let lwr_sim::config::JointsConfig::Flexible(f) = &self.plant.joints else {
                    return Err(bad(
                        KEY,
                        format!("\"{REFLECTED_MOTOR}\" needs flexible joints (plant.joints is rigid)"),
                    ));
                };
                let sim = |e: lwr_sim::SimError| match e {
                    lwr_sim::SimError::Config { key, message } => bad(&format!("plant.{key}"), message),
                    e => bad("plant", e.to_string()),
                };
                let b = f.b.resolve(n, "joints.b").map_err(sim)?;
                let k_t = if self.plant.torque_loop.enabled {
                    self.plant.torque_loop.k_t.resolve(n, "torque_loop.k_t").map_err(sim)?
                } else {
                    DVector::zeros(n)
                };
                b.iter().zip(k_t.iter()).map(|(b, k)| b / (1.0 + k)).collect::<Vec<f64>>()
            }
            Some(ControllerArmature::Named(name)) => {
                return Err(bad(
                    KEY,
                    format!("unknown armature \"{name}\" (\"{REFLECTED_MOTOR}\" or a list)"),
                ));
            }
            Some(ControllerArmature::Each(v)) => {
                if v.len() != n {
                    return Err(bad(KEY, format!("{} values for a {n}-joint model", v.len())));
                }
                v.clone()
            }
        };
        for (i, &x) in a.iter().enumerate() {
            if !(x.is_finite() && x >= 0.0) {
                return Err(bad(&format!("{KEY}[{i}]"), format!("{} kg·m² must be ≥ 0 and finite", num(x))));
            }
            Check::new(path).at_most(&format!("{KEY}[{i}]"), x, limits::MAX_ARMATURE, "kg·m²")?;
        }
        Ok(Some(a))
    }
}

impl ModelSpec {
    /// `[model]`: the inertia scale, the tool offset, the locked joints (the armature needs the
    /// plant: [`Scenario::controller_armature`]).
    fn validate(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        let scale = self.controller_inertia_scale;
        if !(scale.is_finite() && scale > 0.0) {
            return v.invalid("model.controller_inertia_scale", format!("{} must be positive", num(scale)));
        }
        v.at_most(
            "model.controller_inertia_scale",
            scale,
            limits::MAX_INERTIA_SCALE,
            "a model error factor",
        )?;
        for (i, &x) in self.tool_offset.iter().enumerate() {
            v.length(&format!("model.tool_offset[{i}]"), x)?;
        }
        v.length("model.controller_surface_offset", self.controller_surface_offset)?;
        let r = self.controller_surface_radius_scale;
        if !(r.is_finite() && r > 0.0) {
            return v
                .invalid("model.controller_surface_radius_scale", format!("{} must be positive", num(r)));
        }
        for (i, l) in self.locked.iter().enumerate() {
            v.abs_at_most(&format!("model.locked[{i}].value"), l.value, limits::MAX_ANGLE, "rad or m")?;
        }
        for (i, e) in self.controller_link_errors.iter().enumerate() {
            let key = format!("model.controller_link_errors[{i}]");
            if e.link.trim().is_empty() {
                return v.invalid(&format!("{key}.link"), "empty: name a link of the URDF".into());
            }
            if self.controller_link_errors[..i].iter().any(|x| x.link == e.link) {
                return v.invalid(&format!("{key}.link"), format!("`{}` listed twice: give it once", e.link));
            }
            let s = e.mass_scale;
            if !(s.is_finite() && s >= 0.0) {
                return v.invalid(&format!("{key}.mass_scale"), format!("{} must be ≥ 0 and finite", num(s)));
            }
            v.at_most(&format!("{key}.mass_scale"), s, limits::MAX_INERTIA_SCALE, "a model error factor")?;
            for (j, &x) in e.com_offset.iter().enumerate() {
                v.length(&format!("{key}.com_offset[{j}]"), x)?;
            }
        }
        Ok(())
    }
}

impl SurfaceSpec {
    /// `[surface]`: sizes, the mesh file's options, the placement.
    fn validate(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        let (origin, rpy) = match self {
            SurfaceSpec::Plane { origin, rpy, .. } => (origin, rpy),
            SurfaceSpec::Cylinder { radius, half_height, origin, rpy, .. } => {
                v.radius("surface.radius", *radius)?;
                v.positive_length("surface.half_height", *half_height)?;
                (origin, rpy)
            }
            SurfaceSpec::Sphere { radius, origin, rpy, .. } => {
                v.radius("surface.radius", *radius)?;
                (origin, rpy)
            }
            SurfaceSpec::Mesh { file, scale, weld_tolerance, origin, rpy, .. } => {
                if file.trim().is_empty() {
                    return v.invalid("surface.file", "an OBJ or STL file is needed".into());
                }
                v.positive("surface.scale", *scale)?;
                v.at_most("surface.scale", *scale, limits::MAX_MESH_SCALE, "from file units to m")?;
                v.finite("surface.weld_tolerance", *weld_tolerance)?;
                if *weld_tolerance < 0.0 {
                    return v.invalid(
                        "surface.weld_tolerance",
                        format!(
                            "{} m must not be negative (0 welds only equal vertices)",
                            num(*weld_tolerance)
                        ),
                    );
                }
                v.length("surface.weld_tolerance", *weld_tolerance)?;
                (origin, rpy)
            }
        };
        for i in 0..3 {
            v.length(&format!("surface.origin[{i}]"), origin[i])?;
            v.abs_at_most(&format!("surface.rpy[{i}]"), rpy[i], limits::MAX_ANGLE, "rad")?;
        }
        Ok(())
    }
}

impl LawSpec {
    /// `[[laws]]` entry `i`: the keys its kind accepts, gains, force feedback, impedance offset,
    /// activation (a gains preset's name is checked when the file is parsed:
    /// [`GainPreset`](super::GainPreset)).
    fn validate(&self, v: &Check<'_>, i: usize) -> Result<(), ScenarioError> {
        self.validate_kind_keys(v, i)?;
        let g = self.gains.gains();
        if let Err(e) = g.validate() {
            return v.invalid(&format!("laws[{i}].gains"), e.to_string());
        }
        if let Err(e) = self.force_feedback.validate() {
            return v.invalid(&format!("laws[{i}].force_feedback"), e.to_string());
        }
        let gk = |k: &str| format!("laws[{i}].gains.{k}");
        for (k, x) in [("k_trans", g.k_trans), ("k_rot", g.k_rot), ("k_null", g.k_null), ("d_null", g.d_null)]
        {
            v.at_most(&gk(k), x, limits::MAX_GAIN, "SI units")?;
        }
        v.at_most(&gk("zeta"), g.zeta, limits::MAX_DAMPING_RATIO, "damping ratio")?;
        let f = &self.force_feedback;
        let fk = |k: &str| format!("laws[{i}].force_feedback.{k}");
        for (k, x) in [("kp", f.kp), ("ki", f.ki), ("kd", f.kd)] {
            v.at_most(&fk(k), x, limits::MAX_GAIN, "SI units")?;
        }
        if f.i_limit.is_finite() {
            v.at_most(&fk("i_limit"), f.i_limit, limits::MAX_FORCE, "N")?;
        }
        v.length(&format!("laws[{i}].impedance_offset"), self.impedance_offset)?;
        if let Some(a) = &self.activation {
            let ak = |k: &str| format!("laws[{i}].activation.{k}");
            v.force(&ak("f_on"), a.f_on)?;
            v.force(&ak("f_off"), a.f_off)?;
            v.length(&ak("phi_on"), a.phi_on)?;
            v.length(&ak("phi_off"), a.phi_off)?;
            v.positive(&ak("duration"), a.duration)?;
            v.at_most(&ak("duration"), a.duration, limits::MAX_DURATION, "s")?;
        }
        Ok(())
    }
}

impl LawSpec {
    /// `drop_terms` only on a `hybrid` law, each term once; `feedforward` only on a
    /// `conventional` one. The message names the law and its kind.
    fn validate_kind_keys(&self, v: &Check<'_>, i: usize) -> Result<(), ScenarioError> {
        let (name, kind) = (&self.name, self.kind.as_str());
        if !self.drop_terms.is_empty() && self.kind != LawKind::Hybrid {
            return v.invalid(
                &format!("laws[{i}].drop_terms"),
                format!("law `{name}` is `kind = \"{kind}\"`: only a `hybrid` law drops terms of eq. 19"),
            );
        }
        for (k, t) in self.drop_terms.iter().enumerate() {
            if self.drop_terms[..k].contains(t) {
                return v.invalid(
                    &format!("laws[{i}].drop_terms[{k}]"),
                    format!("law `{name}`: `{}` is listed twice", t.as_str()),
                );
            }
        }
        if self.feedforward && self.kind != LawKind::Conventional {
            return v.invalid(
                &format!("laws[{i}].feedforward"),
                format!(
                    "law `{name}` is `kind = \"{kind}\"`: only a `conventional` law takes eq. 16's feed-forward \
                     (the proposed law has it already)"
                ),
            );
        }
        Ok(())
    }
}

impl ReferenceSpec {
    /// `[reference]`: yaw, path, timing, force profile.
    fn validate(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        v.abs_at_most("reference.yaw", self.yaw, limits::MAX_ANGLE, "rad")?;
        let pk = |k: &str| format!("reference.trajectory.path.{k}");
        let centre = |c: &[f64; 2], k: &str| -> Result<(), ScenarioError> {
            v.length(&pk(&format!("{k}[0]")), c[0])?;
            v.length(&pk(&format!("{k}[1]")), c[1])
        };
        match &self.trajectory.path {
            P::Circle { center, radius, phase } | P::Arc { center, radius, phase } => {
                centre(center, "center")?;
                v.positive_length(&pk("radius"), *radius)?;
                v.abs_at_most(&pk("phase"), *phase, limits::MAX_ANGLE, "rad")?;
            }
            P::Eight { center, a, b } => {
                centre(center, "center")?;
                v.length(&pk("a"), *a)?;
                v.length(&pk("b"), *b)?;
            }
            P::Lissajous { center, a, b, ratio, phase } => {
                centre(center, "center")?;
                v.length(&pk("a"), *a)?;
                v.length(&pk("b"), *b)?;
                v.abs_at_most(&pk("ratio"), *ratio, limits::MAX_RATE, "")?;
                v.abs_at_most(&pk("phase"), *phase, limits::MAX_ANGLE, "rad")?;
            }
            P::Line { from, to } => {
                centre(from, "from")?;
                centre(to, "to")?;
            }
        }
        let tk = |k: &str| format!("reference.trajectory.timing.{k}");
        match &self.trajectory.timing {
            T::Quintic { t0, duration, s0, s1 } => {
                v.time(&tk("t0"), *t0)?;
                v.positive(&tk("duration"), *duration)?;
                v.time(&tk("duration"), *duration)?;
                v.abs_at_most(&tk("s0"), *s0, limits::MAX_PATH_PARAMETER, "")?;
                v.abs_at_most(&tk("s1"), *s1, limits::MAX_PATH_PARAMETER, "")?;
            }
            T::Cruise { t0, ramp, rate } => {
                v.time(&tk("t0"), *t0)?;
                v.time(&tk("ramp"), *ramp)?;
                v.abs_at_most(&tk("rate"), *rate, limits::MAX_RATE, "1/s")?;
            }
            T::Oscillate { t0, ramp, amplitude, period } => {
                v.time(&tk("t0"), *t0)?;
                v.time(&tk("ramp"), *ramp)?;
                v.abs_at_most(&tk("amplitude"), *amplitude, limits::MAX_PATH_PARAMETER, "")?;
                v.positive(&tk("period"), *period)?;
                v.time(&tk("period"), *period)?;
            }
        }
        let fk = |k: &str| format!("reference.force.{k}");
        match &self.force {
            ForceProfile::Constant { value } => v.force(&fk("value"), *value)?,
            ForceProfile::Ramp { t0, duration, from, to } => {
                v.time(&fk("t0"), *t0)?;
                v.time(&fk("duration"), *duration)?;
                v.force(&fk("from"), *from)?;
                v.force(&fk("to"), *to)?;
            }
            ForceProfile::Steps { times, levels, transition } => {
                v.count(&fk("times"), times.len(), limits::MAX_FORCE_STEPS)?;
                for (i, t) in times.iter().enumerate() {
                    v.abs_at_most(&fk(&format!("times[{i}]")), *t, limits::MAX_DURATION, "s")?;
                }
                for (i, f) in levels.iter().enumerate() {
                    v.force(&fk(&format!("levels[{i}]")), *f)?;
                }
                v.time(&fk("transition"), *transition)?;
            }
            ForceProfile::Sine { mean, amplitude, period } => {
                v.force(&fk("mean"), *mean)?;
                v.force(&fk("amplitude"), *amplitude)?;
                v.force(&fk("mean + amplitude"), mean.abs() + amplitude.abs())?;
                v.positive(&fk("period"), *period)?;
                v.time(&fk("period"), *period)?;
            }
        }
        // the profile's own consistency (step times increasing, as many levels as times)
        if let Err(e) = self.force.validate() {
            return v.invalid("reference.force", e.to_string());
        }
        Ok(())
    }
}

impl MetricsSpec {
    /// `[metrics]`: the start of the evaluated phase, inside the run of `duration` s; at most
    /// [`limits::MAX_SEEDS`] seeds.
    fn validate(&self, v: &Check<'_>, duration: f64) -> Result<(), ScenarioError> {
        v.count("metrics.seeds", usize::try_from(self.seeds).unwrap_or(usize::MAX), limits::MAX_SEEDS)?;
        let from = self.from;
        if !(from.is_finite() && from >= 0.0 && from < duration) {
            return v.invalid(
                "metrics.from",
                format!("{} s must be in [0, duration = {} s)", num(from), num(duration)),
            );
        }
        Ok(())
    }
}

impl SweepSpec {
    /// `[sweep]`: how many speed factors, each in range.
    fn validate(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        v.count("sweep.speeds", self.speeds.len(), limits::MAX_SWEEP_POINTS)?;
        for (i, &f) in self.speeds.iter().enumerate() {
            v.speed_factor(&format!("sweep.speeds[{i}]"), f)?;
        }
        Ok(())
    }
}

impl Scenario {
    /// `model.armature`: one finite value ≥ 0 per joint, not with `controller_armature`.
    fn robot_armature(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        const KEY: &str = "model.armature";
        let Some(a) = &self.model.armature else { return Ok(()) };
        if self.model.controller_armature.is_some() {
            return v.invalid(
                KEY,
                "give either `armature` (the robot's) or `controller_armature`, not both".into(),
            );
        }
        if a.len() != self.q0.len() {
            return v.invalid(KEY, format!("{} values for a {}-joint model", a.len(), self.q0.len()));
        }
        for (i, &x) in a.iter().enumerate() {
            if !(x.is_finite() && x >= 0.0) {
                return v.invalid(&format!("{KEY}[{i}]"), format!("{} kg·m² must be ≥ 0 and finite", num(x)));
            }
            v.at_most(&format!("{KEY}[{i}]"), x, limits::MAX_ARMATURE, "kg·m²")?;
        }
        Ok(())
    }
}

impl RobotSpec {
    fn validate(&self, v: &Check<'_>) -> Result<(), ScenarioError> {
        let a = self.address.trim();
        if a.is_empty() || a.len() != self.address.len() {
            return v
                .invalid("robot.address", format!("`{}` is not a host name or IP address", self.address));
        }
        v.count("robot.address", a.len(), limits::MAX_ROBOT_ADDRESS)?;
        if a.chars().any(|c| !(c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | ':' | '_'))) {
            return v.invalid("robot.address", format!("`{a}` is not a host name or IP address"));
        }
        v.positive("robot.observer_gain", self.observer_gain)?;
        v.at_most("robot.observer_gain", self.observer_gain, limits::MAX_ROBOT_OBSERVER_GAIN, "1/s")?;
        v.positive("robot.torque_rate_limit", self.torque_rate_limit)?;
        v.at_most(
            "robot.torque_rate_limit",
            self.torque_rate_limit,
            limits::MAX_ROBOT_TORQUE_RATE,
            "Nm/s, the FR3's torque-rate limit",
        )?;
        v.positive("robot.move_speed", self.move_speed)?;
        v.at_most("robot.move_speed", self.move_speed, limits::MAX_ROBOT_MOVE_SPEED, "rad/s")?;
        v.finite("robot.limit_margin", self.limit_margin)?;
        if self.limit_margin < 0.0 {
            return v.invalid(
                "robot.limit_margin",
                format!("{} rad must not be negative", num(self.limit_margin)),
            );
        }
        v.at_most("robot.limit_margin", self.limit_margin, limits::MAX_ROBOT_LIMIT_MARGIN, "rad")?;
        v.positive("robot.max_approach", self.max_approach)?;
        v.at_most("robot.max_approach", self.max_approach, limits::MAX_ROBOT_APPROACH, "m")?;
        v.positive("robot.max_gap", self.max_gap)?;
        v.at_most("robot.max_gap", self.max_gap, limits::MAX_ROBOT_GAP, "s")?;
        Ok(())
    }
}

/// Speed factors of a study under `key`: at least one, each a valid factor.
fn study_speeds(v: &Check<'_>, key: &str, speeds: &[f64]) -> Result<(), ScenarioError> {
    v.count(key, speeds.len(), limits::MAX_SWEEP_POINTS)?;
    if speeds.is_empty() {
        return v.invalid(key, "needs at least one speed".into());
    }
    for (i, &f) in speeds.iter().enumerate() {
        v.speed_factor(&format!("{key}[{i}]"), f)?;
    }
    Ok(())
}

/// `e` with its key rewritten by `f` (an error of a derived case, named under its study).
fn rekey(e: ScenarioError, f: impl Fn(&str) -> String) -> ScenarioError {
    match e {
        ScenarioError::Invalid { path, key, why } => ScenarioError::Invalid { path, key: f(&key), why },
        ScenarioError::TooLarge { path, key, value, limit, why } => {
            ScenarioError::TooLarge { path, key: f(&key), value, limit, why }
        }
        e => e,
    }
}
