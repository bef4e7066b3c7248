//! Cross-checking this crate against other libraries in the JSON format of the Pinocchio oracle
//! (`scripts/pinocchio_oracle.py`, see `docs/pinocchio-crosscheck.md`): read sampled states,
//! evaluate every quantity, write them back in the oracle's joint order and conventions, and
//! compare. Used by `hfic dump`, `hfic conformance` and the fixture tests.
//!
//! Behind the cargo feature `conformance` (off by default; it adds `serde_json`). It needs
//! nothing but this crate, so it lives here; `hfic_repro::conformance` re-exports it.
//!
//! ```toml
//! rbd = { path = "../hfic/crates/rbd", features = ["conformance"] }
//! ```

use nalgebra::{DMatrix, DVector};
use serde_json::{Value, json};

use crate::error::RbdError;
use crate::model::{LoadOptions, Model};
use crate::workspace::Workspace;
use crate::{aba, coriolis, crba, jacobian, kinematics, rnea};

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
        source: RbdError,
    },
    /// The model rejected the set-up (unknown frame).
    #[error(transparent)]
    Model(#[from] RbdError),
    /// An oracle file or the manifest could not be read: missing, a device or folder, larger
    /// than `hfic_io::Input::Oracle`'s limit (256 MiB) or not UTF-8 (the message names the file).
    #[error(transparent)]
    Read(#[from] hfic_io::ReadError),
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
    let a = s
        .get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| ConformanceError::Format(format!("samples[{i}].{key} missing or not an array")))?;
    a.iter()
        .enumerate()
        .map(|(k, x)| {
            x.as_f64()
                .ok_or_else(|| ConformanceError::Format(format!("samples[{i}].{key}[{k}] is not a number")))
        })
        .collect()
}

