//! The problem's rows, normalised into the dual method's form `n' x >= b` with `|n| = 1`.
//!
//! * `G x <= h` row `c' x <= h` becomes `n = -c/|c|`, `b = -h/|c|`;
//! * `A x = b` row `a' x = beta` becomes `n = a/|a|`, `b = beta/|a|` (kept active throughout);
//! * `lb_i <= x_i` becomes `n = e_i`, `b = lb_i`; `x_i <= ub_i` becomes `n = -e_i`, `b = -ub_i`.
//!
//! Normalising makes the method invariant to row scaling (rows of norm 1e-3 and 1e3 give the same
//! iterates up to rounding) and makes every slack a distance in `x`. Rows with one non-zero entry
//! (joint limits passed as rows) are stored as signed unit vectors, so they cost `O(1)` like bounds.
//! Rows that bind nothing are left out: `h_i = +inf`, infinite bounds, and all-zero rows that hold
//! (`0 <= h_i`); an all-zero row that fails is reported as [`Built::ZeroRowViolated`].

use super::factor::Normal;
use super::kernels::{bits_equal, dot, pair_dot};
use crate::problem::{QpError, QpRef};
use crate::validate::{all_finite, check_finite_row};

/// Where an internal constraint comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Origin {
    /// Row `i` of `A x = b`.
    Eq(usize),
    /// Row `i` of `G x <= h`.
    Ineq(usize),
    /// `lb_i <= x_i`.
    Lower(usize),
    /// `x_i <= ub_i`.
    Upper(usize),
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    /// A normalised row stored at `offset`; `pair` names its two non-zero entries when it has
    /// exactly two (a priority row of `K`, for instance).
    Dense {
        offset: usize,
        pair: Option<[usize; 2]>,
    },
    Unit {
        index: usize,
        sign: f64,
    },
}

/// One normalised constraint.
#[derive(Debug, Clone, Copy)]
pub(super) struct Constraint {
    /// Its origin in the problem.
    pub(super) origin: Origin,
    shape: Shape,
    /// Normalised right-hand side `b`.
    pub(super) rhs: f64,
    /// `1/|row|`: an internal multiplier times this is the multiplier of the original row.
    pub(super) scale: f64,
    /// The list's epoch when this normal was last written: equal stamps of one id mean the same
    /// normal.
    stamp: u64,
}

/// Result of [`Constraints::build`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Built {
    /// The list is ready.
    Ready,
    /// This all-zero row cannot hold (`0 <= h_i` or `0 = b_i` fails beyond the tolerance).
    ZeroRowViolated(Origin),
}

/// How one row of `[A; G]` normalises; cached with a copy of the row it belongs to.
#[derive(Debug, Clone, Copy)]
enum RowNorm {
    /// All entries zero (or subnormal).
    Zero,
    /// One non-zero entry: `row = value * e_index`, `scale = 1/|value|`, `sign = signum(value)`.
    Unit { index: usize, sign: f64, scale: f64 },
    /// Several non-zero entries, normalised (including the row's sign) into `rows` at the row's
    /// fixed offset; `scale = 1/|row|`; `pair`: the two non-zero entries when there are exactly
    /// two.
    Dense {
        scale: f64,
        pair: Option<[usize; 2]>,
    },
}

/// The normalised constraint list; equalities come first.
///
/// Each row of `[A; G]` keeps its normalisation together with a copy of the raw row; a row that is
/// bit-identical to the one normalised before (the controller's priority rows, for instance) is
/// not normalised again, only its right-hand side is rescaled.
#[derive(Debug, Clone)]
pub(super) struct Constraints {
    n: usize,
    /// Normalised dense rows: row `r` of `[A; G]` at `r * n`.
    rows: Vec<f64>,
    /// The rows of `[A; G]` as last synchronised (finite; zeros before the first sync); `norms`
    /// belong to them except where `stale`.
    raw: Vec<f64>,
    /// Normalisation of each row of `[A; G]`, `None` until first computed.
    norms: Vec<Option<RowNorm>>,
    /// Per row of `[A; G]`: whether `norms` does not belong to the cached copy in `raw` (a row
    /// never normalised, or one that changed while it bound nothing). `raw` always holds finite
    /// entries (zeros before the first sync).
    stale: Vec<bool>,
    /// Number of `true` entries of `stale`.
    n_stale: usize,
    /// Per row of `G`: whether it was bit-identical to its cached copy at the last sync (runs
    /// of such rows are compared first as one block).
    g_row_kept: Vec<bool>,
    list: Vec<Constraint>,
    /// Whether `list` was completely built from the current `norms` (a later build with known
    /// rows and the same pattern of infinite right-hand sides then only refreshes `rhs`).
    list_valid: bool,
    /// Advanced whenever the list is rebuilt or a normal in it changes; the source of the stamps.
    epoch: u64,
    /// Advanced whenever the list is rebuilt: equal layouts mean the same ids for the same rows.
    layout: u64,
    n_eq: usize,
    /// Constraint id of each `A` row, if it is in the list.
    eq_id: Vec<Option<usize>>,
    /// Constraint id of each `G` row, if it is in the list.
    ineq_id: Vec<Option<usize>>,
    /// Constraint ids of each variable's lower and upper bound, if finite.
    lower_id: Vec<Option<usize>>,
    upper_id: Vec<Option<usize>>,
    /// Whether every row of `G` is in the list, row `i` as constraint `n_eq + i`.
    all_ineq_listed: bool,
    /// Whether any entry of `lower_id`, `upper_id` is `Some`.
    any_lower: bool,
    any_upper: bool,
}

