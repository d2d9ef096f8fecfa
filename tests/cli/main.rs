//! End-to-end tests of the command-line programs: each runs the real binary.

mod convert;
mod generate;
mod hostile;
mod util;
mod validate;
mod view;
