//! Named frames rigidly attached to a body (or to the fixed root), and the user frames a model
//! keeps so that a reduced model can re-create them.

use crate::spatial::Se3;

/// What a frame was made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link.
    Link,
    /// A URDF joint (placed at its child link's frame).
    Joint,
    /// Added with [`Model::add_frame`](crate::Model::add_frame).
    User,
}

/// A named frame rigidly attached to a body (or to the fixed root).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Unique name.
    pub name: String,
    /// Body the frame moves with; `None` for the fixed root (world).
    pub body: Option<usize>,
    /// Placement of the frame in the body frame (in the world frame when `body` is `None`).
    pub placement: Se3,
    /// Link, joint or user frame.
    pub kind: FrameKind,
}

/// Index of a frame in [`Model::frames`](crate::Model::frames), obtained from
/// [`Model::frame_id`](crate::Model::frame_id).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// A frame added by the user, kept so that `Model::reduced` can re-create it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct UserFrame {
    pub(crate) name: String,
    pub(crate) parent_frame: String,
    pub(crate) offset: Se3,
}