impl Constraints {
    /// Storage for `n` variables, `m_ineq` + `m_eq` rows.
    pub(super) fn new(n: usize, m_ineq: usize, m_eq: usize) -> Self {
        Self {
            n,
            rows: vec![0.0; (m_ineq + m_eq) * n],
            raw: vec![0.0; (m_ineq + m_eq) * n],
            norms: vec![None; m_ineq + m_eq],
            stale: vec![true; m_ineq + m_eq],
            n_stale: m_ineq + m_eq,
            g_row_kept: vec![false; m_ineq],
            list: Vec::with_capacity(m_ineq + m_eq + 2 * n),
            list_valid: false,
            epoch: 0,
            layout: 0,
            n_eq: 0,
            eq_id: vec![None; m_eq],
            ineq_id: vec![None; m_ineq],
            lower_id: vec![None; n],
            upper_id: vec![None; n],
            all_ineq_listed: false,
            any_lower: false,
            any_upper: false,
        }
    }

    /// Brings the cached rows up to date with `qp`'s rows of `[G; A]`: a row bit-identical to
    /// its cached copy is neither checked nor normalised again; any other row is checked finite
    /// and, unless it binds nothing (`h_i = +inf`, left out of the list by
    /// [`Constraints::build`]), normalised (and the list must be rebuilt). The normalisation of a
    /// row that binds nothing is left stale until it binds again.
    ///
    /// # Errors
    /// [`QpError::NonFiniteMatrix`] naming `"G"` or `"A"`, the row and the column.
    pub(super) fn sync_rows(&mut self, qp: &QpRef<'_>) -> Result<(), QpError> {
        // The common case first: every row as before, compared in two long runs.
        let (a, g) = (qp.a.as_slice(), qp.g.as_slice());
        let (raw_a, raw_g) = self.raw.split_at(a.len());
        if !(bits_equal(raw_a, a) && bits_equal(raw_g, g)) {
            self.sync_changed_rows(qp)?;
        }
        let m_eq = qp.a.nrows();
        let stale_binds = |(&stale, &h): (&bool, &f64)| stale && h < f64::INFINITY;
        if self.n_stale > 0
            && (self.stale[..m_eq].contains(&true)
                || self.stale[m_eq..].iter().zip(qp.h).any(stale_binds))
        {
            self.normalise_stale_rows(qp);
        }
        Ok(())
    }

    /// The row-by-row part of [`Constraints::sync_rows`].
    #[inline(always)]
    fn sync_changed_rows(&mut self, qp: &QpRef<'_>) -> Result<(), QpError> {
        let m_eq = qp.a.nrows();
        let (m_ineq, n) = (qp.g.nrows(), self.n);
        let g = qp.g.as_slice();
        // Rows up to `checked_to` are compared one by one (a run whose block differed).
        let (mut i, mut checked_to) = (0, 0);
        while i < m_ineq {
            // A run of rows kept at the last sync (a controller's priority rows, which change
            // only in transitions): one block comparison when it is kept again.
            if i >= checked_to && self.g_row_kept[i] {
                let end = (i..m_ineq).find(|&j| !self.g_row_kept[j]).unwrap_or(m_ineq);
                let block = (m_eq + i) * n..(m_eq + end) * n;
                if bits_equal(&self.raw[block], &g[i * n..end * n]) {
                    i = end;
                    continue;
                }
                checked_to = end;
            }
            let (r, row) = (m_eq + i, qp.g.row(i));
            let kept = bits_equal(&self.raw[r * n..(r + 1) * n], row);
            if !kept && qp.h[i] == f64::INFINITY {
                // Binds nothing: checked finite and cached, its normalisation left stale.
                if !all_finite(row) {
                    return check_finite_row("G", i, row);
                }
                self.raw[r * n..(r + 1) * n].copy_from_slice(row);
                self.mark_stale(r);
            } else if !kept {
                let id = self.ineq_id[i];
                self.renormalise_row(r, row, -1.0, ("G", i), id)?;
            }
            self.g_row_kept[i] = kept;
            i += 1;
        }
        for i in 0..m_eq {
            if !bits_equal(&self.raw[i * n..(i + 1) * n], qp.a.row(i)) {
                let id = self.eq_id[i];
                self.renormalise_row(i, qp.a.row(i), 1.0, ("A", i), id)?;
            }
        }
        Ok(())
    }

