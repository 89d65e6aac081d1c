//! Verification of the analytical contact laws (`latchfem::contact_law`).
//!
//! Goal: Puttock-Thwaite Eq. (3)-(4), Hertz line contact and Johnson's
//! approach of centres evaluate to independently computed values; the
//! linearisation (secant, tangent), the inversion F(δ) and the back-solve of
//! the contact length behave as documented; the laws are dimensionally
//! consistent.
//!
//! Reference values: computed by hand with Python 3.11's `math` module in
//! double precision, directly from the printed formulas (not from this
//! crate), e.g. for Eq. (3):
//!
//! ```text
//! B = (1 - 0.22**2) / (math.pi * 169e9)
//! P = 5e-3 / 22.8e-6
//! d = 2*P*B*(1 + math.log(22.8e-6**2 / (P*B*40e-6)))
//! ```
//!
//! and the default length by bisecting F/δ(F; a) = 5.57e5 N/m in a over
//! [5 µm, 100 µm] for 200 iterations. Parameters: E = 169 GPa, ν = 0.22,
//! r = 40 µm, F = 5 mN, a = 22.8 µm unless stated.

use latchfem::contact_law::*;

const E_SI: f64 = 169e9;
const NU: f64 = 0.22;
const R: f64 = 40e-6;
const A: f64 = 22.8e-6;
const F_REF: f64 = 5e-3;

