//! `integrator_accuracy`: every reproduction case of `scenarios/*.toml`, every law, run with the
//! RK4 reference (6 kHz) and with the semi-implicit scheme(s); prints the force-error max and
//! RMS and the contact-lost time of each, the relative differences and whether they lie within
//! the tolerance: 2 % of the reference or 0.02 N (force metrics), 2 % or one control tick
//! (contact-lost time), whichever is larger. Also the wall time of each scheme.
//!
//! ```text
//! cargo run --release --example integrator_accuracy [-- --only exp1_eight] [--semi-hz 3000,6000] [--sweeps] [--pad-stiffness 30000]
//! ```
//!
//! `--pad-stiffness K` sets the compliant pad's stiffness in every case (the pad force is
//! explicit in the semi-implicit step; this probes where that stops being accurate).
//! `--sweeps` adds every point of the scenarios' speed sweeps (where the laws lose contact).
//! A law that stops early (e.g. a singular J̄ at a high speed) must stop with both schemes.
//!
//! Rigid-contact cases (Simulation #1) are integrated by RK4 under `auto` (the semi-implicit
//! scheme does not handle the rigid unilateral contact), so they are listed as such.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use hfic::lwr_sim::{ContactConfig, Integrator};
use hfic::metrics::Metrics;
use hfic::reproduce;
use hfic::scenario::Scenario;

/// Compare the semi-implicit integrator with the RK4 reference on every scenario.
#[derive(Parser, Debug)]
#[command(about)]
struct Args {
    /// Folder of scenario TOML files.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))]
    scenarios: PathBuf,
    /// Run only these cases (comma separated names).
    #[arg(long)]
    only: Option<String>,
    /// Step rates of the semi-implicit scheme to compare (comma separated, multiples of the
    /// torque-loop rate; `default` is the scheme's default rate).
    #[arg(long, default_value = "default")]
    semi_hz: String,
    /// Also compare every point of the speed sweeps.
    #[arg(long)]
    sweeps: bool,
    /// Override the compliant pad's stiffness \[N/m\] in every case (the pad force is explicit
    /// in the semi-implicit step: this probes its limit).
    #[arg(long)]
    pad_stiffness: Option<f64>,
}

/// Metrics (or the error that stopped it) of every law of `s` at path speed factor `speed`,
/// with the integrator set to `scheme` at `hz` (None: its default), and the wall time.
fn run(s: &Scenario, scheme: Integrator, hz: Option<u32>, speed: f64) -> Result<(Vec<Run>, f64), String> {
    let mut s = s.clone();
    s.plant.rates.integrator = scheme;
    s.plant.rates.integrator_hz = hz;
    let t0 = Instant::now();
    let case = reproduce::run_case(&s, speed, |_| {}).map_err(|e| e.to_string())?;
    let wall = t0.elapsed().as_secs_f64();
    Ok((case.runs.into_iter().map(|r| (r.law, r.error.map_or(Ok(r.metrics), Err))).collect(), wall))
}

/// One law's label and metrics (or why it stopped).
type Run = (String, Result<Metrics, String>);

fn within(new: f64, reference: f64, abs: f64) -> bool {
    (new - reference).abs() <= (0.02 * reference.abs()).max(abs)
}

fn pct(new: f64, reference: f64) -> String {
    if reference.abs() > 0.0 {
        format!("{:+.2} %", 100.0 * (new - reference) / reference.abs())
    } else {
        format!("{:+.4}", new - reference)
    }
}