    fn mark_stale(&mut self, r: usize) {
        if !self.stale[r] {
            self.stale[r] = true;
            self.n_stale += 1;
        }
    }

    /// Normalises the rows whose normalisation is stale (never computed, or left out while the
    /// row bound nothing) and that now bind: every equality, and the rows of `G` with a finite
    /// `h`. Their entries are those of the cached copy, checked finite. Runs only on the solves
    /// where such a row starts to bind again.
    #[cold]
    fn normalise_stale_rows(&mut self, qp: &QpRef<'_>) {
        let m_eq = qp.a.nrows();
        for r in 0..self.stale.len() {
            let binds = r < m_eq || qp.h[r - m_eq] < f64::INFINITY;
            if self.stale[r] && binds {
                let (row, sign, at, id) = if r < m_eq {
                    (qp.a.row(r), 1.0, ("A", r), self.eq_id[r])
                } else {
                    (
                        qp.g.row(r - m_eq),
                        -1.0,
                        ("G", r - m_eq),
                        self.ineq_id[r - m_eq],
                    )
                };
                // The row is its cached copy, finite: normalising it cannot fail.
                let normalised = self.renormalise_row(r, row, sign, at, id);
                debug_assert!(normalised.is_ok());
            }
        }
    }

    /// [`Constraints::sync_rows`] for a changed row `r` of `[A; G]` (`sign` is `+1` for `A`, `-1`
    /// for `G`), which is row `at.1` of matrix `at.0` in the problem and constraint `id` of the
    /// list. A changed row keeps its place in a valid list (its normal and scale are rewritten
    /// there, the epoch changes) unless it became all-zero; [`Constraints::build`] rewrites the
    /// right-hand sides.
    #[inline(always)]
    fn renormalise_row(
        &mut self,
        r: usize,
        row: &[f64],
        sign: f64,
        at: (&'static str, usize),
        id: Option<usize>,
    ) -> Result<(), QpError> {
        let n = self.n;
        let Some(norm) = normalise_into(row, sign, &mut self.rows[r * n..(r + 1) * n]) else {
            // A NaN or infinite entry (normalise_into found a non-finite sum of squares).
            return check_finite_row(at.0, at.1, row);
        };
        self.raw[r * n..(r + 1) * n].copy_from_slice(row);
        self.norms[r] = Some(norm);
        if self.stale[r] {
            self.stale[r] = false;
            self.n_stale -= 1;
        }
        match (id, shape_of(norm, r * n, sign)) {
            (_, _) if !self.list_valid => {}
            (Some(id), Some((shape, scale))) => {
                self.epoch = self.epoch.wrapping_add(1);
                let c = &mut self.list[id];
                (c.shape, c.scale, c.stamp) = (shape, scale, self.epoch);
            }
            // In the list but now all-zero: the list must be rebuilt.
            (Some(_), None) => self.list_valid = false,
            // Not in the list: `build` sees whether it must enter.
            (None, _) => {}
        }
        Ok(())
    }

    /// Fills the list from `qp` (validated, its rows passed to [`Constraints::sync_rows`]). `tol`
    /// is the slack allowed to an all-zero row.
    ///
    /// While the same rows are in the list as in the last complete build (the same rows of `h`
    /// and the same bounds infinite, the same rows all-zero), the list keeps its ids (changed
    /// rows were rewritten in place by [`Constraints::sync_rows`]) and only the right-hand sides
    /// are rewritten.
    pub(super) fn build(&mut self, qp: &QpRef<'_>, tol: f64) -> Built {
        if self.list_valid {
            if let Some(built) = self.refresh_rhs(qp, tol) {
                return built;
            }
        }
        self.list_valid = false;
        self.epoch = self.epoch.wrapping_add(1);
        self.layout = self.layout.wrapping_add(1);
        self.list.clear();
        self.eq_id.fill(None);
        self.ineq_id.fill(None);
        self.lower_id.fill(None);
        self.upper_id.fill(None);
        let m_eq = qp.a.nrows();
        for i in 0..m_eq {
            match self.constraint(i, qp.b[i], 1.0, Origin::Eq(i)) {
                Some(c) => {
                    self.eq_id[i] = Some(self.list.len());
                    self.list.push(c);
                }
                None if qp.b[i].abs() > tol => return Built::ZeroRowViolated(Origin::Eq(i)),
                None => {}
            }
        }
        self.n_eq = self.list.len();
        for i in 0..qp.g.nrows() {
            if qp.h[i] == f64::INFINITY {
                continue;
            }
            match self.constraint(m_eq + i, qp.h[i], -1.0, Origin::Ineq(i)) {
                Some(c) => {
                    self.ineq_id[i] = Some(self.list.len());
                    self.list.push(c);
                }
                None if qp.h[i] < -tol => return Built::ZeroRowViolated(Origin::Ineq(i)),
                None => {}
            }
        }
        for i in 0..self.n {
            if let Some(lb) = qp.lb {
                if lb[i] > f64::NEG_INFINITY {
                    self.lower_id[i] = Some(self.list.len());
                    self.push_unit(i, 1.0, lb[i], Origin::Lower(i));
                }
            }
            if let Some(ub) = qp.ub {
                if ub[i] < f64::INFINITY {
                    self.upper_id[i] = Some(self.list.len());
                    self.push_unit(i, -1.0, -ub[i], Origin::Upper(i));
                }
            }
        }
        let n_eq = self.n_eq;
        self.all_ineq_listed =
            (self.ineq_id.iter().enumerate()).all(|(i, &id)| id == Some(n_eq + i));
        self.any_lower = self.lower_id.iter().any(Option::is_some);
        self.any_upper = self.upper_id.iter().any(Option::is_some);
        self.list_valid = true;
        Built::Ready
    }

    /// The stamp of constraint `id`: it changes whenever the list is rebuilt or that constraint's
    /// normal is rewritten, so an equal stamp means the same constraint with the same normal.
    pub(super) fn stamp(&self, id: usize) -> u64 {
        self.list[id].stamp
    }

    /// The list's epoch: it changes whenever a stamp does, so while it is equal every constraint
    /// keeps its normal and its stamp.
    pub(super) fn epoch(&self) -> u64 {
        self.epoch
    }

    /// The list's layout: it changes whenever the list is rebuilt, so while it is equal every
    /// constraint id names the same row or bound.
    pub(super) fn layout(&self) -> u64 {
        self.layout
    }

    /// Rewrites the right-hand sides of the valid list in place; `None` when the pattern of
    /// infinite `h`, `lb`, `ub` entries differs from the list's (rebuild needed).
    fn refresh_rhs(&mut self, qp: &QpRef<'_>, tol: f64) -> Option<Built> {
        let m_eq = qp.a.nrows();
        for (i, &b) in qp.b.iter().enumerate() {
            match self.eq_id[i] {
                Some(id) => self.list[id].rhs = b * self.list[id].scale,
                // Not in the list: an all-zero row, unless it changed since (rebuild needed).
                None if !matches!(self.norms[i], Some(RowNorm::Zero)) => return None,
                None if b.abs() > tol => return Some(Built::ZeroRowViolated(Origin::Eq(i))),
                None => {}
            }
        }
        if self.all_ineq_listed {
            // Every row of G is in the list, in order (the common case): one pass over a run of
            // the list; a row switched off (`h = +inf`) needs a rebuild.
            let ineq = &mut self.list[self.n_eq..self.n_eq + qp.h.len()];
            let mut all_finite = true;
            for (c, &h) in ineq.iter_mut().zip(qp.h) {
                c.rhs = -h * c.scale;
                all_finite &= h < f64::INFINITY;
            }
            return if all_finite {
                self.refresh_bound_rhs(qp)
            } else {
                None
            };
        }
        for (i, &h) in qp.h.iter().enumerate() {
            match self.ineq_id[i] {
                Some(_) if h == f64::INFINITY => return None,
                Some(id) => self.list[id].rhs = -h * self.list[id].scale,
                None if h == f64::INFINITY => {}
                None => {
                    // Not in the list with a finite h: an all-zero row, or the pattern changed.
                    if !matches!(self.norms[m_eq + i], Some(RowNorm::Zero)) {
                        return None;
                    }
                    if h < -tol {
                        return Some(Built::ZeroRowViolated(Origin::Ineq(i)));
                    }
                }
            }
        }
        self.refresh_bound_rhs(qp)
    }

    /// The bounds' part of [`Constraints::refresh_rhs`].
    fn refresh_bound_rhs(&mut self, qp: &QpRef<'_>) -> Option<Built> {
        refresh_bounds(&mut self.list, &self.lower_id, self.any_lower, qp.lb, 1.0)?;
        refresh_bounds(&mut self.list, &self.upper_id, self.any_upper, qp.ub, -1.0)?;
        Some(Built::Ready)
    }

    /// The constraint of row `r` of `[A; G]` (normalised by [`Constraints::sync_rows`]) with rhs
    /// `sign * rhs * scale`; `None` for an all-zero row.
    fn constraint(&self, r: usize, rhs: f64, sign: f64, origin: Origin) -> Option<Constraint> {
        let (shape, scale) = shape_of(self.norms[r]?, r * self.n, sign)?;
        Some(Constraint {
            origin,
            shape,
            rhs: sign * rhs * scale,
            scale,
            stamp: self.epoch,
        })
    }

    fn push_unit(&mut self, index: usize, sign: f64, rhs: f64, origin: Origin) {
        self.list.push(Constraint {
            origin,
            shape: Shape::Unit { index, sign },
            rhs,
            scale: 1.0,
            stamp: self.epoch,
        });
    }

    /// Number of constraints in the list.
    pub(super) fn len(&self) -> usize {
        self.list.len()
    }

    /// Number of equality constraints (ids `0..n_eq`).
    pub(super) fn n_eq(&self) -> usize {
        self.n_eq
    }

    /// Constraint `id`.
    pub(super) fn get(&self, id: usize) -> Constraint {
        self.list[id]
    }

    /// The normal of constraint `id`.
    #[inline]
    pub(super) fn normal(&self, id: usize) -> Normal<'_> {
        match self.list[id].shape {
            Shape::Dense { offset, .. } => Normal::Dense(&self.rows[offset..offset + self.n]),
            Shape::Unit { index, sign } => Normal::Unit { index, sign },
        }
    }

