//! `robustness_sweep` (beyond the paper): one scenario (default Experiment 2, whose laws use force feedback) under a
//! controller-model mass error of ±10 %, a range of pad stiffnesses and of F/T sensor noise,
//! with the same metrics as `reproduce`; writes `target/reproduce/robustness.md`.
//!
//! ```text
//! cargo run --release --example robustness_sweep -- [--scenario scenarios/exp2_arc.toml]
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use hfic::metrics;
use hfic::reproduce;
use hfic::scenario::Scenario;
use lwr_sim::config::{ContactConfig, SensorConfig};

/// Robustness sweep of one scenario.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Scenario file.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/exp2_arc.toml"))]
    scenario: PathBuf,
    /// Output folder.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/target/reproduce"))]
    out: PathBuf,
}

fn variants(s: &Scenario) -> Vec<(String, Scenario)> {
    let mut v = vec![("nominal".to_owned(), s.clone())];
    for scale in [0.9, 1.1] {
        let mut x = s.clone();
        x.model.controller_inertia_scale = scale;
        v.push((format!("controller mass × {scale}"), x));
    }
    for k in [1000.0, 10000.0] {
        let mut x = s.clone();
        if let ContactConfig::Compliant(c) = &mut x.plant.contact {
            c.stiffness = k;
            v.push((format!("pad stiffness {k} N/m"), x));
        }
    }
    for noise in [0.5, 2.0] {
        let mut x = s.clone();
        if let SensorConfig::ForceTorque(f) = &mut x.plant.sensor {
            f.noise = noise;
            v.push((format!("F/T noise σ = {noise} N"), x));
        }
    }
    v
}

fn main() -> ExitCode {
    let a = Args::parse();
    let run = || -> Result<String, Box<dyn std::error::Error>> {
        let s = Scenario::load(&a.scenario)?;
        let f_des = s.reference.force.eval(s.metrics.from).x;
        let mut md = format!("# Robustness sweep of `{}`\n\n", s.name);
        for (label, v) in variants(&s) {
            eprintln!("{label}");
            let run = reproduce::run_case(&v, 1.0, |_| {})?;
            let rows: Vec<_> = run.runs.iter().map(|r| r.metrics.clone()).collect();
            let _ = writeln!(md, "## {label}\n\n{}", metrics::table(&rows, f_des));
        }
        std::fs::create_dir_all(&a.out)?;
        std::fs::write(a.out.join("robustness.md"), &md)?;
        Ok(md)
    };
    match run() {
        Ok(md) => {
            println!("{md}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("robustness_sweep: error: {e}");
            ExitCode::FAILURE
        }
    }
}
