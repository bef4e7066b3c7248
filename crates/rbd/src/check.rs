//! Input validation at the boundary of every algorithm (typed errors, never a panic or NaN).

use nalgebra::{DVector, Vector3};

use crate::error::{RbdError, Result};
use crate::model::{FrameId, Model};
use crate::workspace::Workspace;

/// All entries finite, or the first bad one.
pub(crate) fn finite(what: &'static str, v: impl IntoIterator<Item = f64>) -> Result<()> {
    for (index, value) in v.into_iter().enumerate() {
        if !value.is_finite() {
            return Err(RbdError::NonFinite { what, index, value });
        }
    }
    Ok(())
}

/// A 3-vector with finite entries.
pub(crate) fn finite3(what: &'static str, v: &Vector3<f64>) -> Result<()> {
    finite(what, v.iter().copied())
}

/// A joint-space vector of length nv with finite entries.
pub(crate) fn joint_vector(model: &Model, what: &'static str, v: &DVector<f64>) -> Result<()> {
    if v.len() != model.nv() {
        return Err(RbdError::DimensionMismatch { what, expected: model.nv(), got: v.len() });
    }
    finite(what, v.iter().copied())
}

/// The workspace was built for this model.
pub(crate) fn workspace(model: &Model, ws: &Workspace) -> Result<()> {
    if ws.nv != model.nv() || ws.nframes != model.frames().len() {
        return Err(RbdError::WorkspaceMismatch {
            ws_nv: ws.nv,
            ws_nframes: ws.nframes,
            nv: model.nv(),
            nframes: model.frames().len(),
        });
    }
    Ok(())
}

/// A frame id of this model.
pub(crate) fn frame(model: &Model, id: FrameId) -> Result<()> {
    model.frame(id).map(|_| ())
}

// ---- physical ranges of model parameters (see crate::limits) ----

/// `|x| <= limit` for every entry, or [`RbdError::OutOfRange`] with the first bad value.
pub(crate) fn bounded(
    element: &'static str,
    name: &str,
    quantity: &'static str,
    v: &[f64],
    limit: f64,
    bound: &'static str,
) -> Result<()> {
    match v.iter().find(|x| x.is_nan() || x.abs() > limit) {
        Some(&value) => Err(RbdError::OutOfRange { element, name: name.to_owned(), quantity, value, bound }),
        None => Ok(()),
    }
}

/// No subnormal entry (0 < |x| < f64::MIN_POSITIVE): such values make pivots underflow.
pub(crate) fn not_subnormal(
    element: &'static str,
    name: &str,
    quantity: &'static str,
    v: &[f64],
) -> Result<()> {
    match v.iter().find(|x| x.is_subnormal()) {
        Some(&value) => Err(RbdError::OutOfRange {
            element,
            name: name.to_owned(),
            quantity,
            value,
            bound: "subnormal: 0 or |x| >= 2.2e-308",
        }),
        None => Ok(()),
    }
}

/// A proper rotation: finite, `max |RᵀR − I| <= ROTATION_TOL`, `|det R − 1| <= ROTATION_TOL`.
pub(crate) fn rotation(what: &'static str, r: &nalgebra::Matrix3<f64>) -> Result<()> {
    finite(what, r.iter().copied())?;
    let deviation = (r.transpose() * r - nalgebra::Matrix3::identity()).amax();
    let det = r.determinant();
    if !(deviation <= crate::limits::ROTATION_TOL && (det - 1.0).abs() <= crate::limits::ROTATION_TOL) {
        return Err(RbdError::NotARotation { what, deviation, det });
    }
    Ok(())
}

// ---- finiteness of results (finite inputs may still overflow) ----

/// Whether every entry is finite: `x − x` is 0 for finite x and NaN for ±∞ and NaN, so the
/// sum is 0 exactly when all are finite. Four independent accumulators let it vectorise; no
/// branch per entry.
#[inline]
#[allow(clippy::eq_op)] // x − x is the point: 0 for finite x, NaN otherwise
fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let mut s = chunks.remainder().iter().fold(0.0, |s, x| s + (x - x));
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k] - c[k];
        }
    }
    s += (acc[0] + acc[1]) + (acc[2] + acc[3]);
    s == 0.0
}

/// Every entry of a result finite, or [`RbdError::Overflow`] naming it. One pass over the
/// output, no allocation.
#[inline]
pub(crate) fn output(what: &'static str, v: &[f64]) -> Result<()> {
    if all_finite(v) { Ok(()) } else { Err(RbdError::Overflow { what }) }
}

/// A placement with finite entries.
#[inline]
pub(crate) fn output_se3(what: &'static str, x: &crate::spatial::Se3) -> Result<()> {
    output(what, x.rotation.as_slice())?;
    output(what, x.translation.as_slice())
}

/// A spatial motion with finite entries.
#[inline]
pub(crate) fn output_motion(what: &'static str, v: &crate::spatial::Motion) -> Result<()> {
    output(what, v.lin.as_slice())?;
    output(what, v.ang.as_slice())
}

/// Workspace nv check for `Workspace::try_new`.
pub(crate) fn dense_size(nv: usize) -> Result<()> {
    if nv > crate::limits::MAX_DENSE_NV {
        let mib = nv.saturating_mul(nv).saturating_mul(80) >> 20;
        return Err(RbdError::ModelTooLarge { nv, limit: crate::limits::MAX_DENSE_NV, mib });
    }
    Ok(())
}
