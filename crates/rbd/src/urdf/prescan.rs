//! The bounds checked on URDF text before the XML parser sees it: its size and the nesting
//! depth of its elements ([`crate::limits`]).

use crate::error::{RbdError, Result};
use crate::limits::{MAX_URDF_BYTES, MAX_URDF_DEPTH};

/// Index just past the first `pat` at or after `from` (or the end of the text).
fn skip_past(b: &[u8], from: usize, pat: &[u8]) -> usize {
    let from = from.min(b.len());
    b[from..].windows(pat.len()).position(|w| w == pat).map_or(b.len(), |p| from + p + pat.len())
}

/// The bounds checked before the XML parser sees the text: size and element nesting depth
/// (serde-xml-rs recurses per level, so deep nesting would overflow the stack). One linear
/// scan; comments, CDATA sections, `<?…?>`, `<!DOCTYPE …>`, self-closing tags and quoted
/// attribute values (which may contain `>` or `/`) do not count as levels.
pub(crate) fn prescan(text: &str) -> Result<()> {
    let b = text.as_bytes();
    let n = b.len();
    if n > MAX_URDF_BYTES {
        return Err(RbdError::UrdfTooLarge { bytes: n, limit: MAX_URDF_BYTES });
    }
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(p) = b[i..].iter().position(|&c| c == b'<') {
        i += p;
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_past(b, i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_past(b, i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_past(b, i + 2, b"?>");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_past(b, i + 2, b">");
        } else {
            // a start tag or a declaration: up to the '>' outside quotes (and, for <!…>, outside [ ])
            let decl = rest.starts_with(b"<!");
            let (mut j, mut quote, mut bracket, mut prev) = (i + 1, 0u8, 0usize, 0u8);
            while j < n {
                let c = b[j];
                if quote != 0 {
                    if c == quote {
                        quote = 0;
                    }
                } else if c == b'"' || c == b'\'' {
                    quote = c;
                } else if decl && c == b'[' {
                    bracket += 1;
                } else if decl && c == b']' {
                    bracket = bracket.saturating_sub(1);
                } else if c == b'>' && bracket == 0 {
                    break;
                }
                prev = c;
                j += 1;
            }
            if !decl && prev != b'/' {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    let line = 1 + b[..i].iter().filter(|&&c| c == b'\n').count();
                    return Err(RbdError::UrdfTooDeep { limit: MAX_URDF_DEPTH, line });
                }
            }
            i = (j + 1).min(n);
        }
        if i >= n {
            break;
        }
    }
    Ok(())
}
