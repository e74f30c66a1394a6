//! The independent check of every loop model: its cut-open tree (the same bodies with every coordinate independent,
//! `models/<name>_open.toml`) projected through the loops numerically must give the loop model's equations,
//!
//! ```text
//! M = Gᵀ M_tree G,   h = Gᵀ (M_tree γ + h_tree),   g = Gᵀ g_tree,   B = Gᵀ B_tree,
//! ```
//!
//! with G = ∂q/∂q_i and γ the velocity-product part of q̈ (q̈ = G q̈_i + γ). G and γ come from the four-bar's vector
//! loop written out here (the model files' constraint 2 l1 e1 = [dx, dy] + 2 l3 e3 + 2 l2 e2, differentiated by
//! hand), not from the generated closure; the tree's M, h, g and B come from the open model, which has no loop at
//! all. Agreement is required to 1e-12 of the largest entry at random assembled states, for every parameter set.

use core::f64::consts::{FRAC_PI_2, PI};

use dynamics_tests::{track_closure, SplitMix64};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// One four-bar of a model: the positions in q of its crank q1, coupler q2 and link-3 angle q3, and its lengths.
#[derive(Clone, Copy, Debug)]
struct FourBar {
    crank: usize,
    coupler: usize,
    rocker: usize,
    l1: f64,
    l2: f64,
    l3: f64,
}

/// G = ∂q/∂q_i (NQ × DOF) and γ (NQ) at an assembled q and independent rates qd, from the four-bars' vector loops:
/// Φ = 2 l1 [c1, s1] − [dx, dy] − 2 l3 [c3, s3] − 2 l2 [c2, s2]; Φ_q q̇ = 0 and Φ_q q̈ + Φ̇_q q̇ = 0.
fn projection<const NQ: usize, const DOF: usize>(
    bars: &[FourBar],
    independent: &[usize; DOF],
    q: &SVector<f64, NQ>,
    qd: &SVector<f64, DOF>,
) -> (SMatrix<f64, NQ, DOF>, SVector<f64, NQ>) {
    let mut g = SMatrix::<f64, NQ, DOF>::zeros();
    for (k, &i) in independent.iter().enumerate() {
        g[(i, k)] = 1.0;
    }
    let mut gamma = SVector::<f64, NQ>::zeros();
    for b in bars {
        let (q1, q2, q3) = (q[b.crank], q[b.coupler], q[b.rocker]);
        let d1 = Vector2::new(-q1.sin(), q1.cos()) * (2.0 * b.l1);
        let d2 = Vector2::new(q2.sin(), -q2.cos()) * (2.0 * b.l2);
        let d3 = Vector2::new(q3.sin(), -q3.cos()) * (2.0 * b.l3);
        let a = Matrix2::from_columns(&[d2, d3]);
        let inv = a.try_inverse().expect("the four-bar is singular at a random state");
        let k = independent.iter().position(|&i| i == b.crank).expect("the crank is independent");
        let ratios = -(inv * d1);
        g[(b.coupler, k)] = ratios[0];
        g[(b.rocker, k)] = ratios[1];
        let (w1, w2, w3) = (qd[k], ratios[0] * qd[k], ratios[1] * qd[k]);
        let quadratic = Vector2::new(-q1.cos(), -q1.sin()) * (2.0 * b.l1 * w1 * w1)
            + Vector2::new(q2.cos(), q2.sin()) * (2.0 * b.l2 * w2 * w2)
            + Vector2::new(q3.cos(), q3.sin()) * (2.0 * b.l3 * w3 * w3);
        let acc = -(inv * quadratic);
        gamma[b.coupler] = acc[0];
        gamma[b.rocker] = acc[1];
    }
    (g, gamma)
}

/// Panics unless every entry of `a` and `b` agrees to `tol` of the largest entry of either (at least 1).
fn assert_agree<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>, tol: f64, what: &str) {
    let scale = a.amax().max(b.amax()).max(1.0);
    let worst = (a - b).amax();
    assert!(
        worst <= tol * scale,
        "{what}: the loop model and the projected tree differ by {worst:e} (scale {scale:e})\nloop {a}\ntree {b}"
    );
}