/// Parse an oracle JSON document (`samples[*].q, qd, qdd, aba_tau`; other keys ignored).
pub fn read_oracle(text: &str) -> Result<OracleInput, ConformanceError> {
    let doc: Value = serde_json::from_str(text).map_err(|e| ConformanceError::Format(e.to_string()))?;
    let joint_names = match doc.pointer("/meta/joint_names") {
        None => None,
        Some(v) => Some(
            v.as_array()
                .and_then(|a| a.iter().map(|x| x.as_str().map(str::to_owned)).collect::<Option<Vec<_>>>())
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
    Ok(OracleInput { joint_names, samples, doc })
}

/// `perm[k]` = model index of the input's k-th joint.
fn permutation(model: &Model, names: Option<&[String]>) -> Result<Vec<usize>, ConformanceError> {
    let Some(names) = names else {
        return Ok((0..model.nv()).collect());
    };
    let ours: Vec<&str> = model.joint_names().collect();
    let missing: Vec<&str> = ours.iter().copied().filter(|n| !names.iter().any(|m| m == n)).collect();
    let extra: Vec<&str> = names.iter().map(String::as_str).filter(|n| !ours.contains(n)).collect();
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
        perm.iter().map(|&r| perm.iter().map(|&c| m[(r, c)]).collect()).collect()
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
        let g = rnea::generalized_gravity(model, &mut ws, &q).map_err(e)?.clone();
        let m = crba::crba(model, &mut ws, &q).map_err(e)?.clone();
        let c = coriolis::coriolis_matrix(model, &mut ws, &q, &qd).map_err(e)?.clone();
        let tau = rnea::rnea(model, &mut ws, &q, &qd, &qdd).map_err(e)?.clone();
        let jdqd = jacobian::frame_jdot_qd(model, &mut ws, &q, &qd, fid).map_err(e)?;
        let j = ws.jacobian().clone();
        let x = kinematics::frame_placement(model, &mut ws, &q, fid).map_err(e)?;
        let qdd_aba = aba::aba(model, &mut ws, &q, &qd, &tau_in).map_err(e)?.clone();
        let j_out: Vec<Vec<f64>> = (0..6).map(|r| perm.iter().map(|&c| j[(r, c)]).collect()).collect();
        let rot: Vec<Vec<f64>> = (0..3).map(|r| (0..3).map(|c| x.rotation[(r, c)]).collect()).collect();
        out.push(json!({
            "q": s.q, "qd": s.qd, "qdd": s.qdd, "aba_tau": s.aba_tau,
            "g": vec_out(&g), "M": mat_out(&m), "C": mat_out(&c), "tau_rnea": vec_out(&tau),
            "J": j_out, "Jdot_qd": jdqd.as_slice(), "tip_pos": x.translation.as_slice(), "tip_rot": rot,
            "aba_qdd": vec_out(&qdd_aba),
        }));
    }
    let names: Vec<&str> = perm.iter().map(|&p| model.bodies()[p].joint.name.as_str()).collect();
    Ok(json!({
        "meta": {"joint_names": names, "tip_frame": tip, "nq": model.nq(), "nv": n, "library": "rbd", "gravity": model.gravity().as_slice()},
        "samples": out,
    }))
}

/// Two relative errors of JSON numeric trees of the same shape (numbers, or nested lists of
/// numbers): the oracle's `max|a − b| / (1 + max|b|)` and the scale-free `max|a − b| / max|b|`
/// (0 when both are zero), which stays strict for quantities far below 1 (a small hand's M).
/// `None` when the shapes differ.
pub fn relative_errors(a: &Value, b: &Value) -> Option<(f64, f64)> {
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
    let err = x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    let scale = y.iter().map(|q| q.abs()).fold(0.0, f64::max);
    let scaled = if err == 0.0 { 0.0 } else { err / scale };
    Some((err / (1.0 + scale), scaled))
}

/// The fields of the oracle format that [`dump`] computes.
pub const FIELDS: [&str; 9] = ["g", "M", "C", "tau_rnea", "J", "Jdot_qd", "tip_pos", "tip_rot", "aba_qdd"];

/// The worst relative error of each field for one fixture of the manifest.
#[derive(Clone, Debug)]
pub struct CaseReport {
    /// Fixture name.
    pub name: String,
    /// Number of movable joints of the (reduced) model.
    pub nv: usize,
    /// Number of samples compared.
    pub samples: usize,
    /// Warnings the model loaded with.
    pub warnings: usize,
    /// `(field, worst oracle-relative error, worst scale-free error)` in [`FIELDS`] order
    /// (see [`relative_errors`]).
    pub worst: Vec<(&'static str, f64, f64)>,
}

/// Evaluate every fixture listed in `tests/fixtures/manifest.json` under `root` (the workspace
/// root) and compare it field by field with the stored Pinocchio values. `<mimic>` joints load
/// as independent joints, as in Pinocchio.
pub fn check_manifest(root: &std::path::Path) -> Result<Vec<CaseReport>, ConformanceError> {
    let read = |p: &str| hfic_io::read_text(&root.join(p), hfic_io::Input::Oracle);
    let manifest: Value = serde_json::from_str(&read("tests/fixtures/manifest.json")?)
        .map_err(|e| ConformanceError::Format(format!("tests/fixtures/manifest.json: {e}")))?;
    let cases =
        manifest.as_array().ok_or_else(|| ConformanceError::Format("manifest is not a list".into()))?;
    let field = |c: &Value, k: &str| {
        c[k].as_str()
            .map(str::to_owned)
            .ok_or_else(|| ConformanceError::Format(format!("manifest entry without '{k}'")))
    };
    let mut reports = Vec::with_capacity(cases.len());
    for case in cases {
        let name = field(case, "name")?;
        let opts = LoadOptions { mimic_as_independent: true, ..Default::default() };
        let mut model = Model::from_urdf_file_with(root.join(field(case, "urdf")?), opts)?;
        let lock: Vec<&str> =
            case["lock"].as_array().map(|a| a.iter().filter_map(Value::as_str).collect()).unwrap_or_default();
        if !lock.is_empty() {
            model = model.reduced(&lock, &vec![0.0; lock.len()])?;
        }
        let fixture = field(case, "fixture")?;
        let input = read_oracle(&read(&fixture)?).map_err(|e| match e {
            ConformanceError::Format(m) => ConformanceError::Format(format!("{fixture}: {m}")),
            e => e,
        })?;
        reports.push(compare_case(&name, &model, &field(case, "tip")?, &input)?);
    }
    Ok(reports)
}

/// Evaluate `model` at the states of an oracle file and compare every field with the file's
/// values (the worst error of each field over all samples).
pub fn compare_case(
    name: &str,
    model: &Model,
    tip: &str,
    input: &OracleInput,
) -> Result<CaseReport, ConformanceError> {
    let out = dump(model, tip, input)?;
    let empty = Vec::new();
    let ours = out["samples"].as_array().unwrap_or(&empty);
    let refs = input.doc["samples"].as_array().unwrap_or(&empty);
    let worst = FIELDS
        .iter()
        .map(|&f| {
            let (w, ws) = ours
                .iter()
                .zip(refs)
                .map(|(a, b)| {
                    relative_errors(&a[f], &b[f]).ok_or_else(|| {
                        ConformanceError::Format(format!("{name}: field {f} has another shape"))
                    })
                })
                .try_fold((0.0, 0.0), |acc: (f64, f64), e| e.map(|e| (acc.0.max(e.0), acc.1.max(e.1))))?;
            Ok((f, w, ws))
        })
        .collect::<Result<Vec<_>, ConformanceError>>()?;
    Ok(CaseReport {
        name: name.to_owned(),
        nv: model.nv(),
        samples: ours.len(),
        warnings: model.warnings().len(),
        worst,
    })
}

/// A markdown table of [`check_manifest`] results: one row per fixture, one column per field.
pub fn report_table(reports: &[CaseReport]) -> String {
    let mut s = String::from("| fixture | nv | samples | warnings |");
    for f in FIELDS {
        s.push_str(&format!(" {f} |"));
    }
    s.push_str(" worst scale-free |\n|---|---|---|---|");
    s.push_str(&"---|".repeat(FIELDS.len() + 1));
    for r in reports {
        s.push_str(&format!("\n| {} | {} | {} | {} |", r.name, r.nv, r.samples, r.warnings));
        for (_, w, _) in &r.worst {
            s.push_str(&format!(" {w:.1e} |"));
        }
        let scaled = r.worst.iter().map(|w| w.2).fold(0.0, f64::max);
        s.push_str(&format!(" {scaled:.1e} |"));
    }
    s.push('\n');
    s
}

/// The tolerance of [`report`]: the worst oracle-relative error of any field.
pub const TOLERANCE: f64 = 1e-9;

/// The conformance report as markdown, and whether every field is within [`TOLERANCE`].
pub fn report(reports: &[CaseReport], source: &str) -> (String, bool) {
    let table = report_table(reports);
    let worst = reports.iter().flat_map(|r| r.worst.iter().map(|w| w.1)).fold(0.0, f64::max);
    let ok = worst <= TOLERANCE;
    let verdict = if ok { "OK" } else { "FAIL" };
    let text = format!(
        "# rbd vs Pinocchio\n\nWorst relative error max|rbd − pinocchio| / (1 + max|pinocchio|) per quantity over all \
         samples, and the worst scale-free error max|rbd − pinocchio| / max|pinocchio| of any quantity \
         ({source}, tolerance {TOLERANCE:.0e}).\n\n{table}\n{verdict}: worst {worst:.1e}\n"
    );
    (text, ok)
}
