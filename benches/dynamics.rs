//! Criterion benchmarks of the 1 kHz pipeline, one id per algorithm (named after its module),
//! on the LWR IV+ and the Panda (fingers locked, 7 DoF), like Pinocchio's `benchmark/timings.cpp`:
//! a fixture holds model, workspace and 64 seeded states prepared outside the timed closure;
//! each iteration takes the next state. The control ticks (`control_step_*`) are the laws of a
//! scenario per robot ([`TICK_SCENARIOS`]) on random states and along a logged trajectory
//! (`*_traj`); `sim_step` / `sim_plant` are the simulator's 1 ms period with and without the
//! controller's share.
//!
//! ```text
//! cargo bench -p hfic-benches --bench dynamics            # all
//! cargo bench -p hfic-benches --bench dynamics -- lwr4plus/rnea
//! python3 scripts/bench_compare.py        # side by side with Pinocchio's C++ benchmark
//! ```

use std::hint::black_box;

use constraints::{ConstraintWorkspace, ContactConstraint, Plane};
use control::{ControlInput, Controller};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector};
use nullspace::{ExtendedJacobian, TaskJacobians, joint_selection};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::{self, LoadOptions, Model, Workspace};

const POOL: usize = 64;

struct Fixture {
    name: &'static str,
    model: Model,
    tool: &'static str,
    null: Vec<usize>,
    q0: DVector<f64>,
    q: Vec<DVector<f64>>,
    qd: Vec<DVector<f64>>,
    qdd: Vec<DVector<f64>>,
}

fn root(p: &str) -> String {
    format!("{}/../{p}", env!("CARGO_MANIFEST_DIR"))
}

fn fixtures() -> Vec<Fixture> {
    let lwr = Model::from_urdf_file(root("models/lwr4plus.urdf")).expect("LWR model");
    let opts = LoadOptions { mimic_as_independent: true, ..Default::default() };
    let panda = Model::from_urdf_file_with(root("tests/data/panda.urdf"), opts)
        .and_then(|m| m.reduced(&["panda_finger_joint1", "panda_finger_joint2"], &[0.0, 0.0]))
        .expect("Panda model");
    let mk = |name, model: Model, tool, null: Vec<usize>, q0: Vec<f64>| {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let n = model.nv();
        let q0 = DVector::from_vec(q0);
        // states near a pressing pose (the control steps need a well-conditioned J̄)
        let q = (0..POOL).map(|_| DVector::from_fn(n, |i, _| q0[i] + rng.random_range(-0.1..0.1))).collect();
        let qd = (0..POOL).map(|_| DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0))).collect();
        let qdd = (0..POOL).map(|_| DVector::from_fn(n, |_, _| rng.random_range(-5.0..5.0))).collect();
        Fixture { name, model, tool, null, q0, q, qd, qdd }
    };
    vec![
        mk("lwr4plus", lwr, "lwr_tool_tip", vec![2], vec![0.1, 0.7, 0.1, -1.3, 0.1, 1.0, 0.2]),
        mk("panda", panda, "panda_hand_tcp", vec![2], vec![0.1, 0.3, 0.1, -2.0, 0.1, 2.2, 0.5]),
    ]
}

/// A plane under the tool at q0, its normal against the tool axis.
fn plane_under(f: &Fixture) -> Plane {
    let mut ws = Workspace::new(&f.model);
    let x =
        rbd::frame_placement(&f.model, &mut ws, &f.q0, f.model.frame_id(f.tool).expect("tool")).expect("fk");
    Plane::from_point_normal(x.translation, -x.rotation.column(2).into_owned()).expect("plane")
}

