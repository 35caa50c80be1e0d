//! A reader for NumPy `.npy` files holding a 2-D float map (SAREnv's heatmaps).
//!
//! The format (NumPy's `format.py`): the magic `\x93NUMPY`, a version byte pair, a header
//! length (u16 for version 1, u32 for versions 2 and 3, little-endian), an ASCII Python dict
//! literal `{'descr': '<f8', 'fortran_order': False, 'shape': (660, 660), }`, then the data.
//! Accepted: `f4` or `f8`, either byte order, C order, two dimensions. Everything else is an
//! [`NpyError`] naming the file and what was found. Values must be finite and non-negative
//! and not all zero: a probability map.
//!
//! The map's frame is SAREnv's: row 0 is the south edge, column 0 the west edge.

use std::path::{Path, PathBuf};

/// A 2-D map of non-negative values, row-major, row 0 south.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Columns (x, east).
    pub width: usize,
    /// Rows (y, north).
    pub height: usize,
    /// `height * width` values, `data[row * width + col]`.
    pub data: Vec<f64>,
}

impl Grid {
    /// The value at (row, col).
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.data[row * self.width + col]
    }

    /// Sum of every value.
    pub fn sum(&self) -> f64 {
        self.data.iter().sum()
    }
}

/// Why a `.npy` file could not be read as a probability map.
#[derive(Debug, thiserror::Error)]
pub enum NpyError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// Not a `.npy` file at all.
    #[error("{}: not a NumPy .npy file (found {found}, expected the magic \\x93NUMPY)", path.display())]
    Magic {
        /// The file.
        path: PathBuf,
        /// The first bytes, escaped.
        found: String,
    },
    /// The header is missing, cut short or not the dict NumPy writes.
    #[error("{}: bad .npy header: {what}", path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// A dtype other than float32/float64.
    #[error("{}: dtype {found:?} is not supported (expected float32 or float64: '<f4', '<f8', '>f4', '>f8')", path.display())]
    Dtype {
        /// The file.
        path: PathBuf,
        /// The header's `descr`.
        found: String,
    },
    /// Fortran (column-major) order.
    #[error("{}: Fortran order is not supported (expected a C-order array; save it with np.ascontiguousarray)", path.display())]
    FortranOrder {
        /// The file.
        path: PathBuf,
    },
    /// Not two dimensions, or an empty one.
    #[error("{}: shape {found:?} is not a 2-D map (expected (rows, cols), both at least 1)", path.display())]
    Shape {
        /// The file.
        path: PathBuf,
        /// The header's shape.
        found: Vec<usize>,
    },
    /// Fewer data bytes than the shape needs.
    #[error("{}: truncated: the shape needs {expected} data bytes, the file has {found}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Bytes the shape and dtype need.
        expected: usize,
        /// Bytes present after the header.
        found: usize,
    },
    /// A negative, NaN or infinite value.
    #[error("{}: value {value} at row {row}, column {col} is not a probability (values must be finite and >= 0)", path.display())]
    Value {
        /// The file.
        path: PathBuf,
        /// Row (0 = south).
        row: usize,
        /// Column (0 = west).
        col: usize,
        /// The value.
        value: f64,
    },
    /// Every value is zero.
    #[error("{}: every value is zero: a probability map needs some mass", path.display())]
    AllZero {
        /// The file.
        path: PathBuf,
    },
}

