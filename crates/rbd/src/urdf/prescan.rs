//! The bounds checked on URDF text before the XML parser sees it: its size, NUL bytes, the
//! markup the loader refuses and the nesting depth of its elements ([`crate::limits`]).
//!
//! The depth is counted by a real streaming tokenizer (quick-xml's `Reader`: non-recursive,
//! one pass, no allocation per level beyond its stack of open names), so it sees elements
//! exactly where an XML parser does. urdf-rs parses with RustyXML and re-serialises and walks
//! the tree recursively (and serde-xml-rs deserialises it recursively), so every way the two
//! tokenizers could disagree about where an element starts is refused here instead of guessed:
//! - a `<!DOCTYPE …>` of any form (RustyXML ends it at the first `>`, inside an internal
//!   subset; quick-xml at the matching `]>`): a URDF needs no DTD, entity or notation
//!   declaration ([`RbdError::UrdfDoctype`]);
//! - a processing instruction or XML declaration with a `?` inside (RustyXML ends it at the
//!   first `>` after any `?`, quick-xml at `?>`): [`RbdError::Urdf`];
//! - a NUL byte anywhere ([`RbdError::UrdfNul`]): not XML text.
//!
//! Comments end at the first `-->` and CDATA sections at the first `]]>` in both tokenizers.
//!
//! The same pass checks two attribute values that urdf-rs would rewrite before anything can
//! see them: `quat_xyzw` of an `<origin>` (urdf-rs reads NaN, zero or overflowing quaternions
//! as the identity) and the `<limit>` values of a joint (urdf-rs 1.2 fills omitted ones with
//! `inf`, so a written `inf` is only visible in the text). Both are
//! [`RbdError::InvalidValue`] errors naming the joint or link.

use quick_xml::events::{BytesStart, Event};

use crate::error::{RbdError, Result};
use crate::limits::{MAX_URDF_BYTES, MAX_URDF_DEPTH};

/// Line (1-based) of byte offset `at`.
fn line_of(b: &[u8], at: usize) -> usize {
    1 + b[..at.min(b.len())].iter().filter(|&&c| c == b'\n').count()
}

/// The checks made before the XML parser sees the text (see [the module docs](self)): size,
/// NUL bytes, DOCTYPE, processing instructions and element nesting depth (serde-xml-rs and
/// urdf-rs recurse per level, so deep nesting would overflow the stack). One linear pass.
pub(crate) fn prescan(text: &str) -> Result<()> {
    let b = text.as_bytes();
    if b.len() > MAX_URDF_BYTES {
        return Err(RbdError::UrdfTooLarge { bytes: b.len(), limit: MAX_URDF_BYTES });
    }
    if let Some(at) = b.iter().position(|&c| c == 0) {
        return Err(RbdError::UrdfNul { line: line_of(b, at), offset: at });
    }
    let mut reader = quick_xml::Reader::from_str(text);
    let config = reader.config_mut();
    config.check_end_names = true;
    config.check_comments = true;
    let mut depth = 0usize;
    // the innermost open <link> or <joint>: (element, name), for the messages
    let mut owner: Option<(&'static str, String)> = None;
    loop {
        let start = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let event = reader.read_event().map_err(|e| {
            let at = usize::try_from(reader.error_position()).unwrap_or(usize::MAX);
            RbdError::Urdf { message: format!("line {}: {e}", line_of(b, at)) }
        })?;
        match event {
            Event::Start(e) => {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    return Err(RbdError::UrdfTooDeep { limit: MAX_URDF_DEPTH, line: line_of(b, start) });
                }
                let tag = e.name();
                if tag.as_ref() == b"link" || tag.as_ref() == b"joint" {
                    let element = if tag.as_ref() == b"link" { "link" } else { "joint" };
                    owner = Some((element, attribute(&e, "name").unwrap_or_default()));
                }
                check_values(&e, owner.as_ref())?;
            }
            Event::Empty(e) => check_values(&e, owner.as_ref())?,
            Event::End(e) => {
                depth = depth.saturating_sub(1);
                if matches!(e.name().as_ref(), b"link" | b"joint") {
                    owner = None;
                }
            }
            Event::DocType(_) => return Err(RbdError::UrdfDoctype { line: line_of(b, start) }),
            Event::PI(_) | Event::Decl(_) => {
                // the raw markup `<?…?>`: no '?' between the delimiters
                let end = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX).min(b.len());
                let raw = &b[start.min(end)..end];
                let inner = raw.get(2..raw.len().saturating_sub(2)).unwrap_or(&[]);
                if inner.contains(&b'?') {
                    return Err(RbdError::Urdf {
                        message: format!(
                            "line {}: a processing instruction <?…?> with '?' inside is not accepted",
                            line_of(b, start)
                        ),
                    });
                }
            }
            Event::Eof => return Ok(()),
            _ => {}
        }
    }
}

