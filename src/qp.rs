//! Strictly convex quadratic programmes over a box, the small problems that both the teacher's
//! inverse kinematics and the reproduction's eq. 5 solve under the robot's joint and speed
//! limits.
//!
//! Minimise `f(q) = q^T A q / 2 - b^T q` subject to `lo_i <= q_i <= hi_i`, with `A` symmetric
//! positive definite and every box containing 0. Solved exactly by the primal active-set method
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., 2006, Algorithm 16.3) from the feasible
//! point q = 0: solve on the free components, step until a bound blocks and hold it there,
//! release a held component whose Lagrange multiplier has the wrong sign, until the KKT
//! conditions hold. With the dimension known at compile time every solve is a fixed-size
//! Cholesky factorisation: no allocation.
//!
//! A general QP solver (clarabel) would do the same in an interior-point iteration with setup
//! per call; here each problem has at most a handful of variables and is solved some 10^5 times
//! per cost map, and the active-set answer is the exact vertex-face optimum (tested against the
//! enumeration of every face).
//!
//! With general half-spaces `g^T q >= h` besides the box (the collision-aware reproduction's
//! clearance constraints), [`halfspace_qp`] hands the problem to clarabel (Goulart & Chen,
//! *Clarabel: An interior-point solver for conic programs with quadratic objectives*, 2024),
//! after trying the box alone: when the box's exact minimum already satisfies every
//! half-space, it is the answer, and the interior-point solve is skipped. From a feasible point
//! (q = 0 when the arm is clear where the step starts, the usual case; else one found by
//! alternating projections) the same primal active-set method over the box's rows and the
//! half-spaces together answers exactly, with no per-call setup: the sugar cost map, 2 x 10^5
//! such steps, took 6.7 s with clarabel for each and 1.6 s this way (BENCHES.md). Clarabel
//! remains the solver for every other case.

use nalgebra::{SMatrix, SVector};

/// A half-space `normal^T q >= offset` of a QP's feasible set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace<const N: usize> {
    /// Its inward normal g.
    pub normal: SVector<f64, N>,
    /// Its offset h: q is inside when `g^T q >= h`.
    pub offset: f64,
}

/// Why [`halfspace_qp`] has no answer.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum QpError {
    /// No point of the box satisfies every half-space (clarabel's certificate).
    #[error("the constraints leave no feasible point")]
    Infeasible,
    /// Clarabel stopped short of a solution (its status).
    #[error("the QP solver stopped: {0}")]
    Unsolved(String),
}

/// The minimiser of `q^T A q / 2 - b^T q` over the box `bounds` (as [`box_qp`]; infinite bounds
/// allowed) intersected with the half-spaces `halfspaces`, and whether a half-space is active
/// there (the box's own answer when none is needed).
pub fn halfspace_qp<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    bounds: &[[f64; 2]; N],
    halfspaces: &[HalfSpace<N>],
) -> Result<(SVector<f64, N>, bool), QpError> {
    let (q, _) = box_qp(a, b, bounds);
    let scale = |h: &HalfSpace<N>| 1e-12 * (1.0 + h.offset.abs() + h.normal.amax() * q.amax());
    if halfspaces
        .iter()
        .all(|h| h.normal.dot(&q) >= h.offset - scale(h))
    {
        return Ok((q, false));
    }
    // From a feasible point (0 when every half-space holds there, the current posture clear;
    // else one found by projecting onto the violated ones) the primal active-set method gives
    // the exact optimum in a few microseconds; clarabel takes the rest: no feasible point
    // found that way, or a degenerate working set.
    if let Some(start) = feasible_start(bounds, halfspaces)
        && let Some(q) = general_active_set(a, b, bounds, halfspaces, start)
    {
        return Ok((q, true));
    }
    interior_point(a, b, bounds, halfspaces).map(|q| (q, true))
}

