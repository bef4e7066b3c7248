//! Experiment 1: flat surface, eight-shaped path at up to ≈ 0.55 m/s (Fig. 4).
//!
//! Runs `scenarios/exp1_eight.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp1_eight/` (relative
//! to the working directory). The same as `hfic run scenarios/exp1_eight.toml`.
//!
//! ```text
//! cargo run --release --example exp1_eight
//! ```

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/exp1_eight.toml");
    let out = Path::new("results/exp1_eight");
    let run = hfic::reproduce::run_file(
        &scenario,
        out,
        1.0,
        true,
        "cargo run --release --example exp1_eight",
        |law| eprintln!("running {law}"),
    )?;
    println!("{}\nwritten to {}", run.report, out.display());
    if run.failed {
        return Err("a law did not complete (see report.md)".into());
    }
    Ok(())
}
