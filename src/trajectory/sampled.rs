//! A trajectory given as sampled points (`[trajectory] csv = "path"`, columns `t, x, y, z`):
//! a clamped cubic spline through them, per axis.
//!
//! With knots `t_0 < … < t_n`, values `y_i` and spacings `h_i = t_(i+1) − t_i`, the spline's
//! second derivatives `M_i` solve the tridiagonal system
//!
//! `2 h_0 M_0 + h_0 M_1 = 6 (y_1 − y_0) / h_0`,
//! `h_(i−1) M_(i−1) + 2 (h_(i−1) + h_i) M_i + h_i M_(i+1) = 6 ((y_(i+1) − y_i)/h_i − (y_i − y_(i−1))/h_(i−1))`,
//! `h_(n−1) M_(n−1) + 2 h_(n−1) M_n = −6 (y_n − y_(n−1)) / h_(n−1)`
//!
//! (the first and last rows clamp the slope to zero: the path starts and ends at rest), and on
//! `[t_i, t_(i+1)]`, with `a = t_(i+1) − t`, `b = t − t_i`,
//!
//! `S = M_i a³/(6h) + M_(i+1) b³/(6h) + (y_i/h − M_i h/6) a + (y_(i+1)/h − M_(i+1) h/6) b`.
//!
//! The path is C² between the first and the last sample, at rest and held before the first and
//! after the last (its acceleration steps there, from zero to the spline's `M_0` and back). A
//! clamped spline reproduces any cubic whose slope is zero at both ends exactly
//! (`tests/first_hour.rs` checks it).

use nalgebra::Vector3;
use std::path::Path;
use thiserror::Error;

/// Why a sampled trajectory could not be read.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{file}: {what}")]
pub struct SampledPathError {
    /// The CSV file.
    pub file: String,
    /// What is wrong, with the line and what to do.
    pub what: String,
}

/// Points at given times, joined by a clamped cubic spline per axis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampledPath {
    times: Vec<f64>,
    points: Vec<Vector3<f64>>,
    /// The spline's second derivatives at the knots, per axis.
    second: Vec<Vector3<f64>>,
}

impl SampledPath {
    /// The spline through `points` at the increasing `times` (at least one point).
    pub fn new(times: Vec<f64>, points: Vec<Vector3<f64>>) -> Self {
        let second = clamped_second_derivatives(&times, &points);
        Self {
            times,
            points,
            second,
        }
    }

    /// Reads `t, x, y, z` columns (a header row naming them, in any order; other columns are
    /// ignored) from the CSV file at `path`.
    pub fn from_csv(path: &Path) -> Result<Self, SampledPathError> {
        let file = path.display().to_string();
        let fail = |what: String| SampledPathError {
            file: file.clone(),
            what,
        };
        crate::safety::files::check(path, crate::safety::files::MAX_TEXT_BYTES, "a trajectory")
            .map_err(|e| fail(format!("cannot read it: {e}")))?;
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(|e| fail(format!("cannot read it: {e}")))?;
        let headers = reader
            .headers()
            .map_err(|e| fail(format!("cannot read its header row: {e}")))?
            .clone();
        let column = |name: &str| {
            if headers.iter().filter(|h| *h == name).count() > 1 {
                return Err(fail(format!(
                    "the column '{name}' is in its header row twice: name each column once"
                )));
            }
            headers.iter().position(|h| h == name).ok_or_else(|| {
                fail(format!(
                    "no column '{name}' in its header row ({}): a trajectory CSV has columns t, \
                     x, y, z (s and m)",
                    headers.iter().collect::<Vec<_>>().join(", ")
                ))
            })
        };
        let columns = [column("t")?, column("x")?, column("y")?, column("z")?];
        let (mut times, mut points) = (Vec::new(), Vec::new());
        for (k, record) in reader.records().enumerate() {
            // The header is line 1.
            let line = k + 2;
            let record = record.map_err(|e| fail(format!("line {line}: {e}")))?;
            let mut values = [0.0; 4];
            for (value, (&c, name)) in values
                .iter_mut()
                .zip(columns.iter().zip(["t", "x", "y", "z"]))
            {
                let text = record.get(c).unwrap_or("");
                *value = text
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        fail(format!(
                            "line {line}: {name} = '{text}' is not a finite number"
                        ))
                    })?;
            }
            if let Some(&last) = times.last() {
                if values[0] <= last {
                    return Err(fail(format!(
                        "line {line}: t = {} is not after the line before's t = {last}: give the \
                         points in increasing time",
                        values[0]
                    )));
                }
            }
            times.push(values[0]);
            points.push(Vector3::new(values[1], values[2], values[3]));
        }
        if times.is_empty() {
            return Err(fail("it has a header but no points".to_string()));
        }
        Ok(Self::new(times, points))
    }

    /// The same path run `s` times faster (every time over `s`).
    pub fn scale_speed(&mut self, s: f64) {
        let times = self.times.iter().map(|t| t / s).collect();
        *self = Self::new(times, std::mem::take(&mut self.points));
    }

    /// Position, velocity and acceleration at time `t`.
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let zero = Vector3::zeros();
        match self.times.as_slice() {
            [] => (zero, zero, zero),
            [first, ..] if t <= *first => (self.points[0], zero, zero),
            [.., last] if t >= *last => (self.points[self.points.len() - 1], zero, zero),
            times => {
                let i = times.partition_point(|&ti| ti <= t).max(1) - 1;
                let h = times[i + 1] - times[i];
                let (a, b) = (times[i + 1] - t, t - times[i]);
                let (y0, y1) = (self.points[i], self.points[i + 1]);
                let (m0, m1) = (self.second[i], self.second[i + 1]);
                let c0 = y0 / h - m0 * (h / 6.0);
                let c1 = y1 / h - m1 * (h / 6.0);
                let p =
                    m0 * (a * a * a / (6.0 * h)) + m1 * (b * b * b / (6.0 * h)) + c0 * a + c1 * b;
                let v = -m0 * (a * a / (2.0 * h)) + m1 * (b * b / (2.0 * h)) - c0 + c1;
                let acc = m0 * (a / h) + m1 * (b / h);
                (p, v, acc)
            }
        }
    }

    /// The time of the last point, s.
    pub fn end(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }
}

