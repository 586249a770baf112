//! The thesis' Examples 1 and 2, reproduced to the printed digits.

use flyby::math::{Quat, erf_spin_rational};
use flyby::path::Segment;
use glam::DVec3;

/// The table prints six decimals; a value matches when it rounds to them.
const PRINTED_6: f64 = 5e-7 + 1e-12;

struct Example {
    phi: [f64; 3],
    a1: [f64; 4],
    a2: [f64; 4],
    /// ω₁ numerator, t², t, 1, after dividing by the lead coefficient of |A|².
    num: [f64; 3],
    /// Denominator t³, t², t, 1 (monic quartic).
    den: [f64; 4],
    lead: f64,
    max_erf_spin: (f64, f64),
    roll_at_1: f64,
    min_distance: f64,
}

const A0: [f64; 4] = [0.0, 2.371387, 0.421694, 2.108471];

fn examples() -> [Example; 2] {
    [
        Example {
            phi: [0.0, 0.0, 0.0],
            a1: [0.0, 2.997778, 0.532738, 1.144431],
            a2: [0.0, 3.254254, 0.768225, 0.0],
            num: [-2.162398, 7.323350, 13.862346],
            den: [-0.951792, 15.828445, -10.827595, 55.429666],
            lead: 0.184864,
            max_erf_spin: (0.3232, 5e-5),
            roll_at_1: 0.30383,
            min_distance: 9.900,
        },
        Example {
            phi: [0.0, 0.0, 1.0],
            a1: [0.0, 2.534989, -0.798425, 0.656626],
            a2: [-2.738360, 1.758281, 0.415074, -0.646439],
            num: [-0.810670, 3.227985, -0.547300],
            den: [-0.932238, 0.887350, -0.889965, 0.715198],
            lead: 14.327430,
            max_erf_spin: (3.024, 5e-4),
            roll_at_1: 1.59018,
            min_distance: 6.142,
        },
    ]
}

fn assert_quat(q: Quat, printed: [f64; 4], what: &str) {
    let got = [q.w, q.v.x, q.v.y, q.v.z];
    for (g, p) in got.iter().zip(printed) {
        assert!((g - p).abs() < PRINTED_6, "{what}: got {got:?}, printed {printed:?}");
    }
}

fn segment(ex: &Example) -> Segment {
    Segment::new(DVec3::new(1.0, 2.0, 10.0), DVec3::new(10.0, 5.0, 0.0), ex.phi).unwrap()
}

#[test]
fn a_coefficients() {
    for ex in examples() {
        let s = segment(&ex);
        assert_quat(s.a.coeffs()[0], A0, "A0");
        assert_quat(s.a.coeffs()[1], ex.a1, "A1");
        assert_quat(s.a.coeffs()[2], ex.a2, "A2");
    }
}

#[test]
fn erf_spin_numerator_and_denominator() {
    for ex in examples() {
        let (num, den) = erf_spin_rational(&segment(&ex).a);
        let (num, den) = (num.to_monomial(), den.to_monomial());
        let lead = den[4];
        assert!((lead - ex.lead).abs() < PRINTED_6, "lead {lead}");
        // The t³ term of the numerator vanishes: scal(a i ā) = 0 for the lead a.
        assert!(num[3].abs() < 1e-12 * lead);
        for (k, printed) in ex.num.iter().enumerate() {
            let got = num[2 - k] / lead;
            assert!((got - printed).abs() < PRINTED_6, "numerator t^{}: {got}", 2 - k);
        }
        for (k, printed) in ex.den.iter().enumerate() {
            let got = den[3 - k] / lead;
            assert!((got - printed).abs() < PRINTED_6, "denominator t^{}: {got}", 3 - k);
        }
    }
}

#[test]
fn spin_maxima_roll_and_closest_approach() {
    for ex in examples() {
        let s = segment(&ex);
        let ts = (0..=10_000).map(|i| i as f64 / 10_000.0);
        let max_erf = ts.clone().map(|t| s.erf_spin(t).abs()).fold(0.0, f64::max);
        let max_rmdf = ts.map(|t| s.rmdf_spin(t).abs()).fold(0.0, f64::max);
        assert!(
            (max_erf - ex.max_erf_spin.0).abs() < ex.max_erf_spin.1,
            "max ERF spin {max_erf}"
        );
        assert!(max_rmdf < 1e-14, "max RMDF spin {max_rmdf}");

        let roll = s.rmdf(1.0).roll_to(&s.erf(1.0));
        assert!((roll - ex.roll_at_1).abs() < 5e-6, "roll {roll}");
        // Both frames start equal, so the roll at t = 1 is the integral of the ERF spin.
        let integral = quadrature::double_exponential::integrate(|t| s.erf_spin(t), 0.0, 1.0, 1e-12).integral;
        assert!((integral - roll).abs() < 1e-10, "∫ω₁ = {integral}, roll {roll}");

        let (_, d) = s.closest_approach();
        assert!((d - ex.min_distance).abs() < 5e-4, "closest {d}");
    }
}
