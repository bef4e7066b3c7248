//! The plant: rigid-body link dynamics from `rbd`, elastic joints with motor inertia and
//! friction, and the contact force of the tool point.
//!
//! - Link side: M(q) q̈ + C(q, q̇) q̇ + g(q) = τ_J + τ^ext (+ τ_dist, a user disturbance).
//! - Motor side (flexible joints): B θ̈ + τ_J = τ_m − τ_f(θ̇), τ_J = K(θ − q) + D(θ̇ − q̇),
//!   τ_f = F_V θ̇ + F_S tanh(θ̇/v_s) (sheet §3–§4, P9, P15).
//! - Rigid joints: τ_J = τ (ideal torque source), no motor states.
//!
//! State vector x = [q; q̇] (rigid) or [q; q̇; θ; θ̇] (flexible), n entries each, read through
//! the named views of [`StateLayout`]. The input over a step (zero-order hold) is τ (rigid) or
//! τ_m (flexible).
//!
//! Two integration schemes step the plant (`rates.integrator`): RK4 through
//! `Plant::derivative` (one ABA per stage), and the linearly implicit Euler step
//! `Plant::semi_implicit_step`, which reads one fused rbd pass
//! (`Plant::compute_terms`, i.e. `rbd::compute_all_terms`) per step.
//!
//! Files: `params` (the parameters resolved from the configuration), `state` (the state
//! vector's layout, [`PlantState`], [`Energy`]); this one the plant and its dynamics.

use constraints::{ConstraintError, ConstraintWorkspace, ContactConstraint, Surface, SurfacePoint};
use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Vector3};
use rbd::Model;

use crate::contact::{self, PadForce};
use crate::error::{Result, SimError};

mod params;
mod state;

pub use params::{ContactParams, PlantParams};
pub use state::{Energy, PlantState, StateLayout};

// ---- contact mode and outputs ----

/// Whether the rigid contact constraint is enforced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mode {
    /// No rigid constraint (free flight, or a compliant/no contact model).
    Free,
    /// Rigid unilateral constraint active (λ from the constrained dynamics).
    Constrained,
}

/// Contact quantities of the last evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactSample {
    /// The surface query succeeded (false past the edge of a bounded surface, or too far).
    pub valid: bool,
    /// Φ \[m\] (+∞ when not valid).
    pub phi: f64,
    /// Φ̇ = J_Φ q̇ \[m/s\] (0 when not valid).
    pub phi_dot: f64,
    /// Outward normal (world).
    pub normal: Vector3<f64>,
    /// Pressing force F_Φ^ext = f_n (compliant) or λ (rigid) \[N\].
    pub f_normal: f64,
    /// Force of the surface on the tool \[N\] (world).
    pub force: Vector3<f64>,
    /// Tangential part of `force` \[N\].
    pub f_tangential: Vector3<f64>,
}

// ---- workspace ----

/// Preallocated buffers of one plant.
#[derive(Clone, Debug)]
pub(crate) struct PlantWs {
    pub(crate) rbd: rbd::Workspace,
    pub(crate) cws: ConstraintWorkspace,
    pub(crate) sp: SurfacePoint,
    pub(crate) q: DVector<f64>,
    pub(crate) qd: DVector<f64>,
    pub(crate) tau_j: DVector<f64>,
    pub(crate) tau_link: DVector<f64>,
    pub(crate) y: DVector<f64>,
    /// τ^ext = J_pᵀ f of the compliant pad at the state of the last [`Plant::compute_terms`].
    pub(crate) tau_c: DVector<f64>,
    /// J_Φ = nᵀJ_p (1 × n) at the state of the last sensing pass.
    pub(crate) j_phi: DMatrix<f64>,
    /// Semi-implicit step: right-hand side / Δq̇, and the diagonal shift of M.
    pub(crate) dv: DVector<f64>,
    pub(crate) shift: DVector<f64>,
    pub(crate) inv_be: DVector<f64>,
    /// Tool-point velocity J_p q̇ of the last [`Plant::contact_at_terms`].
    pub(crate) p_dot: Vector3<f64>,
    pub(crate) out: ContactSample,
}

/// The plant: model, contact constraint on the tool frame, parameters and buffers.
#[derive(Debug)]
pub(crate) struct Plant<S: Surface> {
    pub(crate) model: Arc<Model>,
    pub(crate) contact: ContactConstraint<S>,
    pub(crate) params: PlantParams,
    pub(crate) ws: PlantWs,
}

