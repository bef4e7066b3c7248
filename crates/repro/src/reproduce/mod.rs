//! The reproduction of Simulation #1 and Experiments 1–4: run a scenario's laws on the
//! simulated LWR IV+, write CSV logs, figures shaped like the paper's and a metrics table.
//!
//! One file per concept: `run.rs` runs cases (and writes `report.md`, `summary.json`),
//! `case.rs` a case's section of the report and its figures, `output.rs` the output folder
//! (replaced as a whole) and the names of its files, `sweep.rs` speed and robustness sweeps,
//! `map.rs` robustness maps, `readme.rs` the README's results block.

use crate::scenario::ScenarioError;

mod case;
mod map;
mod output;
mod readme;
mod run;
mod sweep;

pub use case::write_case;
pub use map::{MapRow, run_map, write_map};
pub use output::{OUTPUT_MARKER, OutputDir, file_stem, law_csv_name, slug};
pub use readme::update_readme;
pub use run::{
    CaseRun, LawRun, Outcome, count_runs, run_case, run_cases, run_file, scenario_files, select_cases,
};
pub use sweep::{SweepPoint, check_speeds, robustness_sweep, robustness_variants, speed_sweep, write_sweep};

/// Errors of a reproduction run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproduceError {
    /// The scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The simulator.
    #[error("{case} / {law}: simulation: {source}")]
    Sim {
        /// Case.
        case: String,
        /// Law.
        law: String,
        /// Cause.
        #[source]
        source: Box<lwr_sim::SimError>,
    },
    /// `--only` named a case that no scenario file of the folder has.
    #[error("no case named {wanted} in {dir} (available: {available})")]
    NoSuchCase {
        /// The names not found, comma separated.
        wanted: String,
        /// The folder searched.
        dir: String,
        /// The cases the folder has, comma separated.
        available: String,
    },
    /// Output files.
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: String,
        /// What failed.
        message: String,
    },
}