/// Writes the projection test of one loop model against its cut-open tree.
macro_rules! projection_test {
    ($name:ident, $loop_model:ident, $open_model:ident, $bars:expr) => {
        #[test]
        fn $name() {
            use generated::$loop_model as lm;
            use generated::$open_model as om;
            let independent: [usize; lm::DOF] = core::array::from_fn(|k| {
                lm::COORDINATES.iter().position(|c| *c == lm::VELOCITIES[k]).expect("a velocity names a coordinate")
            });
            assert_eq!(lm::COORDINATES, om::COORDINATES, "the open model has the loop model's coordinates");
            assert_eq!(lm::INPUTS, om::INPUTS, "the open model has the loop model's inputs");
            // The home pose of the model files: every coupler at pi/2, everything else at 0.
            let mut home = SVector::<f64, { lm::NQ }>::zeros();
            for (set, (name, p)) in lm::PARAMETER_SETS.iter().enumerate() {
                let (open_name, po) = om::PARAMETER_SETS[set];
                assert_eq!(*name, open_name, "the parameter sets are in the same order");
                let bars: Vec<FourBar> = $bars(p);
                for b in &bars {
                    home[b.coupler] = FRAC_PI_2;
                }
                let mut rng = SplitMix64::new(0x10_0b5 + set as u64);
                let mut worst = 0.0f64;
                for _ in 0..40 {
                    let target = SVector::<f64, { lm::DOF }>::from_fn(|k, _| {
                        if bars.iter().any(|b| b.crank == independent[k]) {
                            rng.uniform(-PI, PI)
                        } else {
                            rng.uniform(-1.0, 1.0)
                        }
                    });
                    let q =
                        track_closure(&home, &independent, &target, 0.05, |qi, guess| lm::solve_closure(p, qi, guess))
                            .unwrap_or_else(|e| panic!("{name}: no assembly at {target:?}: {e}"));
                    let qd: SVector<f64, { lm::DOF }> = rng.vector(-3.0, 3.0);
                    let (g, gamma) = projection(&bars, &independent, &q, &qd);
                    let qd_full = g * qd;
                    let (m, h, grav) = lm::mass_matrix_bias_gravity(p, &q, &qd);
                    let (mt, ht, gt) = om::mass_matrix_bias_gravity(&po, &q, &qd_full);
                    let b = lm::input_matrix(p, &q);
                    let bt = om::input_matrix(&po, &q);
                    let gt_ = g.transpose();
                    assert_agree(&m, &(gt_ * mt * g), 1e-12, &format!("{name}: M at q = {q:?}"));
                    assert_agree(
                        &h,
                        &(gt_ * (mt * gamma + ht)),
                        1e-12,
                        &format!("{name}: h at q = {q:?}, qd = {qd:?}"),
                    );
                    assert_agree(&grav, &(gt_ * gt), 1e-12, &format!("{name}: g at q = {q:?}"));
                    assert_agree(&(h + grav), &(gt_ * (mt * gamma + ht + gt)), 1e-12, &format!("{name}: h + g"));
                    assert_agree(&b, &(gt_ * bt), 1e-12, &format!("{name}: B at q = {q:?}"));
                    worst = worst.max((m - gt_ * mt * g).amax()).max((h - gt_ * (mt * gamma + ht)).amax());
                }
                assert!(worst.is_finite(), "{name}: the comparison ran");
            }
        }
    };
}

projection_test!(
    exo_four_bar_is_its_open_tree_through_the_loop,
    exo_four_bar,
    exo_four_bar_open,
    |p: &generated::exo_four_bar::Params| {
        vec![FourBar { crank: 0, coupler: 1, rocker: 2, l1: p.l1, l2: p.l2, l3: p.l3 }]
    }
);

projection_test!(
    exo_four_bar_full_is_its_open_tree_through_the_loop,
    exo_four_bar_full,
    exo_four_bar_full_open,
    |p: &generated::exo_four_bar_full::Params| vec![FourBar {
        crank: 0,
        coupler: 1,
        rocker: 2,
        l1: p.l1,
        l2: p.l2,
        l3: p.l3
    }]
);

projection_test!(
    etmicae_is_its_open_tree_through_both_hip_loops,
    etmicae,
    etmicae_open,
    |p: &generated::etmicae::Params| {
        vec![
            FourBar { crank: 0, coupler: 1, rocker: 2, l1: p.l1, l2: p.l2, l3: p.l3 },
            FourBar { crank: 9, coupler: 10, rocker: 11, l1: p.l1, l2: p.l2, l3: p.l3 },
        ]
    }
);
