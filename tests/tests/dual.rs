//! The dual numbers of `generated::Dual` on the generated energies, against two identities of mechanics that
//! hold for every model: ∂T/∂q̇ = M(q) q̇ for the kinetic energy T = ½ q̇ᵀ M q̇, and ∂V/∂q = g(q) for the
//! potential energy of an open model (the paper's g is ∂V/∂q by definition). Along two random directions at
//! once: a dual's width multiplies the stack frame of the function it runs through, and the human's energies in
//! duals of all 37 directions overflow a test thread's 2 MiB stack in a debug build.

use dynamics_tests::{assert_matrix_close, SplitMix64};
use generated::{Dual, Number};
use nalgebra::{SVector, Vector2};

macro_rules! energy_test {
    ($m:ident { loops: $loops:tt, $($facts:tt)* }) => {
        #[test]
        fn $m() {
            use generated::$m as m;
            let mut rng = SplitMix64::new(29);
            for (set, p) in m::PARAMETER_SETS {
                let d = p.map(Dual::<f64, 2>::constant);
                for _ in 0..5 {
                    let q: SVector<f64, { m::NQ }> = rng.vector(-1.2, 1.2);
                    let qd: SVector<f64, { m::DOF }> = rng.vector(-2.0, 2.0);
                    let u: SVector<f64, { m::DOF }> = rng.vector(-1.2, 1.2);
                    let w: SVector<f64, { m::DOF }> = rng.vector(-2.0, 2.0);
                    let along = |x: &SVector<f64, { m::DOF }>, i: usize| Dual { re: x[i], eps: [u[i], w[i]] };
                    // ∂T/∂q̇ along u and w.
                    let qd_dual = SVector::from_fn(|i, _| along(&qd, i));
                    let t = m::kinetic_energy(&d, &q.map(Dual::constant), &qd_dual);
                    assert!((t.re - m::kinetic_energy(&p, &q, &qd)).abs() <= 1e-13 * (1.0 + t.re.abs()));
                    let mqd = m::mass_matrix(&p, &q) * qd;
                    let expected = Vector2::new(mqd.dot(&u), mqd.dot(&w));
                    assert_matrix_close(&Vector2::from(t.eps), &expected, 1e-12, &format!("{set}: dT/dqd"));
                    if !$loops {
                        // ∂V/∂q along u and w (an open model's coordinates are its independent ones).
                        let q_dual = SVector::<Dual<f64, 2>, { m::NQ }>::from_fn(|i, _| {
                            let mut d = Dual::constant(q[i]);
                            d.eps = [u.get(i).copied().unwrap_or(0.0), w.get(i).copied().unwrap_or(0.0)];
                            d
                        });
                        let v = m::potential_energy(&d, &q_dual);
                        let g = m::gravity(&p, &q);
                        let expected = Vector2::new(g.dot(&u), g.dot(&w));
                        assert_matrix_close(&Vector2::from(v.eps), &expected, 1e-12, &format!("{set}: dV/dq"));
                    }
                }
            }
        }
    };
}

/// A literal has no derivative, and a fused multiply-add has the product rule's.
#[test]
fn literals_and_multiply_adds() {
    let lit = <Dual<f64, 2> as Number>::lit(0.1);
    assert_eq!((lit.re, lit.eps), (0.1, [0.0, 0.0]));
    let (a, b, c) =
        (Dual { re: 3.0, eps: [1.0, 0.0] }, Dual { re: 0.5, eps: [0.0, 1.0] }, Dual { re: -1.0, eps: [2.0, 2.0] });
    let r = Number::fmuladd(a, b, c);
    assert_eq!((r.re, r.eps), (0.5, [2.5, 5.0]));
}

mod every_model_energies_differentiate_to_m_qd_and_g {
    use super::*;
    generated::for_each_model!(energy_test);
}
