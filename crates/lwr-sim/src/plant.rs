//! The plant: rigid-body link dynamics from `rbd`, elastic joints with motor inertia and
//! friction, and the contact force of the tool point.
//!
//! - Link side: M(q) q̈ + C(q, q̇) q̇ + g(q) = τ_J + τ^ext (+ τ_dist, a user disturbance).
//! - Motor side (flexible joints): B θ̈ + τ_J = τ_m − τ_f(θ̇), τ_J = K(θ − q) + D(θ̇ − q̇),
//!   τ_f = F_V θ̇ + F_S tanh(θ̇/v_s) (sheet §3–§4, P9, P15).
//! - Rigid joints: τ_J = τ (ideal torque source), no motor states.
//!
//! State vector x = [q; q̇] (rigid) or [q; q̇; θ; θ̇] (flexible), n entries each. The input over a
//! step (zero-order hold) is τ (rigid) or τ_m (flexible).

use constraints::{ConstraintError, ConstraintWorkspace, ContactConstraint, Surface, SurfacePoint};
use nalgebra::{DVector, Vector3};
use rbd::Model;

use crate::config::{CompliantContact, ContactConfig, JointsConfig, PlantConfig};
use crate::contact::{self, PadForce};
use crate::error::{Result, SimError};

// ---- parameters ----

/// The contact model with resolved parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactParams {
    /// No contact forces.
    None,
    /// Rigid unilateral contact with Baumgarte frequency ω \[rad/s\] and initial tolerance \[m\].
    Rigid {
        /// Baumgarte natural frequency ω_B \[rad/s\].
        omega: f64,
        /// Initial-contact tolerance \[m\].
        tolerance: f64,
    },
    /// Compliant pad.
    Compliant(CompliantContact),
}

/// Plant parameters resolved for one model (per-joint vectors of length n).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantParams {
    /// Number of joints n.
    pub n: usize,
    /// Elastic joints with motor states.
    pub flexible: bool,
    /// Joint stiffness K \[Nm/rad\] (zero for rigid joints).
    pub k: DVector<f64>,
    /// Joint damping D \[Nm·s/rad\] (zero for rigid joints).
    pub d: DVector<f64>,
    /// Reflected rotor inertia B \[kg·m²\] (zero for rigid joints).
    pub b: DVector<f64>,
    /// Friction on (flexible joints with `friction.enabled`).
    pub friction: bool,
    /// Coulomb friction F_S \[Nm\] (zero when friction is off).
    pub coulomb: DVector<f64>,
    /// Viscous friction F_V \[Nm·s/rad\] (zero when friction is off).
    pub viscous: DVector<f64>,
    /// Friction regularisation velocity \[rad/s\].
    pub v_s: f64,
    /// Joint torque limits \[Nm\] (URDF effort; +∞ where the URDF gives none).
    pub effort: DVector<f64>,
    /// Joint velocity limits \[rad/s\] (URDF velocity; +∞ where the URDF gives none).
    pub velocity: DVector<f64>,
    /// Contact model.
    pub contact: ContactParams,
}

fn limit_or_inf(v: f64) -> f64 {
    if v.is_finite() && v > 0.0 { v } else { f64::INFINITY }
}

impl PlantParams {
    /// Resolve `cfg` (validated first) for `model`.
    pub fn new(model: &Model, cfg: &PlantConfig) -> Result<Self> {
        cfg.validate()?;
        let n = model.nv();
        let z = DVector::zeros(n);
        let (flexible, k, d, b) = match &cfg.joints {
            JointsConfig::Rigid {} => (false, z.clone(), z.clone(), z.clone()),
            JointsConfig::Flexible(f) => {
                (true, f.k.resolve(n, "joints.k")?, f.d.resolve(n, "joints.d")?, f.b.resolve(n, "joints.b")?)
            }
        };
        let contact = match &cfg.contact {
            ContactConfig::None {} => ContactParams::None,
            ContactConfig::Rigid(r) => ContactParams::Rigid { omega: r.baumgarte, tolerance: r.tolerance },
            ContactConfig::Compliant(c) => ContactParams::Compliant(*c),
        };
        // friction lists are resolved only where they are used
        let friction = flexible && cfg.friction.enabled;
        let (coulomb, viscous) = if friction {
            (
                cfg.friction.coulomb.resolve(n, "friction.coulomb")?,
                cfg.friction.viscous.resolve(n, "friction.viscous")?,
            )
        } else {
            (z.clone(), z.clone())
        };
        Ok(Self {
            n,
            flexible,
            k,
            d,
            b,
            friction,
            coulomb,
            viscous,
            v_s: cfg.friction.v_s,
            effort: model.effort_limits().map(limit_or_inf),
            velocity: model.velocity_limits().map(limit_or_inf),
            contact,
        })
    }