/// Does this surface error mean "no contact possible here" rather than a failure?
fn no_contact(e: &ConstraintError) -> bool {
    matches!(e, ConstraintError::TooFar { .. } | ConstraintError::OutsideSurface { .. })
}

impl<S: Surface> Plant<S> {
    pub(crate) fn new(model: Arc<Model>, contact: ContactConstraint<S>, params: PlantParams) -> Self {
        let n = model.nv();
        let ws = PlantWs {
            rbd: rbd::Workspace::new(&model),
            cws: ConstraintWorkspace::new(&model),
            sp: SurfacePoint::default(),
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            tau_j: DVector::zeros(n),
            tau_link: DVector::zeros(n),
            y: DVector::zeros(n),
            tau_c: DVector::zeros(n),
            j_phi: DMatrix::zeros(1, n),
            dv: DVector::zeros(n),
            shift: DVector::zeros(n),
            inv_be: DVector::zeros(n),
            p_dot: Vector3::zeros(),
            out: ContactSample::default(),
        };
        Self { model, contact, params, ws }
    }

    /// Copy q, q̇ out of x.
    fn load(&mut self, x: &DVector<f64>) {
        let l = self.params.layout();
        self.ws.q.copy_from(&l.q(x));
        self.ws.qd.copy_from(&l.qd(x));
    }

    /// τ_J at x: K(θ − q) + D(θ̇ − q̇) (flexible) or the input τ (rigid), into `ws.tau_j`.
    fn joint_torque(&mut self, x: &DVector<f64>, tau: &DVector<f64>) {
        let p = &self.params;
        if !p.flexible {
            self.ws.tau_j.copy_from(tau);
            return;
        }
        let l = p.layout();
        let (q, qd, th, thd) = (l.q(x), l.qd(x), l.theta(x), l.theta_dot(x));
        for i in 0..p.n {
            self.ws.tau_j[i] = p.k[i] * (th[i] - q[i]) + p.d[i] * (thd[i] - qd[i]);
        }
    }

    /// Joint torque τ_J at x (flexible: from the spring and damper; rigid: the input `tau`).
    pub(crate) fn joint_torque_at(&mut self, x: &DVector<f64>, tau: &DVector<f64>) -> &DVector<f64> {
        self.joint_torque(x, tau);
        &self.ws.tau_j
    }

    /// Φ at the tool point of x (`None` when the surface reports no contact possible there).
    pub(crate) fn phi(&mut self, x: &DVector<f64>) -> Result<Option<f64>> {
        self.load(x);
        let pose =
            rbd::frame_placement(&self.model, &mut self.ws.rbd, &self.ws.q, self.contact.tool_frame())?;
        match self.contact.surface().query(&pose.translation, &mut self.ws.sp) {
            Ok(()) => Ok(Some(self.ws.sp.phi)),
            Err(e) if no_contact(&e) => Ok(None),
            Err(e) => Err(e.into()),
        }
    }

    /// Full constraint update at (q, q̇) in `ws`: Φ, J_Φ, J̇_Φq̇, tool pose and velocity, and the
    /// tool Jacobian left in `ws.rbd`. Returns false when the surface reports no contact.
    pub(crate) fn update_constraint(&mut self) -> Result<bool> {
        match self.contact.update(&self.model, &mut self.ws.rbd, &mut self.ws.cws, &self.ws.q, &self.ws.qd) {
            Ok(()) => Ok(true),
            Err(e) if no_contact(&e) => Ok(false),
            Err(e) => Err(e.into()),
        }
    }

    /// Φ̇ = J_Φ q̇ from the last constraint update.
    fn phi_dot(&self) -> f64 {
        let j = self.ws.cws.j_phi();
        (0..self.params.n).map(|k| j[(0, k)] * self.ws.qd[k]).sum()
    }

