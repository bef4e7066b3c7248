//! Experiment 2: flat surface, arc; the laws with and without the PI force feedback (Fig. 5–6).
//!
//! Runs `scenarios/exp2_arc.toml` on the simulated LWR IV+, prints the metrics table and writes
//! the CSV logs, the figures, `report.md` and `summary.json` into `results/exp2_arc/` (relative
//! to the working directory). The same as `hfic run scenarios/exp2_arc.toml --sweep`.
//!
//! ```text
//! cargo run --release --example exp2_arc
//! ```

mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::run("exp2_arc")
}