fn bench_rbd(c: &mut Criterion, f: &Fixture) {
    let m = &f.model;
    let mut ws = Workspace::new(m);
    let tip = m.frame_id(f.tool).expect("tool");
    let mut g = c.benchmark_group(f.name);
    let mut i = 0;
    let mut next = || {
        i = (i + 1) % POOL;
        i
    };
    g.bench_function("floor", |b| {
        b.iter(|| {
            let k = next();
            let mut s = 0usize;
            for body in m.bodies() {
                s += body.parent.unwrap_or(0);
            }
            black_box((s, k))
        })
    });
    // fk: the joints only, Pinocchio's forwardKinematics(q); fk_frames: and every frame
    g.bench_function("fk", |b| {
        b.iter(|| rbd::forward_kinematics_bodies(m, &mut ws, &f.q[next()]).map(|x| x[0].translation.x))
    });
    g.bench_function("fk_frames", |b| {
        b.iter(|| rbd::forward_kinematics(m, &mut ws, &f.q[next()]).map(|_| ()))
    });
    g.bench_function("frame_jacobian", |b| {
        b.iter(|| rbd::frame_jacobian(m, &mut ws, &f.q[next()], tip).map(|j| j[(0, 0)]))
    });
    g.bench_function("jdot_qd", |b| {
        b.iter(|| {
            let k = next();
            rbd::frame_jdot_qd(m, &mut ws, &f.q[k], &f.qd[k], tip).map(|v| v[0])
        })
    });
    g.bench_function("rnea", |b| {
        b.iter(|| {
            let k = next();
            rbd::rnea(m, &mut ws, &f.q[k], &f.qd[k], &f.qdd[k]).map(|t| t[0])
        })
    });
    g.bench_function("crba", |b| b.iter(|| rbd::crba(m, &mut ws, &f.q[next()]).map(|x| x[(0, 0)])));
    g.bench_function("coriolis_matrix", |b| {
        b.iter(|| {
            let k = next();
            rbd::coriolis_matrix(m, &mut ws, &f.q[k], &f.qd[k]).map(|x| x[(0, 0)])
        })
    });
    g.bench_function("gravity", |b| {
        b.iter(|| rbd::generalized_gravity(m, &mut ws, &f.q[next()]).map(|x| x[0]))
    });
    g.bench_function("aba", |b| {
        b.iter(|| {
            let k = next();
            rbd::aba(m, &mut ws, &f.q[k], &f.qd[k], &f.qdd[k]).map(|x| x[0])
        })
    });
    g.bench_function("compute_all_terms", |b| {
        b.iter(|| {
            let k = next();
            rbd::compute_all_terms(m, &mut ws, &f.q[k], &f.qd[k]).map(|_| ws.mass_matrix()[(0, 0)])
        })
    });
    g.bench_function("mass_matrix_inverse", |b| {
        b.iter(|| rbd::mass_matrix_inverse(m, &mut ws, &f.q[next()]).map(|x| x[(0, 0)]))
    });
    g.bench_function("mass_matrix_inverse_cholesky", |b| {
        b.iter(|| rbd::cholesky::mass_matrix_inverse(m, &mut ws, &f.q[next()]).map(|x| x[(0, 0)]))
    });
    // factor a fixed M (Pinocchio: cholesky::decompose on a filled data.M), and factor + solve
    rbd::crba(m, &mut ws, &f.q[0]).expect("crba");
    g.bench_function("cholesky", |b| {
        b.iter(|| rbd::cholesky::factor(m, &mut ws).map(|_| ws.cholesky_factor()[(0, 0)]))
    });
    let mut x = DVector::zeros(m.nv());
    g.bench_function("cholesky_solve", |b| {
        b.iter(|| {
            let k = next();
            x.copy_from(&f.qdd[k]);
            rbd::cholesky::factor(m, &mut ws).and_then(|_| rbd::cholesky::solve(m, &ws, &mut x)).map(|_| x[0])
        })
    });
    // nalgebra and faer Cholesky of the same M (dense), for the size choice
    let mm = ws.mass_matrix().clone();
    g.bench_function("cholesky_nalgebra_dense", |b| {
        b.iter(|| black_box(mm.clone()).cholesky().map(|c| c.solve(&f.qdd[next()])[0]))
    });
    let mut fixed = nalgebra::SMatrix::<f64, 7, 7>::zeros();
    if m.nv() == 7 {
        fixed.copy_from(&mm);
        g.bench_function("cholesky_nalgebra_fixed", |b| {
            b.iter(|| {
                let k = next();
                let rhs = nalgebra::SVector::<f64, 7>::from_iterator(f.qdd[k].iter().copied());
                black_box(fixed).cholesky().map(|c| c.solve(&rhs)[0])
            })
        });
    }
    g.finish();
}

