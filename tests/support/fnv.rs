//! FNV-1a, 64 bits: the hash that pins exported files (`fixtures/snapshots/builtin_export.txt`)
//! and deformed meshes in the tests: enough to tell two outputs apart, no dependency. fap-face's
//! tests and the command-line suite include this file by path.
#![allow(dead_code)]

/// The hash of no bytes (FNV-1a's 64-bit offset basis).
pub const EMPTY: u64 = 0xcbf2_9ce4_8422_2325;

/// `hash` continued over `bytes`.
pub fn extend(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The hash of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    extend(EMPTY, bytes)
}
