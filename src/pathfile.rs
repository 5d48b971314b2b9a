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
    /// A header without the chosen columns (`x` and `y` unless told otherwise).
    #[error(
        "line {line}: header `{header}` lacks a chosen column (x and y by default; --columns)"
    )]
    Header {
        /// 1-based line number.
        line: usize,
        /// The header as written.
        header: String,
    },
    /// Columns were chosen by name but the file starts with numbers.
    #[error("line {line}: columns chosen by name (--columns) but the file has no header row")]
    NoHeader {
        /// 1-based line number.
        line: usize,
    },
    /// A row that is not numbers in the x and y columns.
    #[error("line {line}: {message}")]
    Row {
        /// 1-based line number.
        line: usize,
        /// What is wrong, quoting the row.
        message: String,
    },
    /// More points than [`MAX_POINTS`] (refused before the path is built).
    #[error("{count} points is more than the limit of {max} points a path")]
    TooManyPoints {
        /// Points (or rows) found.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A heading that is not finite or beyond ±[`crate::track::MAX_HEADING`] radians.
    #[error("{place}: heading {} is not a heading in radians (finite, within ±{max})", short(*.value))]
    Heading {
        /// Where: `line 4`, `smoothed.headings[3]`.
        place: String,
        /// The value as read.
        value: f64,
        /// The bound.
        max: f64,
    },
    /// A plan JSON that is not JSON or lacks the contract's keys.
    #[error("not a plan JSON: {message}")]
    Plan {
        /// The parser's message.
        message: String,
    },
    /// A point of a plan JSON that is not `[x, y]` of finite metres.
    #[error("{stage}.points[{index}]: {message}")]
    Point {
        /// `raw`, `pruned` or `smoothed`.
        stage: String,
        /// 0-based index of the point.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// The plan JSON has no such path (`--paths` asked for it).
    #[error("no `{stage}.points` in the plan JSON")]
    Missing {
        /// The path asked for.
        stage: String,
    },
}

/// A number as people write it: `1e39`, not forty digits.
fn short(v: f64) -> String {
    if v.is_finite() && (v.abs() >= 1e6 || (v != 0.0 && v.abs() < 1e-4)) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Most points one path may have (10⁶: a 10 km path at 1 cm spacing): physics and the
/// verdict cost time in proportion, so a larger file is refused before it is followed.
pub const MAX_POINTS: usize = 1_000_000;

/// The paths of a plan JSON, read by their contract keys.
#[derive(serde::Deserialize)]
struct PlanPaths {
    raw: Option<PlanStage>,
    pruned: Option<PlanStage>,
    smoothed: Option<PlanStage>,
}

#[derive(serde::Deserialize)]
struct PlanStage {
    points: Vec<Vec<f64>>,
    #[serde(default)]
    headings: Option<Vec<f64>>,
}

/// Reads the paths `stages` (`raw`, `pruned`, `smoothed`) of a plan JSON (the `plan
/// --json` contract; other keys ignored): each point `[x, y]` in finite metres, at most
/// [`MAX_POINTS`], and the planned `headings` where the plan has them (finite, within
/// ±[`crate::track::MAX_HEADING`], one a point).
pub fn parse_plan_json(
    text: &str,
    stages: &[&str],
) -> Result<Vec<(String, PathFile)>, PathFileError> {
    let plan: PlanPaths = serde_json::from_str(text).map_err(|e| PathFileError::Plan {
        message: e.to_string(),
    })?;
    stages
        .iter()
        .map(|&k| {
            let stage = match k {
                "raw" => &plan.raw,
                "pruned" => &plan.pruned,
                "smoothed" => &plan.smoothed,
                _ => &None,
            };
            let stage = stage.as_ref().ok_or_else(|| PathFileError::Missing {
                stage: k.to_string(),
            })?;
            Ok((k.to_string(), stage_path(k, stage)?))
        })
        .collect()
}

fn stage_path(k: &str, stage: &PlanStage) -> Result<PathFile, PathFileError> {
    if stage.points.len() > MAX_POINTS {
        return Err(PathFileError::TooManyPoints {
            count: stage.points.len(),
            max: MAX_POINTS,
        });
    }
    let point = |index: usize, message: String| PathFileError::Point {
        stage: k.to_string(),
        index,
        message,
    };
    let mut points = Vec::with_capacity(stage.points.len());
    for (index, p) in stage.points.iter().enumerate() {
        match p.as_slice() {
            [x, y] if x.is_finite() && y.is_finite() => points.push(Point::new(*x, *y)),
            [_, _] => return Err(point(index, format!("{p:?} is not finite"))),
            _ => {
                return Err(point(
                    index,
                    format!("has {} numbers; a point is [x, y] in metres", p.len()),
                ))
            }
        }
    }
    if points.is_empty() {
        return Err(PathFileError::Empty);
    }
    if let Some(h) = &stage.headings {
        for (i, &v) in h.iter().enumerate() {
            check_heading(v, || format!("{k}.headings[{i}]"))?;
        }
    }
    Ok(PathFile {
        points,
        headings: stage.headings.clone(),
    })
}

/// A heading must be finite and within ±[`crate::track::MAX_HEADING`] radians.
fn check_heading(v: f64, place: impl FnOnce() -> String) -> Result<(), PathFileError> {
    let max = crate::track::MAX_HEADING;
    if v.is_finite() && v.abs() <= max {
        Ok(())
    } else {
        Err(PathFileError::Heading {
            place: place(),
            value: v,
            max,
        })
    }
}

/// Which columns hold the path: names matched against a header row, without case,
/// quotes or surrounding spaces. `theta`, when given, is the planned heading (radians) of
/// the leg leaving each point.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    /// The x column's name.
    pub x: String,
    /// The y column's name.
    pub y: String,
    /// The heading column's name, if headings are read.
    pub theta: Option<String>,
}

impl Default for Columns {
    fn default() -> Self {
        Columns {
            x: "x".into(),
            y: "y".into(),
            theta: None,
        }
    }
}

/// A path read from a file: its points and, when a heading column was chosen, one
/// heading per point.
#[derive(Clone, Debug, PartialEq)]
pub struct PathFile {
    /// The points, metres.
    pub points: Vec<Point>,
    /// Planned headings, radians (with [`Columns::theta`] only).
    pub headings: Option<Vec<f64>>,
}

/// Reads `x,y` rows (`,`, `;`, tab or spaces between fields) with an optional header
/// naming the columns (`x,y,theta`, `time;x;y`, …) and `#` comments; extra columns are
/// ignored. A UTF-8 byte-order mark is skipped. Without a header, x and y are the first
/// two columns. A first line that is neither numbers nor a header with `x` and `y` is an
/// error, never a silently dropped point.
pub fn parse_csv(text: &str) -> Result<Vec<Point>, PathFileError> {
    parse_columns(text, &Columns::default(), false).map(|f| f.points)
}

/// The text for the csv reader and its delimiter: `,`, `;` or a tab when the first line
/// holds one; otherwise runs of spaces become one comma each (no quoting there).
fn delimited<'a>(text: &'a str, first: &str) -> (std::borrow::Cow<'a, str>, u8) {
    match [b',', b';', b'\t']
        .into_iter()
        .find(|c| first.contains(*c as char))
    {
        Some(d) => (std::borrow::Cow::Borrowed(text), d),
        None => {
            let normalised = text
                .lines()
                .map(|l| l.split_whitespace().collect::<Vec<_>>().join(","))
                .collect::<Vec<_>>()
                .join("\n");
            (std::borrow::Cow::Owned(normalised), b',')
        }
    }
}