fn silicon() -> Elastic {
    Elastic::new(E_SI, NU).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn puttock_thwaite_matches_hand_computed_values() {
    let law = PuttockThwaite::new(silicon(), R, A).unwrap();
    // A handful of flops from the same inputs: agreement to a few ulp is
    // expected; 1e-14 relative leaves room for a different evaluation order.
    assert!(
        rel(law.b(), 1.7923295129733444e-12) < 1e-14,
        "B = {}",
        law.b()
    );
    let d = law.deflection(F_REF).unwrap();
    // One log and a few products: 1e-13 relative.
    assert!(rel(d, 8.966524071062659e-09) < 1e-13, "delta = {d:e}");
    assert!(
        rel(
            law.secant_stiffness(F_REF).unwrap(),
            F_REF / 8.966524071062659e-09
        ) < 1e-13
    );
    // Monotone range and maximum deflection, closed forms a^3/(B r) and 2a^2/r.
    assert!(rel(law.monotone_force_limit_n(), 165.32049372352583) < 1e-13);
    assert!(rel(law.max_deflection_m(), 2.5991999999999994e-05) < 1e-13);
    // delta(0) = 0 exactly (the limit of -P ln P).
    assert_eq!(law.deflection(0.0).unwrap(), 0.0);
}

#[test]
fn hertz_and_johnson_match_hand_computed_values() {
    let m = silicon();
    let p = F_REF / A;
    let b = hertz_half_width(p, R, R, &m, &m).unwrap();
    let p0 = hertz_peak_pressure(p, R, R, &m, &m).unwrap();
    let dj = johnson_approach_of_centres(p, R, R, &m, &m).unwrap();
    // Square roots and logs of the same inputs: 1e-13 relative.
    assert!(rel(b, 2.5077630438534256e-07) < 1e-13, "b = {b:e}");
    assert!(rel(p0, 556709692.11227) < 1e-13, "p0 = {p0:e}");
    assert!(rel(dj, 9.367858248594017e-09) < 1e-13, "delta_J = {dj:e}");
    // Two equivalent forms of p0 (Johnson 1985 4.2): 2P/(pi b) = sqrt(P E*/(pi R*)).
    let es = contact_modulus(&m, &m);
    let rs = relative_radius(R, R).unwrap();
    assert!(rel(p0, (p * es / (std::f64::consts::PI * rs)).sqrt()) < 1e-14);
    // The semi-elliptic pressure carries the load: integral of p = pi b p0 / 2 = P.
    assert!(rel(std::f64::consts::PI * b * p0 / 2.0, p) < 1e-14);
    // Identical-cylinder helper with P = F/a.
    let dj2 = johnson_identical_cylinders_deflection(F_REF, A, R, &m).unwrap();
    assert!(rel(dj2, dj) < 1e-15);
    // Zero load gives zero everything (no NaN from ln(0)).
    assert_eq!(hertz_half_width(0.0, R, R, &m, &m).unwrap(), 0.0);
    assert_eq!(hertz_peak_pressure(0.0, R, R, &m, &m).unwrap(), 0.0);
    assert_eq!(johnson_approach_of_centres(0.0, R, R, &m, &m).unwrap(), 0.0);
}

#[test]
fn default_length_reproduces_the_paper_contact_stiffness() {
    let law = default_puttock_thwaite().unwrap();
    // The brief says "about 22.8 um": the Python bisection gives 22.765 um.
    // The Rust root finder stops at 1e-14 relative in 1/a; the problem's
    // condition number |d ln a / d ln delta| is about 1.4 here, so 1e-12 is safe.
    assert!(
        rel(law.length_m(), 2.2765070067996974e-05) < 1e-12,
        "a = {:e}",
        law.length_m()
    );
    assert!((law.length_m() - 22.8e-6).abs() < 0.05e-6);
    // The secant at 5 mN reproduces k_c (root finder tolerance 1e-14, amplified
    // by the condition number and a division: 1e-12).
    let k = law.secant_stiffness(DEFAULT_REFERENCE_FORCE_N).unwrap();
    assert!(rel(k, PAPER_CONTACT_STIFFNESS_N_PER_M) < 1e-12, "k = {k:e}");
    let text = default_derivation_text().unwrap();
    assert!(text.contains("22.765"), "{text}");
}

#[test]
fn back_solved_length_reproduces_any_reachable_stiffness() {
    let m = silicon();
    for &k in &[2e5, 5.57e5, 1e6, 1e7] {
        for &f in &[1e-3, 5e-3, 1e-2] {
            let a = length_for_secant(k, f, R, &m).unwrap();
            let law = PuttockThwaite::new(m, R, a).unwrap();
            let ks = law.secant_stiffness(f).unwrap();
            // Same reasoning as above; larger k means a longer line and a
            // flatter delta(a), so allow 1e-11.
            assert!(rel(ks, k) < 1e-11, "k = {k:e}, F = {f:e}: got {ks:e}");
        }
    }
    // Below the minimum secant a_m/(6B) (1.2866e5 N/m at 5 mN, hand-computed)
    // no length works: a typed error, not a panic.
    match length_for_secant(1.2e5, F_REF, R, &m) {
        Err(ContactLawError::StiffnessUnreachable { min_stiffness, .. }) => {
            assert!(rel(min_stiffness, 128659.88693222328) < 1e-12)
        }
        other => panic!("expected StiffnessUnreachable, got {other:?}"),
    }
}

#[test]
fn inversion_round_trip_over_six_decades() {
    let law = PuttockThwaite::new(silicon(), R, A).unwrap();
    let mut f = 1e-7;
    while f < 10.0 {
        let d = law.deflection(f).unwrap();
        let back = law.force(d).unwrap();
        // The forward law has condition number |d ln delta / d ln F| close
        // to 1 (0.9-1.0 here), and the inversion stops at 1e-14 relative: 1e-12.
        assert!(rel(back, f) < 1e-12, "F = {f:e}: back {back:e}");
        // The saturating version used by the ODE agrees.
        let sat = law.force_saturating(d, None);
        assert!(rel(sat, f) < 1e-12);
        f *= 3.7;
    }
    assert_eq!(law.force(0.0).unwrap(), 0.0);
    // Beyond the monotone branch: typed errors.
    assert!(matches!(
        law.deflection(200.0),
        Err(ContactLawError::OutsideMonotoneRange { .. })
    ));
    assert!(matches!(
        law.force(3e-5),
        Err(ContactLawError::DeflectionOutOfRange { .. })
    ));
}

#[test]
fn tangent_matches_finite_difference() {
    let law = PuttockThwaite::new(silicon(), R, A).unwrap();
    let m = silicon();
    for &f in &[1e-4, 1e-3, 5e-3, 1e-2, 1.0] {
        // Central difference with h = 1e-4 F: truncation ~ h^2 |delta'''| / 6
        // which is ~1e-8 relative for this log law (delta''' ~ 2B/(a F^2)), and
        // round-off ~ eps delta / h ~ 1e-12 relative: tolerance 1e-7.
        let h = 1e-4 * f;
        let fd = (law.deflection(f + h).unwrap() - law.deflection(f - h).unwrap()) / (2.0 * h);
        let c = law.compliance(f).unwrap();
        assert!(rel(c, fd) < 1e-7, "F = {f:e}: {c:e} vs {fd:e}");
        let kt = law.tangent_stiffness(f).unwrap();
        assert!(rel(kt, 1.0 / fd) < 1e-7);
        // The tangent is stiffer than the secant on this concave-in-F law
        // (dδ/dF < δ/F because d²δ/dF² < 0 and δ(0) = 0).
        assert!(kt > law.secant_stiffness(f).unwrap());
        // Johnson's derivative, same step and tolerance.
        let p = f / A;
        let hp = 1e-4 * p;
        let jd = (johnson_approach_of_centres(p + hp, R, R, &m, &m).unwrap()
            - johnson_approach_of_centres(p - hp, R, R, &m, &m).unwrap())
            / (2.0 * hp);
        let ja = johnson_approach_derivative(p, R, R, &m, &m).unwrap();
        assert!(rel(ja, jd) < 1e-7, "P = {p:e}: {ja:e} vs {jd:e}");
    }
    // At F = 0 Eq. (3) is infinitely compliant (zero tangent stiffness).
    assert_eq!(law.tangent_stiffness(0.0).unwrap(), 0.0);
}

#[test]
fn stored_energy_is_the_integral_of_force() {
    let law = PuttockThwaite::new(silicon(), R, A).unwrap();
    let dmax = law.deflection(8e-3).unwrap();
    // Composite Simpson with 2000 panels on F(δ); F has an integrable
    // δ/ln(1/δ)-type behaviour at 0 only, so Simpson's error is dominated by
    // the first panel: about 1e-9 relative. Tolerance 1e-7.
    let n = 2000;
    let h = dmax / n as f64;
    let mut s = law.force(0.0).unwrap() + law.force(dmax).unwrap();
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += w * law.force(i as f64 * h).unwrap();
    }
    let numeric = s * h / 3.0;
    let closed = law.energy(dmax).unwrap();
    assert!(rel(closed, numeric) < 1e-7, "{closed:e} vs {numeric:e}");
    let cl = ContactLaw::PuttockThwaite(law);
    assert!(rel(cl.energy(dmax), closed) < 1e-12);
    assert_eq!(cl.energy(-1e-9), 0.0);
    assert_eq!(cl.force(-1e-9), 0.0);
}

