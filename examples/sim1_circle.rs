//! Simulation #1: rigid plane, circle, constant force; the proposed law, its q̇ = 0 ablation and the conventional law (Fig. 3).
//!
//! Runs `scenarios/sim1_circle.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/sim1_circle/` (relative
//! to the working directory). The same as `hfic run scenarios/sim1_circle.toml`.
//!
//! ```text
//! cargo run --release --example sim1_circle
//! ```

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sim1_circle.toml");
    let out = Path::new("results/sim1_circle");
    let run = hfic::reproduce::run_file(
        &scenario,
        out,
        1.0,
        true,
        "cargo run --release --example sim1_circle",
        |law| eprintln!("running {law}"),
    )?;
    println!("{}\nwritten to {}", run.report, out.display());
    if run.failed {
        return Err("a law did not complete (see report.md)".into());
    }
    Ok(())
}