fn bench_pipeline(c: &mut Criterion, f: &Fixture) {
    let m = &f.model;
    let n = m.nv();
    let tip = f.tool;
    let mut g = c.benchmark_group(f.name);
    let contact = ContactConstraint::new(m, tip, plane_under(f)).expect("contact");
    let (mut rws, mut cws) = (Workspace::new(m), ConstraintWorkspace::new(m));
    let mut i = 0;
    let mut next = || {
        i = (i + 1) % POOL;
        i
    };
    // Λ_Φ = (J_Φ M⁻¹ J_Φᵀ)⁻¹ with the tree Cholesky
    let mut w = DVector::zeros(n);
    g.bench_function("lambda_phi", |b| {
        b.iter(|| {
            let k = next();
            contact.update(m, &mut rws, &mut cws, &f.q[k], &f.qd[k]).expect("contact");
            rbd::crba(m, &mut rws, &f.q[k]).expect("crba");
            rbd::cholesky::factor(m, &mut rws).expect("factor");
            w.copy_from(&cws.j_phi().row(0).transpose());
            rbd::cholesky::solve(m, &rws, &mut w).expect("solve");
            1.0 / cws.j_phi().row(0).dot(&w.transpose())
        })
    });
    // J̄, A, Ȧ, M̄, C̄, Λ_Φ from M, M⁻¹, C and the contact rows
    let mut ext = ExtendedJacobian::new(n, 1, 5).expect("dims");
    let j2 = joint_selection(n, &f.null);
    let j2d = DMatrix::zeros(j2.nrows(), n);
    let k = 3;
    let mm = rbd::crba(m, &mut rws, &f.q[k]).expect("crba").clone();
    let minv = rbd::cholesky::mass_matrix_inverse(m, &mut rws, &f.q[k]).expect("minv").clone();
    let cc = rbd::coriolis_matrix(m, &mut rws, &f.q[k], &f.qd[k]).expect("C").clone();
    contact.update(m, &mut rws, &mut cws, &f.q[k], &f.qd[k]).expect("contact");
    g.bench_function("extended_jacobian", |b| {
        b.iter(|| {
            let t = TaskJacobians {
                j_phi: cws.j_phi(),
                j_phi_dot: cws.j_phi_dot(),
                j_x: cws.j_x(),
                j_x_dot: cws.j_x_dot(),
                j2: &j2,
                j2_dot: &j2d,
            };
            ext.update(&mm, &minv, &cc, &t).map(|_| ext.sigma_min())
        })
    });
    g.finish();
}

/// A controller that times its inner controller's `step` (for the plant-only cost of a tick)
/// and, from `record_from` on, records the first [`TRAJ_TICKS`] inputs it sees.
struct Probe {
    inner: Box<dyn Controller>,
    spent: std::time::Duration,
    record_from: f64,
    inputs: Vec<TickInput>,
}

impl Probe {
    fn new(inner: Box<dyn Controller>) -> Self {
        Self { inner, spent: std::time::Duration::ZERO, record_from: f64::INFINITY, inputs: Vec::new() }
    }

    fn recording_from(mut self, t: f64) -> Self {
        self.record_from = t;
        self
    }
}

impl Controller for Probe {
    fn nv(&self) -> usize {
        self.inner.nv()
    }
    fn step(&mut self, input: &ControlInput<'_>, tau: &mut DVector<f64>) -> control::Result<()> {
        if input.t >= self.record_from - 1e-9 && self.inputs.len() < TRAJ_TICKS {
            self.inputs.push(TickInput {
                t: input.t,
                q: input.q.clone(),
                qd: input.qd.clone(),
                f_phi_ext: input.f_phi_ext,
            });
        }
        let t0 = std::time::Instant::now();
        let r = self.inner.step(input, tau);
        self.spent += t0.elapsed();
        r
    }
    fn diagnostics(&self) -> control::Diagnostics {
        self.inner.diagnostics()
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
    fn name(&self) -> &str {
        self.inner.name()
    }
}

/// The scenarios whose laws the control-tick benchmarks time, per criterion group: the one
/// place that names them (scripts/bench_compare.py reads this list for the C++ peer).
const TICK_SCENARIOS: [(&str, &str); 2] =
    [("lwr4plus", "scenarios/sim1_circle.toml"), ("panda", "benches/pinocchio/panda_circle.toml")];
/// Criterion id → the scenario's law it times.
const TICK_LAWS: [(&str, &str); 2] =
    [("control_step_hybrid", "proposed"), ("control_step_conventional", "conventional")];
/// Ticks of the logged trajectory, from this time on [s].
const TRAJ_TICKS: usize = 256;
const TRAJ_FROM: f64 = 1.0;

/// One tick's input, owned (a state of the random pool or of the logged trajectory).
struct TickInput {
    t: f64,
    q: DVector<f64>,
    qd: DVector<f64>,
    f_phi_ext: Option<f64>,
}

impl TickInput {
    fn input(&self) -> ControlInput<'_> {
        let mut inp = ControlInput::new(self.t, &self.q, &self.qd);
        inp.f_phi_ext = self.f_phi_ext;
        inp
    }
}

