//! `hfic.Simulator`: lwr-sim stepped from Python one control tick at a time — `sense()` →
//! your τ → `apply(tau)` → `record(...)` → `integrate()` (MuJoCo's `mj_step1` / `mj_step2`
//! pattern) — built and started as `Scenario.run` runs a law, so a loop with the same law
//! reproduces `Scenario.run` bit for bit.

use constraints::Surface;
use lwr_sim::{Log, PlantState};
use nalgebra::DVector;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::errors::SimulationError;
use crate::convert::{Guarded, GuardedRef};
use crate::convert::{arg_vector, vector_out};
use crate::scenario::{Controller, log_to_dict};

/// The mutable part of a [`Simulator`].
struct SimBuffers {
    sim: lwr_sim::Simulator<Box<dyn Surface>>,
    start: PlantState,
    log: Log,
    tau: DVector<f64>,
}

/// The simulated LWR IV+ of a scenario (`Scenario.simulator()`), stepped by hand.
#[pyclass(frozen, module = "hfic", name = "Simulator")]
pub struct Simulator {
    n: usize,
    duration: f64,
    buffers: Guarded<SimBuffers>,
}

impl std::fmt::Debug for Simulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulator").field("n", &self.n).finish()
    }
}

fn sim_err(e: lwr_sim::SimError) -> PyErr {
    SimulationError::new_err(e.to_string())
}

impl Simulator {
    /// A simulator and its start state for runs of `duration` seconds (the log is allocated by
    /// `start`).
    pub(crate) fn new(
        sim: lwr_sim::Simulator<Box<dyn Surface>>,
        start: PlantState,
        duration: f64,
    ) -> PyResult<Self> {
        let n = sim.model().nv();
        sim.ticks_for(duration).map_err(sim_err)?;
        let b = SimBuffers { sim, start, log: Log::default(), tau: DVector::zeros(n) };
        Ok(Self { n, duration, buffers: Guarded::new("hfic.Simulator", b) })
    }

    fn lock(&self, py: Python<'_>) -> PyResult<GuardedRef<'_, SimBuffers>> {
        self.buffers.lock(py)
    }
}

#[pymethods]
impl Simulator {
    /// Start a run with `controller` (a `hfic.Controller`): reset it, put the plant at the
    /// scenario's start (at rest on the surface, the pad carrying F_des(0)), close a rigid
    /// contact with the controller's first command (as `Scenario.run` does), clear the log.
    fn start(&self, py: Python<'_>, controller: &Controller) -> PyResult<()> {
        let b = &mut *self.lock(py)?;
        let mut c = controller.lock(py)?;
        b.sim.start(c.ctrl.as_mut(), &b.start).map_err(sim_err)?;
        b.log = Log::with_capacity(self.n, b.sim.ticks_for(self.duration).map_err(sim_err)?);
        b.log.joint_names = b.sim.model().joint_names().map(str::to_string).collect();
        b.log.controller = c.ctrl.name().to_string();
        Ok(())
    }

    /// Stage 1: measure at the current tick. Returns what a controller reads: `t` [s], `q`,
    /// `qd` (nv,), `f_meas` (the pressing force [N] fed back, or None), `f_tool` (3,) (the tool
    /// force, world, or None) and `tau_ext` (nv,) (the momentum observer's residual, or None) —
    /// the arguments of `Controller.step`.
    fn sense<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = &mut *self.lock(py)?;
        b.sim.sense().map_err(sim_err)?;
        let input = b.sim.input();
        let d = PyDict::new(py);
        d.set_item("t", input.t)?;
        d.set_item("q", vector_out(py, input.q.as_slice()))?;
        d.set_item("qd", vector_out(py, input.qd.as_slice()))?;
        d.set_item("f_meas", input.f_phi_ext)?;
        d.set_item("f_tool", input.f_tool_ext.map(|f| vector_out(py, f.as_slice())))?;
        d.set_item("tau_ext", input.tau_ext.map(|r| vector_out(py, r.as_slice())))?;
        Ok(d)
    }

    /// Stage 2: apply the joint torque `tau` (nv,) for this control period (checked: a
    /// non-finite entry is a `SimulationError`; clamped to the URDF effort limits).
    fn apply(&self, py: Python<'_>, tau: &Bound<'_, PyAny>) -> PyResult<()> {
        let tau_arg = arg_vector("tau", tau, self.n)?;
        let b = &mut *self.lock(py)?;
        tau_arg.copy_to(&mut b.tau);
        b.sim.apply(&b.tau).map_err(sim_err)
    }

    /// Stage 3 (optional): log this tick's row, with the diagnostics of `controller` (F_des,
    /// F_Φ^ctrl, the eq. 19 terms, …) if given.
    #[pyo3(signature = (controller=None))]
    fn record(&self, py: Python<'_>, controller: Option<&Controller>) -> PyResult<()> {
        let b = &mut *self.lock(py)?;
        let diag = match controller {
            Some(c) => c.lock(py)?.ctrl.diagnostics(),
            None => control::Diagnostics::default(),
        };
        b.sim.record(&mut b.log, &diag).map_err(sim_err)
    }

    /// Stage 4: integrate one control period and advance to the next tick.
    fn integrate(&self, py: Python<'_>) -> PyResult<()> {
        self.lock(py)?.sim.integrate().map_err(sim_err)
    }

    /// The recorded rows as `Scenario.run` returns them for a law (the log's columns as numpy
    /// arrays, `joint_names`), with the run's counters copied in.
    fn log<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = &mut *self.lock(py)?;
        b.sim.finish(&mut b.log);
        let d = PyDict::new(py);
        log_to_dict(py, &b.log, &d)?;
        Ok(d)
    }

    /// Time of the next control tick [s].
    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<f64> {
        Ok(self.lock(py)?.sim.time())
    }

    /// Control ticks of the scenario's run (its `duration`).
    #[getter]
    fn ticks(&self, py: Python<'_>) -> PyResult<usize> {
        self.lock(py)?.sim.ticks_for(self.duration).map_err(sim_err)
    }

    /// Number of joints.
    #[getter]
    fn nv(&self) -> usize {
        self.n
    }

    fn __repr__(&self) -> String {
        format!("Simulator(nv={}, duration={})", self.n, self.duration)
    }
}
