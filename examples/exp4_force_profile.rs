//! Experiment 4: cylinder, (β, x) path, desired force stepping between 5 and 10 N (Fig. 9–10).
//!
//! Runs `scenarios/exp4_force_profile.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp4_force_profile/` (relative
//! to the working directory). The same as `hfic run scenarios/exp4_force_profile.toml`.
//!
//! ```text
//! cargo run --release --example exp4_force_profile
//! ```

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/exp4_force_profile.toml");
    let out = Path::new("results/exp4_force_profile");
    let run = hfic::reproduce::run_file(
        &scenario,
        out,
        1.0,
        true,
        "cargo run --release --example exp4_force_profile",
        |law| eprintln!("running {law}"),
    )?;
    println!("{}\nwritten to {}", run.report, out.display());
    if run.failed {
        return Err("a law did not complete (see report.md)".into());
    }
    Ok(())
}
