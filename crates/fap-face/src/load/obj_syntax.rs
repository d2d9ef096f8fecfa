//! The statements of an OBJ file, read line by line, each checked where it stands, so that
//! every error has a line and a column: binary data (a control character anywhere in the
//! file, [`fap_format::pos::find_binary`], or a carriage return inside a line), numbers
//! that are not finite 32-bit floats, faces of fewer than three corners, and indices
//! (positions, texture coordinates, normals) that point nowhere. [`super::obj`] builds the
//! meshes from the statements, taking a face's corners one at a time.
//!
//! Read: `v` (3 coordinates, then an optional `w` that divides them or 3 colour values,
//! which are ignored), `vt` (u and v, and an ignored w), `vn`, `f` (corners `v`, `v/vt`,
//! `v//vn`, `v/vt/vn`, 1-based or negative from the end), `l` (ignored, as are points), `o`
//! and `g` (both start an object), `mtllib` (one file, whose name may hold spaces) and
//! `usemtl`. Comments run from `#` to the end of the line. Other statements (`s`, `p`,
//! free-form curves, ...) are ignored.

use fap_format::Pos;

use crate::error::Error;

/// A position in the text from 1-based line and column and the line's byte offset.
fn at(line: usize, column: usize, offset: usize) -> Pos {
    Pos::new(
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(column).unwrap_or(u32::MAX),
        offset as u64,
    )
}

/// One corner of a face: 0-based indices into the positions and texture coordinates read
/// so far (checked to exist).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Corner {
    /// The position.
    pub(super) v: usize,
    /// The texture coordinate, when the corner names one.
    pub(super) vt: Option<usize>,
}

/// One statement of an OBJ file.
#[derive(Debug)]
pub(super) enum Statement<'a> {
    /// A position (`v`), divided by its `w` when it has one.
    Vertex([f32; 3]),
    /// A texture coordinate (`vt`).
    TexCoord([f32; 2]),
    /// A normal (`vn`): counted for the corners that name one, not kept.
    Normal,
    /// A face (`f`) of at least three corners, each checked as it is taken.
    Face(Corners<'a>),
    /// A polyline (`l`): no triangles, but it belongs to the current object.
    Line,
    /// An object or group name (`o`, `g`), empty when none is given.
    Object(&'a str),
    /// A material library (`mtllib`).
    MaterialLibrary(&'a str),
    /// A material (`usemtl`).
    UseMaterial(&'a str),
}

/// The tokens of one line (comment removed), with their 1-based columns, as they are
/// taken: nothing is held for a line, and each character is counted once, so a long line
/// costs time in proportion to its length and no memory.
#[derive(Clone, Debug)]
struct Tokens<'a> {
    rest: &'a str,
    /// The column of `rest`'s first character.
    col: usize,
}

/// The tokens of `content`.
fn tokens(content: &str) -> Tokens<'_> {
    Tokens {
        rest: content,
        col: 1,
    }
}

impl<'a> Iterator for Tokens<'a> {
    type Item = (usize, &'a str);

    fn next(&mut self) -> Option<(usize, &'a str)> {
        let trimmed = self.rest.trim_start_matches([' ', '\t']);
        // What was skipped is spaces and tabs, one byte and one column each.
        self.col += self.rest.len() - trimmed.len();
        let end = trimmed.find([' ', '\t']).unwrap_or(trimmed.len());
        let (token, rest) = trimmed.split_at(end);
        self.rest = rest;
        if token.is_empty() {
            return None;
        }
        let col = self.col;
        self.col += token.chars().count();
        Some((col, token))
    }
}

/// The corners of a face or polyline, read and checked as they are taken (each with its
/// position), so that a face of any length is never held whole.
#[derive(Clone)]
pub(super) struct Corners<'a> {
    tokens: Tokens<'a>,
    /// How many positions, texture coordinates and normals there are so far.
    counts: [usize; 3],
    line: usize,
    line_start: usize,
}

impl Iterator for Corners<'_> {
    type Item = Result<(Pos, Corner), Error>;

    fn next(&mut self) -> Option<Self::Item> {
        let (col, corner) = self.tokens.next()?;
        let pos = at(self.line, col, self.line_start);
        Some(read_corner(corner, self.counts, pos).map(|c| (pos, c)))
    }
}

impl std::fmt::Debug for Corners<'_> {
    /// The corners that read, as a list.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list()
            .entries(self.clone().filter_map(Result::ok).map(|(_, c)| c))
            .finish()
    }
}