    /// ẋ = f(x) for the input `tau` (rigid: τ_J; flexible: τ_m), the disturbance `tau_dist` and
    /// the contact mode; fills `ws.out` with the contact quantities.
    pub(crate) fn derivative(
        &mut self,
        x: &DVector<f64>,
        tau: &DVector<f64>,
        tau_dist: &DVector<f64>,
        mode: Mode,
        xdot: &mut DVector<f64>,
    ) -> Result<()> {
        let n = self.params.n;
        self.load(x);
        self.joint_torque(x, tau);
        // link-side torque τ_J + τ_dist (+ contact below)
        for i in 0..n {
            self.ws.tau_link[i] = self.ws.tau_j[i] + tau_dist[i];
        }
        self.ws.out = ContactSample { phi: f64::INFINITY, ..ContactSample::default() };
        let mut rigid_active = false;
        match self.params.contact {
            ContactParams::None => {}
            ContactParams::Compliant(_) => {
                // cheap test first: tool placement and surface query only; in contact, the
                // tool Jacobian and the pad force of the sensing pass' own evaluation
                if let Some(phi) = self.phi(x)? {
                    self.ws.out.valid = true;
                    self.ws.out.phi = phi;
                    self.ws.out.normal = self.ws.sp.normal;
                    if phi < 0.0 {
                        let tool = self.contact.tool_frame();
                        rbd::frame_jacobian(&self.model, &mut self.ws.rbd, &self.ws.q, tool)?;
                        self.tool_velocity();
                        self.contact_at_query();
                        for k in 0..n {
                            self.ws.tau_link[k] += self.ws.tau_c[k];
                        }
                    }
                }
            }
            ContactParams::Rigid { .. } => {
                if mode == Mode::Constrained {
                    // J_Φ, J̇_Φq̇ at the current state (a failed query opens the contact)
                    rigid_active = self.update_constraint()?;
                    if rigid_active {
                        self.ws.out.valid = true;
                        self.ws.out.phi = self.ws.cws.phi()[0];
                        self.ws.out.phi_dot = self.phi_dot();
                        self.ws.out.normal = self.ws.cws.surface_point().normal;
                    }
                }
            }
        }
        // unconstrained forward dynamics q̈ = M⁻¹(τ_link − C q̇ − g): through the Cholesky factor
        // when the rigid contact needs M⁻¹J_Φᵀ, else by ABA (RBDA §7.3, cheaper)
        let (model, rws) = (&self.model, &mut self.ws.rbd);
        let qdd = if rigid_active {
            rbd::cholesky::forward_dynamics(model, rws, &self.ws.q, &self.ws.qd, &self.ws.tau_link)?
        } else {
            rbd::aba(model, rws, &self.ws.q, &self.ws.qd, &self.ws.tau_link)?
        };
        let l = self.params.layout();
        l.q_mut(xdot).copy_from(&l.qd(x));
        l.qd_mut(xdot).copy_from(qdd);
        // rigid contact: q̈ += M⁻¹ J_Φᵀ λ
        if rigid_active {
            let omega = match self.params.contact {
                ContactParams::Rigid { omega, .. } => omega,
                _ => 0.0,
            };
            let inv_lambda = contact::mobility(
                &self.model,
                &self.ws.rbd,
                self.ws.cws.j_phi(),
                &self.ws.q,
                &mut self.ws.y,
            )?;
            let lambda = contact::rigid_lambda(
                self.ws.cws.j_phi(),
                self.ws.rbd.qdd(),
                inv_lambda,
                self.ws.cws.j_phi_dot_qd()[0],
                self.ws.out.phi_dot,
                self.ws.out.phi,
                omega,
            );
            let mut qdd = l.qd_mut(xdot);
            for i in 0..n {
                qdd[i] += self.ws.y[i] * lambda;
            }
            self.ws.out.f_normal = lambda;
            self.ws.out.force = self.ws.out.normal * lambda;
        }
        // motor side: θ̈ = B⁻¹(τ_m − τ_f(θ̇) − τ_J)
        if self.params.flexible {
            l.theta_mut(xdot).copy_from(&l.theta_dot(x));
            let thd = l.theta_dot(x);
            let mut thdd = l.theta_dot_mut(xdot);
            for i in 0..n {
                let tau_f = self.params.friction_torque(i, thd[i]);
                thdd[i] = (tau[i] - tau_f - self.ws.tau_j[i]) / self.params.b[i];
            }
        }
        Ok(())
    }

