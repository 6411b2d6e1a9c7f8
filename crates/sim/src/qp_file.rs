//! The QP file format of `cbf qp solve` and `--dump-qps` (docs/cli.md#the-qp-format, the qpsolvers convention):
//!
//! ```text
//! minimize 1/2 x'Px + q'x   subject to   Gx <= h,   Ax = b,   lb <= x <= ub
//! ```
//!
//! as a JSON object `{"P": [[..], ..], "q": [..], "G": .., "h": .., "A": .., "b": .., "lb": .., "ub": ..}`
//! with dense row-major matrices; `G`/`h`, `A`/`b`, `lb`, `ub` are optional and `null` bound
//! entries mean unbounded (a `null` entry of `h` is `+inf`: the row binds nothing).

use qp_backends::{QpDims, QpError, QpRef, RowMajor};
use serde::{Deserialize, Serialize};

/// A QP as read from JSON (owned, row-major, validated shapes).
#[derive(Debug, Clone, PartialEq)]
pub struct QpData {
    /// Variables.
    pub n: usize,
    /// `P`, `n x n`.
    pub p: Vec<f64>,
    /// `q`, `n`.
    pub q: Vec<f64>,
    /// `G`, `m_ineq x n`.
    pub g: Vec<f64>,
    /// `h`, `m_ineq`.
    pub h: Vec<f64>,
    /// `A`, `m_eq x n`.
    pub a: Vec<f64>,
    /// `b`, `m_eq`.
    pub b: Vec<f64>,
    /// Lower bounds (`-inf` for none).
    pub lb: Option<Vec<f64>>,
    /// Upper bounds (`+inf` for none).
    pub ub: Option<Vec<f64>>,
}

/// The JSON object as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct QpJson {
    P: Vec<Vec<f64>>,
    q: Vec<f64>,
    #[serde(default)]
    G: Option<Vec<Vec<f64>>>,
    /// `null` entries: `+inf`, a row that binds nothing (as the controller writes redundant
    /// rows of `K`).
    #[serde(default)]
    h: Option<Vec<Option<f64>>>,
    #[serde(default)]
    A: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    b: Option<Vec<f64>>,
    #[serde(default)]
    lb: Option<Vec<Option<f64>>>,
    #[serde(default)]
    ub: Option<Vec<Option<f64>>>,
}

