//! The rig members of `fap-gen --stream` lines (`--rig arkit,oculus,vrm`). The rig forms
//! of `fap-convert` and `fap-gen` are written by [`fap_format::rig::RigWriter`].

use fap_blend::emotion::ExpressionReader;
use fap_format::fap::Frame;
use fap_format::rig::json as rig_json;
use fap_format::rig::{ArkitMap, VisemeTable, VrmFrame};

/// Which rigs `fap-gen --stream --rig` adds to each jsonl frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RigChoice {
    /// `"arkit":{"weights":{…},"head":[…],"leftEye":[…],"rightEye":[…]}`.
    pub arkit: bool,
    /// `"oculus":{"viseme_sil":…,…}`.
    pub oculus: bool,
    /// `"vrm":{"aa":…,…}`.
    pub vrm: bool,
}

impl RigChoice {
    /// Parses `arkit,oculus,vrm` (any of them, comma-separated).
    ///
    /// # Errors
    /// A name that is not one of the three.
    pub fn parse(text: &str) -> Result<RigChoice, String> {
        let mut c = RigChoice::default();
        for name in text.split(',').map(str::trim) {
            match name {
                "arkit" => c.arkit = true,
                "oculus" => c.oculus = true,
                "vrm" => c.vrm = true,
                other => {
                    return Err(format!(
                        "`{}` is not a rig: give arkit, oculus or vrm, comma-separated",
                        other.escape_debug()
                    ));
                }
            }
        }
        Ok(c)
    }

    /// True if no rig is chosen.
    pub fn is_empty(self) -> bool {
        !(self.arkit || self.oculus || self.vrm)
    }

    /// The JSON members (each after a comma) for a frame's line; `reader` reads the
    /// expression layer (VRM's emotions, and the mouth without it for the visemes).
    pub fn members(self, frame: &Frame, reader: Option<&ExpressionReader>) -> String {
        let mut out = String::new();
        let map = ArkitMap::standard();
        let table = VisemeTable::standard();
        let rig = map.to_arkit(frame);
        let oculus = match reader {
            Some(r) => table.oculus_weights(&r.speech_part(frame)),
            None => table.oculus_weights(frame),
        };
        if self.arkit {
            out.push_str(",\"arkit\":{");
            rig_json::arkit_members(&mut out, &rig);
            out.push('}');
        }
        if self.oculus {
            out.push_str(",\"oculus\":");
            rig_json::oculus_weights(&mut out, &oculus);
        }
        if self.vrm {
            let emotions = reader.map_or([0.0; 6], |r| r.read(frame));
            out.push_str(",\"vrm\":");
            rig_json::vrm_weights(&mut out, &VrmFrame::new(&oculus, &rig, &emotions));
        }
        out
    }
}
