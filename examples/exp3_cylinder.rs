//! Experiment 3: cylinder, fast path, the speed pushed until the conventional law loses contact (Fig. 7–8).
//!
//! Runs `scenarios/exp3_cylinder.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp3_cylinder/` (relative
//! to the working directory). The same as `hfic run scenarios/exp3_cylinder.toml`.
//!
//! ```text
//! cargo run --release --example exp3_cylinder
//! ```

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/exp3_cylinder.toml");
    let out = Path::new("results/exp3_cylinder");
    let run = hfic::reproduce::run_file(
        &scenario,
        out,
        1.0,
        true,
        "cargo run --release --example exp3_cylinder",
        |law| eprintln!("running {law}"),
    )?;
    println!("{}\nwritten to {}", run.report, out.display());
    if run.failed {
        return Err("a law did not complete (see report.md)".into());
    }
    Ok(())
}