/// A point of the box inside every half-space: 0 if it is one, else cyclic projections onto
/// the violated half-spaces, clamped into the box after each (von Neumann's alternating
/// projections; a few sweeps settle the usual case, a posture just inside one pair's safety
/// distance; where half-spaces meet at a narrow angle it converges slowly, and 8 sweeps left 9 %
/// of the sugar map's constrained steps to the interior-point solver, 100 leave 3 % (the map's
/// time 12 % less)). `None` when 100 sweeps do not find one.
fn feasible_start<const N: usize>(
    bounds: &[[f64; 2]; N],
    halfspaces: &[HalfSpace<N>],
) -> Option<SVector<f64, N>> {
    let mut q = SVector::<f64, N>::zeros();
    let clamp = |q: &mut SVector<f64, N>| {
        for i in 0..N {
            q[i] = q[i].clamp(bounds[i][0], bounds[i][1]);
        }
    };
    for _ in 0..100 {
        if halfspaces.iter().all(|h| h.normal.dot(&q) >= h.offset) {
            return Some(q);
        }
        for h in halfspaces {
            let gap = h.offset - h.normal.dot(&q);
            let norm2 = h.normal.norm_squared();
            if gap > 0.0 && norm2 > 0.0 {
                // A hair past the plane, so that rounding leaves the point inside.
                q += h.normal * (gap * (1.0 + 1e-9) / norm2);
                clamp(&mut q);
            }
        }
    }
    halfspaces
        .iter()
        .all(|h| h.normal.dot(&q) >= h.offset)
        .then_some(q)
}

/// Every constraint as a row `g^T q >= h`: each finite bound of the box (upper, then lower,
/// component by component), then the half-spaces.
fn all_rows<const N: usize>(
    bounds: &[[f64; 2]; N],
    halfspaces: &[HalfSpace<N>],
) -> Vec<HalfSpace<N>> {
    let mut rows = Vec::with_capacity(2 * N + halfspaces.len());
    for (i, [lo, hi]) in bounds.iter().enumerate() {
        let e = SVector::<f64, N>::from_fn(|r, _| f64::from(u8::from(r == i)));
        if hi.is_finite() {
            rows.push(HalfSpace {
                normal: -e,
                offset: -hi,
            });
        }
        if lo.is_finite() {
            rows.push(HalfSpace {
                normal: e,
                offset: *lo,
            });
        }
    }
    rows.extend_from_slice(halfspaces);
    rows
}

/// The primal active-set method (Nocedal & Wright, Algorithm 16.3) over general rows
/// `g^T q >= h`: the box's finite bounds and the half-spaces, from the feasible point `start`.
/// Each pass solves the equality-constrained problem on the working set by its KKT system;
/// `None` when that system is singular (linearly dependent working rows) or the passes run
/// out, for the caller to hand the problem to a general solver.
fn general_active_set<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    bounds: &[[f64; 2]; N],
    halfspaces: &[HalfSpace<N>],
    start: SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    use nalgebra::{DMatrix, DVector};
    let rows = all_rows(bounds, halfspaces);
    let scale = b.amax().max(a.amax()).max(f64::MIN_POSITIVE);
    let mut q = start;
    let mut working: Vec<usize> = Vec::with_capacity(N);
    for _ in 0..8 * (rows.len() + N) {
        // KKT of the working set: [A -G^T; G 0] [p; lambda] = [-(A q - b); 0].
        let w = working.len();
        let mut kkt = DMatrix::<f64>::zeros(N + w, N + w);
        kkt.view_mut((0, 0), (N, N)).copy_from(a);
        for (k, &r) in working.iter().enumerate() {
            for c in 0..N {
                kkt[(N + k, c)] = rows[r].normal[c];
                kkt[(c, N + k)] = -rows[r].normal[c];
            }
        }
        let gradient = a * q - b;
        let mut rhs = DVector::<f64>::zeros(N + w);
        for c in 0..N {
            rhs[c] = -gradient[c];
        }
        let solution = kkt.lu().solve(&rhs)?;
        let p = SVector::<f64, N>::from_fn(|i, _| solution[i]);
        if p.amax() <= 1e-13 * (1.0 + q.amax()) {
            // Stationary on the working set: optimal when every multiplier is >= 0, else
            // drop the most negative one.
            let worst = (0..w)
                .map(|k| (k, solution[N + k]))
                .filter(|(_, l)| *l < -1e-12 * scale)
                .min_by(|x, y| x.1.total_cmp(&y.1));
            match worst {
                None => return Some(q),
                Some((k, _)) => {
                    working.remove(k);
                }
            }
            continue;
        }
        // Step until the first row outside the working set blocks.
        let mut alpha = 1.0;
        let mut blocking = None;
        for (r, row) in rows.iter().enumerate() {
            if working.contains(&r) {
                continue;
            }
            let rate = row.normal.dot(&p);
            if rate < 0.0 {
                let s = ((row.offset - row.normal.dot(&q)) / rate).max(0.0);
                if s < alpha {
                    alpha = s;
                    blocking = Some(r);
                }
            }
        }
        q += p * alpha;
        if let Some(r) = blocking {
            if working.len() == N {
                return None;
            }
            working.push(r);
        }
    }
    None
}

