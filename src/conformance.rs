//! Cross-checking `rbd` against other libraries in the JSON format of Pinocchio's oracle
//! (`shared/anchors/oracle.py`): read sampled states, evaluate every quantity, write them back
//! in the oracle's joint order and conventions. Used by the `rbd_dump` example and the
//! fixture tests.

use nalgebra::{DMatrix, DVector};
use rbd::{Model, Workspace};
use serde_json::{Value, json};

/// What can go wrong when reading an oracle file or evaluating it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConformanceError {
    /// The JSON is not an oracle file.
    #[error("input JSON: {0}")]
    Format(String),
    /// The joint names of the file do not match the model.
    #[error("joint names of the input do not match the model: {0}")]
    JointNames(String),
    /// The model rejected a state.
    #[error("sample {sample}: {source}")]
    Rbd {
        /// Index of the sample.
        sample: usize,
        /// The model's error.
        #[source]
        source: rbd::RbdError,
    },
    /// The model rejected the set-up (unknown frame).
    #[error(transparent)]
    Model(#[from] rbd::RbdError),
}

/// One sampled state of an oracle file, in the file's joint order.
#[derive(Clone, Debug)]
pub struct OracleSample {
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Joint accelerations.
    pub qdd: Vec<f64>,
    /// Torques for the forward-dynamics sample.
    pub aba_tau: Vec<f64>,
}

/// The states of an oracle file and, if present, its joint order.
#[derive(Clone, Debug)]
pub struct OracleInput {
    /// `meta.joint_names`, when the file has it.
    pub joint_names: Option<Vec<String>>,
    /// `samples[*]`.
    pub samples: Vec<OracleSample>,
    /// The whole document (reference values, for comparison).
    pub doc: Value,
}

fn vec_field(s: &Value, key: &str, i: usize) -> Result<Vec<f64>, ConformanceError> {
    let a = s.get(key).and_then(Value::as_array).ok_or_else(|| {
        ConformanceError::Format(format!("samples[{i}].{key} missing or not an array"))
    })?;
    a.iter()
        .enumerate()
        .map(|(k, x)| {
            x.as_f64().ok_or_else(|| {
                ConformanceError::Format(format!("samples[{i}].{key}[{k}] is not a number"))
            })
        })
        .collect()
}

/// Parse an oracle JSON document (`samples[*].q, qd, qdd, aba_tau`; other keys ignored).
pub fn read_oracle(text: &str) -> Result<OracleInput, ConformanceError> {
    let doc: Value =
        serde_json::from_str(text).map_err(|e| ConformanceError::Format(e.to_string()))?;
    let joint_names = match doc.pointer("/meta/joint_names") {
        None => None,
        Some(v) => Some(
            v.as_array()
                .and_then(|a| {
                    a.iter()
                        .map(|x| x.as_str().map(str::to_owned))
                        .collect::<Option<Vec<_>>>()
                })
                .ok_or_else(|| {
                    ConformanceError::Format("meta.joint_names is not a list of strings".into())
                })?,
        ),
    };
    let raw = doc
        .get("samples")
        .and_then(Value::as_array)
        .ok_or_else(|| ConformanceError::Format("no 'samples' array".into()))?;
    let samples = raw
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Ok(OracleSample {
                q: vec_field(s, "q", i)?,
                qd: vec_field(s, "qd", i)?,
                qdd: vec_field(s, "qdd", i)?,
                aba_tau: vec_field(s, "aba_tau", i)?,
            })
        })
        .collect::<Result<Vec<_>, ConformanceError>>()?;
    Ok(OracleInput {
        joint_names,
        samples,
        doc,
    })
}

/// `perm[k]` = model index of the input's k-th joint.
fn permutation(model: &Model, names: Option<&[String]>) -> Result<Vec<usize>, ConformanceError> {
    let Some(names) = names else {
        return Ok((0..model.nv()).collect());
    };
    let ours: Vec<&str> = model.joint_names().collect();
    let missing: Vec<&str> = ours
        .iter()
        .copied()
        .filter(|n| !names.iter().any(|m| m == n))
        .collect();
    let extra: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|n| !ours.contains(n))
        .collect();
    if !missing.is_empty() || !extra.is_empty() || names.len() != ours.len() {
        return Err(ConformanceError::JointNames(format!(
            "model joints not in input: {missing:?}; input joints not in model: {extra:?}"
        )));
    }
    names.iter().map(|n| Ok(model.joint_index(n)?)).collect()
}