/// Read a `.npy` file as a [`Grid`].
pub fn read_npy(path: &Path) -> Result<Grid, NpyError> {
    let bytes = std::fs::read(path).map_err(|source| NpyError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_npy(&bytes, path)
}

/// Parse the bytes of a `.npy` file; `path` names it in errors.
pub fn parse_npy(bytes: &[u8], path: &Path) -> Result<Grid, NpyError> {
    let p = || path.to_path_buf();
    const MAGIC: &[u8] = b"\x93NUMPY";
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        let head = &bytes[..bytes.len().min(8)];
        return Err(NpyError::Magic {
            path: p(),
            found: head.escape_ascii().to_string(),
        });
    }
    let header_err = |what: &str| NpyError::Header {
        path: p(),
        what: what.to_string(),
    };
    if bytes.len() < 10 {
        return Err(header_err("the file ends inside the preamble"));
    }
    let major = bytes[6];
    let (len, start): (usize, usize) = match major {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err(header_err("the file ends inside the preamble"));
            }
            let l = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
            (l, 12)
        }
        v => {
            return Err(header_err(&format!(
                "format version {v} (expected 1, 2 or 3)"
            )));
        }
    };
    let end = start
        .checked_add(len)
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| header_err("the file ends inside the header"))?;
    let header = std::str::from_utf8(&bytes[start..end])
        .map_err(|_| header_err("the header is not text"))?;
    let descr = dict_value(header, "descr")
        .ok_or_else(|| header_err(&format!("no 'descr' in {:?}", header.trim())))?;
    let descr = unquote(descr).ok_or_else(|| header_err("'descr' is not a string"))?;
    let fortran = dict_value(header, "fortran_order")
        .ok_or_else(|| header_err(&format!("no 'fortran_order' in {:?}", header.trim())))?;
    let shape = dict_value(header, "shape")
        .ok_or_else(|| header_err(&format!("no 'shape' in {:?}", header.trim())))?;
    let shape = parse_shape(shape).ok_or_else(|| header_err(&format!("bad shape {shape:?}")))?;

    let (size, big) = match descr {
        "<f8" | "=f8" | "f8" | "<d" => (8, false),
        ">f8" | ">d" => (8, true),
        "<f4" | "=f4" | "f4" | "<f" => (4, false),
        ">f4" | ">f" => (4, true),
        other => {
            return Err(NpyError::Dtype {
                path: p(),
                found: other.to_string(),
            });
        }
    };
    match fortran.trim() {
        "False" => {}
        "True" => return Err(NpyError::FortranOrder { path: p() }),
        other => return Err(header_err(&format!("fortran_order {other:?}"))),
    }
    if shape.len() != 2 || shape.contains(&0) {
        return Err(NpyError::Shape {
            path: p(),
            found: shape,
        });
    }
    let (height, width) = (shape[0], shape[1]);
    let expected = height
        .checked_mul(width)
        .and_then(|n| n.checked_mul(size))
        .ok_or_else(|| header_err("the shape overflows"))?;
    let data_bytes = &bytes[end..];
    if data_bytes.len() < expected {
        return Err(NpyError::Truncated {
            path: p(),
            expected,
            found: data_bytes.len(),
        });
    }
    let data: Vec<f64> = data_bytes[..expected]
        .chunks_exact(size)
        .map(|c| match (size, big) {
            (8, false) => f64::from_le_bytes(c.try_into().expect("8 bytes")),
            (8, true) => f64::from_be_bytes(c.try_into().expect("8 bytes")),
            (_, false) => f64::from(f32::from_le_bytes(c.try_into().expect("4 bytes"))),
            (_, true) => f64::from(f32::from_be_bytes(c.try_into().expect("4 bytes"))),
        })
        .collect();
    if let Some(i) = data.iter().position(|v| !v.is_finite() || *v < 0.0) {
        return Err(NpyError::Value {
            path: p(),
            row: i / width,
            col: i % width,
            value: data[i],
        });
    }
    if data.iter().all(|v| *v == 0.0) {
        return Err(NpyError::AllZero { path: p() });
    }
    Ok(Grid {
        width,
        height,
        data,
    })
}

/// The raw text of `key`'s value in a Python dict literal (up to the next top-level comma).
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let k1 = format!("'{key}'");
    let k2 = format!("\"{key}\"");
    let at = header
        .find(&k1)
        .map(|i| i + k1.len())
        .or_else(|| header.find(&k2).map(|i| i + k2.len()))?;
    let rest = header[at..].trim_start().strip_prefix(':')?.trim_start();
    let mut depth = 0i32;
    for (i, ch) in rest.char_indices() {
        match ch {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' | '}' if depth == 0 => return Some(rest[..i].trim()),
            _ => {}
        }
    }
    None
}

/// `'abc'` or `"abc"` -> `abc`.
fn unquote(s: &str) -> Option<&str> {
    let s = s.trim();
    s.strip_prefix('\'')
        .and_then(|r| r.strip_suffix('\''))
        .or_else(|| s.strip_prefix('"').and_then(|r| r.strip_suffix('"')))
}

/// `(660, 659)` or `(5,)` or `()` -> the dimensions.
fn parse_shape(s: &str) -> Option<Vec<usize>> {
    let inner = s.trim().strip_prefix('(')?.strip_suffix(')')?;
    inner
        .split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| t.trim_end_matches('L').parse().ok())
        .collect()
}

