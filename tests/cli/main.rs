//! End-to-end tests of the command-line programs: each runs the real binary.

mod align;
mod audio;
mod batch;
mod bounded;
mod convert;
mod external;
mod fba;
mod generate;
mod glb;
mod glb_head;
mod honest;
mod hostile;
mod inputs_kept;
mod manual;
mod outputs;
mod poses;
mod rig;
mod stream;
mod tts_timing;
mod util;
mod validate;
mod view;
mod web;
mod window;