/// What follows the statement's keyword on its line, trimmed.
fn rest_after<'a>(content: &'a str, keyword: &str) -> &'a str {
    let start = content.trim_start_matches([' ', '\t']);
    start[keyword.len()..].trim_matches([' ', '\t'])
}

/// Reads `bytes` as OBJ text and hands each statement to `each`, in order. A face's
/// corners are read as `each` takes them: their errors come from the [`Corners`].
///
/// # Errors
/// [`Error::Syntax`] for binary data or a malformed number or index, [`Error::Invalid`] for
/// an out-of-range value, a `w` of 0 or one that scales a vertex out of range, a face of
/// fewer than 3 corners or an index of a polyline that points nowhere; and what `each`
/// returns.
pub(super) fn parse(
    bytes: &[u8],
    mut each: impl FnMut(Statement<'_>) -> Result<(), Error>,
) -> Result<(), Error> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        // The bytes before the error are UTF-8.
        let good = String::from_utf8_lossy(&bytes[..e.valid_up_to()]);
        Error::Syntax {
            pos: fap_format::pos::position_of(&good, good.len()),
            message: "binary data (not UTF-8 text): not an OBJ file".to_owned(),
        }
    })?;
    if let Some((pos, c)) = fap_format::pos::find_binary(text) {
        return Err(Error::Syntax {
            pos,
            message: format!("{}: not an OBJ file", fap_format::pos::binary_message(c)),
        });
    }
    let (mut v, mut vt, mut vn) = (0usize, 0usize, 0usize);
    let mut offset = 0;
    for (k, raw) in text.split('\n').enumerate() {
        let line_no = k + 1;
        let line_start = offset;
        offset += raw.len() + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        // A carriage return ends a line only before its line feed: one inside the line
        // (a file with the old Mac line ends) would end up inside a token.
        if let Some(k) = line.find('\r') {
            return Err(Error::Syntax {
                pos: at(line_no, line[..k].chars().count() + 1, line_start + k),
                message: "a carriage return inside a line: OBJ lines end with a line feed"
                    .to_owned(),
            });
        }
        let content = line.split('#').next().unwrap_or("");
        let mut args = tokens(content);
        let Some((keyword_col, keyword)) = args.next() else {
            continue;
        };
        let pos = |c: usize| at(line_no, c, line_start);
        // At most `max` numbers (6).
        let numbers = |min: usize, max: usize, what: &str| -> Result<Vec<f32>, Error> {
            let list: Vec<_> = args.clone().take(max + 1).collect();
            if list.len() < min || list.len() > max {
                return Err(Error::Syntax {
                    pos: pos(keyword_col),
                    message: format!(
                        "`{what}` takes {min} to {max} numbers, found {}",
                        args.clone().count()
                    ),
                });
            }
            list.into_iter()
                .map(|(c, t)| {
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
                    // Read as a 32-bit float directly (rounded once, as the text says).
                    Ok(t.parse::<f32>().unwrap_or(x as f32))
                })
                .collect()
        };
        let corners = |min: usize, what: &str| -> Result<Corners<'_>, Error> {
            let found = args.clone().take(min).count();
            if found < min {
                return Err(Error::Invalid {
                    pos: pos(keyword_col),
                    message: format!("{what} needs at least {min} corners, this one has {found}"),
                });
            }
            Ok(Corners {
                tokens: args.clone(),
                counts: [v, vt, vn],
                line: line_no,
                line_start,
            })
        };
        let statement = match keyword {
            "v" => {
                let x = numbers(3, 6, "v")?;
                v += 1;
                // The `w`, when there is one.
                let (w_col, w_text) = args.clone().nth(3).unwrap_or((keyword_col, ""));
                match x[3..] {
                    [] | [_, _, _] => Statement::Vertex([x[0], x[1], x[2]]),
                    [0.0] => {
                        return Err(Error::Invalid {
                            pos: pos(w_col),
                            message: "a `w` of 0 scales the vertex to infinity".to_owned(),
                        });
                    }
                    [w] => {
                        let p = [x[0] / w, x[1] / w, x[2] / w];
                        if !p.iter().all(|c| c.is_finite()) {
                            return Err(Error::Invalid {
                                pos: pos(w_col),
                                message: format!(
                                    "dividing by the `w` {} scales the vertex out of range: coordinates must be finite and within ±3.4e38",
                                    w_text
                                ),
                            });
                        }
                        Statement::Vertex(p)
                    }
                    _ => {
                        return Err(Error::Syntax {
                            pos: pos(keyword_col),
                            message: format!(
                                "`v` takes 3 coordinates, then a w or 3 colour values; found {} numbers",
                                x.len()
                            ),
                        });
                    }
                }
            }
            "vt" => {
                let x = numbers(2, 3, "vt")?;
                vt += 1;
                Statement::TexCoord([x[0], x[1]])
            }
            "vn" => {
                numbers(3, 3, "vn")?;
                vn += 1;
                Statement::Normal
            }
            "f" => Statement::Face(corners(3, "a face")?),
            "l" => {
                for corner in corners(2, "a line")? {
                    corner?;
                }
                Statement::Line
            }
            "o" | "g" => Statement::Object(rest_after(content, keyword)),
            "mtllib" => Statement::MaterialLibrary(rest_after(content, keyword)),
            "usemtl" => match rest_after(content, keyword) {
                "" => {
                    return Err(Error::Syntax {
                        pos: pos(keyword_col),
                        message: "`usemtl` names no material".to_owned(),
                    });
                }
                name => Statement::UseMaterial(name),
            },
            _ => continue,
        };
        each(statement)?;
    }
    Ok(())
}