#[test]
fn laws_are_dimensionally_consistent() {
    // Scale every length by s at fixed modulus: forces scale by s^2 (F ~ E L^2),
    // P = F/a by s, and every deflection/half-width by s; p0 is invariant.
    // Pure rescaling only changes rounding: 1e-13 relative.
    let m = silicon();
    let s = 7.3;
    let law1 = PuttockThwaite::new(m, R, A).unwrap();
    let law2 = PuttockThwaite::new(m, s * R, s * A).unwrap();
    let d1 = law1.deflection(F_REF).unwrap();
    let d2 = law2.deflection(s * s * F_REF).unwrap();
    assert!(rel(d2, s * d1) < 1e-13);
    let p = F_REF / A;
    let b1 = hertz_half_width(p, R, R, &m, &m).unwrap();
    let b2 = hertz_half_width(s * p, s * R, s * R, &m, &m).unwrap();
    assert!(rel(b2, s * b1) < 1e-13);
    let q1 = hertz_peak_pressure(p, R, R, &m, &m).unwrap();
    let q2 = hertz_peak_pressure(s * p, s * R, s * R, &m, &m).unwrap();
    assert!(rel(q2, q1) < 1e-13);
    let j1 = johnson_approach_of_centres(p, R, R, &m, &m).unwrap();
    let j2 = johnson_approach_of_centres(s * p, s * R, s * R, &m, &m).unwrap();
    assert!(rel(j2, s * j1) < 1e-13);
    // Orders of magnitude at 5 mN: b of a quarter micron, b/r < 1% (Hertz's
    // half-space assumption holds), deflections of about 9 nm, and Eq. (3)
    // within 10% of Johnson's plane-strain value.
    assert!(b1 > 0.2e-6 && b1 < 0.3e-6 && b1 / R < 0.01);
    assert!(d1 > 8e-9 && d1 < 1e-8);
    assert!(rel(d1, j1) < 0.1);
}

