//! CSV export: one row per frame, one column per field, empty cells for absent FAPs.

use std::io::{self, Write};

use super::frame::{Fap1, Fap2, Frame};
use crate::tables::faps::FapId;

/// Writes frames as CSV rows under a fixed header row.
///
/// Columns: `frame`, `time_s`, the four FAP 1 fields, the six FAP 2 fields, `fap1` and
/// `fap2` (for dialects that write FAP 1/2 as one number), then FAPs 3 to 68 under their
/// standard names (`open_jaw`, ...). Values use the shortest exact decimal form.
pub struct CsvWriter<W: Write> {
    out: W,
    fps: f64,
    line: String,
}

const HIGH_LEVEL_COLUMNS: &str = "viseme_select1,viseme_select2,viseme_blend,viseme_def,\
expression_select1,expression_intensity1,expression_select2,expression_intensity2,init_face,expression_def,fap1,fap2";

impl<W: Write> CsvWriter<W> {
    /// Writes the header row. `fps` gives the `time_s` column (frame number / fps).
    ///
    /// # Errors
    /// I/O errors.
    pub fn new(mut out: W, fps: f64) -> io::Result<CsvWriter<W>> {
        let mut line = format!("frame,time_s,{HIGH_LEVEL_COLUMNS}");
        for fap in FapId::low_level() {
            line.push(',');
            line.push_str(fap.name());
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
        line.clear();
        Ok(CsvWriter { out, fps, line })
    }

    /// Writes one frame as a row.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame(&mut self, frame: &Frame) -> io::Result<()> {
        use std::fmt::Write as _;
        let l = &mut self.line;
        l.clear();
        let _ = write!(l, "{},{}", frame.number, f64::from(frame.number) / self.fps);
        match frame.viseme {
            Some(Fap1::Viseme(v)) => {
                for f in v.fields() {
                    let _ = write!(l, ",{f}");
                }
            }
            _ => l.push_str(",,,,"),
        }
        match frame.expression {
            Some(Fap2::Expression(e)) => {
                for f in e.fields() {
                    let _ = write!(l, ",{f}");
                }
            }
            _ => l.push_str(",,,,,,"),
        }
        match frame.viseme {
            Some(Fap1::Single(v)) => {
                let _ = write!(l, ",{v}");
            }
            _ => l.push(','),
        }
        match frame.expression {
            Some(Fap2::Single(v)) => {
                let _ = write!(l, ",{v}");
            }
            _ => l.push(','),
        }
        for fap in FapId::low_level() {
            l.push(',');
            if let Some(v) = frame.get(fap) {
                let _ = write!(l, "{}", v + 0.0);
            }
        }
        l.push('\n');
        self.out.write_all(l.as_bytes())
    }

    /// Flushes and gives the output back.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_have_one_cell_per_column() {
        let mut f = Frame::new(2);
        f.put(FapId::OPEN_JAW, 120.0);
        f.put(FapId::PULL_R_EAR, -1.5);
        let mut w = CsvWriter::new(Vec::new(), 25.0).expect("in memory");
        w.write_frame(&f).expect("in memory");
        let text = String::from_utf8(w.finish().expect("in memory")).expect("utf8");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        let head: Vec<&str> = lines[0].split(',').collect();
        let row: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(head.len(), 2 + 12 + 66);
        assert_eq!(row.len(), head.len());
        assert_eq!(row[0], "2");
        assert_eq!(row[1], "0.08");
        assert_eq!(head[14], "open_jaw");
        assert_eq!(row[14], "120");
        assert_eq!(row[row.len() - 1], "-1.5");
    }
}