/// One corner `v`, `v/vt`, `v//vn` or `v/vt/vn` at `pos`, given how many positions,
/// texture coordinates and normals there are so far.
fn read_corner(corner: &str, counts: [usize; 3], pos: Pos) -> Result<Corner, Error> {
    let mut found = [None; 3];
    for (k, part) in corner.split('/').enumerate() {
        let Some((&count, what)) = counts
            .get(k)
            .zip(["vertex", "texture coordinate", "normal"].get(k))
        else {
            return Err(Error::Syntax {
                pos,
                message: format!("`{corner}` has more than 3 indices"),
            });
        };
        if part.is_empty() {
            if k == 0 {
                return Err(Error::Syntax {
                    pos,
                    message: format!("`{corner}` names no vertex"),
                });
            }
            continue;
        }
        let i: i64 = part.parse().map_err(|_| Error::Syntax {
            pos,
            message: format!("`{part}` in `{corner}` is not an index"),
        })?;
        // 1-based from the start, or negative from the end of what is read so far.
        let index = match i {
            0 => None,
            i if i > 0 => usize::try_from(i - 1).ok().filter(|&i| i < count),
            i => usize::try_from(i.unsigned_abs())
                .ok()
                .and_then(|back| count.checked_sub(back)),
        };
        let Some(index) = index else {
            return Err(Error::Invalid {
                pos,
                message: format!("`{corner}`: {what} {i} does not exist ({count} so far)"),
            });
        };
        found[k] = Some(index);
    }
    Ok(Corner {
        v: found[0].unwrap_or(0),
        vt: found[1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn statements(text: &str) -> Result<Vec<String>, Error> {
        let mut out = Vec::new();
        parse(text.as_bytes(), |s| {
            // A face's corners are checked as they are taken.
            if let Statement::Face(corners) = &s {
                for corner in corners.clone() {
                    corner?;
                }
            }
            out.push(format!("{s:?}"));
            Ok(())
        })?;
        Ok(out)
    }

    fn err(text: &str) -> (u32, u32, String) {
        let e = statements(text).expect_err(text);
        let p = e.pos().expect("a position");
        (p.line, p.column, e.to_string())
    }

    #[test]
    fn valid_files_pass() {
        let s = statements("# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\n")
            .expect("valid");
        assert_eq!(s.len(), 8);
        assert_eq!(
            s[6],
            format!(
                "Face({:?})",
                (0..4)
                    .map(|v| Corner { v, vt: Some(0) })
                    .collect::<Vec<_>>()
            )
        );
        let back = [3, 2, 1].map(|v| Corner { v, vt: None }).to_vec();
        assert_eq!(s[7], format!("Face({back:?})"));
    }

    #[test]
    fn names_w_and_comments_are_read_as_written() {
        let s = statements(
            "mtllib my lib.mtl\no  a face \ng\nusemtl skin # the skin\nv 2 4 6 2\nv 1 2 3 0.5 0.5 0.5 # a colour\nvt 0.5 1 0\n",
        )
        .expect("valid");
        assert_eq!(
            s,
            [
                "MaterialLibrary(\"my lib.mtl\")",
                "Object(\"a face\")",
                "Object(\"\")",
                "UseMaterial(\"skin\")",
                "Vertex([1.0, 2.0, 3.0])",
                "Vertex([1.0, 2.0, 3.0])",
                "TexCoord([0.5, 1.0])",
            ]
        );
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
        let (l, c, m) = err(&format!("{head}f 1 -4 2\n"));
        assert_eq!((l, c), (4, 5));
        assert!(m.contains("vertex -4 does not exist (3 so far)"), "{m}");
        let (l, c, m) = err(&format!("{head}vt 0 0\nvn 0 0 1\nf 1 2 3/1/1/1\n"));
        assert_eq!((l, c), (6, 7));
        assert!(m.contains("more than 3 indices"), "{m}");
        let (l, c, m) = err(&format!("{head}l 1\n"));
        assert_eq!((l, c), (4, 1));
        assert!(m.contains("a line needs at least 2"), "{m}");
        let (l, c, m) = err("v 1 2 3 0\n");
        assert_eq!((l, c), (1, 9));
        assert!(m.contains("`w` of 0"), "{m}");
        let (l, c, m) = err("v 1 2 3 -0\n");
        assert_eq!((l, c), (1, 9));
        assert!(m.contains("`w` of 0"), "{m}");
        // Each number is in range, their quotient is not.
        let (l, c, m) = err("v 0 0 0\nv 1 0 0 1e-45\n");
        assert_eq!((l, c), (2, 9));
        assert!(
            m.contains("the `w` 1e-45 scales the vertex out of range"),
            "{m}"
        );
        let (l, c, _) = err("v 0 -3e38 0 0.5\n");
        assert_eq!((l, c), (1, 13));
        let s = statements("v 3e38 0 0 1e-30\n")
            .expect_err("infinite")
            .to_string();
        assert!(s.contains("out of range"), "{s}");
        let (l, c, m) = err("v 1 2 3 4 5\n");
        assert_eq!((l, c), (1, 1));
        assert!(m.contains("a w or 3 colour values"), "{m}");
        let (l, c, m) = err("vt 1\n");
        assert_eq!((l, c), (1, 1));
        assert!(m.contains("`vt` takes 2 to 3 numbers, found 1"), "{m}");
        let (l, c, m) = err("v 0 0 0\n  usemtl   \n");
        assert_eq!((l, c), (2, 3));
        assert!(m.contains("names no material"), "{m}");
        let (l, _, m) = err("v 0 0 0\n\u{1}\u{2}junk\n");
        assert_eq!(l, 2);
        assert!(m.contains("binary"), "{m}");
        assert!(m.contains("U+0001"), "{m}");
        let (l, c, m) = err("v 0 0 0\r\nv 1\t\u{3b1} \u{7f}\n");
        assert_eq!((l, c), (2, 7));
        assert!(m.contains("U+007F (DEL)"), "{m}");
        // Found anywhere in the file, before the statements are read.
        let (l, c, m) = err("f 1 2 3\n\u{1b}\n");
        assert_eq!((l, c), (2, 1));
        assert!(m.contains("binary"), "{m}");
        let (l, c, m) = err("v 0 0 0\r\nv 1 0 0\rv 0 1 0\r\n");
        assert_eq!((l, c), (2, 8));
        assert!(m.contains("carriage return inside a line"), "{m}");
        let mut bin = b"v 0 0 0\nv ".to_vec();
        bin.extend([0xff, 0xfe]);
        let e = parse(&bin, |_| Ok(())).expect_err("binary");
        assert_eq!(e.pos().map(|p| (p.line, p.column)), Some((2, 3)));
    }

    #[test]
    fn a_long_line_is_read_in_one_pass_with_its_columns() {
        // Tabs, spaces and characters of several bytes: each token's column is the count
        // of the characters before it.
        let line = " f\t1 \u{3b1}\u{3b2}  2/1\t \u{4f60}x";
        let cols: Vec<_> = tokens(line).map(|(c, _)| c).collect();
        assert_eq!(cols, [2, 4, 6, 10, 15]);
        // 1,000,000 corners on one face line, the last of them out of range: counting the
        // rest of the line again for each token would take hours, one pass takes well
        // under a second; the error's column shows every character was counted once.
        let n = 1_000_000;
        let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf");
        for _ in 0..n {
            text.push_str(" 1");
        }
        text.push_str("\t\u{3b1}9\n");
        let (l, c, m) = err(&text);
        assert_eq!((l, c), (4, 2 + 2 * n as u32 + 1));
        assert!(m.contains("`\u{3b1}9` is not an index"), "{m}");
        let mut corners = 0;
        parse(text.replace("\u{3b1}9", "3").as_bytes(), |s| {
            if let Statement::Face(c) = s {
                for corner in c {
                    corner?;
                    corners += 1;
                }
            }
            Ok(())
        })
        .expect("valid");
        assert_eq!(corners, n + 1);
    }
}