#[test]
fn bad_parameters_are_typed_errors() {
    let bad_nu = Elastic::new(E_SI, 0.5).unwrap_err();
    assert!(bad_nu.to_string().contains("poisson_ratio"), "{bad_nu}");
    assert!(bad_nu.to_string().contains("(-1, 0.5)"));
    let bad_e = Elastic::new(-1.0, NU).unwrap_err();
    assert!(bad_e.to_string().contains("youngs_modulus_pa"));
    assert!(PuttockThwaite::new(silicon(), 0.0, A).is_err());
    assert!(PuttockThwaite::new(silicon(), R, f64::NAN).is_err());
    let law = PuttockThwaite::new(silicon(), R, A).unwrap();
    assert!(law.deflection(-1e-3).is_err());
    assert!(law.secant_stiffness(0.0).is_err());
    assert!(ContactLaw::linear(-5.0).is_err());
}

/// A synthetic FEM-like table (force N, deflection m) sampled from Eq. (3)
/// at the Fig. 9 forces.
fn synthetic_table(pt: &PuttockThwaite) -> Vec<(f64, f64)> {
    [0.1e-3, 0.5e-3, 1e-3, 2e-3, 3e-3, 5e-3, 7.5e-3, 10e-3]
        .iter()
        .map(|&f| (f, pt.deflection(f).unwrap()))
        .collect()
}

