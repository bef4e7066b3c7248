//! Experiment 3: cylinder, fast path, the speed pushed until the conventional law loses contact (Fig. 7–8).
//!
//! Runs `scenarios/exp3_cylinder.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp3_cylinder/` (relative
//! to the working directory). The same as `hfic run scenarios/exp3_cylinder.toml --sweep`.
//!
//! ```text
//! cargo run --release --example exp3_cylinder
//! ```

mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::run("exp3_cylinder")
}