/// The inputs of [`TRAJ_TICKS`] consecutive ticks from [`TRAJ_FROM`] of the scenario's run with
/// the proposed law (what `hfic run` logs).
fn logged_trajectory(s: &hfic_repro::scenario::Scenario, b: &hfic_repro::scenario::Built) -> Vec<TickInput> {
    let law = s.laws.iter().find(|l| l.name == "proposed").expect("a law named proposed");
    let inner = s.make_controller(b, law, 1.0).expect("controller");
    let mut rec = Probe::new(inner).recording_from(TRAJ_FROM);
    let surface = s.make_surface(b).expect("surface");
    let mut sim =
        lwr_sim::Simulator::new(b.plant_model.clone(), &b.tool, surface, s.plant.clone()).expect("sim");
    let x0 = sim.equilibrium_state(&b.q0).expect("equilibrium");
    let ticks = sim.ticks_for(TRAJ_FROM + 0.3).expect("ticks");
    let mut log = lwr_sim::Log::with_capacity(b.plant_model.nv(), ticks + 1);
    sim.start(&mut rec, &x0).expect("start");
    while rec.inputs.len() < TRAJ_TICKS {
        sim.tick(&mut rec, &mut log).expect("tick");
    }
    rec.inputs
}

/// 64 seeded states near the scenario's start q0 (± 0.1 rad, q̇ in ± 1 rad/s) at consecutive
/// 1 ms ticks from [`TRAJ_FROM`], measured force 9 N.
fn random_ticks(q0: &DVector<f64>) -> Vec<TickInput> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    (0..POOL)
        .map(|k| TickInput {
            t: TRAJ_FROM + k as f64 * 1e-3,
            q: DVector::from_fn(q0.len(), |i, _| q0[i] + rng.random_range(-0.1..0.1)),
            qd: DVector::from_fn(q0.len(), |_, _| rng.random_range(-1.0..1.0)),
            f_phi_ext: Some(9.0),
        })
        .collect()
}

/// The states of a state file of scripts/bench_compare.py (`t q[n] qd[n] f_meas …` a line,
/// `#` comments): the ticks its C++ peer times and checks against `hfic tick`.
fn ticks_from_file(path: &std::path::Path, n: usize) -> Vec<TickInput> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().expect("a number")).collect();
            assert!(v.len() > 2 * n + 1, "{}: short line", path.display());
            TickInput {
                t: v[0],
                q: DVector::from_column_slice(&v[1..1 + n]),
                qd: DVector::from_column_slice(&v[1 + n..1 + 2 * n]),
                f_phi_ext: Some(v[1 + 2 * n]),
            }
        })
        .collect()
}

/// `control_step_hybrid`, `control_step_conventional`: one tick of the scenario's law on the
/// random states; `…_traj`: the same along the logged trajectory (warm starts as in a run).
/// Each benchmark starts a fresh controller and steps it through its states in order, cyclically.
/// With `HFIC_BENCH_CONTROL=DIR` (scripts/bench_compare.py sets it) both sets are read from
/// `DIR/control-<group>/states-{random,traj}.txt`, the very ticks the C++ peer times.
fn bench_ticks(c: &mut Criterion, group: &str, scenario: &str) {
    let s = hfic_repro::scenario::Scenario::load(std::path::Path::new(&root(scenario))).expect("scenario");
    let b = s.build().expect("build");
    let n = b.controller_model.nv();
    let sets = match std::env::var_os("HFIC_BENCH_CONTROL") {
        Some(dir) => {
            let file =
                |set: &str| std::path::Path::new(&dir).join(format!("control-{group}/states-{set}.txt"));
            [("", ticks_from_file(&file("random"), n)), ("_traj", ticks_from_file(&file("traj"), n))]
        }
        None => [("", random_ticks(&b.q0)), ("_traj", logged_trajectory(&s, &b))],
    };
    let mut g = c.benchmark_group(group);
    let mut tau = DVector::zeros(n);
    for (id, law_name) in TICK_LAWS {
        let law = s.laws.iter().find(|l| l.name == law_name).expect("law of the scenario");
        for (suffix, states) in &sets {
            let mut ctrl = s.make_controller(&b, law, 1.0).expect("controller");
            let mut i = 0;
            g.bench_function(format!("{id}{suffix}"), |bench| {
                bench.iter(|| {
                    let inp = states[i].input();
                    i = (i + 1) % states.len();
                    ctrl.step(&inp, &mut tau).map(|_| tau[0])
                })
            });
        }
    }
    g.finish();
}