/// A QP file that cannot be used: which field, what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QpFileError {
    /// Not JSON, or not the expected object (serde's message with line and column).
    #[error("line {line}, column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's description.
        message: String,
    },
    /// A matrix row of the wrong length, or a vector whose length does not match.
    #[error("{field}: expected {expected} entries, got {got}")]
    Shape {
        /// `P[2]`, `h`, `lb`, ...
        field: String,
        /// Entries required.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// One of a pair (`G` and `h`, `A` and `b`) without the other.
    #[error("{given} is given without {missing}")]
    Unpaired {
        /// The field present.
        given: &'static str,
        /// The field absent.
        missing: &'static str,
    },
    /// The data breaks the solver's contract (NaN, asymmetric or indefinite `P`, `lb > ub`).
    #[error("{0}")]
    Contract(#[from] QpError),
}

impl QpData {
    /// Parses the JSON text of one problem.
    ///
    /// # Errors
    /// [`QpFileError`] naming the field.
    pub fn from_json(text: &str) -> Result<Self, QpFileError> {
        let raw: QpJson = serde_json::from_str(text).map_err(|e| QpFileError::Json {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        Self::from_raw(raw)
    }

    fn from_raw(raw: QpJson) -> Result<Self, QpFileError> {
        let n = raw.q.len();
        let p = flatten("P", &raw.P, Some(n), n)?;
        let h = (raw.h).map(|h| h.into_iter().map(|v| v.unwrap_or(f64::INFINITY)).collect());
        let (g, h) = pair("G", "h", raw.G.as_deref(), h, n)?;
        let (a, b) = pair("A", "b", raw.A.as_deref(), raw.b, n)?;
        let bound = |field: &str,
                     v: Option<Vec<Option<f64>>>,
                     none: f64|
         -> Result<Option<Vec<f64>>, QpFileError> {
            v.map(|v| {
                if v.len() == n {
                    Ok(v.into_iter().map(|x| x.unwrap_or(none)).collect())
                } else {
                    Err(QpFileError::Shape {
                        field: field.to_owned(),
                        expected: n,
                        got: v.len(),
                    })
                }
            })
            .transpose()
        };
        let lb = bound("lb", raw.lb, f64::NEG_INFINITY)?;
        let ub = bound("ub", raw.ub, f64::INFINITY)?;
        Ok(Self {
            n,
            p,
            q: raw.q,
            g,
            h,
            a,
            b,
            lb,
            ub,
        })
    }

    /// The problem's dimensions.
    pub fn dims(&self) -> QpDims {
        QpDims {
            n: self.n,
            m_ineq: self.h.len(),
            m_eq: self.b.len(),
        }
    }

    /// A borrowed view for a solver.
    ///
    /// # Errors
    /// Never for data built by [`QpData::from_json`] (its shapes are checked); kept for safety.
    pub fn view(&self) -> Result<QpRef<'_>, QpError> {
        let d = self.dims();
        Ok(QpRef {
            p: RowMajor::new("P", &self.p, d.n, d.n)?,
            q: &self.q,
            g: RowMajor::new("G", &self.g, d.m_ineq, d.n)?,
            h: &self.h,
            a: RowMajor::new("A", &self.a, d.m_eq, d.n)?,
            b: &self.b,
            lb: self.lb.as_deref(),
            ub: self.ub.as_deref(),
        })
    }
}

fn flatten(
    field: &str,
    rows: &[Vec<f64>],
    expected_rows: Option<usize>,
    n: usize,
) -> Result<Vec<f64>, QpFileError> {
    if let Some(expected) = expected_rows {
        if rows.len() != expected {
            return Err(QpFileError::Shape {
                field: format!("{field} (rows)"),
                expected,
                got: rows.len(),
            });
        }
    }
    let mut flat = Vec::with_capacity(rows.len() * n);
    for (i, row) in rows.iter().enumerate() {
        if row.len() != n {
            return Err(QpFileError::Shape {
                field: format!("{field}[{i}]"),
                expected: n,
                got: row.len(),
            });
        }
        flat.extend_from_slice(row);
    }
    Ok(flat)
}

fn pair(
    mat: &'static str,
    rhs: &'static str,
    m: Option<&[Vec<f64>]>,
    v: Option<Vec<f64>>,
    n: usize,
) -> Result<(Vec<f64>, Vec<f64>), QpFileError> {
    match (m, v) {
        (None, None) => Ok((Vec::new(), Vec::new())),
        (Some(_), None) => Err(QpFileError::Unpaired {
            given: mat,
            missing: rhs,
        }),
        (None, Some(_)) => Err(QpFileError::Unpaired {
            given: rhs,
            missing: mat,
        }),
        (Some(m), Some(v)) => {
            if v.len() != m.len() {
                return Err(QpFileError::Shape {
                    field: rhs.to_owned(),
                    expected: m.len(),
                    got: v.len(),
                });
            }
            Ok((flatten(mat, m, None, n)?, v))
        }
    }
}

/// Writes a problem (and extra fields) as one JSON object in the file format, for `--dump-qps`.
pub fn to_json_value(qp: &QpRef<'_>) -> serde_json::Value {
    let rows =
        |m: &RowMajor<'_>| -> Vec<Vec<f64>> { (0..m.nrows()).map(|i| m.row(i).to_vec()).collect() };
    let bound = |b: Option<&[f64]>| {
        b.map(|b| {
            b.iter()
                .map(|x| x.is_finite().then_some(*x))
                .collect::<Vec<_>>()
        })
    };
    serde_json::json!({
        "P": rows(&qp.p), "q": qp.q, "G": rows(&qp.g), "h": qp.h, "A": rows(&qp.a), "b": qp.b,
        "lb": bound(qp.lb), "ub": bound(qp.ub),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_full_format_with_null_bounds() {
        let qp = QpData::from_json(
            r#"{"P": [[2, 0], [0, 2]], "q": [-2, -5], "G": [[1, 2]], "h": [3], "lb": [0, null], "ub": [null, 4]}"#,
        )
        .expect("valid");
        assert_eq!(
            qp.dims(),
            QpDims {
                n: 2,
                m_ineq: 1,
                m_eq: 0
            }
        );
        assert_eq!(qp.p, vec![2.0, 0.0, 0.0, 2.0]);
        assert_eq!(qp.lb, Some(vec![0.0, f64::NEG_INFINITY]));
        assert_eq!(qp.ub, Some(vec![f64::INFINITY, 4.0]));
        let back = to_json_value(&qp.view().expect("view"));
        assert_eq!(back["lb"], serde_json::json!([0.0, null]));
    }

    #[test]
    fn a_null_right_hand_side_is_a_row_that_binds_nothing_and_round_trips() {
        let qp = QpData::from_json(
            r#"{"P": [[2, 0], [0, 2]], "q": [-2, -5], "G": [[1, 2], [0, 1]], "h": [3, null]}"#,
        )
        .expect("valid");
        assert_eq!(qp.h, vec![3.0, f64::INFINITY]);
        let back = to_json_value(&qp.view().expect("view"));
        assert_eq!(back["h"], serde_json::json!([3.0, null]));
    }

    #[test]
    fn shape_errors_name_the_field() {
        let e = QpData::from_json(r#"{"P": [[1, 0], [0]], "q": [0, 0]}"#).unwrap_err();
        assert_eq!(
            e,
            QpFileError::Shape {
                field: "P[1]".into(),
                expected: 2,
                got: 1
            }
        );
        let e = QpData::from_json(r#"{"P": [[1]], "q": [0], "G": [[1]]}"#).unwrap_err();
        assert_eq!(
            e,
            QpFileError::Unpaired {
                given: "G",
                missing: "h"
            }
        );
        let e = QpData::from_json(r#"{"P": [[1]], "q": [0], "lb": [0, 1]}"#).unwrap_err();
        assert_eq!(
            e,
            QpFileError::Shape {
                field: "lb".into(),
                expected: 1,
                got: 2
            }
        );
        assert!(matches!(
            QpData::from_json(r#"{"P": [[1]], "q": [0], "c": 1}"#),
            Err(QpFileError::Json { .. })
        ));
    }
}