    /// The two non-zero entries of constraint `id`'s normal when it has exactly two (then `n' x`
    /// is [`pair_dot`] of them, bit for bit the dense product).
    #[inline]
    pub(super) fn pair(&self, id: usize) -> Option<[usize; 2]> {
        match self.list[id].shape {
            Shape::Dense { pair, .. } => pair,
            Shape::Unit { .. } => None,
        }
    }

    /// The slack `n' x - b` of constraint `id` (negative when violated).
    #[inline(always)]
    pub(super) fn slack(&self, id: usize, x: &[f64]) -> f64 {
        self.normal(id).dot(x) - self.list[id].rhs
    }

    /// Whether `x` satisfies every constraint within `tol * (1 + |b|)`, and those marked in
    /// `equal` (indexed by id) also with equality to that tolerance (a NaN fails).
    pub(super) fn all_hold(&self, x: &[f64], tol: f64, equal: &[bool]) -> bool {
        let n = self.n;
        self.list.iter().zip(equal).all(|(c, &equal)| {
            let value = match c.shape {
                Shape::Dense {
                    offset,
                    pair: Some(pair),
                } => pair_dot(&self.rows[offset..offset + n], x, pair),
                Shape::Dense { offset, .. } => dot(&self.rows[offset..offset + n], x),
                Shape::Unit { index, sign } => sign * x[index],
            };
            let slack = value - c.rhs;
            // The violation to compare: `-slack`, or `|slack|` for a row held with equality.
            let violation = if equal { slack.abs() } else { -slack };
            violation <= tol * (1.0 + c.rhs.abs())
        })
    }

