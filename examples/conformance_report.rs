//! `conformance_report`: compare rbd with Pinocchio on every committed fixture (Panda, LWR IV+,
//! UR5, xArm7, Baxter, Allegro hand, double pendulum, a two-arm torso, reduced models) and
//! print the worst relative error of each quantity, as a markdown table that is also written
//! to `target/conformance/report.md`.
//!
//! ```text
//! cargo run --release --example conformance_report
//! ```

use std::path::Path;
use std::process::ExitCode;

use hfic::conformance;

fn main() -> ExitCode {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let reports = match conformance::check_manifest(root) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("conformance_report: error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let table = conformance::report_table(&reports);
    let worst = reports.iter().flat_map(|r| r.worst.iter().map(|w| w.1)).fold(0.0, f64::max);
    let verdict = if worst <= 1e-9 { "OK" } else { "FAIL" };
    let text = format!(
        "# rbd vs Pinocchio\n\nWorst relative error max|rbd − pinocchio| / (1 + max|pinocchio|) per quantity over all samples, and the worst scale-free error max|rbd − pinocchio| / max|pinocchio| of any quantity \
         (fixtures from `scripts/gen_fixtures.py`, tolerance 1e-9).\n\n{table}\n{verdict}: worst {worst:.1e}\n"
    );
    println!("{text}");
    let dir = root.join("target/conformance");
    if let Err(e) = std::fs::create_dir_all(&dir).and_then(|_| std::fs::write(dir.join("report.md"), &text)) {
        eprintln!("conformance_report: cannot write {}: {e}", dir.display());
        return ExitCode::FAILURE;
    }
    println!("written to {}", dir.join("report.md").display());
    if verdict == "OK" { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}