/// The unescaped value of attribute `name`, if present and well formed (a malformed one is
/// left to the parser, which reports it).
fn attribute(e: &BytesStart<'_>, name: &str) -> Option<String> {
    e.try_get_attribute(name).ok().flatten().and_then(|a| a.unescape_value().ok()).map(|v| v.into_owned())
}

/// `quat_xyzw` of an `<origin>` and the `<limit>` values of a joint (see [the module docs](self)).
fn check_values(e: &BytesStart<'_>, owner: Option<&(&'static str, String)>) -> Result<()> {
    let (element, name) = owner
        .map_or(("element", String::from_utf8_lossy(e.name().as_ref()).into_owned()), |(el, n)| {
            (*el, n.clone())
        });
    let invalid = |what: String| RbdError::InvalidValue { element, name: name.clone(), what };
    match e.name().as_ref() {
        b"origin" => {
            let Some(raw) = attribute(e, "quat_xyzw") else { return Ok(()) };
            let values: Vec<f64> = raw.split_whitespace().map_while(|v| v.parse().ok()).collect();
            // not four numbers: urdf-rs's own error ("quat_xyzw must be four floating point values")
            if values.len() != 4 || raw.split_whitespace().count() != 4 {
                return Ok(());
            }
            let short = short(&raw);
            if values.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!("origin quat_xyzw=\"{short}\" is not finite")));
            }
            let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let norm = if scale > 0.0 {
                values.iter().map(|v| (v / scale).powi(2)).sum::<f64>().sqrt() * scale
            } else {
                0.0
            };
            if !(QUAT_MIN_NORM..=QUAT_MAX_NORM).contains(&norm) {
                return Err(invalid(format!(
                    "origin quat_xyzw=\"{short}\" has length {} (a rotation needs a quaternion of length in [1e-12, 1e12], normalised by the loader)",
                    crate::error::Num(norm)
                )));
            }
        }
        b"limit" if element == "joint" => {
            for what in ["lower", "upper", "velocity", "effort"] {
                let Some(raw) = attribute(e, what) else { continue };
                if raw.trim().parse::<f64>().is_ok_and(f64::is_infinite) {
                    return Err(invalid(format!(
                        "limit {what}=\"{}\" is infinite (limits must be finite; a joint without position limits is type=\"continuous\", and velocity or effort 0 means no limit)",
                        short(&raw)
                    )));
                }
            }
        }
        _ => {}
    }
    Ok(())
}

/// Shortest and longest `quat_xyzw` accepted (the loader normalises it): a zero quaternion is
/// no rotation, and components past 1e154 square to infinity in urdf-rs's normalisation.
const QUAT_MIN_NORM: f64 = 1e-12;
const QUAT_MAX_NORM: f64 = 1e12;

/// An attribute value for a message: at most 40 characters.
fn short(v: &str) -> String {
    let v = v.trim();
    if v.chars().count() <= 40 {
        v.to_owned()
    } else {
        format!("{}…", v.chars().take(40).collect::<String>())
    }
}
