//! Experiment 2: flat surface, arc; the laws with and without the PI force feedback (Fig. 5–6).
//!
//! Runs `scenarios/exp2_arc.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp2_arc/` (relative
//! to the working directory). The same as `hfic run scenarios/exp2_arc.toml`.
//!
//! ```text
//! cargo run --release --example exp2_arc
//! ```

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/exp2_arc.toml");
    let out = Path::new("results/exp2_arc");
    let run = hfic::reproduce::run_file(
        &scenario,
        out,
        1.0,
        true,
        "cargo run --release --example exp2_arc",
        |law| eprintln!("running {law}"),
    )?;
    println!("{}\nwritten to {}", run.report, out.display());
    if run.failed {
        return Err("a law did not complete (see report.md)".into());
    }
    Ok(())
}
