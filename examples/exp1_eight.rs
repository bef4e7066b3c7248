//! Experiment 1: flat surface, eight-shaped path at up to ≈ 0.55 m/s (Fig. 4).
//!
//! Runs `scenarios/exp1_eight.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp1_eight/` (relative
//! to the working directory). The same as `hfic run scenarios/exp1_eight.toml --sweep`.
//!
//! ```text
//! cargo run --release --example exp1_eight
//! ```

mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::run("exp1_eight")
}
