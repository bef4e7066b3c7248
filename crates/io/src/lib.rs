//! Bounded reads of input files and atomic writes of output files: the one mechanism every
//! hfic crate and tool uses to touch the file system.
//!
//! - [`read_text`], [`read_bytes`]: a regular file of at most [`Input::limit`] bytes, else a
//!   typed [`ReadError`] naming the file, the kind and the bound (devices, FIFOs and folders
//!   are refused before a byte is read, so `/dev/urandom` or `/dev/zero` cannot hang or fill
//!   memory).
//! - [`write_atomic`]: a temporary file beside the target, synced and renamed over it; a full
//!   disk or a kill leaves the previous file, never a truncated one ([`WriteError`]).
//! - [`temp_name`], [`remove_stale`]: the names of temporaries (`.<name>.tmp-<pid>`) and the
//!   removal of those whose process no longer runs.

mod read;
mod write;

pub use read::{Input, ReadError, read_bytes, read_text};
pub use write::{WriteError, remove_stale, temp_name, write_atomic, write_atomic_with};