/// The bytes of a version-1 `.npy` file holding `grid` as little-endian float32 or float64,
/// C order (for fixtures and tests).
pub fn to_npy_bytes(grid: &Grid, float32: bool) -> Vec<u8> {
    let descr = if float32 { "<f4" } else { "<f8" };
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': False, 'shape': ({}, {}), }}",
        grid.height, grid.width
    );
    // Pad so the data starts on a 64-byte boundary, as NumPy does; the header ends in '\n'.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + grid.data.len() * 8);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in &grid.data {
        if float32 {
            out.extend_from_slice(&(*v as f32).to_le_bytes());
        } else {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(descr: &str, fortran: &str, shape: &str, data: &[u8]) -> Vec<u8> {
        let header =
            format!("{{'descr': '{descr}', 'fortran_order': {fortran}, 'shape': {shape}, }}\n");
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        out.extend_from_slice(data);
        out
    }

    fn f8(vals: &[f64]) -> Vec<u8> {
        vals.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    fn parse(b: &[u8]) -> Result<Grid, NpyError> {
        parse_npy(b, Path::new("m.npy"))
    }

    #[test]
    fn reads_float64_c_order_row_major() {
        let g = parse(&file(
            "<f8",
            "False",
            "(2, 3)",
            &f8(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]),
        ))
        .unwrap();
        assert_eq!((g.height, g.width), (2, 3));
        assert_eq!(g.at(1, 0), 3.0);
        assert_eq!(g.at(0, 2), 2.0);
    }

    #[test]
    fn reads_float32_and_big_endian() {
        let d: Vec<u8> = [0.5f32, 0.25]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let g = parse(&file("<f4", "False", "(1, 2)", &d)).unwrap();
        assert_eq!(g.data, vec![0.5, 0.25]);
        let d: Vec<u8> = [0.5f64, 0.75]
            .iter()
            .flat_map(|v| v.to_be_bytes())
            .collect();
        let g = parse(&file(">f8", "False", "(2, 1)", &d)).unwrap();
        assert_eq!(g.data, vec![0.5, 0.75]);
    }

    #[test]
    fn round_trips_through_the_writer() {
        let g = Grid {
            width: 3,
            height: 2,
            data: vec![0.0, 0.125, 0.5, 0.25, 0.0, 0.125],
        };
        for f32_ in [false, true] {
            let b = to_npy_bytes(&g, f32_);
            let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
            assert_eq!((10 + hl) % 64, 0);
            assert_eq!(parse(&b).unwrap(), g);
        }
    }

    #[test]
    fn each_bad_file_is_a_typed_error_naming_the_file() {
        let ok = f8(&[1.0, 2.0]);
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (b"PK\x03\x04zip".to_vec(), "not a NumPy"),
            (file("<i8", "False", "(1, 2)", &ok), "dtype \"<i8\""),
            (file("<f8", "True", "(1, 2)", &ok), "Fortran order"),
            (file("<f8", "False", "(1, 1, 2)", &ok), "[1, 1, 2]"),
            (file("<f8", "False", "(2,)", &ok), "[2]"),
            (
                file("<f8", "False", "(2, 2)", &ok),
                "needs 32 data bytes, the file has 16",
            ),
            (
                file("<f8", "False", "(1, 2)", &f8(&[1.0, -0.5])),
                "value -0.5 at row 0, column 1",
            ),
            (
                file("<f8", "False", "(1, 2)", &f8(&[f64::NAN, 1.0])),
                "value NaN",
            ),
            (
                file("<f8", "False", "(1, 2)", &f8(&[1.0, f64::INFINITY])),
                "value inf",
            ),
            (
                file("<f8", "False", "(1, 2)", &f8(&[0.0, 0.0])),
                "every value is zero",
            ),
            (
                b"\x93NUMPY\x01\x00\xff\x00{'descr'".to_vec(),
                "ends inside the header",
            ),
            (b"\x93NUMPY\x07\x00\x10\x00".to_vec(), "format version 7"),
        ];
        for (bytes, want) in cases {
            let e = parse(&bytes).unwrap_err().to_string();
            assert!(e.starts_with("m.npy: "), "{e}");
            assert!(e.contains(want), "{e:?} should say {want:?}");
        }
        assert!(matches!(
            parse(&file("<f8", "True", "(1, 2)", &ok)),
            Err(NpyError::FortranOrder { .. })
        ));
    }
}