/// [`parse_csv`] with the columns named by `columns`, which then need a header row
/// (`explicit`: the caller chose them, so a file without a header is refused rather
/// than read by position). Fields are split by the `csv` crate (quotes, CRLF, ragged
/// rows).
pub fn parse_columns(
    text: &str,
    columns: &Columns,
    explicit: bool,
) -> Result<PathFile, PathFileError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'));
    let Some(first) = first else {
        return Err(PathFileError::Empty);
    };
    let (body, delimiter) = delimited(text, first);
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(body.as_bytes());
    let mut picked: Option<(usize, usize, Option<usize>)> = None;
    let (mut points, mut headings) = (Vec::new(), Vec::new());
    for record in reader.records() {
        let record = record.map_err(|e| PathFileError::Row {
            line: e.position().map_or(0, |p| p.line() as usize),
            message: e.to_string(),
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let fields: Vec<&str> = record.iter().collect();
        if fields.iter().all(|f| f.is_empty()) {
            continue;
        }
        let text_of = || fields.join(&(delimiter as char).to_string());
        if picked.is_none() && points.is_empty() && fields.iter().any(|f| f.parse::<f64>().is_err())
        {
            picked =
                Some(
                    header_columns(&fields, columns).ok_or_else(|| PathFileError::Header {
                        line,
                        header: text_of(),
                    })?,
                );
            continue;
        }
        if picked.is_none() && explicit {
            return Err(PathFileError::NoHeader { line });
        }
        let (cx, cy, ct) = *picked.get_or_insert((0, 1, None));
        let row = |e: String| PathFileError::Row {
            line,
            message: format!("{e} in `{}`", text_of()),
        };
        if points.len() == MAX_POINTS {
            return Err(PathFileError::TooManyPoints {
                count: MAX_POINTS + 1,
                max: MAX_POINTS,
            });
        }
        points.push(Point::new(
            number(&fields, cx, "x").map_err(row)?,
            number(&fields, cy, "y").map_err(row)?,
        ));
        if let Some(ct) = ct {
            let v = number(&fields, ct, "theta").map_err(row)?;
            check_heading(v, || format!("line {line}"))?;
            headings.push(v);
        }
    }
    if points.is_empty() {
        return Err(PathFileError::Empty);
    }
    let headings = columns.theta.as_ref().map(|_| headings);
    Ok(PathFile { points, headings })
}

/// The indices of the chosen columns in a header (names compared without case, quotes
/// or surrounding spaces).
fn header_columns(fields: &[&str], c: &Columns) -> Option<(usize, usize, Option<usize>)> {
    let find = |name: &str| {
        fields
            .iter()
            .position(|f| f.trim_matches('"').trim().eq_ignore_ascii_case(name.trim()))
    };
    let theta = match &c.theta {
        Some(t) => Some(find(t)?),
        None => None,
    };
    Some((find(&c.x)?, find(&c.y)?, theta))
}

fn number(fields: &[&str], k: usize, axis: &str) -> Result<f64, String> {
    let f = fields
        .get(k)
        .ok_or_else(|| format!("no {axis} column ({} fields)", fields.len()))?;
    let v: f64 = f.parse().map_err(|_| format!("bad {axis} `{f}`"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("non-finite {axis} `{f}`"))
    }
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

    #[test]
    fn columns_by_name_with_headings_and_quotes() {
        let cols = Columns {
            x: "pos_x".into(),
            y: "pos_y".into(),
            theta: Some("yaw".into()),
        };
        let text = "stamp,\"pos_x\",pos_y,yaw,note\n0,1,2,0.5,\"a, b\"\n1,3,4.5,-0.25,c\n";
        let f = parse_columns(text, &cols, true).unwrap();
        assert_eq!(f.points, vec![Point::new(1.0, 2.0), Point::new(3.0, 4.5)]);
        assert_eq!(f.headings, Some(vec![0.5, -0.25]));
        // Chosen by name: a file of bare numbers is refused, not read by position.
        assert_eq!(
            parse_columns("1,2,0\n3,4,0\n", &cols, true),
            Err(PathFileError::NoHeader { line: 1 })
        );
        // A header without the chosen column names the line.
        assert!(matches!(
            parse_columns("x,y\n1,2\n", &cols, true),
            Err(PathFileError::Header { line: 1, .. })
        ));
        // A non-finite heading is a row error.
        assert!(matches!(
            parse_columns("pos_x,pos_y,yaw\n1,2,inf\n", &cols, true),
            Err(PathFileError::Row { line: 2, .. })
        ));
    }
}
