//! Path files as people export them (spreadsheets, ROS bag dumps): CSV-like text of
//! points in metres. Parsed here, not in the binary, so the library's users and the
//! fuzz target get the same typed errors.

use thiserror::Error;

use crate::geom::Point;

/// Why a path file was refused. `line` counts from 1, as editors do.
#[derive(Debug, Error, PartialEq)]
pub enum PathFileError {
    /// No point in the file.
    #[error("no points")]
    Empty,
    /// A header without `x` and `y` columns.
    #[error("line {line}: header `{header}` has no `x` and `y` columns")]
    Header {
        /// 1-based line number.
        line: usize,
        /// The header as written.
        header: String,
    },
    /// A row that is not numbers in the x and y columns.
    #[error("line {line}: {message}")]
    Row {
        /// 1-based line number.
        line: usize,
        /// What is wrong, quoting the row.
        message: String,
    },
}

/// Reads `x,y` rows (`,`, `;`, tab or spaces between fields) with an optional header
/// naming the columns (`x,y,theta`, `time;x;y`, …) and `#` comments; extra columns are
/// ignored. A UTF-8 byte-order mark is skipped. Without a header, x and y are the first
/// two columns. A first line that is neither numbers nor a header with `x` and `y` is an
/// error, never a silently dropped point.
pub fn parse_csv(text: &str) -> Result<Vec<Point>, PathFileError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut columns: Option<(usize, usize)> = None;
    let mut sep: Option<Separator> = None;
    let mut pts = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let s = *sep.get_or_insert_with(|| Separator::of(line));
        let fields: Vec<&str> = s.split(line);
        if columns.is_none() && pts.is_empty() && fields.iter().any(|f| f.parse::<f64>().is_err()) {
            columns = Some(
                header_columns(&fields).ok_or_else(|| PathFileError::Header {
                    line: n + 1,
                    header: line.to_string(),
                })?,
            );
            continue;
        }
        let (cx, cy) = *columns.get_or_insert((0, 1));
        pts.push(
            row_point(&fields, cx, cy).map_err(|message| PathFileError::Row {
                line: n + 1,
                message: format!("{message} in `{line}`"),
            })?,
        );
    }
    if pts.is_empty() {
        return Err(PathFileError::Empty);
    }
    Ok(pts)
}

/// The field separator, chosen once from the first line that is not a comment.
#[derive(Clone, Copy)]
enum Separator {
    Char(char),
    Whitespace,
}

impl Separator {
    fn of(line: &str) -> Self {
        [',', ';', '\t']
            .into_iter()
            .find(|c| line.contains(*c))
            .map_or(Separator::Whitespace, Separator::Char)
    }

    fn split(self, line: &str) -> Vec<&str> {
        match self {
            Separator::Char(c) => line.split(c).map(str::trim).collect(),
            Separator::Whitespace => line.split_whitespace().collect(),
        }
    }
}

/// The indices of the `x` and `y` columns of a header (names compared without case,
/// quotes or surrounding spaces).
fn header_columns(fields: &[&str]) -> Option<(usize, usize)> {
    let find = |name: &str| {
        fields
            .iter()
            .position(|f| f.trim_matches('"').trim().eq_ignore_ascii_case(name))
    };
    Some((find("x")?, find("y")?))
}

fn row_point(fields: &[&str], cx: usize, cy: usize) -> Result<Point, String> {
    let num = |k: usize, axis: &str| -> Result<f64, String> {
        let f = fields
            .get(k)
            .ok_or_else(|| format!("no {axis} column ({} fields)", fields.len()))?;
        let v: f64 = f.parse().map_err(|_| format!("bad {axis} `{f}`"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("non-finite {axis} `{f}`"))
        }
    };
    Ok(Point::new(num(cx, "x")?, num(cy, "y")?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xy(text: &str) -> Vec<(f64, f64)> {
        parse_csv(text)
            .unwrap()
            .into_iter()
            .map(|p| (p.x, p.y))
            .collect()
    }

    #[test]
    fn plain_rows_headers_and_separators() {
        let want = vec![(1.0, 2.0), (3.0, 4.5)];
        assert_eq!(xy("1,2\n3,4.5\n"), want);
        assert_eq!(xy("x,y\n1,2\n3,4.5\n"), want);
        assert_eq!(xy("\u{feff}x,y\r\n1,2\r\n3,4.5\r\n"), want);
        assert_eq!(xy("x;y\n1;2\n3;4.5\n"), want);
        assert_eq!(
            xy("# exported\nt\tx\ty\ttheta\n0\t1\t2\t0.1\n1\t3\t4.5\t0.2\n"),
            want
        );
        assert_eq!(xy("time, Y, X\n0, 2, 1\n1, 4.5, 3\n"), want);
        assert_eq!(xy("1 2 0.3\n3 4.5 0.3\n"), want);
    }

    #[test]
    fn garbage_is_an_error_not_a_lost_point() {
        assert!(matches!(
            parse_csv("a,b\n1,2\n"),
            Err(PathFileError::Header { line: 1, .. })
        ));
        assert!(matches!(
            parse_csv("1,2\n3,nan\n"),
            Err(PathFileError::Row { line: 2, .. })
        ));
        assert!(matches!(
            parse_csv("1,2\n3\n"),
            Err(PathFileError::Row { line: 2, .. })
        ));
        assert_eq!(parse_csv("# only\n\n"), Err(PathFileError::Empty));
        assert_eq!(parse_csv("x,y\n"), Err(PathFileError::Empty));
    }
}