/// Clarabel on the problem in its form: minimise `x^T P x / 2 + c^T x` subject to
/// `A x + s = d`, `s >= 0`, each row of A one bound or half-space written as `a^T x <= d`.
fn interior_point<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    bounds: &[[f64; 2]; N],
    halfspaces: &[HalfSpace<N>],
) -> Result<SVector<f64, N>, QpError> {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    };
    // P: the upper triangle of A, column by column.
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for c in 0..N {
        for r in 0..=c {
            rowval.push(r);
            nzval.push(a[(r, c)]);
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(N, N, colptr, rowval, nzval);
    let c: Vec<f64> = (-b).iter().copied().collect();
    // Each row g^T x >= h as -g^T x <= -h.
    let rows = all_rows(bounds, halfspaces);
    let m = rows.len();
    let dense: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| r.normal.iter().map(|v| -v).collect())
        .collect();
    let constraints = CscMatrix::from(dense.iter().map(|r| r.as_slice()));
    let d: Vec<f64> = rows.iter().map(|r| -r.offset).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| QpError::Unsolved(e.to_string()))?;
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&p, &c, &constraints, &d, &cones, settings)
        .map_err(|e| QpError::Unsolved(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Ok(SVector::from_iterator(solver.solution.x.iter().copied()))
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Err(QpError::Infeasible)
        }
        other => Err(QpError::Unsolved(format!("{other:?}"))),
    }
}

/// Which side of its box a component is held at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Lower,
    Upper,
}

/// The minimiser of `q^T A q / 2 - b^T q` over the box `bounds` (each `[lo, hi]` with
/// `lo <= 0 <= hi`), and which components end held at a bound.
pub fn box_qp<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    bounds: &[[f64; 2]; N],
) -> (SVector<f64, N>, [bool; N]) {
    let mut q = SVector::<f64, N>::zeros();
    let mut held: [Option<Side>; N] = [None; N];
    // Each pass holds one more component or releases one; a strictly convex QP over a box of N
    // components ends in far fewer passes than this cap.
    for _ in 0..16 * (N + 1) {
        let p = face_step(a, &(a * q - b), &held);
        // Step towards the face's minimiser until the first bound blocks.
        let mut alpha = 1.0;
        let mut blocking = None;
        for i in (0..N).filter(|&i| held[i].is_none()) {
            let [lo, hi] = bounds[i];
            if p[i] < 0.0 && q[i] + p[i] < lo {
                let s = (lo - q[i]) / p[i];
                if s < alpha {
                    alpha = s;
                    blocking = Some((i, Side::Lower));
                }
            } else if p[i] > 0.0 && q[i] + p[i] > hi {
                let s = (hi - q[i]) / p[i];
                if s < alpha {
                    alpha = s;
                    blocking = Some((i, Side::Upper));
                }
            }
        }
        q += p * alpha.max(0.0);
        if let Some((i, side)) = blocking {
            q[i] = match side {
                Side::Lower => bounds[i][0],
                Side::Upper => bounds[i][1],
            };
            held[i] = Some(side);
            continue;
        }
        // q minimises f on this face; release the held component whose multiplier is most
        // negative (f falls by moving it off its bound, into the box), if any.
        let g = a * q - b;
        let scale = b.amax().max(a.amax() * q.amax()).max(f64::MIN_POSITIVE);
        let release = (0..N)
            .filter_map(|i| {
                let multiplier = match held[i]? {
                    Side::Lower => g[i],
                    Side::Upper => -g[i],
                };
                (multiplier < -1e-12 * scale).then_some((i, multiplier))
            })
            .min_by(|x, y| x.1.total_cmp(&y.1));
        match release {
            Some((i, _)) => held[i] = None,
            None => break,
        }
    }
    (q, held.map(|h| h.is_some()))
}

