//! Changes of a loaded case: values replaced at dotted keys (as if the file had said so) and
//! the points of a robustness map; both give a case validated like a loaded file.

use super::{LinkError, MapParameter, MapSpec, Scenario, ScenarioError, limits, num};

impl Scenario {
    /// `("laws.0.force_feedback", {"kp": 1.0, "ki": 10.0})` (a number indexes a list). A key
    /// may name a table that the file left to its defaults. The result is validated like a
    /// loaded file; relative paths still resolve against the original file's folder. Errors
    /// name the key: [`ScenarioError::Invalid`] for a path that does not exist,
    /// [`ScenarioError::Parse`] for a value of the wrong type or an unknown field.
    pub fn with_values(&self, edits: &[(&str, serde_json::Value)]) -> Result<Scenario, ScenarioError> {
        let path = self.path();
        let bad =
            |key: &str, why: String| ScenarioError::Invalid { path: path.clone(), key: key.into(), why };
        let mut doc = serde_json::to_value(self)
            .map_err(|e| ScenarioError::Parse { path: path.clone(), message: e.to_string() })?;
        for (key, value) in edits {
            let parts: Vec<&str> = key.split('.').collect();
            if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
                return Err(bad(key, "a dotted key such as `plant.sensor` is needed".into()));
            }
            let mut node = &mut doc;
            for (i, part) in parts.iter().enumerate() {
                let last = i + 1 == parts.len();
                let here = parts[..i].join(".");
                node = match node {
                    serde_json::Value::Object(map) => {
                        if last {
                            map.insert((*part).to_owned(), value.clone());
                            break;
                        }
                        map.entry((*part).to_owned())
                            .or_insert_with(|| serde_json::Value::Object(Default::default()))
                    }
                    serde_json::Value::Array(list) => {
                        let k: usize = part.parse().map_err(|_| {
                            bad(key, format!("`{here}` is a list: index it with a number, not `{part}`"))
                        })?;
                        let len = list.len();
                        let Some(item) = list.get_mut(k) else {
                            return Err(bad(key, format!("`{here}` has {len} entries, no index {k}")));
                        };
                        if last {
                            *item = value.clone();
                            break;
                        }
                        item
                    }
                    _ => return Err(bad(key, format!("`{here}` is a value, not a table"))),
                };
            }
        }
        let mut x: Scenario = serde_json::from_value(doc).map_err(|e| ScenarioError::Parse {
            path: path.clone(),
            message: format!(
                "after setting {}: {e}",
                edits.iter().map(|(k, _)| *k).collect::<Vec<_>>().join(", ")
            ),
        })?;
        x.source = self.source.clone();
        x.validate(&path)?;
        Ok(x)
    }

    /// The case of `doc`, the JSON form of a scenario (`serde_json::to_value` of one, as
    /// [`Scenario::with_values`] edits it), read from `source` (paths resolve against its
    /// folder); validated like a loaded file. How a scenario travels to another process (a
    /// Ray worker, a pickled `hfic.Scenario`).
    pub fn from_json(doc: serde_json::Value, source: &std::path::Path) -> Result<Scenario, ScenarioError> {
        let path = source.display().to_string();
        let mut x: Scenario = serde_json::from_value(doc)
            .map_err(|e| ScenarioError::Parse { path: path.clone(), message: e.to_string() })?;
        x.source = source.to_path_buf();
        x.validate(&path)?;
        Ok(x)
    }

    /// This case with `parameter` set to `value` (a point of a robustness map,
    /// [`MapSpec`](super::MapSpec)). Fails with [`ScenarioError::Invalid`] when the case has no
    /// such parameter (K_T with rigid joints, a pad stiffness without the compliant contact) or
    /// the value is out of range.
    pub fn with_parameter(&self, parameter: MapParameter, value: f64) -> Result<Scenario, ScenarioError> {
        let bad = |key: &str, why: String| ScenarioError::Invalid { path: self.path(), key: key.into(), why };
        let positive = |key: &str| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(bad(key, format!("{} must be positive and finite", num(value))))
            }
        };
        let mut x = self.clone();
        match parameter {
            MapParameter::TorqueLoopGain => {
                if !matches!(x.plant.joints, lwr_sim::config::JointsConfig::Flexible(_)) {
                    return Err(bad("plant.joints", "a torque-loop gain needs flexible joints".into()));
                }
                if !(value.is_finite() && value >= 0.0) {
                    return Err(bad(
                        "plant.torque_loop.k_t",
                        format!("{} must be ≥ 0 and finite", num(value)),
                    ));
                }
                x.plant.torque_loop.k_t = lwr_sim::config::PerJoint::All(value);
            }
            MapParameter::ControllerMass => {
                positive("model.controller_inertia_scale")?;
                x.model.controller_inertia_scale = value;
            }
            MapParameter::SurfaceOffset => {
                if !(value.is_finite() && value.abs() <= limits::MAX_LENGTH) {
                    return Err(bad(
                        "model.controller_surface_offset",
                        format!("{} m must be finite, |x| ≤ {} m", num(value), limits::MAX_LENGTH),
                    ));
                }
                x.model.controller_surface_offset = value;
            }
            MapParameter::SurfaceRadiusScale => {
                positive("model.controller_surface_radius_scale")?;
                x.model.controller_surface_radius_scale = value;
            }
            MapParameter::PadStiffness => {
                positive("plant.contact.stiffness")?;
                match &mut x.plant.contact {
                    lwr_sim::config::ContactConfig::Compliant(c) => c.stiffness = value,
                    _ => {
                        return Err(bad(
                            "plant.contact",
                            "a pad stiffness needs the compliant contact".into(),
                        ));
                    }
                }
            }
            MapParameter::MeasurementDelay => {
                if !(value.is_finite() && (0.0..=lwr_sim::config::MAX_MEASUREMENT_DELAY).contains(&value)) {
                    return Err(bad(
                        "plant.measurement_delay",
                        format!(
                            "{} s must be between 0 and {} s",
                            num(value),
                            lwr_sim::config::MAX_MEASUREMENT_DELAY
                        ),
                    ));
                }
                x.plant.measurement_delay = value;
            }
            MapParameter::ForceFeedbackKp | MapParameter::ForceFeedbackKi => {
                let key = if parameter == MapParameter::ForceFeedbackKp {
                    "force_feedback.kp"
                } else {
                    "force_feedback.ki"
                };
                if !(value.is_finite() && (0.0..=limits::MAX_GAIN).contains(&value)) {
                    return Err(bad(key, format!("{} must be in [0, {}]", num(value), limits::MAX_GAIN)));
                }
                let mut any = false;
                for l in x.laws.iter_mut().filter(|l| l.force_feedback.active()) {
                    any = true;
                    if parameter == MapParameter::ForceFeedbackKp {
                        l.force_feedback.kp = value;
                    } else {
                        l.force_feedback.ki = value;
                    }
                }
                if !any {
                    return Err(bad(
                        key,
                        "no law of the map has force feedback (set `force_feedback` on one)".into(),
                    ));
                }
            }
            MapParameter::ContactFriction => {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(bad("plant.contact.mu", format!("{} must be ≥ 0 and finite", num(value))));
                }
                match &mut x.plant.contact {
                    lwr_sim::config::ContactConfig::Compliant(c) => c.mu = value,
                    _ => {
                        return Err(bad(
                            "plant.contact",
                            "a pad friction needs the compliant contact".into(),
                        ));
                    }
                }
            }
            MapParameter::ObserverGain => {
                positive("plant.sensor.gain")?;
                match &mut x.plant.sensor {
                    lwr_sim::config::SensorConfig::Observer(o) => o.gain = value,
                    _ => {
                        return Err(bad(
                            "plant.sensor",
                            "an observer gain needs the `observer` sensor".into(),
                        ));
                    }
                }
            }
            MapParameter::LinkMass | MapParameter::LinkComOffset => {
                return Err(bad(
                    parameter.key(),
                    "a link parameter needs the map's `link` (Scenario::with_map_value)".into(),
                ));
            }
            MapParameter::ForceFeedbackScale => {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(bad(
                        "force_feedback",
                        format!("scale {} must be ≥ 0 and finite", num(value)),
                    ));
                }
                for l in &mut x.laws {
                    l.force_feedback.kp *= value;
                    l.force_feedback.ki *= value;
                }
            }
        }
        Ok(x)
    }

    /// This case at the point `value` of `map`: [`Scenario::with_parameter`], or for a link
    /// parameter the map's `link` with its mass scaled or its CoM moved along the map's
    /// `com_direction` (an entry of `model.controller_link_errors`, replacing what the case
    /// gave that link for the same quantity). The link's name is checked when the case is
    /// built (the URDF knows its links).
    pub fn with_map_value(&self, map: &MapSpec, value: f64) -> Result<Scenario, ScenarioError> {
        if !map.parameter.of_a_link() {
            return self.with_parameter(map.parameter, value);
        }
        let key = map.parameter.key();
        let bad = |why: String| ScenarioError::Invalid { path: self.path(), key: key.into(), why };
        let mut x = self.clone();
        let errors = &mut x.model.controller_link_errors;
        let k = match errors.iter().position(|e| e.link == map.link) {
            Some(k) => k,
            None => {
                errors.push(LinkError { link: map.link.clone(), mass_scale: 1.0, com_offset: [0.0; 3] });
                errors.len() - 1
            }
        };
        if map.parameter == MapParameter::LinkMass {
            if !(value.is_finite() && (0.0..=limits::MAX_INERTIA_SCALE).contains(&value)) {
                return Err(bad(format!("{} must be in [0, {}]", num(value), limits::MAX_INERTIA_SCALE)));
            }
            errors[k].mass_scale = value;
        } else {
            if !(value.is_finite() && value.abs() <= limits::MAX_LENGTH) {
                return Err(bad(format!("{} m must be finite, |x| ≤ {} m", num(value), limits::MAX_LENGTH)));
            }
            let d = map.com_direction_unit();
            errors[k].com_offset = [d[0] * value, d[1] * value, d[2] * value];
        }
        Ok(x)
    }
}