/// `sim_step`: one 1 ms control period of Experiment 1 (flexible joints, 3 kHz torque loop,
/// compliant pad, momentum observer, the proposed law) with the scenario's plant (the default
/// integrator: three semi-implicit steps) and one control tick. `sim_step_rk4`: the same with
/// the RK4 reference (6 RK4 steps). `sim_plant` / `sim_plant_rk4`: the same tick minus the time
/// spent in the controller's `step` (the simulator's own cost per 1 ms).
fn bench_sim(c: &mut Criterion) {
    let s = hfic_repro::scenario::Scenario::load(std::path::Path::new(&root("scenarios/exp1_eight.toml")))
        .expect("scenario");
    let b = s.build().expect("build");
    let mut g = c.benchmark_group("lwr4plus");
    // the primitives of one semi-implicit step: the fused pass, the shifted tree Cholesky with
    // one solve, and (once per tick, for the observer) the Coriolis pass over the fused data
    {
        let m = &b.plant_model;
        let mut ws = Workspace::new(m);
        let q = b.q0.clone();
        let qd = DVector::from_fn(m.nv(), |i, _| 0.3 - 0.07 * i as f64);
        let d = DVector::from_element(m.nv(), 0.01);
        let mut x = DVector::from_element(m.nv(), 1.0);
        g.bench_function("compute_all_terms", |bench| {
            bench.iter(|| {
                rbd::compute_all_terms(m, &mut ws, black_box(&q), &qd).map(|_| ws.nonlinear_effects()[0])
            })
        });
        g.bench_function("factor_shifted_solve", |bench| {
            bench.iter(|| {
                rbd::cholesky::factor_shifted(m, &mut ws, black_box(&d))?;
                rbd::cholesky::solve(m, &ws, &mut x).map(|_| x[0])
            })
        });
        g.bench_function("compute_coriolis", |bench| {
            bench.iter(|| rbd::compute_coriolis(m, &mut ws).map(|c| c[(0, 0)]))
        });
    }
    let mut rk4 = s.plant.clone();
    rk4.rates.integrator = lwr_sim::Integrator::Rk4;
    for (name, plant, plant_only) in [
        ("sim_step", &s.plant, false),
        ("sim_step_rk4", &rk4, false),
        ("sim_plant", &s.plant, true),
        ("sim_plant_rk4", &rk4, true),
    ] {
        g.bench_function(name, |bench| {
            bench.iter_custom(|iters| {
                let inner = s.make_controller(&b, &s.laws[0], 1.0).expect("controller");
                let mut ctrl = Probe::new(inner);
                let surface = s.make_surface(&b).expect("surface");
                let mut sim = lwr_sim::Simulator::new(b.plant_model.clone(), &b.tool, surface, plant.clone())
                    .expect("sim");
                let x0 = sim.equilibrium_state(&b.q0).expect("equilibrium");
                let mut log = lwr_sim::Log::with_capacity(b.plant_model.nv(), iters as usize + 1);
                sim.start(&mut ctrl, &x0).expect("start");
                ctrl.spent = std::time::Duration::ZERO;
                let t0 = std::time::Instant::now();
                for _ in 0..iters {
                    sim.tick(&mut ctrl, &mut log).expect("tick");
                }
                let total = t0.elapsed();
                if plant_only { total.saturating_sub(ctrl.spent) } else { total }
            })
        });
    }
    g.finish();
}

fn all(c: &mut Criterion) {
    for f in fixtures() {
        bench_rbd(c, &f);
        bench_pipeline(c, &f);
    }
    for (group, scenario) in TICK_SCENARIOS {
        bench_ticks(c, group, scenario);
    }
    bench_sim(c);
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1)).sample_size(30);
    targets = all
}
criterion_main!(benches);
