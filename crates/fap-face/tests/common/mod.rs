//! Shared by the integration tests: where the third-party Song head is.

use std::path::PathBuf;

#[path = "../../../../tests/support/third_party.rs"]
mod shared;

/// The Song head's `.fdp` from `../shared/third_party/`, or `None` (with a printed note)
/// when that folder is absent, as in a user's clone. Under CI (`CI=true`) its absence is a
/// failure, not a skip.
pub fn song() -> Option<PathBuf> {
    shared::third_party("crystal-ttvs/Song/song.fdp")
}
