//! The latency of one control tick along a whole supervised task (tare, approach, blend,
//! tracking, lift-off, retreat) on the simulated LWR IV+: the proposed and the conventional law
//! bare and inside `control::robot::Supervisor` (guards, F/T pipeline, phases). Each tick's
//! `step` is timed alone; the simulator's work between ticks is not counted. Prints p50, p99,
//! p99.9 and the maximum over all ticks of `rounds` runs.
//!
//! ```text
//! cargo run --release --example tick_latency [-- ROUNDS]
//! ```

use std::path::Path;
use std::time::Instant;

use hfic::case_sim::case_simulator;
use hfic::lwr_sim::Log;
use hfic::nalgebra::DVector;
use hfic::scenario::Scenario;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rounds: usize = std::env::args().nth(1).map(|a| a.parse()).transpose()?.unwrap_or(5);
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/examples/supervised_plane.toml");
    let supervised = Scenario::load(&file)?;
    let mut bare = supervised.clone();
    bare.supervisor = None;
    println!("| law | ticks | p50 [µs] | p99 [µs] | p99.9 [µs] | max [µs] |");
    println!("|---|---|---|---|---|---|");
    for (what, s) in [("bare", &bare), ("supervised", &supervised)] {
        let built = s.build()?;
        for law in &s.laws {
            let mut times = Vec::new();
            for _ in 0..rounds {
                let mut ctrl = s.make_controller(&built, law, 1.0)?;
                let (mut sim, start) = case_simulator(s, &built, &law.name)?;
                sim.start(ctrl.as_mut(), &start)?;
                let mut tau = DVector::zeros(ctrl.nv());
                let ticks = sim.ticks_for(s.duration)?;
                let mut log = Log::with_capacity(ctrl.nv(), ticks);
                for _ in 0..ticks {
                    sim.sense()?;
                    let input = sim.input();
                    let t0 = Instant::now();
                    ctrl.step(&input, &mut tau)?;
                    times.push(t0.elapsed().as_secs_f64() * 1e6);
                    sim.apply(&tau)?;
                    sim.record(&mut log, &ctrl.diagnostics())?;
                    sim.integrate()?;
                }
            }
            times.sort_by(f64::total_cmp);
            println!(
                "| {} ({what}) | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
                law.name,
                times.len(),
                percentile(&times, 0.5),
                percentile(&times, 0.99),
                percentile(&times, 0.999),
                times.last().copied().unwrap_or(f64::NAN)
            );
        }
    }
    Ok(())
}
