//! The one-call functions against the functions they combine, for every model at random states:
//! `mass_matrix_and_nonlinear_effects` gives M and h + g, and `mass_matrix_and_rhs` gives M and B τ − h − g, each to
//! 1e-12 of the size of its largest entry (the one-call programs share subexpressions and sum in other orders, so
//! they agree to rounding, not bit for bit).

use dynamics_tests::{assert_matrix_close, SplitMix64};
use nalgebra::SVector;

macro_rules! one_call_test {
    ($m:ident { $($facts:tt)* }) => {
        #[test]
        fn $m() {
            use generated::$m as m;
            let mut rng = SplitMix64::new(31);
            for (set, p) in m::PARAMETER_SETS {
                for _ in 0..5 {
                    let q: SVector<f64, { m::NQ }> = rng.vector(-1.2, 1.2);
                    let qd: SVector<f64, { m::DOF }> = rng.vector(-2.0, 2.0);
                    let tau: SVector<f64, { m::NU }> = rng.vector(-5.0, 5.0);
                    let mass = m::mass_matrix(&p, &q);
                    let (h, g) = (m::bias(&p, &q, &qd), m::gravity(&p, &q));
                    let (m1, nle) = m::mass_matrix_and_nonlinear_effects(&p, &q, &qd);
                    assert_matrix_close(&m1, &mass, 1e-12, &format!("{set}: M with h + g"));
                    assert_matrix_close(&nle, &(h + g), 1e-12, &format!("{set}: h + g"));
                    let (m2, rhs) = m::mass_matrix_and_rhs(&p, &q, &qd, &tau);
                    assert_matrix_close(&m2, &mass, 1e-12, &format!("{set}: M with B τ − h − g"));
                    let expected = m::input_matrix(&p, &q) * tau - h - g;
                    assert_matrix_close(&rhs, &expected, 1e-12, &format!("{set}: B τ − h − g"));
                }
            }
        }
    };
}

mod every_model_one_call_equals_its_parts {
    use super::*;
    generated::for_each_model!(one_call_test);
}
