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

use nalgebra::{SMatrix, SVector};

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
    /// lower or at its upper bound (3^4 faces); the minimiser of each face whose free
    /// components lie inside the box is feasible, and the best of them is the minimum.
    fn enumerated_minimum(a: &Matrix4<f64>, b: &Vector4<f64>, bounds: &[[f64; 2]; 4]) -> f64 {
        let objective = |q: &Vector4<f64>| (q.transpose() * a * q)[0] / 2.0 - b.dot(q);
        let mut best = f64::INFINITY;
        for code in 0..81 {
            let side: [usize; 4] = std::array::from_fn(|i| (code / 3usize.pow(i as u32)) % 3);
            let mut q = Vector4::from_fn(|i, _| match side[i] {
                1 => bounds[i][0],
                2 => bounds[i][1],
                _ => 0.0,
            });
            let free: Vec<usize> = (0..4).filter(|&i| side[i] == 0).collect();
            if !free.is_empty() {
                let n = free.len();
                let aff = DMatrix::from_fn(n, n, |r, c| a[(free[r], free[c])]);
                let rhs = DVector::from_fn(n, |r, _| {
                    b[free[r]]
                        - (0..4)
                            .filter(|&s| side[s] != 0)
                            .map(|s| a[(free[r], s)] * q[s])
                            .sum::<f64>()
                });
                let sol = aff.cholesky().unwrap().solve(&rhs);
                for (r, &i) in free.iter().enumerate() {
                    q[i] = sol[r];
                }
            }
            if (0..4).all(|i| q[i] >= bounds[i][0] - 1e-12 && q[i] <= bounds[i][1] + 1e-12) {
                best = best.min(objective(&q));
            }
        }
        best
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(500))]
        #[test]
        fn box_qp_is_the_exact_minimum_over_the_box(
            m in proptest::collection::vec(-1.0f64..1.0, 16),
            ridge in 0.01f64..1.0,
            bv in proptest::collection::vec(-2.0f64..2.0, 4),
            lo in proptest::collection::vec(0.0f64..0.5, 4),
            hi in proptest::collection::vec(0.0f64..0.5, 4),
        ) {
            let m = Matrix4::from_iterator(m.iter().copied());
            let a = m * m.transpose() + Matrix4::identity() * ridge;
            let b = Vector4::from_iterator(bv.iter().copied());
            let bounds: [[f64; 2]; 4] = std::array::from_fn(|i| [-lo[i], hi[i]]);
            let (q, held) = box_qp(&a, &b, &bounds);
            for i in 0..4 {
                proptest::prop_assert!(q[i] >= bounds[i][0] - 1e-12 && q[i] <= bounds[i][1] + 1e-12);
                if held[i] {
                    proptest::prop_assert!(q[i] == bounds[i][0] || q[i] == bounds[i][1]);
                }
            }
            let found = (q.transpose() * a * q)[0] / 2.0 - b.dot(&q);
            let best = enumerated_minimum(&a, &b, &bounds);
            proptest::prop_assert!(found <= best + 1e-10 * (1.0 + best.abs()), "{found} > {best}");
        }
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