    /// The constraint id of `G` row `i`, if that row is in the list.
    pub(super) fn ineq_id(&self, i: usize) -> Option<usize> {
        self.ineq_id[i]
    }

    /// The constraint id of a variable's lower (`upper == false`) or upper bound, if finite.
    pub(super) fn bound_id(&self, i: usize, upper: bool) -> Option<usize> {
        if upper {
            self.upper_id[i]
        } else {
            self.lower_id[i]
        }
    }
}

/// The list shape and scale of a row normalised as `norm`, stored at `offset` in the normalised
/// rows, with the row's sign (`+1` for `A`, `-1` for `G`); `None` for an all-zero row.
fn shape_of(norm: RowNorm, offset: usize, sign: f64) -> Option<(Shape, f64)> {
    match norm {
        RowNorm::Zero => None,
        RowNorm::Unit {
            index,
            sign: s,
            scale,
        } => Some((
            Shape::Unit {
                index,
                sign: sign * s,
            },
            scale,
        )),
        RowNorm::Dense { scale, pair } => Some((Shape::Dense { offset, pair }, scale)),
    }
}

/// Rewrites the right-hand sides `sign * bound_i` of one side's bound constraints (`ids` per
/// variable, `any` when one of them is in the list); `None` when a bound's finiteness no longer
/// matches its presence in the list.
fn refresh_bounds(
    list: &mut [Constraint],
    ids: &[Option<usize>],
    any: bool,
    bounds: Option<&[f64]>,
    sign: f64,
) -> Option<()> {
    match bounds {
        None => (!any).then_some(()),
        Some(bounds) => {
            for (&id, &bound) in ids.iter().zip(bounds) {
                match id {
                    Some(id) if bound.is_finite() => list[id].rhs = sign * bound,
                    None if !bound.is_finite() => {}
                    _ => return None,
                }
            }
            Some(())
        }
    }
}

