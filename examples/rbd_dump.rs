//! `rbd_dump`: evaluate g, M, C, RNEA, the tip Jacobian, J̇q̇, the tip pose and ABA at the
//! states of an oracle JSON file (`shared/anchors/oracle.py`) and write them in the same format,
//! for comparison with Pinocchio or any other library (`compare_dump.py`).
//!
//! ```text
//! cargo run --release --example rbd_dump -- --urdf FILE --tip FRAME --states IN.json --out OUT.json
//! ```

use std::process::ExitCode;

use clap::Parser;
use hfic::conformance;
use hfic::rbd::{LoadOptions, Model};

/// Evaluate rbd at the states of an oracle JSON file.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// URDF file of the robot.
    #[arg(long)]
    urdf: String,
    /// Frame whose Jacobian, J̇q̇ and pose are written (default: the input's meta.tip_frame).
    #[arg(long)]
    tip: Option<String>,
    /// Oracle JSON with samples[*].q, qd, qdd, aba_tau (and optionally meta.joint_names).
    #[arg(long)]
    states: String,
    /// Output JSON.
    #[arg(long)]
    out: String,
    /// Joints to lock at 0, comma separated (like oracle.py --lock); default: the input's meta.locked_joints.
    #[arg(long)]
    lock: Option<String>,
    /// Reject inertias that violate the triangle inequality.
    #[arg(long)]
    strict: bool,
    /// Reject `<mimic>` joints instead of loading them as independent joints (which is what
    /// Pinocchio's buildModelFromUrdf does, and so this tool's default).
    #[arg(long)]
    reject_mimic: bool,
}

fn run(a: &Args) -> Result<String, String> {
    let model = Model::from_urdf_file_with(
        &a.urdf,
        LoadOptions { strict: a.strict, mimic_as_independent: !a.reject_mimic },
    )
    .map_err(|e| format!("{}: {e}", a.urdf))?;
    let text = std::fs::read_to_string(&a.states).map_err(|e| format!("cannot read {}: {e}", a.states))?;
    let input = conformance::read_oracle(&text).map_err(|e| format!("{}: {e}", a.states))?;
    let lock: Vec<String> = match &a.lock {
        Some(s) => s.split(',').filter(|x| !x.is_empty()).map(str::to_owned).collect(),
        None => input
            .doc
            .pointer("/meta/locked_joints")
            .and_then(|v| v.as_array())
            .map(|v| v.iter().filter_map(|x| x.as_str().map(str::to_owned)).collect())
            .unwrap_or_default(),
    };
    let model = if lock.is_empty() {
        model
    } else {
        let names: Vec<&str> = lock.iter().map(String::as_str).collect();
        model.reduced(&names, &vec![0.0; names.len()]).map_err(|e| format!("locking {lock:?}: {e}"))?
    };
    for w in model.warnings() {
        eprintln!("rbd_dump: warning: {w}");
    }
    let tip = match (&a.tip, input.doc.pointer("/meta/tip_frame").and_then(|v| v.as_str())) {
        (Some(t), _) => t.clone(),
        (None, Some(t)) => t.to_owned(),
        (None, None) => return Err("no --tip given and the input has no meta.tip_frame".into()),
    };
    let out = conformance::dump(&model, &tip, &input).map_err(|e| e.to_string())?;
    let text = serde_json::to_string(&out).map_err(|e| e.to_string())?;
    std::fs::write(&a.out, text).map_err(|e| format!("cannot write {}: {e}", a.out))?;
    Ok(format!(
        "rbd_dump: {} samples of {} (nv = {}, tip {tip}) -> {}",
        input.samples.len(),
        a.urdf,
        model.nv(),
        a.out
    ))
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(msg) => {
            println!("{msg}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("rbd_dump: error: {e}");
            ExitCode::FAILURE
        }
    }
}
