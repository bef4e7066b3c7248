//! The terms of loading a model: the options it takes ([`LoadOptions`]) and what it reports
//! besides errors ([`ModelWarning`]).

use std::fmt;

use crate::error::Num3;

/// Something in the URDF that loads but deserves attention. Nothing is accepted silently:
/// each is listed by [`Model::warnings`](crate::Model::warnings).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ModelWarning {
    /// Principal moments violate I1 + I2 ≥ I3 (physically impossible, accepted as Pinocchio
    /// does; [`LoadOptions::strict`] turns this into an error).
    TriangleInequality {
        /// Link name.
        link: String,
        /// Principal moments, ascending \[kg m²\].
        moments: [f64; 3],
    },
    /// A link moved by a joint has zero mass and inertia (URDF without `<inertial>`: urdf-rs
    /// reads mass 0). Harmless unless a whole subtree is massless, which makes M singular.
    Massless {
        /// Link name.
        link: String,
    },
    /// A `<mimic>` joint loaded as an independent joint ([`LoadOptions::mimic_as_independent`]).
    MimicIgnored {
        /// The mimic joint.
        joint: String,
        /// The joint it mimics in the URDF.
        of: String,
    },
    /// A revolute/prismatic joint without usable limits (missing `<limit>` reads as all zeros).
    MissingLimit {
        /// Joint name.
        joint: String,
        /// Which limit ("position", "velocity", "effort").
        which: &'static str,
    },
}

impl fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TriangleInequality { link, moments } => write!(
                f,
                "link '{link}': principal moments {} kg m² violate the triangle inequality (accepted; physically inconsistent)",
                Num3(*moments)
            ),
            Self::Massless { link } => {
                write!(f, "link '{link}' has zero mass and inertia (no <inertial> in the URDF?)")
            }
            Self::MimicIgnored { joint, of } => {
                write!(f, "joint '{joint}' mimics '{of}' in the URDF; loaded as an independent joint")
            }
            Self::MissingLimit { joint, which } => {
                write!(f, "joint '{joint}' has no {which} limit (taken as unlimited)")
            }
        }
    }
}

/// Options for URDF loading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Turn triangle-inequality violations of link inertias into [`RbdError::TriangleInequality`](crate::RbdError::TriangleInequality)
    /// instead of a [`ModelWarning`].
    pub strict: bool,
    /// Load `<mimic>` joints as independent joints (what Pinocchio's `buildModelFromUrdf` does),
    /// listed as [`ModelWarning::MimicIgnored`]. By default a mimic joint is
    /// [`RbdError::Unsupported`](crate::RbdError::Unsupported).
    pub mimic_as_independent: bool,
}
