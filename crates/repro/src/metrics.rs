//! Metrics of one run, as in the paper's comparisons: force error during intended contact,
//! contact-lost time, peak speeds, saturations.

use lwr_sim::Log;
use rbd::{FrameId, Model, Workspace};

/// The numbers of one run (one law on one case). Serialized as they are (SI units, keys as the
/// field names) in each run's `summary.json`; a NaN (a failed run's force error) as `null`.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Law label.
    pub law: String,
    /// RMS of F_true − F_des over the intended-contact window \[N\].
    pub force_rms: f64,
    /// Max |F_true − F_des| over the window \[N\].
    pub force_max: f64,
    /// Time without contact inside the window \[s\].
    pub contact_lost: f64,
    /// Number of lift-offs in the window.
    pub liftoffs: usize,
    /// Peak tool translational speed \[m/s\].
    pub peak_speed: f64,
    /// Peak tool rotational speed \[rad/s\].
    pub peak_rot_speed: f64,
    /// Peak joint-velocity norm ‖q̇‖ \[rad/s\].
    pub peak_qd_norm: f64,
    /// Control ticks with a clamped torque command.
    pub torque_saturations: usize,
    /// Control ticks with a joint beyond its velocity limit.
    pub velocity_violations: usize,
    /// First time contact was lost in the window \[s\] (None: never).
    pub first_loss: Option<f64>,
    /// ‖q̇‖ at the first contact loss \[rad/s\].
    pub qd_norm_at_first_loss: Option<f64>,
}

/// ‖q̇‖ at every tick.
pub fn qd_norms(log: &Log) -> Vec<f64> {
    log.qd.chunks(log.n).map(|v| v.iter().map(|x| x * x).sum::<f64>().sqrt()).collect()
}

/// Tool angular speed |ω| at every tick, from q and q̇ (the log has the linear part only).
pub fn rot_speeds(log: &Log, model: &Model, tool: FrameId) -> Vec<f64> {
    let mut ws = Workspace::new(model);
    let n = log.n;
    log.q
        .chunks(n)
        .zip(log.qd.chunks(n))
        .map(|(q, qd)| {
            let (q, qd) = (nalgebra::DVector::from_column_slice(q), nalgebra::DVector::from_column_slice(qd));
            rbd::frame_velocity(model, &mut ws, &q, &qd, tool).map(|v| v.ang.norm()).unwrap_or(f64::NAN)
        })
        .collect()
}

/// Metrics of `log` over the window t ≥ `from`.
pub fn compute(law: &str, log: &Log, model: &Model, tool: FrameId, from: f64) -> Metrics {
    let qn = qd_norms(log);
    let rot = rot_speeds(log, model, tool);
    let dt = if log.t.len() > 1 { log.t[1] - log.t[0] } else { 0.0 };
    let mut m = Metrics { law: law.to_owned(), ..Default::default() };
    let (mut sum2, mut count) = (0.0, 0usize);
    let mut was_in = true;
    for i in 0..log.len() {
        let v = log.tool_v[i];
        m.peak_speed = m.peak_speed.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
        m.peak_rot_speed = m.peak_rot_speed.max(rot[i]);
        m.peak_qd_norm = m.peak_qd_norm.max(qn[i]);
        m.torque_saturations += usize::from(log.torque_saturated[i]);
        m.velocity_violations += usize::from(log.velocity_exceeded[i]);
        if log.t[i] < from {
            continue;
        }
        let e = log.f_true[i] - log.f_des[i];
        sum2 += e * e;
        count += 1;
        m.force_max = m.force_max.max(e.abs());
        let inside = log.in_contact[i];
        if !inside {
            m.contact_lost += dt;
            if m.first_loss.is_none() {
                m.first_loss = Some(log.t[i]);
                m.qd_norm_at_first_loss = Some(qn[i]);
            }
            if was_in {
                m.liftoffs += 1;
            }
        }
        was_in = inside;
    }
    m.force_rms = if count > 0 { (sum2 / count as f64).sqrt() } else { f64::NAN };
    m
}

/// A markdown table of several runs of one case.
pub fn table(rows: &[Metrics], f_des: f64) -> String {
    let mut s = String::from(
        "| law | force error RMS [N] | max [N] | max / F_des | contact lost [s] | lift-offs | peak tool speed [m/s] | peak rot. speed [rad/s] | peak ‖q̇‖ [rad/s] | torque sat. | vel. viol. |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.1} % | {:.3} | {} | {:.3} | {:.3} | {:.2} | {} | {} |\n",
            r.law,
            r.force_rms,
            r.force_max,
            100.0 * r.force_max / f_des.abs().max(1e-12),
            r.contact_lost,
            r.liftoffs,
            r.peak_speed,
            r.peak_rot_speed,
            r.peak_qd_norm,
            r.torque_saturations,
            r.velocity_violations
        ));
    }
    s
}