    /// Dimension of the state vector: 2n (rigid) or 4n (flexible).
    pub fn state_dim(&self) -> usize {
        if self.flexible { 4 * self.n } else { 2 * self.n }
    }

    /// Motor friction τ_f(θ̇_i) = F_V θ̇ + F_S tanh(θ̇/v_s) of joint i (0 when friction is off).
    pub fn friction_torque(&self, i: usize, theta_dot: f64) -> f64 {
        if !self.friction {
            return 0.0;
        }
        self.viscous[i] * theta_dot + self.coulomb[i] * (theta_dot / self.v_s).tanh()
    }
}

// ---- state ----

/// The continuous state of the plant. For rigid joints θ = q and θ̇ = q̇.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// Link positions q \[rad\].
    pub q: DVector<f64>,
    /// Link velocities q̇ \[rad/s\].
    pub qd: DVector<f64>,
    /// Motor positions θ, link side \[rad\].
    pub theta: DVector<f64>,
    /// Motor velocities θ̇, link side \[rad/s\].
    pub theta_dot: DVector<f64>,
}

impl PlantState {
    /// At rest at `q` with the motors at q (no joint torque).
    pub fn at_rest(q: &DVector<f64>) -> Self {
        let z = DVector::zeros(q.len());
        Self { q: q.clone(), qd: z.clone(), theta: q.clone(), theta_dot: z }
    }

    /// Pack into x = [q; q̇] or [q; q̇; θ; θ̇].
    pub(crate) fn pack(&self, flexible: bool, x: &mut DVector<f64>) {
        let n = self.q.len();
        x.rows_mut(0, n).copy_from(&self.q);
        x.rows_mut(n, n).copy_from(&self.qd);
        if flexible {
            x.rows_mut(2 * n, n).copy_from(&self.theta);
            x.rows_mut(3 * n, n).copy_from(&self.theta_dot);
        }
    }

    /// Unpack from x (θ = q, θ̇ = q̇ for rigid joints).
    pub(crate) fn unpack(&mut self, flexible: bool, x: &DVector<f64>) {
        let n = self.q.len();
        self.q.copy_from(&x.rows(0, n));
        self.qd.copy_from(&x.rows(n, n));
        if flexible {
            self.theta.copy_from(&x.rows(2 * n, n));
            self.theta_dot.copy_from(&x.rows(3 * n, n));
        } else {
            self.theta.copy_from(&self.q);
            self.theta_dot.copy_from(&self.qd);
        }
    }
}

/// Energy of the plant \[J\] (gravity potential zero at the world origin).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Link kinetic energy ½ q̇ᵀ M q̇.
    pub kinetic: f64,
    /// Gravity potential.
    pub potential: f64,
    /// Motor kinetic energy ½ θ̇ᵀ B θ̇.
    pub motor_kinetic: f64,
    /// Joint spring energy ½ (θ − q)ᵀ K (θ − q).
    pub elastic: f64,
    /// Pad spring energy (compliant contact).
    pub contact: f64,
}

impl Energy {
    /// Sum of all parts.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.motor_kinetic + self.elastic + self.contact
    }
}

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
    pub(crate) out: ContactSample,
}

/// The plant: model, contact constraint on the tool frame, parameters and buffers.
#[derive(Debug)]
pub(crate) struct Plant<S: Surface> {
    pub(crate) model: Model,
    pub(crate) contact: ContactConstraint<S>,
    pub(crate) params: PlantParams,
    pub(crate) ws: PlantWs,
}

/// Does this surface error mean "no contact possible here" rather than a failure?
fn no_contact(e: &ConstraintError) -> bool {
    matches!(e, ConstraintError::TooFar { .. } | ConstraintError::OutsideSurface { .. })
}

