//! End-to-end tests of the command-line programs: each runs the real binary.

mod convert;
mod util;
mod validate;
