//! Checks an OBJ file's text before tobj reads it, so that every error has a line and a
//! column: binary data, numbers that are not finite 32-bit floats, faces of fewer than three
//! corners, and indices (positions, texture coordinates, normals) that point nowhere.

use fap_format::Pos;

use crate::error::Error;

fn at(line: usize, column: usize, offset: usize) -> Pos {
    Pos::new(
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(column).unwrap_or(u32::MAX),
        offset as u64,
    )
}

/// Checks `bytes` as OBJ text.
///
/// # Errors
/// [`Error::Syntax`] for binary data or a malformed number or index, [`Error::Invalid`] for
/// an out-of-range value, a face of fewer than 3 corners or an index that points nowhere.
pub fn check(bytes: &[u8]) -> Result<(), Error> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        // The bytes before the error are UTF-8.
        let good = String::from_utf8_lossy(&bytes[..e.valid_up_to()]);
        Error::Syntax {
            pos: fap_format::pos::position_of(&good, good.len()),
            message: "binary data (not UTF-8 text): not an OBJ file".to_owned(),
        }
    })?;
    let (mut v, mut vt, mut vn) = (0usize, 0usize, 0usize);
    let mut offset = 0;
    for (k, raw) in text.split('\n').enumerate() {
        let line_no = k + 1;
        let line_start = offset;
        offset += raw.len() + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        if let Some((col, c)) = line
            .chars()
            .enumerate()
            .find(|(_, c)| c.is_control() && *c != '\t')
        {
            return Err(Error::Syntax {
                pos: at(line_no, col + 1, line_start),
                message: format!(
                    "binary data (the control character {:?}): not an OBJ file",
                    c
                ),
            });
        }
        let content = line.split('#').next().unwrap_or("");
        // Tokens with their columns (in characters, 1-based).
        let mut tokens: Vec<(usize, &str)> = Vec::new();
        let mut col = 1;
        let mut rest = content;
        while !rest.is_empty() {
            let trimmed = rest.trim_start_matches([' ', '\t']);
            col += rest.chars().count() - trimmed.chars().count();
            if trimmed.is_empty() {
                break;
            }
            let end = trimmed.find([' ', '\t']).unwrap_or(trimmed.len());
            tokens.push((col, &trimmed[..end]));
            col += trimmed[..end].chars().count();
            rest = &trimmed[end..];
        }
        let Some(&(_, keyword)) = tokens.first() else {
            continue;
        };
        let pos = |c: usize| at(line_no, c, line_start);
        let numbers = |min: usize, max: usize, what: &str| -> Result<(), Error> {
            let args = &tokens[1..];
            if args.len() < min || args.len() > max {
                return Err(Error::Syntax {
                    pos: pos(tokens[0].0),
                    message: format!(
                        "`{what}` takes {min} to {max} numbers, found {}",
                        args.len()
                    ),
                });
            }
            for &(c, t) in args {
                let x: f64 = t.parse().map_err(|_| Error::Syntax {
                    pos: pos(c),
                    message: format!("`{t}` is not a number"),
                })?;
                if !(x.is_finite() && x.abs() <= f64::from(f32::MAX)) {
                    return Err(Error::Invalid {
                        pos: pos(c),
                        message: format!(
                            "`{t}` is out of range: numbers must be finite and within ±3.4e38"
                        ),
                    });
                }
            }
            Ok(())
        };
        match keyword {
            "v" => {
                numbers(3, 6, "v")?;
                v += 1;
            }
            "vt" => {
                numbers(1, 3, "vt")?;
                vt += 1;
            }
            "vn" => {
                numbers(3, 3, "vn")?;
                vn += 1;
            }
            "f" => {
                let corners = &tokens[1..];
                if corners.len() < 3 {
                    return Err(Error::Invalid {
                        pos: pos(tokens[0].0),
                        message: format!(
                            "a face needs at least 3 corners, this one has {}",
                            corners.len()
                        ),
                    });
                }
                for &(c, corner) in corners {
                    for (part, (count, what)) in corner.split('/').zip([
                        (v, "vertex"),
                        (vt, "texture coordinate"),
                        (vn, "normal"),
                    ]) {
                        if part.is_empty() {
                            if what == "vertex" {
                                return Err(Error::Syntax {
                                    pos: pos(c),
                                    message: format!("`{corner}` names no vertex"),
                                });
                            }
                            continue;
                        }
                        let i: i64 = part.parse().map_err(|_| Error::Syntax {
                            pos: pos(c),
                            message: format!("`{part}` in `{corner}` is not an index"),
                        })?;
                        let ok = match i {
                            0 => false,
                            i if i > 0 => (i as u64) <= count as u64,
                            i => i.unsigned_abs() <= count as u64,
                        };
                        if !ok {
                            return Err(Error::Invalid {
                                pos: pos(c),
                                message: format!(
                                    "`{corner}`: {what} {i} does not exist ({count} so far)"
                                ),
                            });
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> (u32, u32, String) {
        let e = check(text.as_bytes()).expect_err(text);
        let p = e.pos().expect("a position");
        (p.line, p.column, e.to_string())
    }

    #[test]
    fn valid_files_pass() {
        check(b"# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\n")
            .expect("valid");
    }

    #[test]
    fn every_invalid_case_has_its_line_and_column() {
        let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let (l, c, m) = err(&format!("{head}f 1 2\n"));
        assert_eq!((l, c), (4, 1));
        assert!(m.contains("at least 3 corners"), "{m}");
        let (l, c, m) = err(&format!("{head}f 1//1 2//1 3//1\n"));
        assert_eq!((l, c), (4, 3));
        assert!(m.contains("normal 1 does not exist"), "{m}");
        let (l, c, _) = err("v 0 nan 0\n");
        assert_eq!((l, c), (1, 5));
        let (l, c, m) = err("v 0 0 1e39\n");
        assert_eq!((l, c), (1, 7));
        assert!(m.contains("out of range"), "{m}");
        let (l, _, _) = err("v 0 0 1e309\n");
        assert_eq!(l, 1);
        let (l, c, m) = err(&format!("{head}f 1 2 9\n"));
        assert_eq!((l, c), (4, 7));
        assert!(m.contains("vertex 9 does not exist (3 so far)"), "{m}");
        let (l, _, m) = err("v 0 0 0\n\u{1}\u{2}junk\n");
        assert_eq!(l, 2);
        assert!(m.contains("binary"), "{m}");
        let mut bin = b"v 0 0 0\nv ".to_vec();
        bin.extend([0xff, 0xfe]);
        let e = check(&bin).expect_err("binary");
        assert_eq!(e.pos().map(|p| (p.line, p.column)), Some((2, 3)));
    }
}