impl<S: Surface> Plant<S> {
    pub(crate) fn new(model: Model, contact: ContactConstraint<S>, params: PlantParams) -> Self {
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
            out: ContactSample::default(),
        };
        Self { model, contact, params, ws }
    }

    /// Copy q, q̇ out of x.
    fn load(&mut self, x: &DVector<f64>) {
        let n = self.params.n;
        self.ws.q.copy_from(&x.rows(0, n));
        self.ws.qd.copy_from(&x.rows(n, n));
    }

    /// τ_J at x: K(θ − q) + D(θ̇ − q̇) (flexible) or the input τ (rigid), into `ws.tau_j`.
    fn joint_torque(&mut self, x: &DVector<f64>, tau: &DVector<f64>) {
        let n = self.params.n;
        let p = &self.params;
        for i in 0..n {
            self.ws.tau_j[i] = if p.flexible {
                p.k[i] * (x[2 * n + i] - x[i]) + p.d[i] * (x[3 * n + i] - x[n + i])
            } else {
                tau[i]
            };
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
            ContactParams::Compliant(c) => {
                // cheap test first: tool placement and surface query only
                if let Some(phi) = self.phi(x)? {
                    self.ws.out.valid = true;
                    self.ws.out.phi = phi;
                    self.ws.out.normal = self.ws.sp.normal;
                    if phi < 0.0 {
                        // in contact: ṗ = J_p q̇, pad force, τ^ext = J_pᵀ f
                        let tool = self.contact.tool_frame();
                        let j = rbd::frame_jacobian(&self.model, &mut self.ws.rbd, &self.ws.q, tool)?;
                        let mut p_dot = Vector3::zeros();
                        for k in 0..n {
                            p_dot += Vector3::new(j[(0, k)], j[(1, k)], j[(2, k)]) * self.ws.qd[k];
                        }
                        let n_w = self.ws.sp.normal;
                        let pf: PadForce = contact::pad_force(&c, phi, &n_w, &p_dot);
                        let f = pf.total(&n_w);
                        for k in 0..n {
                            self.ws.tau_link[k] += j[(0, k)] * f.x + j[(1, k)] * f.y + j[(2, k)] * f.z;
                        }
                        self.ws.out.phi_dot = n_w.dot(&p_dot);
                        self.ws.out.f_normal = pf.normal;
                        self.ws.out.force = f;
                        self.ws.out.f_tangential = pf.tangential;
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
        for i in 0..n {
            xdot[i] = x[n + i];
            xdot[n + i] = qdd[i];
        }
        // rigid contact: q̈ += M⁻¹ J_Φᵀ λ
        if rigid_active {
            let omega = match self.params.contact {
                ContactParams::Rigid { omega, .. } => omega,
                _ => 0.0,
            };
            let inv_lambda =
                contact::mobility(&self.model, &self.ws.rbd, self.ws.cws.j_phi(), &mut self.ws.y)?;
            let lambda = contact::rigid_lambda(
                self.ws.cws.j_phi(),
                self.ws.rbd.qdd(),
                inv_lambda,
                self.ws.cws.j_phi_dot_qd()[0],
                self.ws.out.phi_dot,
                self.ws.out.phi,
                omega,
            );
            for i in 0..n {
                xdot[n + i] += self.ws.y[i] * lambda;
            }
            self.ws.out.f_normal = lambda;
            self.ws.out.force = self.ws.out.normal * lambda;
        }
        // motor side: θ̈ = B⁻¹(τ_m − τ_f(θ̇) − τ_J)
        if self.params.flexible {
            for i in 0..n {
                let theta_dot = x[3 * n + i];
                let tau_f = self.params.friction_torque(i, theta_dot);
                xdot[2 * n + i] = theta_dot;
                xdot[3 * n + i] = (tau[i] - tau_f - self.ws.tau_j[i]) / self.params.b[i];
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
        let inv_lambda = contact::mobility(&self.model, &self.ws.rbd, self.ws.cws.j_phi(), &mut self.ws.y)?;
        // P = −Λ_Φ J_Φ q̇⁻, q̇⁺ = q̇⁻ + y P
        let impulse = -phi_dot / inv_lambda;
        for i in 0..n {
            x[n + i] += self.ws.y[i] * impulse;
        }
        Ok(Some((impulse, phi_dot)))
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
            for i in 0..n {
                let (td, dq) = (x[3 * n + i], x[2 * n + i] - x[i]);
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
        const NAMES: [&str; 4] = ["q", "qd", "theta", "theta_dot"];
        let n = self.params.n;
        for (i, &v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(SimError::BlewUp { t, joint: i % n, what: NAMES[i / n], value: v });
            }
        }
        Ok(())
    }
}
