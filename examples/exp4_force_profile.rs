//! Experiment 4: cylinder, (β, x) path, desired force stepping between 5 and 10 N (Fig. 9–10).
//!
//! Runs `scenarios/exp4_force_profile.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp4_force_profile/` (relative
//! to the working directory). The same as `hfic run scenarios/exp4_force_profile.toml --sweep`.
//!
//! ```text
//! cargo run --release --example exp4_force_profile
//! ```

mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::run("exp4_force_profile")
}