#[test]
fn tabulated_law_interpolates_integrates_and_reads_csv() {
    let pt = PuttockThwaite::new(silicon(), R, A).unwrap();
    let pairs = synthetic_table(&pt);
    let table = TabulatedLaw::from_pairs(&pairs, "synthetic").unwrap();
    assert_eq!(table.forces_n()[0], 0.0);
    for &(f, d) in &pairs {
        // Table nodes are reproduced up to one interpolation rounding.
        assert!(rel(table.force(d), f) < 1e-14);
        assert!(rel(table.deflection(f), d) < 1e-14);
    }
    assert!(
        rel(
            table.secant_stiffness(5e-3).unwrap(),
            pt.secant_stiffness(5e-3).unwrap()
        ) < 1e-14
    );
    // Between nodes the chord of the concave δ(F) (convex F(δ)) lies above the
    // force curve: F_table(δ) >= F_PT(δ).
    let dmid = 0.5 * (pairs[4].1 + pairs[5].1);
    assert!(table.force(dmid) >= pt.force(dmid).unwrap());
    // Extrapolation continues the last segment.
    let (f6, d6) = pairs[6];
    let (f7, d7) = pairs[7];
    let slope = (f7 - f6) / (d7 - d6);
    assert!(rel(table.force(2.0 * d7), f7 + slope * d7) < 1e-13);
    // A linear table stores exactly 1/2 k d^2 (trapezoid rule is exact).
    let k = 5.57e5;
    let lin = TabulatedLaw::from_pairs(&[(1e-3, 1e-3 / k), (4e-3, 4e-3 / k)], "lin").unwrap();
    let d = 3e-3 / k;
    assert!(rel(lin.energy(d), 0.5 * k * d * d) < 1e-13);

    // CSV with the FEM study's columns (plus others, in another order).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig9.csv");
    let mut text = String::from("deflection_pt_m,force_N,deflection_fem_m\n");
    for &(f, d) in &pairs {
        text.push_str(&format!("{:e},{:e},{:e}\n", 0.0, f, d));
    }
    std::fs::write(&path, text).unwrap();
    let read = TabulatedLaw::from_csv(&path).unwrap();
    for &(f, d) in &pairs {
        // `{:e}` prints the shortest round-tripping representation.
        assert!(rel(read.force(d), f) < 1e-14);
    }
    // Missing column, non-monotone data, non-numbers: typed errors.
    std::fs::write(&path, "force_N,other\n1e-3,2\n").unwrap();
    let e = TabulatedLaw::from_csv(&path).unwrap_err();
    assert!(e.to_string().contains("deflection_fem_m"), "{e}");
    std::fs::write(&path, "force_N,deflection_fem_m\n1e-3,2e-9\n2e-3,1e-9\n").unwrap();
    assert!(matches!(
        TabulatedLaw::from_csv(&path),
        Err(ContactLawError::Table { .. })
    ));
    std::fs::write(&path, "force_N,deflection_fem_m\n1e-3,abc\n").unwrap();
    assert!(TabulatedLaw::from_csv(&path)
        .unwrap_err()
        .to_string()
        .contains("abc"));
    assert!(TabulatedLaw::from_csv(&dir.path().join("missing.csv")).is_err());
}

/// Goal: `ContactLaw::tangent` (used by the quasi-static latch balance) is
/// dF/dδ for each law: k_c for the linear law, the inverse compliance of
/// Eq. (3) at F(δ), the segment slope of a table; zero without contact.
#[test]
fn contact_law_tangent_is_the_force_derivative() {
    let pt = PuttockThwaite::new(silicon(), R, A).unwrap();
    let pairs = synthetic_table(&pt);
    let laws = [
        ContactLaw::paper_linear(),
        ContactLaw::PuttockThwaite(pt),
        ContactLaw::Tabulated(TabulatedLaw::from_pairs(&pairs, "synthetic").unwrap()),
    ];
    // Eq. (3) saturates at its maximum deflection δ*: slope 0 from there on
    // (and no ±∞ from the vanishing logarithm at δ* itself).
    let dstar = pt.max_deflection_m();
    assert_eq!(laws[1].tangent(dstar), 0.0);
    assert_eq!(laws[1].tangent(1.01 * dstar), 0.0);
    assert!(laws[1].tangent(0.99 * dstar).is_finite());
    for law in &laws {
        assert_eq!(law.tangent(0.0), 0.0);
        assert_eq!(law.tangent(-1e-9), 0.0);
        for &f in &[1.5e-3, 4e-3, 8e-3] {
            let d = pt.deflection(f).unwrap();
            // Central difference, h = 1e-5 δ, at forces between table nodes
            // (so both points lie in one segment, the nodes being >= 10% of
            // δ apart), truncation ~1e-10 relative for
            // Eq. (3) (see `tangent_matches_finite_difference`), round-off
            // ~eps/1e-5 = 2e-11: tolerance 1e-7.
            let h = 1e-5 * d;
            let fd = (law.force(d + h) - law.force(d - h)) / (2.0 * h);
            assert!(
                rel(law.tangent(d), fd) < 1e-7,
                "{}: {:e} vs {fd:e} at {d:e} m",
                law.kind(),
                law.tangent(d)
            );
        }
    }
}