    /// Inelastic impact at x: q̇⁺ = (I − M⁻¹J_ΦᵀΛ_ΦJ_Φ) q̇⁻ when the tool approaches
    /// (J_Φ q̇⁻ < 0). Returns (impulse P, Φ̇⁻) and writes q̇⁺ into x; `None` if the surface query
    /// failed.
    pub(crate) fn impact(&mut self, x: &mut DVector<f64>) -> Result<Option<(f64, f64)>> {
        let n = self.params.n;
        self.load(x);
        if !self.update_constraint()? {
            return Ok(None);
        }
        let phi_dot = self.phi_dot();
        if phi_dot >= 0.0 {
            return Ok(Some((0.0, phi_dot)));
        }
        // M, its factor, y = M⁻¹J_Φᵀ, Λ_Φ⁻¹ = J_Φ y
        rbd::crba(&self.model, &mut self.ws.rbd, &self.ws.q)?;
        rbd::cholesky::factor(&self.model, &mut self.ws.rbd)?;
        let inv_lambda =
            contact::mobility(&self.model, &self.ws.rbd, self.ws.cws.j_phi(), &self.ws.q, &mut self.ws.y)?;
        // P = −Λ_Φ J_Φ q̇⁻, q̇⁺ = q̇⁻ + y P
        let impulse = -phi_dot / inv_lambda;
        let mut qd = self.params.layout().qd_mut(x);
        for i in 0..n {
            qd[i] += self.ws.y[i] * impulse;
        }
        Ok(Some((impulse, phi_dot)))
    }

    // ---- one fused pass: sensing and the semi-implicit step ----

    /// The fused rbd pass at x's (q, q̇) (`rbd::compute_all_terms`): M, C q̇ + g, g, placements
    /// and world axes in `ws.rbd`, read by the getters below without another tree pass.
    pub(crate) fn compute_terms(&mut self, x: &DVector<f64>) -> Result<()> {
        self.load(x);
        rbd::compute_all_terms(&self.model, &mut self.ws.rbd, &self.ws.q, &self.ws.qd)?;
        Ok(())
    }

    /// Contact at the state of the last [`Plant::compute_terms`], with the tool Jacobian already
    /// in `ws.rbd` (`rbd::get_frame_jacobian` or `get_frame_motion`) and the tool point `p`:
    /// ṗ = J_p q̇ (`ws.p_dot`), surface query, then [`Plant::contact_at_query`]. Returns false
    /// when the surface reports no contact.
    pub(crate) fn contact_at_terms(&mut self, p: &Vector3<f64>) -> Result<bool> {
        self.ws.out = ContactSample { phi: f64::INFINITY, ..ContactSample::default() };
        self.ws.tau_c.fill(0.0);
        self.tool_velocity();
        // Φ is evaluated for every contact model (logged also without contact forces)
        match self.contact.surface().query(p, &mut self.ws.sp) {
            Ok(()) => {}
            Err(e) if no_contact(&e) => return Ok(false),
            Err(e) => return Err(e.into()),
        }
        self.contact_at_query();
        Ok(true)
    }

    /// ṗ = J_p q̇ into `ws.p_dot`, from the tool Jacobian in `ws.rbd` and q̇ in `ws.qd`.
    fn tool_velocity(&mut self) {
        let j = self.ws.rbd.jacobian();
        let mut p_dot = Vector3::zeros();
        for k in 0..self.params.n {
            p_dot += Vector3::new(j[(0, k)], j[(1, k)], j[(2, k)]) * self.ws.qd[k];
        }
        self.ws.p_dot = p_dot;
    }

    /// The one contact evaluation of the plant, read by the sensing pass and both integrators:
    /// from the surface point in `ws.sp`, the tool Jacobian in `ws.rbd` and ṗ in `ws.p_dot`:
    /// J_Φ = nᵀJ_p (`ws.j_phi`), Φ, Φ̇ = nᵀṗ, n, and for the pressed compliant pad its force
    /// (`ws.out`) and τ^ext = J_pᵀ f (`ws.tau_c`, zero otherwise).
    fn contact_at_query(&mut self) {
        let n = self.params.n;
        let j = self.ws.rbd.jacobian();
        let (n_w, p_dot) = (self.ws.sp.normal, self.ws.p_dot);
        for k in 0..n {
            self.ws.j_phi[(0, k)] = n_w.dot(&Vector3::new(j[(0, k)], j[(1, k)], j[(2, k)]));
        }
        let phi = self.ws.sp.phi;
        self.ws.out.valid = true;
        self.ws.out.phi = phi;
        self.ws.out.phi_dot = n_w.dot(&p_dot);
        self.ws.out.normal = n_w;
        self.ws.tau_c.fill(0.0);
        if let ContactParams::Compliant(c) = self.params.contact
            && phi < 0.0
        {
            let pf: PadForce = contact::pad_force(&c, phi, &n_w, &p_dot);
            let f = pf.total(&n_w);
            for k in 0..n {
                self.ws.tau_c[k] = j[(0, k)] * f.x + j[(1, k)] * f.y + j[(2, k)] * f.z;
            }
            self.ws.out.f_normal = pf.normal;
            self.ws.out.force = f;
            self.ws.out.f_tangential = pf.tangential;
        }
    }