/// The step p that minimises f(q + p) with the held components fixed (p_i = 0 there), given
/// the gradient `g = A q - b`: `A_ff p_f = -g_f`, solved as the full system with the held rows
/// and columns replaced by the identity.
fn face_step<const N: usize>(
    a: &SMatrix<f64, N, N>,
    g: &SVector<f64, N>,
    held: &[Option<Side>; N],
) -> SVector<f64, N> {
    let mut m = *a;
    let mut rhs = -g;
    for i in (0..N).filter(|&i| held[i].is_some()) {
        m.row_mut(i).fill(0.0);
        m.column_mut(i).fill(0.0);
        m[(i, i)] = 1.0;
        rhs[i] = 0.0;
    }
    // A is positive definite, so is m; should rounding say otherwise, a ridge of 1e-12 of its
    // scale restores it.
    let ridge = SMatrix::<f64, N, N>::identity() * (1e-12 * m.amax().max(f64::MIN_POSITIVE));
    match m.cholesky().or_else(|| (m + ridge).cholesky()) {
        Some(ch) => ch.solve(&rhs),
        None => SVector::zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Matrix4, Vector4};

    /// The exact minimum over the box by enumerating every face: each component free, at its
    /// lower or at its upper bound (3^N faces); the minimiser of each face whose free
    /// components lie inside the box is feasible, and the best of them is the minimum.
    fn enumerated_minimum<const N: usize>(
        a: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
        bounds: &[[f64; 2]; N],
    ) -> f64 {
        let objective = |q: &SVector<f64, N>| (q.transpose() * a * q)[0] / 2.0 - b.dot(q);
        let mut best = f64::INFINITY;
        for code in 0..3usize.pow(N as u32) {
            let side: [usize; N] = std::array::from_fn(|i| (code / 3usize.pow(i as u32)) % 3);
            let mut q = SVector::<f64, N>::from_fn(|i, _| match side[i] {
                1 => bounds[i][0],
                2 => bounds[i][1],
                _ => 0.0,
            });
            let free: Vec<usize> = (0..N).filter(|&i| side[i] == 0).collect();
            if !free.is_empty() {
                let n = free.len();
                let aff = DMatrix::from_fn(n, n, |r, c| a[(free[r], free[c])]);
                let rhs = DVector::from_fn(n, |r, _| {
                    b[free[r]]
                        - (0..N)
                            .filter(|&s| side[s] != 0)
                            .map(|s| a[(free[r], s)] * q[s])
                            .sum::<f64>()
                });
                let sol = aff.cholesky().unwrap().solve(&rhs);
                for (r, &i) in free.iter().enumerate() {
                    q[i] = sol[r];
                }
            }
            if (0..N).all(|i| q[i] >= bounds[i][0] - 1e-12 && q[i] <= bounds[i][1] + 1e-12) {
                best = best.min(objective(&q));
            }
        }
        best
    }

    /// A random strictly convex problem of size N: A = M M^T + ridge I, b, and a box around 0.
    fn random_problem<const N: usize>(
        m: &[f64],
        ridge: f64,
        bv: &[f64],
        lo: &[f64],
        hi: &[f64],
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>, [[f64; 2]; N]) {
        let m = SMatrix::<f64, N, N>::from_iterator(m.iter().copied());
        let a = m * m.transpose() + SMatrix::<f64, N, N>::identity() * ridge;
        let b = SVector::<f64, N>::from_iterator(bv.iter().copied());
        (a, b, std::array::from_fn(|i| [-lo[i], hi[i]]))
    }

    /// `box_qp` inside its box, holding only components at a bound, and at the enumerated
    /// minimum.
    fn check_box_qp<const N: usize>(
        a: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
        bounds: &[[f64; 2]; N],
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let (q, held) = box_qp(a, b, bounds);
        for i in 0..N {
            proptest::prop_assert!(q[i] >= bounds[i][0] - 1e-12 && q[i] <= bounds[i][1] + 1e-12);
            if held[i] {
                proptest::prop_assert!(q[i] == bounds[i][0] || q[i] == bounds[i][1]);
            }
        }
        let found = (q.transpose() * a * q)[0] / 2.0 - b.dot(&q);
        let best = enumerated_minimum(a, b, bounds);
        proptest::prop_assert!(
            found <= best + 1e-10 * (1.0 + best.abs()),
            "{found} > {best}"
        );
        Ok(())
    }

    /// From a feasible start (0 when every offset <= 0, else found by projection) the active
    /// set answers; clarabel, asked directly, must find the same minimum value, and both must
    /// be feasible. When clarabel finds the problem infeasible, no start is found.
    fn check_half_spaces<const N: usize>(
        a: &SMatrix<f64, N, N>,
        b: &SVector<f64, N>,
        bounds: &[[f64; 2]; N],
        hs: &[HalfSpace<N>],
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let f = |q: &SVector<f64, N>| (q.transpose() * a * q)[0] / 2.0 - b.dot(q);
        let start = feasible_start(bounds, hs);
        let ipm = match interior_point(a, b, bounds, hs) {
            Ok(q) => q,
            Err(QpError::Infeasible) => {
                proptest::prop_assert!(start.is_none());
                return Ok(());
            }
            Err(e) => return Err(proptest::test_runner::TestCaseError::fail(e.to_string())),
        };
        if let Some(x0) = start {
            for h in hs {
                proptest::prop_assert!(h.normal.dot(&x0) >= h.offset);
            }
        }
        let exact = start.and_then(|x0| general_active_set(a, b, bounds, hs, x0));
        for q in exact.iter().chain([&ipm]) {
            for i in 0..N {
                proptest::prop_assert!(q[i] >= bounds[i][0] - 1e-7 && q[i] <= bounds[i][1] + 1e-7);
            }
            for h in hs {
                proptest::prop_assert!(h.normal.dot(q) >= h.offset - 1e-7);
            }
        }
        // Degenerate working sets are allowed to decline (the caller then uses clarabel).
        if let Some(q) = exact {
            proptest::prop_assert!(
                (f(&q) - f(&ipm)).abs() <= 1e-6 * (1.0 + f(&ipm).abs()),
                "active set {} vs clarabel {}",
                f(&q),
                f(&ipm)
            );
        }
        Ok(())
    }

    fn half_spaces<const N: usize>(normals: &[f64], offsets: &[f64]) -> Vec<HalfSpace<N>> {
        (0..offsets.len())
            .map(|k| HalfSpace {
                normal: SVector::<f64, N>::from_fn(|i, _| normals[N * k + i]),
                offset: offsets[k],
            })
            .collect()
    }

    // The HOAP-2's arm size and the Panda's.
    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(500))]
        #[test]
        fn box_qp_is_the_exact_minimum_over_the_box_of_4(
            m in proptest::collection::vec(-1.0f64..1.0, 16),
            ridge in 0.01f64..1.0,
            bv in proptest::collection::vec(-2.0f64..2.0, 4),
            lo in proptest::collection::vec(0.0f64..0.5, 4),
            hi in proptest::collection::vec(0.0f64..0.5, 4),
        ) {
            let (a, b, bounds) = random_problem::<4>(&m, ridge, &bv, &lo, &hi);
            check_box_qp(&a, &b, &bounds)?;
        }

        #[test]
        fn box_qp_is_the_exact_minimum_over_the_box_of_7(
            m in proptest::collection::vec(-1.0f64..1.0, 49),
            ridge in 0.01f64..1.0,
            bv in proptest::collection::vec(-2.0f64..2.0, 7),
            lo in proptest::collection::vec(0.0f64..0.5, 7),
            hi in proptest::collection::vec(0.0f64..0.5, 7),
        ) {
            let (a, b, bounds) = random_problem::<7>(&m, ridge, &bv, &lo, &hi);
            check_box_qp(&a, &b, &bounds)?;
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(300))]
        #[test]
        fn the_active_set_and_clarabel_agree_on_half_spaces_of_4(
            m in proptest::collection::vec(-1.0f64..1.0, 16),
            ridge in 0.01f64..1.0,
            bv in proptest::collection::vec(-2.0f64..2.0, 4),
            lo in proptest::collection::vec(0.0f64..0.5, 4),
            hi in proptest::collection::vec(0.0f64..0.5, 4),
            normals in proptest::collection::vec(-1.0f64..1.0, 12),
            offsets in proptest::collection::vec(-0.3f64..0.15, 3),
        ) {
            let (a, b, bounds) = random_problem::<4>(&m, ridge, &bv, &lo, &hi);
            check_half_spaces(&a, &b, &bounds, &half_spaces::<4>(&normals, &offsets))?;
        }

        #[test]
        fn the_active_set_and_clarabel_agree_on_half_spaces_of_7(
            m in proptest::collection::vec(-1.0f64..1.0, 49),
            ridge in 0.01f64..1.0,
            bv in proptest::collection::vec(-2.0f64..2.0, 7),
            lo in proptest::collection::vec(0.0f64..0.5, 7),
            hi in proptest::collection::vec(0.0f64..0.5, 7),
            normals in proptest::collection::vec(-1.0f64..1.0, 28),
            offsets in proptest::collection::vec(-0.3f64..0.15, 4),
        ) {
            let (a, b, bounds) = random_problem::<7>(&m, ridge, &bv, &lo, &hi);
            check_half_spaces(&a, &b, &bounds, &half_spaces::<7>(&normals, &offsets))?;
        }
    }

    #[test]
    fn one_half_space_is_the_projection_onto_it() {
        // A = I, b = c: the minimum of |q - c|^2 / 2 over g^T q >= h is c moved along g by
        // (h - g^T c) / |g|^2 when c is outside; the box is wide.
        let c = Vector4::new(0.3, -0.2, 0.1, 0.05);
        let g = Vector4::new(-1.0, 0.5, 0.0, 2.0);
        let h = -0.05;
        let want = c + g * ((h - g.dot(&c)) / g.norm_squared());
        let wide = [[-5.0, 5.0]; 4];
        let hs = [HalfSpace {
            normal: g,
            offset: h,
        }];
        let (q, active) = halfspace_qp(&Matrix4::identity(), &c, &wide, &hs).unwrap();
        assert!(active);
        assert!((q - want).norm() < 1e-12, "{q} vs {want}");
        // The same from a start that violates it (h > 0): clarabel's answer, to its accuracy.
        let hs = [HalfSpace {
            normal: g,
            offset: 0.2,
        }];
        let want = c + g * ((0.2 - g.dot(&c)) / g.norm_squared());
        let (q, _) = halfspace_qp(&Matrix4::identity(), &c, &wide, &hs).unwrap();
        assert!((q - want).norm() < 1e-6, "{q} vs {want}");
    }

    #[test]
    fn an_inactive_half_space_leaves_the_box_answer() {
        let b = Vector4::new(2.0, -3.0, 0.25, -0.1);
        let bounds = [[-1.0, 1.0], [-0.5, 0.5], [-1.0, 1.0], [0.0, 1.0]];
        let hs = [HalfSpace {
            normal: Vector4::new(1.0, 0.0, 0.0, 0.0),
            offset: -0.5,
        }];
        let (q, active) = halfspace_qp(&Matrix4::identity(), &b, &bounds, &hs).unwrap();
        assert!(!active);
        assert_eq!(q, box_qp(&Matrix4::identity(), &b, &bounds).0);
    }

    #[test]
    fn contradicting_half_spaces_are_infeasible() {
        let e = Vector4::new(1.0, 0.0, 0.0, 0.0);
        let hs = [
            HalfSpace {
                normal: e,
                offset: 0.3,
            },
            HalfSpace {
                normal: -e,
                offset: 0.1,
            },
        ];
        let r = halfspace_qp(
            &Matrix4::identity(),
            &Vector4::zeros(),
            &[[-1.0, 1.0]; 4],
            &hs,
        );
        assert_eq!(r, Err(QpError::Infeasible));
    }

    #[test]
    fn inside_the_box_it_is_the_unconstrained_solution() {
        let a = Matrix4::new(
            4.0, 1.0, 0.0, 0.5, 1.0, 3.0, 0.2, 0.0, 0.0, 0.2, 2.0, 0.1, 0.5, 0.0, 0.1, 1.0,
        );
        let b = Vector4::new(0.1, -0.2, 0.05, 0.0);
        let (q, held) = box_qp(&a, &b, &[[-1.0, 1.0]; 4]);
        assert_eq!(held, [false; 4]);
        assert!((q - a.try_inverse().unwrap() * b).norm() < 1e-14);
    }

    #[test]
    fn a_separable_problem_clamps_each_component() {
        // A = I: the minimum is b clamped into the box, component by component.
        let b = Vector4::new(2.0, -3.0, 0.25, -0.1);
        let bounds = [[-1.0, 1.0], [-0.5, 0.5], [-1.0, 1.0], [0.0, 1.0]];
        let (q, held) = box_qp(&Matrix4::identity(), &b, &bounds);
        assert_eq!(q, Vector4::new(1.0, -0.5, 0.25, 0.0));
        assert_eq!(held, [true, true, false, true]);
    }

    #[test]
    fn a_held_component_is_released_when_its_multiplier_says_so() {
        // Coupled: the unconstrained minimum leaves the box in q0, and holding q0 at its bound
        // then pushes q1 out; the first hold is then wrong for the optimum, which the
        // enumeration confirms.
        let a = Matrix4::new(
            1.0, 0.9, 0.0, 0.0, 0.9, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        );
        let b = Vector4::new(1.0, -1.2, 0.0, 0.0);
        let bounds = [[-0.3, 0.3], [-0.3, 0.3], [-1.0, 1.0], [-1.0, 1.0]];
        let (q, _) = box_qp(&a, &b, &bounds);
        let f = (q.transpose() * a * q)[0] / 2.0 - b.dot(&q);
        assert!((f - enumerated_minimum(&a, &b, &bounds)).abs() < 1e-12);
    }
}
