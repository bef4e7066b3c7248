//! `speed_sweep`: scale a scenario's path speed and report, per law, force error (max, RMS) and
//! contact-lost time against the peak joint-velocity norm, and the speed at which each law
//! first loses contact (the paper saw ≈ 0.8 rad/s for the conventional law and contact held to
//! ≈ 2.9 rad/s with the proposed one, Experiment 3).
//!
//! ```text
//! cargo run --release --example speed_sweep -- [--scenario scenarios/exp3_cylinder.toml] [--speeds 0.5,1,1.5,2]
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use hfic::reproduce;
use hfic::scenario::Scenario;

/// Speed sweep of one scenario.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Scenario file.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/exp3_cylinder.toml"))]
    scenario: PathBuf,
    /// Speed factors (comma separated; default: the scenario's `[sweep] speeds`).
    #[arg(long, value_delimiter = ',')]
    speeds: Vec<f64>,
    /// Output folder.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/target/reproduce"))]
    out: PathBuf,
}

fn main() -> ExitCode {
    let a = Args::parse();
    let run = || -> Result<String, Box<dyn std::error::Error>> {
        let s = Scenario::load(&a.scenario)?;
        let speeds = if a.speeds.is_empty() { s.sweep.speeds.clone() } else { a.speeds.clone() };
        if speeds.is_empty() {
            return Err("no speeds: give --speeds or a [sweep] table".into());
        }
        let pts = reproduce::speed_sweep(&s, &speeds, |v, law| eprintln!("speed × {v}: {law}"))?;
        Ok(reproduce::write_sweep(&s, &pts, &a.out, &format!("{} speed sweep", s.name))?)
    };
    match run() {
        Ok(md) => {
            println!("{md}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("speed_sweep: error: {e}");
            ExitCode::FAILURE
        }
    }
}