fn main() -> ExitCode {
    let a = Args::parse();
    let only: Option<Vec<&str>> = a.only.as_deref().map(|s| s.split(',').collect());
    let semi: Vec<Option<u32>> = match a
        .semi_hz
        .split(',')
        .map(|v| if v.trim() == "default" { Ok(None) } else { v.trim().parse::<u32>().map(Some) })
        .collect()
    {
        Ok(v) => v,
        Err(e) => {
            eprintln!("--semi-hz: {e}");
            return ExitCode::FAILURE;
        }
    };
    let files = match reproduce::scenario_files(&a.scenarios) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let mut all_ok = true;
    println!(
        "| case | law | scheme | force max [N] | Δ | force RMS [N] | Δ | contact lost [s] | Δ | within |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut walls = Vec::new();
    for f in files {
        let mut s = match Scenario::load(&f) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{}: {e}", f.display());
                return ExitCode::FAILURE;
            }
        };
        if let (Some(k), ContactConfig::Compliant(c)) = (a.pad_stiffness, &mut s.plant.contact) {
            c.stiffness = k;
        }
        if only.as_ref().is_some_and(|o| !o.contains(&s.name.as_str())) {
            continue;
        }
        let tick = 1.0 / f64::from(s.plant.rates.control_hz);
        let rigid = matches!(s.plant.contact, ContactConfig::Rigid(_));
        let mut speeds = vec![1.0];
        if a.sweeps {
            speeds.extend(s.sweep.speeds.iter().copied().filter(|&v| v != 1.0));
        }
        let (mut w_ref, mut w_semi) = (0.0, vec![0.0; semi.len()]);
        for &speed in &speeds {
            let label = if speed == 1.0 { s.name.clone() } else { format!("{} × {speed}", s.name) };
            let (reference, w) = match run(&s, Integrator::Rk4, None, speed) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("{label} / rk4: {e}");
                    return ExitCode::FAILURE;
                }
            };
            w_ref += w;
            for (law, m) in &reference {
                match m {
                    Ok(m) => println!(
                        "| {label} | {law} | rk4 6 kHz (reference) | {:.4} | | {:.4} | | {:.3} | | |",
                        m.force_max, m.force_rms, m.contact_lost
                    ),
                    Err(e) => {
                        println!("| {label} | {law} | rk4 6 kHz (reference) | stopped: {e} | | | | | | |")
                    }
                }
            }
            if rigid {
                println!("| {label} | (all) | auto → rk4 (rigid contact) | = | | = | | = | | yes |");
                continue;
            }
            for (k, &hz) in semi.iter().enumerate() {
                let mut cfg = s.plant.clone();
                cfg.rates.integrator = Integrator::SemiImplicit;
                cfg.rates.integrator_hz = hz;
                let scheme = format!("semi-implicit {:.0} kHz", f64::from(cfg.integrator_hz()) / 1000.0);
                let (new, w) = match run(&s, Integrator::SemiImplicit, hz, speed) {
                    Ok(r) => r,
                    Err(e) => {
                        println!("| {label} | (all) | {scheme} | failed: {e} | | | | | | no |");
                        all_ok = false;
                        continue;
                    }
                };
                w_semi[k] += w;
                for ((law, m), (_, r)) in new.iter().zip(&reference) {
                    let (m, r) = match (m, r) {
                        (Ok(m), Ok(r)) => (m, r),
                        (Err(_), Err(_)) => {
                            println!("| {label} | {law} | {scheme} | stopped (as RK4) | | | | | | yes |");
                            continue;
                        }
                        (m, _) => {
                            let what = m.as_ref().err().cloned().unwrap_or_else(|| "ran, RK4 stopped".into());
                            println!("| {label} | {law} | {scheme} | {what} | | | | | | **no** |");
                            all_ok = false;
                            continue;
                        }
                    };
                    let ok = within(m.force_max, r.force_max, 0.02)
                        && within(m.force_rms, r.force_rms, 0.02)
                        && within(m.contact_lost, r.contact_lost, tick);
                    all_ok &= ok;
                    println!(
                        "| {label} | {law} | {scheme} | {:.4} | {} | {:.4} | {} | {:.3} | {} | {} |",
                        m.force_max,
                        pct(m.force_max, r.force_max),
                        m.force_rms,
                        pct(m.force_rms, r.force_rms),
                        m.contact_lost,
                        pct(m.contact_lost, r.contact_lost),
                        if ok { "yes" } else { "**no**" }
                    );
                }
            }
        }
        let w_semi = if rigid { Vec::new() } else { semi.iter().copied().zip(w_semi).collect() };
        walls.push((s.name.clone(), w_ref, w_semi));
    }
    println!("\n| case | rk4 wall [s] | semi-implicit wall [s] |\n|---|---|---|");
    for (name, w_ref, w_semi) in walls {
        let semi: Vec<String> = w_semi
            .iter()
            .map(|(hz, w)| match hz {
                Some(hz) => format!("{w:.2} ({} kHz)", hz / 1000),
                None => format!("{w:.2} (default rate)"),
            })
            .collect();
        println!("| {name} | {w_ref:.2} | {} |", if semi.is_empty() { "—".into() } else { semi.join(", ") });
    }
    println!("\nall within tolerance: {all_ok}");
    if all_ok { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}