/// Normalises `sign * row` into `dst` when it has several non-zero entries; entries below
/// `f64::MIN_POSITIVE` (subnormal) count as zero: they carry no usable direction. `None` when an
/// entry is NaN or infinite (`dst` is then left unspecified).
fn normalise_into(row: &[f64], sign: f64, dst: &mut [f64]) -> Option<RowNorm> {
    // One branch-free pass, in pairs (two accumulators, as the kernels' dot): the count of usable
    // (normal, non-subnormal) entries and the sum of squares (a subnormal's square is 0).
    let usable = |v: f64| usize::from(v.abs() >= f64::MIN_POSITIVE);
    let (mut count, mut sq) = ([0_usize; 2], [0.0_f64; 2]);
    let mut pairs = row.chunks_exact(2);
    for p in &mut pairs {
        for k in 0..2 {
            count[k] += usable(p[k]);
            sq[k] += p[k] * p[k];
        }
    }
    let (mut nonzeros, mut sum_sq) = (count[0] + count[1], sq[0] + sq[1]);
    if let [v] = *pairs.remainder() {
        nonzeros += usable(v);
        sum_sq += v * v;
    }
    // A NaN or infinite entry makes the sum NaN or infinite (so may an overflow of finite ones).
    if !sum_sq.is_finite() && !row.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut pair = None;
    match nonzeros {
        0 => return Some(RowNorm::Zero),
        1 => {
            // The one usable entry (found, as `nonzeros == 1`).
            let last = (row.iter())
                .rposition(|v| v.abs() >= f64::MIN_POSITIVE)
                .unwrap_or(0);
            return Some(RowNorm::Unit {
                index: last,
                sign: row[last].signum(),
                scale: 1.0 / row[last].abs(),
            });
        }
        2 => {
            let mut usable_at =
                (row.iter().enumerate()).filter(|(_, v)| v.abs() >= f64::MIN_POSITIVE);
            if let (Some((a, _)), Some((b, _))) = (usable_at.next(), usable_at.next()) {
                pair = Some([a, b]);
            }
        }
        _ => {}
    }
    // A finite sum of squares of at least 1e-290 neither overflowed nor lost relative precision
    // to underflow (squares below f64::MIN_POSITIVE then weigh less than 1e-17 of it); otherwise
    // the norm is computed on the row divided by its largest entry.
    let norm = if sum_sq.is_finite() && sum_sq >= 1e-290 {
        sum_sq.sqrt()
    } else {
        let max_abs = row.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let inv_max = 1.0 / max_abs;
        max_abs
            * row
                .iter()
                .map(|v| (v * inv_max) * (v * inv_max))
                .sum::<f64>()
                .sqrt()
    };
    let scale = 1.0 / norm;
    let signed_scale = sign * scale;
    for (d, &v) in dst.iter_mut().zip(row) {
        *d = if v.abs() >= f64::MIN_POSITIVE {
            signed_scale * v
        } else {
            0.0
        };
    }
    Some(RowNorm::Dense { scale, pair })
}