    /// The rigid-contact multiplier λ at the state of the last [`Plant::compute_terms`] and
    /// [`Plant::contact_at_terms`] (valid contact), with `jdot_qd` = J̇q̇ of the tool frame and the
    /// input `tau` (τ_J, rigid joints): factors M, q̈_free = M⁻¹(τ_J + τ_dist − C q̇ − g),
    /// J̇_Φq̇ = nᵀJ̇_pq̇ + ṗᵀHṗ, then λ as in [`Plant::derivative`]. Writes `ws.out`.
    pub(crate) fn rigid_lambda_at_terms(
        &mut self,
        jdot_qd: &nalgebra::Vector6<f64>,
        p_dot: &Vector3<f64>,
        tau: &DVector<f64>,
        tau_dist: &DVector<f64>,
    ) -> Result<f64> {
        let ContactParams::Rigid { omega, .. } = self.params.contact else { return Ok(0.0) };
        let n = self.params.n;
        rbd::cholesky::factor(&self.model, &mut self.ws.rbd)?;
        // q̈_free into ws.dv
        let nle = self.ws.rbd.nonlinear_effects();
        for i in 0..n {
            self.ws.dv[i] = tau[i] + tau_dist[i] - nle[i];
        }
        rbd::cholesky::solve(&self.model, &self.ws.rbd, &mut self.ws.dv)?;
        let inv_lambda =
            contact::mobility(&self.model, &self.ws.rbd, &self.ws.j_phi, &self.ws.q, &mut self.ws.y)?;
        let (n_w, h) = (self.ws.sp.normal, self.ws.sp.hessian);
        let acc_lin = Vector3::new(jdot_qd[0], jdot_qd[1], jdot_qd[2]);
        let j_phi_dot_qd = n_w.dot(&acc_lin) + p_dot.dot(&(h * p_dot));
        let lambda = contact::rigid_lambda(
            &self.ws.j_phi,
            &self.ws.dv,
            inv_lambda,
            j_phi_dot_qd,
            self.ws.out.phi_dot,
            self.ws.out.phi,
            omega,
        );
        self.ws.out.f_normal = lambda;
        self.ws.out.force = n_w * lambda;
        Ok(lambda)
    }

    /// Energy at x.
    pub(crate) fn energy(&mut self, x: &DVector<f64>) -> Result<Energy> {
        let n = self.params.n;
        self.load(x);
        let mut e = Energy {
            kinetic: rbd::kinetic_energy(&self.model, &mut self.ws.rbd, &self.ws.q, &self.ws.qd)?,
            potential: rbd::potential_energy(&self.model, &mut self.ws.rbd, &self.ws.q)?,
            ..Energy::default()
        };
        if self.params.flexible {
            let l = self.params.layout();
            let (q, th, thd) = (l.q(x), l.theta(x), l.theta_dot(x));
            for i in 0..n {
                let (td, dq) = (thd[i], th[i] - q[i]);
                e.motor_kinetic += 0.5 * self.params.b[i] * td * td;
                e.elastic += 0.5 * self.params.k[i] * dq * dq;
            }
        }
        if let ContactParams::Compliant(c) = self.params.contact
            && let Some(phi) = self.phi(x)?
        {
            e.contact = contact::pad_energy(&c, phi);
        }
        Ok(e)
    }

    /// First non-finite state entry as a [`SimError::BlewUp`].
    pub(crate) fn check_finite(&self, x: &DVector<f64>, t: f64) -> Result<()> {
        for (i, &v) in x.iter().enumerate() {
            if !v.is_finite() {
                let (what, joint) = self.params.layout().name_of(i);
                let joint_name = self.model.joint_names().nth(joint).unwrap_or("?").to_string();
                return Err(SimError::BlewUp { t, joint, joint_name, what, value: v });
            }
        }
        Ok(())
    }
}
