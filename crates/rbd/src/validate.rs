//! Validation of values against the documented bounds of [`crate::limits`]: finite numbers,
//! physical ranges of model parameters, proper rotations, the workspace size. Used by the URDF
//! loader, the model's setters and `Workspace::try_new`; it knows nothing of a model or a
//! workspace (the checks of algorithm arguments and results are `check`'s).

use nalgebra::{Matrix3, Vector3};

use crate::error::{RbdError, Result};
use crate::limits::{MAX_DENSE_NV, ROTATION_TOL};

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

/// A changed link inertia within the load limits: mass at most [`crate::limits::MAX_MASS`],
/// inertia entries at most [`crate::limits::MAX_INERTIA`], neither subnormal. `quantities`
/// names the mass and the inertia entry in the error (e.g. "scaled mass \[kg\]").
pub(crate) fn link_inertia(
    link: &str,
    i: &crate::spatial::Inertia,
    (mass, entry): (&'static str, &'static str),
) -> Result<()> {
    use crate::limits::{MAX_INERTIA, MAX_MASS};
    bounded("link", link, mass, &[i.mass], MAX_MASS, "<= 1e9 kg")?;
    bounded("link", link, entry, i.i_o.as_slice(), MAX_INERTIA, "|I_ij| <= 1e12 kg m²")?;
    not_subnormal("link", link, mass, &[i.mass])?;
    not_subnormal("link", link, entry, i.i_o.as_slice())
}

/// A proper rotation: finite, `max |RᵀR − I| <= ROTATION_TOL`, `|det R − 1| <= ROTATION_TOL`.
pub(crate) fn rotation(what: &'static str, r: &Matrix3<f64>) -> Result<()> {
    finite(what, r.iter().copied())?;
    let deviation = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    if !(deviation <= ROTATION_TOL && (det - 1.0).abs() <= ROTATION_TOL) {
        return Err(RbdError::NotARotation { what, deviation, det });
    }
    Ok(())
}

/// Workspace nv check for `Workspace::try_new`.
pub(crate) fn dense_size(nv: usize) -> Result<()> {
    if nv > MAX_DENSE_NV {
        let mib = nv.saturating_mul(nv).saturating_mul(80) >> 20;
        return Err(RbdError::ModelTooLarge { nv, limit: MAX_DENSE_NV, mib });
    }
    Ok(())
}