/// The second derivatives of the clamped (zero end slopes) cubic spline, per axis, by the Thomas
/// algorithm on the system of the module's documentation.
fn clamped_second_derivatives(times: &[f64], points: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = times.len();
    if n < 2 {
        return vec![Vector3::zeros(); n];
    }
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let slope = |i: usize| (points[i + 1] - points[i]) / h[i];
    // Rows: sub-diagonal a, diagonal b, super-diagonal c, right-hand side d.
    let mut a = vec![0.0; n];
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![Vector3::zeros(); n];
    b[0] = 2.0 * h[0];
    c[0] = h[0];
    d[0] = slope(0) * 6.0;
    for i in 1..n - 1 {
        a[i] = h[i - 1];
        b[i] = 2.0 * (h[i - 1] + h[i]);
        c[i] = h[i];
        d[i] = (slope(i) - slope(i - 1)) * 6.0;
    }
    a[n - 1] = h[n - 2];
    b[n - 1] = 2.0 * h[n - 2];
    d[n - 1] = -slope(n - 2) * 6.0;
    // Forward sweep, then back substitution (the matrix is diagonally dominant).
    for i in 1..n {
        let w = a[i] / b[i - 1];
        b[i] -= w * c[i - 1];
        let previous = d[i - 1];
        d[i] -= previous * w;
    }
    let mut m = vec![Vector3::zeros(); n];
    m[n - 1] = d[n - 1] / b[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (d[i] - m[i + 1] * c[i]) / b[i];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::SampledPath;
    use nalgebra::Vector3;

    #[test]
    fn a_clamped_spline_reproduces_a_cubic_at_rest_at_both_ends() {
        // p(t) = 3t² − 2t³ on [0, 1] has zero slope at both ends; unequal knots.
        let p = |t: f64| 3.0 * t * t - 2.0 * t * t * t;
        let v = |t: f64| 6.0 * t - 6.0 * t * t;
        let a = |t: f64| 6.0 - 12.0 * t;
        let times = vec![0.0, 0.1, 0.35, 0.5, 0.8, 1.0];
        let points = times
            .iter()
            .map(|&t| Vector3::new(p(t), -2.0 * p(t), 0.5))
            .collect();
        let path = SampledPath::new(times, points);
        for k in 0..=100 {
            let t = k as f64 / 100.0;
            let (pos, vel, acc) = path.at(t);
            assert!((pos.x - p(t)).abs() < 1e-12, "{t}");
            assert!((pos.y + 2.0 * p(t)).abs() < 1e-12, "{t}");
            assert!((pos.z - 0.5).abs() < 1e-12 && vel.z.abs() < 1e-12, "{t}");
            assert!(
                (vel.x - v(t)).abs() < 1e-10,
                "{t}: {} against {}",
                vel.x,
                v(t)
            );
            if t > 0.0 && t < 1.0 {
                assert!(
                    (acc.x - a(t)).abs() < 1e-9,
                    "{t}: {} against {}",
                    acc.x,
                    a(t)
                );
            }
        }
        // Held at rest outside.
        assert_eq!(path.at(-1.0).0.x, 0.0);
        assert_eq!(path.at(2.0).0.x, 1.0);
        assert_eq!(path.at(2.0).1, Vector3::zeros());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Any header and cells, of the names and values a careless file has: a path whose
        /// times increase and whose points are finite, or an error naming the file; never a
        /// panic.
        #[test]
        fn any_csv_trajectory_is_a_checked_path_or_an_error(
            header in proptest::collection::vec(0usize..6, 0..7),
            cells in proptest::collection::vec(proptest::collection::vec(0usize..9, 0..8), 0..10),
        ) {
            let names = ["t", "x", "y", "z", "w", " x "];
            let values = ["0", "1", "-2.5", "NaN", "inf", "", "abc", "1e308", "3"];
            let mut text = header.iter().map(|&i| names[i]).collect::<Vec<_>>().join(",");
            text.push('\n');
            for row in &cells {
                text += &row.iter().map(|&i| values[i]).collect::<Vec<_>>().join(",");
                text.push('\n');
            }
            let dir = tempfile::tempdir().unwrap();
            let file = dir.path().join("p.csv");
            std::fs::write(&file, &text).unwrap();
            match SampledPath::from_csv(&file) {
                Ok(path) => {
                    proptest::prop_assert!(path.times.windows(2).all(|w| w[0] < w[1]));
                    proptest::prop_assert!(path.points.iter().all(|p| p.iter().all(|c| c.is_finite())));
                }
                Err(e) => proptest::prop_assert!(e.to_string().contains("p.csv"), "{}", e),
            }
        }
    }
}
