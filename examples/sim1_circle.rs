//! Simulation #1: rigid plane, circle, constant force; the proposed law, its q̇ = 0 ablation and the conventional law (Fig. 3).
//!
//! Runs `scenarios/sim1_circle.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/sim1_circle/` (relative
//! to the working directory). The same as `hfic run scenarios/sim1_circle.toml --sweep`.
//!
//! ```text
//! cargo run --release --example sim1_circle
//! ```

mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::run("sim1_circle")
}
