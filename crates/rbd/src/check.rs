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

/// Every entry finite, or [`RbdError::Overflow`] naming the result. One pass over the output,
/// no allocation.
#[inline]
pub(crate) fn output<'a>(what: &'static str, v: impl IntoIterator<Item = &'a f64>) -> Result<()> {
    // a branch-free fold (vectorises); no early exit needed on the rare error path
    if v.into_iter().fold(true, |ok, x| ok & x.is_finite()) {
        Ok(())
    } else {
        Err(RbdError::Overflow { what })
    }
}

/// A placement with finite entries.
#[inline]
pub(crate) fn output_se3(what: &'static str, x: &crate::spatial::Se3) -> Result<()> {
    output(what, x.rotation.iter().chain(x.translation.iter()))
}

/// Workspace nv check for `Workspace::try_new`.
pub(crate) fn dense_size(nv: usize) -> Result<()> {
    if nv > crate::limits::MAX_DENSE_NV {
        let mib = nv.saturating_mul(nv).saturating_mul(80) >> 20;
        return Err(RbdError::ModelTooLarge { nv, limit: crate::limits::MAX_DENSE_NV, mib });
    }
    Ok(())
}
