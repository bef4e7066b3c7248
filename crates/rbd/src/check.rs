//! Checks at the boundary of every algorithm: the arguments (vector lengths, finite entries,
//! the workspace of this model, frame ids) and the results (finite, or
//! [`RbdError::Overflow`](crate::RbdError::Overflow)): typed errors, never a panic or NaN.

use nalgebra::DVector;

use crate::error::{RbdError, Result};
use crate::model::{FrameId, Model};
use crate::spatial::{Motion, Se3};
use crate::validate;
use crate::workspace::Workspace;

/// A joint-space vector of length nv with finite entries.
pub(crate) fn joint_vector(model: &Model, what: &'static str, v: &DVector<f64>) -> Result<()> {
    if v.len() != model.nv() {
        return Err(RbdError::DimensionMismatch { what, expected: model.nv(), got: v.len() });
    }
    validate::finite(what, v.iter().copied())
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
pub(crate) fn output_se3(what: &'static str, x: &Se3) -> Result<()> {
    output(what, x.rotation.as_slice())?;
    output(what, x.translation.as_slice())
}

/// Placements with finite entries, in one pass (the 12 entries of each summed as x − x).
#[inline]
#[allow(clippy::eq_op)] // x − x: 0 for finite x, NaN otherwise
pub(crate) fn output_placements(what: &'static str, xs: &[Se3]) -> Result<()> {
    let mut acc = 0.0;
    for x in xs {
        let (r, t) = (&x.rotation, &x.translation);
        let mut a = [0.0f64; 3];
        for k in 0..3 {
            a[k] =
                (r[(0, k)] - r[(0, k)]) + (r[(1, k)] - r[(1, k)]) + (r[(2, k)] - r[(2, k)]) + (t[k] - t[k]);
        }
        acc += a[0] + a[1] + a[2];
    }
    if acc == 0.0 { Ok(()) } else { Err(RbdError::Overflow { what }) }
}

/// A spatial motion with finite entries.
#[inline]
pub(crate) fn output_motion(what: &'static str, v: &Motion) -> Result<()> {
    output(what, v.lin.as_slice())?;
    output(what, v.ang.as_slice())
}
