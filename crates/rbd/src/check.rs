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
