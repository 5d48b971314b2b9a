//! numpy arrays in and out: points as `(N, 2)` float64 arrays (owned by numpy, no copy
//! beyond the one that builds them), and arrays in from any array-like.

use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, PyArray2, PyArrayLike2};
use pyo3::prelude::*;

use smoothpath::geom::Point;

/// A row-major `flat` of `cols` columns as an `(N, cols)` array that numpy owns.
pub fn rows2<'py>(py: Python<'py>, flat: Vec<f64>, cols: usize) -> Bound<'py, PyArray2<f64>> {
    let n = flat.len() / cols.max(1);
    match Array2::from_shape_vec((n, cols), flat) {
        Ok(a) => PyArray2::from_owned_array(py, a),
        Err(_) => PyArray2::zeros(py, (0, cols), false),
    }
}

/// `[x, y]` pairs as an `(N, 2)` array.
pub fn pairs<'py>(py: Python<'py>, points: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    rows2(py, points.iter().flatten().copied().collect(), 2)
}

/// A path given as an `(N, 2)` array of x, y or an `(N, 3)` array of x, y, heading
/// (metres, radians): its points and, with three columns, its headings.
pub fn path_in(
    py: Python<'_>,
    a: PyArrayLike2<'_, f64, AllowTypeChange>,
) -> PyResult<(Vec<Point>, Option<Vec<f64>>)> {
    let v = a.as_array();
    let (n, cols) = v.dim();
    if cols != 2 && cols != 3 {
        return Err(crate::errors::param_msg(
            py,
            "path",
            format!("an array of shape ({n}, {cols})"),
            "must be (N, 2) for x, y or (N, 3) for x, y, heading",
        ));
    }
    let points = (0..n).map(|i| Point::new(v[[i, 0]], v[[i, 1]])).collect();
    let headings = (cols == 3).then(|| (0..n).map(|i| v[[i, 2]]).collect());
    Ok((points, headings))
}