/// Evaluate every quantity of the oracle format at each input state; returns the output
/// document `{meta, samples}` in the input's joint order.
pub fn dump(model: &Model, tip: &str, input: &OracleInput) -> Result<Value, ConformanceError> {
    let n = model.nv();
    let perm = permutation(model, input.joint_names.as_deref())?;
    let fid = model.frame_id(tip)?;
    let mut ws = Workspace::new(model);
    let to_model = |x: &[f64], what: &str, i: usize| -> Result<DVector<f64>, ConformanceError> {
        if x.len() != n {
            return Err(ConformanceError::Format(format!(
                "samples[{i}].{what} has length {}, the model has nv = {n}",
                x.len()
            )));
        }
        let mut v = DVector::zeros(n);
        for (k, &p) in perm.iter().enumerate() {
            v[p] = x[k];
        }
        Ok(v)
    };
    let vec_out = |v: &DVector<f64>| -> Vec<f64> { perm.iter().map(|&p| v[p]).collect() };
    let mat_out = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        perm.iter()
            .map(|&r| perm.iter().map(|&c| m[(r, c)]).collect())
            .collect()
    };
    let mut out = Vec::with_capacity(input.samples.len());
    for (i, s) in input.samples.iter().enumerate() {
        let e = |source| ConformanceError::Rbd { sample: i, source };
        let (q, qd, qdd, tau_in) = (
            to_model(&s.q, "q", i)?,
            to_model(&s.qd, "qd", i)?,
            to_model(&s.qdd, "qdd", i)?,
            to_model(&s.aba_tau, "aba_tau", i)?,
        );
        let g = rbd::generalized_gravity(model, &mut ws, &q)
            .map_err(e)?
            .clone();
        let m = rbd::crba(model, &mut ws, &q).map_err(e)?.clone();
        let c = rbd::coriolis_matrix(model, &mut ws, &q, &qd)
            .map_err(e)?
            .clone();
        let tau = rbd::rnea(model, &mut ws, &q, &qd, &qdd).map_err(e)?.clone();
        let jdqd = rbd::frame_jdot_qd(model, &mut ws, &q, &qd, fid).map_err(e)?;
        let j = ws.jacobian().clone();
        let x = rbd::frame_placement(model, &mut ws, &q, fid).map_err(e)?;
        let qdd_aba = rbd::aba(model, &mut ws, &q, &qd, &tau_in)
            .map_err(e)?
            .clone();
        let j_out: Vec<Vec<f64>> = (0..6)
            .map(|r| perm.iter().map(|&c| j[(r, c)]).collect())
            .collect();
        let rot: Vec<Vec<f64>> = (0..3)
            .map(|r| (0..3).map(|c| x.rotation[(r, c)]).collect())
            .collect();
        out.push(json!({
            "q": s.q, "qd": s.qd, "qdd": s.qdd, "aba_tau": s.aba_tau,
            "g": vec_out(&g), "M": mat_out(&m), "C": mat_out(&c), "tau_rnea": vec_out(&tau),
            "J": j_out, "Jdot_qd": jdqd.as_slice(), "tip_pos": x.translation.as_slice(), "tip_rot": rot,
            "aba_qdd": vec_out(&qdd_aba),
        }));
    }
    let names: Vec<&str> = perm
        .iter()
        .map(|&p| model.bodies()[p].joint.name.as_str())
        .collect();
    Ok(json!({
        "meta": {"joint_names": names, "tip_frame": tip, "nq": model.nq(), "nv": n, "library": "rbd", "gravity": model.gravity().as_slice()},
        "samples": out,
    }))
}

/// Oracle-style relative error `max|a − b| / (1 + max|b|)` of two JSON numeric trees of the same
/// shape (numbers, or nested lists of numbers); `None` when the shapes differ.
pub fn relative_error(a: &Value, b: &Value) -> Option<f64> {
    fn flat(v: &Value, out: &mut Vec<f64>) -> Option<()> {
        match v {
            Value::Number(x) => out.push(x.as_f64()?),
            Value::Array(a) => a.iter().try_for_each(|x| flat(x, out))?,
            _ => return None,
        }
        Some(())
    }
    let (mut x, mut y) = (Vec::new(), Vec::new());
    flat(a, &mut x)?;
    flat(b, &mut y)?;
    if x.len() != y.len() {
        return None;
    }
    let err = x
        .iter()
        .zip(&y)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    let scale = y.iter().map(|q| q.abs()).fold(0.0, f64::max);
    Some(err / (1.0 + scale))
}

/// The fields of the oracle format that [`dump`] computes.
pub const FIELDS: [&str; 9] = [
    "g", "M", "C", "tau_rnea", "J", "Jdot_qd", "tip_pos", "tip_rot", "aba_qdd",
];
