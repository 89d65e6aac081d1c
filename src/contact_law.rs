//! Analytical contact laws for two parallel elastic cylinders (line contact),
//! their linearisation, inversion, and the tabulated laws that the FEM study
//! produces.
//!
//! Everything is in SI units: forces in N, lengths in m, moduli in Pa, force
//! per unit length in N/m, stiffnesses in N/m, energies in J.
//!
//! Laws provided:
//!
//! * [`PuttockThwaite`]: the paper's Eq. (3)-(4), total approach of two
//!   identical cylinders of finite contact length `a`,
//!   δ = 2PB[1 + ln(a²/(P B r))], B = (1 − ν²)/(πE), P = F/a.
//! * [`hertz_half_width`] and [`hertz_peak_pressure`]: Hertz line contact of
//!   two parallel cylinders (Johnson 1985, §4.2).
//! * [`johnson_approach_of_centres`]: approach of the axes of two cylinders in
//!   plane strain (Johnson 1985, §5.6, Eq. 5.36).
//! * [`TabulatedLaw`]: a piecewise-linear F(δ) read from a table such as the
//!   FEM `fig9.csv` (columns `force_N`, `deflection_fem_m`).
//!
//! and the linearisation tools of the verification study: the secant
//! stiffness through (0, 0) at a reference force (the paper uses 5 mN), the
//! tangent stiffness dF/dδ, the inversion F(δ) of a law given as δ(F)
//! ([`invert_monotone`]), and the back-solve of the contact length `a` that
//! makes the Eq. (3) secant equal a prescribed k_c ([`length_for_secant`]).
//!
//! The paper (Section 3) gives neither E, ν nor the contact length. The
//! defaults here are E = 169 GPa, ν = 0.22 (silicon), r = 40 µm (Table 1),
//! and the length `a` back-solved so that Eq. (3)'s secant at 5 mN equals the
//! paper's k_c = 5.57e5 N/m, which gives a ≈ 22.8 µm; [`default_derivation_text`]
//! prints that derivation.
//!
//! # Example
//!
//! ```
//! use latchfem::contact_law::{default_puttock_thwaite, DEFAULT_REFERENCE_FORCE_N};
//!
//! let law = default_puttock_thwaite().unwrap();
//! // The back-solved length reproduces the paper's linear contact stiffness.
//! let k = law.secant_stiffness(DEFAULT_REFERENCE_FORCE_N).unwrap();
//! assert!((k - 5.57e5).abs() < 1e-6 * 5.57e5);
//! // Round trip force -> deflection -> force.
//! let d = law.deflection(2e-3).unwrap();
//! let f = law.force(d).unwrap();
//! assert!((f - 2e-3).abs() < 1e-12);
//! ```

use std::f64::consts::PI;
use std::path::Path;

/// Young's modulus used by default, Pa (silicon; the paper gives none).
pub const DEFAULT_YOUNGS_MODULUS_PA: f64 = 169e9;
/// Poisson's ratio used by default, dimensionless (silicon; the paper gives none).
pub const DEFAULT_POISSON_RATIO: f64 = 0.22;
/// Radius of both contact surfaces, m (Table 1: r = 40 µm).
pub const DEFAULT_RADIUS_M: f64 = 40e-6;
/// The paper's linear contact stiffness k_c, N/m (Table 1).
pub const PAPER_CONTACT_STIFFNESS_N_PER_M: f64 = 5.57e5;
/// Reference force of the paper's linearisation, N (Section 4: 5 mN).
pub const DEFAULT_REFERENCE_FORCE_N: f64 = 5e-3;

/// Errors of the analytical contact laws. Every variant names the offending
/// quantity and, where it applies, the expected range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContactLawError {
    /// A parameter outside its physical range.
    #[error("{name} = {value:e} is invalid; it must be {expected}")]
    InvalidParameter {
        /// Parameter name, with its unit.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A force beyond the range in which Eq. (3) increases with the force.
    #[error(
        "force {force_n:e} N is outside the monotone range of Puttock-Thwaite Eq. (3): \
         it must be in [0, a^3/(B r)] = [0, {limit_n:e}] N"
    )]
    OutsideMonotoneRange {
        /// The rejected force, N.
        force_n: f64,
        /// Largest force for which dδ/dF ≥ 0, N.
        limit_n: f64,
    },
    /// A deflection that the law cannot produce (beyond its maximum).
    #[error("deflection {deflection_m:e} m is invalid; it must be in [0, {max_m:e}] m")]
    DeflectionOutOfRange {
        /// The rejected deflection, m.
        deflection_m: f64,
        /// Largest deflection the law produces on its monotone branch, m.
        max_m: f64,
    },
    /// A stiffness no contact length can reach with Eq. (3).
    #[error(
        "k_c = {stiffness:e} N/m cannot be reached by Eq. (3) at F = {force_n:e} N: \
         it must exceed the minimum secant {min_stiffness:e} N/m"
    )]
    StiffnessUnreachable {
        /// Requested secant stiffness, N/m.
        stiffness: f64,
        /// Reference force, N.
        force_n: f64,
        /// Smallest secant the law can have at this force (over all lengths), N/m.
        min_stiffness: f64,
    },
    /// The bracketing root finder did not converge.
    #[error("{what}: root finding did not converge in {iterations} iterations")]
    NoConvergence {
        /// What was being solved.
        what: &'static str,
        /// Iterations spent.
        iterations: usize,
    },
    /// A bad contact-law table.
    #[error("contact-law table {source_name}: {reason}")]
    Table {
        /// File name or other description of the table's origin.
        source_name: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, ContactLawError>;

fn check_positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ContactLawError::InvalidParameter {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}

fn check_non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ContactLawError::InvalidParameter {
            name,
            value,
            expected: "finite and >= 0",
        })
    }
}

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν, dimensionless, in (−1, 0.5).
    pub poisson_ratio: f64,
}

impl Elastic {
    /// Checks E > 0 (Pa) and −1 < ν < 0.5.
    pub fn new(youngs_modulus_pa: f64, poisson_ratio: f64) -> Result<Self> {
        check_positive("youngs_modulus_pa (Pa)", youngs_modulus_pa)?;
        if !(poisson_ratio.is_finite() && poisson_ratio > -1.0 && poisson_ratio < 0.5) {
            return Err(ContactLawError::InvalidParameter {
                name: "poisson_ratio",
                value: poisson_ratio,
                expected: "in (-1, 0.5)",
            });
        }
        Ok(Self {
            youngs_modulus_pa,
            poisson_ratio,
        })
    }

    /// The default silicon: E = 169 GPa, ν = 0.22.
    pub fn silicon() -> Self {
        Self {
            youngs_modulus_pa: DEFAULT_YOUNGS_MODULUS_PA,
            poisson_ratio: DEFAULT_POISSON_RATIO,
        }
    }

    /// Plane-strain compliance (1 − ν²)/E, 1/Pa.
    pub fn plane_strain_compliance(&self) -> f64 {
        (1.0 - self.poisson_ratio * self.poisson_ratio) / self.youngs_modulus_pa
    }

    /// Puttock-Thwaite's material parameter, Eq. (4): B = (1 − ν²)/(πE), 1/Pa (= m²/N).
    pub fn puttock_thwaite_b(&self) -> f64 {
        self.plane_strain_compliance() / PI
    }
}

/// Contact modulus E* of two bodies, Pa:
/// 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂ (Johnson 1985, Eq. 4.22 notation,
/// used by the line-contact formulas of §4.2).
pub fn contact_modulus(body1: &Elastic, body2: &Elastic) -> f64 {
    1.0 / (body1.plane_strain_compliance() + body2.plane_strain_compliance())
}

/// Relative radius R* of two convex cylinders, m: 1/R* = 1/r₁ + 1/r₂.
/// Both radii in m, > 0 (convex surfaces).
pub fn relative_radius(r1_m: f64, r2_m: f64) -> Result<f64> {
    check_positive("r1_m (m)", r1_m)?;
    check_positive("r2_m (m)", r2_m)?;
    Ok(r1_m * r2_m / (r1_m + r2_m))
}

/// Hertz contact half-width b of two parallel cylinders, m.
///
/// Source: K. L. Johnson, *Contact Mechanics*, Cambridge University Press,
/// 1985, §4.2 (two-dimensional contact of cylinders), b² = 4PR*/(πE*).
///
/// Arguments: `load_per_length_n_per_m` P (N/m, ≥ 0), the radii `r1_m`,
/// `r2_m` (m), the two materials (E in Pa).
///
/// Assumptions: frictionless, linear-elastic, isotropic bodies; b ≪ R*
/// (each body treated as an elastic half-space); plane strain, i.e. the
/// contact length is long compared with b so that end effects are ignored.
pub fn hertz_half_width(
    load_per_length_n_per_m: f64,
    r1_m: f64,
    r2_m: f64,
    body1: &Elastic,
    body2: &Elastic,
) -> Result<f64> {
    check_non_negative("load_per_length_n_per_m (N/m)", load_per_length_n_per_m)?;
    let rs = relative_radius(r1_m, r2_m)?;
    let es = contact_modulus(body1, body2);
    Ok((4.0 * load_per_length_n_per_m * rs / (PI * es)).sqrt())
}

/// Hertz peak contact pressure p₀ of two parallel cylinders, Pa.
///
/// Source: Johnson 1985, §4.2: p(x) = p₀ √(1 − x²/b²) with p₀ = 2P/(πb)
/// = (P E*/(π R*))^½.
///
/// Arguments and assumptions as for [`hertz_half_width`]. At P = 0 the
/// pressure is 0.
pub fn hertz_peak_pressure(
    load_per_length_n_per_m: f64,
    r1_m: f64,
    r2_m: f64,
    body1: &Elastic,
    body2: &Elastic,
) -> Result<f64> {
    let b = hertz_half_width(load_per_length_n_per_m, r1_m, r2_m, body1, body2)?;
    if b == 0.0 {
        return Ok(0.0);
    }
    Ok(2.0 * load_per_length_n_per_m / (PI * b))
}

/// Approach of the centres (axes) of two parallel cylinders pressed together
/// in plane strain, m.
///
/// Source: Johnson 1985, §5.6, Eq. (5.36):
///
/// ```text
/// δ = P(1 − ν₁²)/(πE₁) · (2 ln(4r₁/b) − 1) + P(1 − ν₂²)/(πE₂) · (2 ln(4r₂/b) − 1)
/// ```
///
/// with b the Hertz half-width of [`hertz_half_width`].
///
/// Arguments: P (N/m, ≥ 0), radii r₁, r₂ (m), materials (E in Pa).
///
/// Assumptions: Hertz pressure at the contact; each cylinder is a
/// two-dimensional disc in plane strain, held in equilibrium by an equal and
/// opposite load; δ is the change of the distance between the two **axes**,
/// i.e. the reference point of each body sits a depth rᵢ below the initial
/// contact line. For the half-cylinders of the Fig. 9 FEM scene the loaded
/// flat face passes through the axis, so this is the matching reference
/// (the FEM loads the face by a uniform traction, not at the axis, which
/// is one reason the two need not agree exactly). No end effects: the
/// contact length plays no role, unlike Eq. (3).
///
/// The formula is increasing in P while b < 4rᵢ/e for both bodies (far
/// beyond the loads of interest: b would be of the order of the radius).
pub fn johnson_approach_of_centres(
    load_per_length_n_per_m: f64,
    r1_m: f64,
    r2_m: f64,
    body1: &Elastic,
    body2: &Elastic,
) -> Result<f64> {
    let b = hertz_half_width(load_per_length_n_per_m, r1_m, r2_m, body1, body2)?;
    if b == 0.0 {
        return Ok(0.0);
    }
    let p = load_per_length_n_per_m;
    let term = |ri: f64, m: &Elastic| p * m.puttock_thwaite_b() * (2.0 * (4.0 * ri / b).ln() - 1.0);
    Ok(term(r1_m, body1) + term(r2_m, body2))
}

/// dδ/dP of [`johnson_approach_of_centres`], m²/N (since b ∝ √P,
/// d(2 ln(4r/b))/dP = −1/P, giving Σ Bᵢ(2 ln(4rᵢ/b) − 2)).
pub fn johnson_approach_derivative(
    load_per_length_n_per_m: f64,
    r1_m: f64,
    r2_m: f64,
    body1: &Elastic,
    body2: &Elastic,
) -> Result<f64> {
    let b = hertz_half_width(load_per_length_n_per_m, r1_m, r2_m, body1, body2)?;
    if b == 0.0 {
        return Ok(f64::INFINITY);
    }
    let term = |ri: f64, m: &Elastic| m.puttock_thwaite_b() * (2.0 * (4.0 * ri / b).ln() - 2.0);
    Ok(term(r1_m, body1) + term(r2_m, body2))
}

/// Johnson's Eq. (5.36) for two identical cylinders (radius `radius_m`, m)
/// over a contact length `length_m` (m): δ(F) with P = F/a. `force_n` in N.
pub fn johnson_identical_cylinders_deflection(
    force_n: f64,
    length_m: f64,
    radius_m: f64,
    material: &Elastic,
) -> Result<f64> {
    check_non_negative("force_n (N)", force_n)?;
    check_positive("length_m (m)", length_m)?;
    johnson_approach_of_centres(force_n / length_m, radius_m, radius_m, material, material)
}

/// Puttock-Thwaite's force-deflection law for two identical cylinders, the
/// paper's Eq. (3)-(4).
///
/// Source: M. J. Puttock and E. G. Thwaite, *Elastic compression of spheres
/// and cylinders at point and line contact*, National Standards Laboratory
/// Technical Paper No. 25, CSIRO, Melbourne, 1969; quoted as Eq. (3) of the
/// seed paper:
///
/// ```text
/// δ = 2PB [1 + ln(a²/(P B r))],   B = (1 − ν²)/(πE),   P = F/a
/// ```
///
/// δ: total approach of the two cylinders (m); F: total force (N); a: full
/// axial length of the contact line (m); r: radius of both cylinders (m).
///
/// Assumptions (the paper's list): smooth surfaces, isotropic linear
/// elasticity, no yield, no friction; identical cylinders; uniform load
/// along the length.
///
/// Monotonicity: dδ/dP = 2B ln(a²/(P B r)), so δ increases with F only for
/// F < F* = a³/(B r) (≈ 165 N for the default scene, far beyond the mN
/// forces of the latch); at F* the deflection reaches its maximum
/// δ* = 2a²/r. Beyond F* the law is meaningless and every method here
/// returns [`ContactLawError::OutsideMonotoneRange`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PuttockThwaite {
    material: Elastic,
    radius_m: f64,
    length_m: f64,
    /// Secant stiffness at a small force, N/m: a first guess for F(δ).
    secant_hint_n_per_m: f64,
}

impl PuttockThwaite {
    /// Builds the law: `material` (E in Pa), cylinder radius `radius_m` (m,
    /// > 0) and full axial contact length `length_m` (m, > 0).
    pub fn new(material: Elastic, radius_m: f64, length_m: f64) -> Result<Self> {
        let material = Elastic::new(material.youngs_modulus_pa, material.poisson_ratio)?;
        check_positive("radius_m (m)", radius_m)?;
        check_positive("length_m (m)", length_m)?;
        let mut law = Self {
            material,
            radius_m,
            length_m,
            secant_hint_n_per_m: f64::NAN,
        };
        // Secant at 1 mN (or 1% of F* for tiny scenes): since Eq. (3)'s
        // secant varies only logarithmically with F, F ≈ k_hint δ starts
        // Newton within a few per cent of the root.
        let f_hint = (1e-3f64).min(0.01 * law.monotone_force_limit_n());
        law.secant_hint_n_per_m = f_hint / law.deflection_unchecked(f_hint);
        Ok(law)
    }

    /// The material.
    pub fn material(&self) -> Elastic {
        self.material
    }
    /// Cylinder radius r, m.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }
    /// Axial contact length a, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }
    /// B of Eq. (4), 1/Pa.
    pub fn b(&self) -> f64 {
        self.material.puttock_thwaite_b()
    }

    /// Largest force of the monotone branch, F* = a³/(B r), N.
    pub fn monotone_force_limit_n(&self) -> f64 {
        self.length_m.powi(3) / (self.b() * self.radius_m)
    }

    /// Largest deflection of the monotone branch, δ* = 2a²/r, m.
    pub fn max_deflection_m(&self) -> f64 {
        2.0 * self.length_m * self.length_m / self.radius_m
    }

    fn check_force(&self, force_n: f64) -> Result<f64> {
        check_non_negative("force_n (N)", force_n)?;
        let limit = self.monotone_force_limit_n();
        if force_n > limit {
            return Err(ContactLawError::OutsideMonotoneRange {
                force_n,
                limit_n: limit,
            });
        }
        Ok(force_n)
    }

    /// δ(F) of Eq. (3), m, for a total force `force_n` in N (0 ≤ F ≤ F*).
    pub fn deflection(&self, force_n: f64) -> Result<f64> {
        let f = self.check_force(force_n)?;
        Ok(self.deflection_unchecked(f))
    }

    fn deflection_unchecked(&self, force_n: f64) -> f64 {
        if force_n <= 0.0 {
            return 0.0;
        }
        let p = force_n / self.length_m;
        let pb = p * self.b();
        2.0 * pb * (1.0 + (self.length_m * self.length_m / (pb * self.radius_m)).ln())
    }

    /// Compliance dδ/dF of Eq. (3), m/N: (2B/a) ln(a²/(P B r)). Infinite at F = 0.
    pub fn compliance(&self, force_n: f64) -> Result<f64> {
        let f = self.check_force(force_n)?;
        Ok(self.compliance_unchecked(f))
    }

    fn compliance_unchecked(&self, force_n: f64) -> f64 {
        if force_n <= 0.0 {
            return f64::INFINITY;
        }
        let pb = force_n / self.length_m * self.b();
        2.0 * self.b() / self.length_m * (self.length_m * self.length_m / (pb * self.radius_m)).ln()
    }

    /// Tangent stiffness dF/dδ at force `force_n` (N), N/m. Zero at F = 0
    /// (the logarithm makes Eq. (3) infinitely compliant there) and infinite
    /// at F = F*.
    pub fn tangent_stiffness(&self, force_n: f64) -> Result<f64> {
        Ok(1.0 / self.compliance(force_n)?)
    }

    /// Secant stiffness through (0, 0) at the reference force `force_n`
    /// (N, > 0): F/δ(F), N/m. The paper's linearisation uses 5 mN.
    pub fn secant_stiffness(&self, force_n: f64) -> Result<f64> {
        check_positive("reference force (N)", force_n)?;
        Ok(force_n / self.deflection(force_n)?)
    }

    /// Inversion F(δ) of Eq. (3), N, for a deflection `deflection_m` in
    /// [0, δ*] (m). Safeguarded Newton on the monotone branch (see
    /// [`invert_monotone`]); relative accuracy about 1e-14.
    pub fn force(&self, deflection_m: f64) -> Result<f64> {
        check_non_negative("deflection_m (m)", deflection_m)?;
        let max = self.max_deflection_m();
        if deflection_m > max {
            return Err(ContactLawError::DeflectionOutOfRange {
                deflection_m,
                max_m: max,
            });
        }
        if deflection_m == 0.0 {
            return Ok(0.0);
        }
        let limit = self.monotone_force_limit_n();
        invert_monotone(
            |f| (self.deflection_unchecked(f), self.compliance_unchecked(f)),
            deflection_m,
            0.0,
            limit,
            None,
            "Puttock-Thwaite F(delta)",
        )
    }

    /// Strain energy stored at deflection δ, ∫₀^δ F dδ', J. Closed form from
    /// integrating by parts: U = Fδ − ∫₀^F δ(F') dF' with
    /// ∫₀^F δ dF' = (B F²/a)[3/2 + ln(a³/(B r F))].
    pub fn energy(&self, deflection_m: f64) -> Result<f64> {
        let f = self.force(deflection_m)?;
        Ok(self.energy_at_force(f, deflection_m))
    }

    fn energy_at_force(&self, force_n: f64, deflection_m: f64) -> f64 {
        if force_n <= 0.0 {
            return 0.0;
        }
        let c = self.length_m.powi(3) / (self.b() * self.radius_m);
        let complementary =
            self.b() * force_n * force_n / self.length_m * (1.5 + (c / force_n).ln());
        force_n * deflection_m - complementary
    }

    /// Force (N) and stored energy (J) at a deflection (m), saturating at
    /// the end of the monotone branch (δ > δ* gives F*, a state the latch
    /// model never reaches: δ* is tens of µm). Used in ODE right-hand sides,
    /// where an error cannot be returned. `guess_n` (N) speeds up Newton.
    pub fn force_saturating(&self, deflection_m: f64, guess_n: Option<f64>) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        let max = self.max_deflection_m();
        if deflection_m >= max {
            return self.monotone_force_limit_n();
        }
        invert_monotone(
            |f| (self.deflection_unchecked(f), self.compliance_unchecked(f)),
            deflection_m,
            0.0,
            self.monotone_force_limit_n(),
            guess_n,
            "Puttock-Thwaite F(delta)",
        )
        .unwrap_or(f64::NAN)
    }

    /// Stored energy, J, saturating like [`Self::force_saturating`].
    pub fn energy_saturating(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        let f = self.force_saturating(deflection_m, None);
        self.energy_at_force(f, deflection_m.min(self.max_deflection_m()))
    }
}

/// Solves δ(F) = `target` for F in [`lo`, `hi`] where δ increases with F on
/// that interval. `law(F)` returns (δ(F), dδ/dF). Safeguarded Newton: a
/// Newton step that leaves the current bracket is replaced by a bisection
/// (geometric when the bracket is positive, since forces span decades).
/// `guess` is an optional starting point. Converges when the bracket or the
/// step is below 1e-14 relative, or the residual is zero.
///
/// Returns [`ContactLawError::DeflectionOutOfRange`] if `target` lies
/// outside [δ(lo), δ(hi)].
pub fn invert_monotone<L>(
    law: L,
    target: f64,
    lo: f64,
    hi: f64,
    guess: Option<f64>,
    what: &'static str,
) -> Result<f64>
where
    L: Fn(f64) -> (f64, f64),
{
    const MAX_ITER: usize = 200;
    const RTOL: f64 = 1e-14;
    let (mut a, mut b) = (lo, hi);
    let (da, _) = law(a);
    let (db, _) = law(b);
    if !(target >= da && target <= db) {
        return Err(ContactLawError::DeflectionOutOfRange {
            deflection_m: target,
            max_m: db,
        });
    }
    if target == da {
        return Ok(a);
    }
    if target == db {
        return Ok(b);
    }
    let mut x = match guess {
        Some(g) if g > a && g < b => g,
        _ => {
            if a > 0.0 {
                (a * b).sqrt()
            } else {
                // Linear interpolation from the upper end, clamped inside.
                (b * target / db).clamp(b * 1e-12, 0.5 * b)
            }
        }
    };
    for _ in 0..MAX_ITER {
        let (d, dd) = law(x);
        let r = d - target;
        if r == 0.0 {
            return Ok(x);
        }
        if r < 0.0 {
            a = x;
        } else {
            b = x;
        }
        let newton = x - r / dd;
        let next = if dd.is_finite() && dd > 0.0 && newton > a && newton < b {
            newton
        } else if a > 0.0 {
            (a * b).sqrt()
        } else {
            0.5 * (a + b).max(b * 1e-300)
        };
        let step = (next - x).abs();
        x = next;
        if step <= RTOL * x.abs() || (b - a) <= RTOL * b.abs() {
            return Ok(x);
        }
    }
    Err(ContactLawError::NoConvergence {
        what,
        iterations: MAX_ITER,
    })
}

/// Back-solves the axial contact length a (m) for which Eq. (3)'s secant
/// through (0, 0) at `reference_force_n` (N) equals `stiffness_n_per_m` (N/m),
/// for identical cylinders of radius `radius_m` (m) and the given material.
///
/// At fixed F, δ(a) = (2FB/a)[1 + ln(a³/(F B r))] rises from 0 to its
/// maximum 6FB/a_m at a_m = (e² F B r)^⅓ and then decreases towards 0. The
/// physical root is on the decreasing branch a > a_m (the longer the line,
/// the stiffer); it exists iff k_c > a_m/(6B), the smallest secant Eq. (3)
/// can have at this force (about 1.3e5 N/m at 5 mN for the default
/// material). On that branch the force is also inside Eq. (3)'s monotone
/// range (F < a³/(B r) ⇔ a > a_m e^(−2/3)).
pub fn length_for_secant(
    stiffness_n_per_m: f64,
    reference_force_n: f64,
    radius_m: f64,
    material: &Elastic,
) -> Result<f64> {
    check_positive("stiffness_n_per_m (N/m)", stiffness_n_per_m)?;
    check_positive("reference_force_n (N)", reference_force_n)?;
    check_positive("radius_m (m)", radius_m)?;
    let material = Elastic::new(material.youngs_modulus_pa, material.poisson_ratio)?;
    let f = reference_force_n;
    let bm = material.puttock_thwaite_b();
    let a_m = (std::f64::consts::E.powi(2) * f * bm * radius_m).cbrt();
    let min_k = a_m / (6.0 * bm);
    if stiffness_n_per_m <= min_k {
        return Err(ContactLawError::StiffnessUnreachable {
            stiffness: stiffness_n_per_m,
            force_n: f,
            min_stiffness: min_k,
        });
    }
    let target = f / stiffness_n_per_m;
    // Work in s = 1/a on the decreasing branch: δ is then increasing in s.
    // δ(s) = 2FBs[1 + ln(1/(s³ F B r))], dδ/ds = 2FB[1 + ln(1/(s³FBr))] − 6FB.
    let law = |s: f64| {
        let ln_term = (1.0 / (s * s * s * f * bm * radius_m)).ln();
        let d = 2.0 * f * bm * s * (1.0 + ln_term);
        let dd = 2.0 * f * bm * (1.0 + ln_term) - 6.0 * f * bm;
        (d, dd)
    };
    // Upper bracket in a: grow until δ(a) < target (δ → 0 as a → ∞).
    let mut a_hi = 2.0 * a_m;
    let mut iterations = 0;
    while law(1.0 / a_hi).0 > target {
        a_hi *= 2.0;
        iterations += 1;
        if iterations > 200 {
            return Err(ContactLawError::NoConvergence {
                what: "contact length bracket",
                iterations,
            });
        }
    }
    let s = invert_monotone(
        law,
        target,
        1.0 / a_hi,
        1.0 / a_m,
        None,
        "contact length for k_c",
    )?;
    Ok(1.0 / s)
}

/// The default Eq. (3) scene: silicon (E = 169 GPa, ν = 0.22), r = 40 µm, and
/// the length back-solved so that the secant at 5 mN is 5.57e5 N/m.
pub fn default_puttock_thwaite() -> Result<PuttockThwaite> {
    let material = Elastic::silicon();
    let a = length_for_secant(
        PAPER_CONTACT_STIFFNESS_N_PER_M,
        DEFAULT_REFERENCE_FORCE_N,
        DEFAULT_RADIUS_M,
        &material,
    )?;
    PuttockThwaite::new(material, DEFAULT_RADIUS_M, a)
}

/// A human-readable derivation of the default scene for a report: inputs,
/// B, the back-solved length, the check that the secant reproduces k_c, and
/// the Hertz/Johnson values at the reference force for comparison.
pub fn derivation_text(
    material: &Elastic,
    radius_m: f64,
    stiffness_n_per_m: f64,
    reference_force_n: f64,
) -> Result<String> {
    use std::fmt::Write;
    let a = length_for_secant(stiffness_n_per_m, reference_force_n, radius_m, material)?;
    let law = PuttockThwaite::new(*material, radius_m, a)?;
    let d = law.deflection(reference_force_n)?;
    let k = reference_force_n / d;
    let p = reference_force_n / a;
    let b_hertz = hertz_half_width(p, radius_m, radius_m, material, material)?;
    let p0 = hertz_peak_pressure(p, radius_m, radius_m, material, material)?;
    let dj = johnson_approach_of_centres(p, radius_m, radius_m, material, material)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Default contact scene (the paper gives no E, nu or length):"
    );
    let _ = writeln!(
        s,
        "  E = {:.4e} Pa, nu = {}, r = {:.3e} m",
        material.youngs_modulus_pa, material.poisson_ratio, radius_m
    );
    let _ = writeln!(
        s,
        "  B = (1 - nu^2)/(pi E) = {:.6e} 1/Pa            (Eq. 4)",
        material.puttock_thwaite_b()
    );
    let _ = writeln!(
        s,
        "  target: secant F/delta at F = {:.3e} N equal to k_c = {:.4e} N/m,",
        reference_force_n, stiffness_n_per_m
    );
    let _ = writeln!(
        s,
        "          i.e. delta = F/k_c = {:.6e} m",
        reference_force_n / stiffness_n_per_m
    );
    let _ = writeln!(
        s,
        "  solve 2 (F/a) B [1 + ln(a^3/(F B r))] = F/k_c for a (decreasing branch):"
    );
    let _ = writeln!(s, "  a = {:.6e} m  ({:.3} um)", a, a * 1e6);
    let _ = writeln!(
        s,
        "  check: P = F/a = {:.4} N/m, delta(F) = {:.6e} m, F/delta = {:.6e} N/m",
        p, d, k
    );
    let _ = writeln!(
        s,
        "  Eq. (3) monotone for F < a^3/(B r) = {:.3e} N",
        law.monotone_force_limit_n()
    );
    let _ = writeln!(
        s,
        "  at F: Hertz half-width b = {:.4e} m, peak pressure p0 = {:.4e} Pa (Johnson 1985, 4.2)",
        b_hertz, p0
    );
    let _ = writeln!(
        s,
        "        Johnson approach of centres = {:.6e} m, secant {:.4e} N/m (Johnson 1985, Eq. 5.36)",
        dj,
        reference_force_n / dj
    );
    Ok(s)
}

/// [`derivation_text`] for the defaults (silicon, r = 40 µm, k_c = 5.57e5 N/m, 5 mN).
pub fn default_derivation_text() -> Result<String> {
    derivation_text(
        &Elastic::silicon(),
        DEFAULT_RADIUS_M,
        PAPER_CONTACT_STIFFNESS_N_PER_M,
        DEFAULT_REFERENCE_FORCE_N,
    )
}

/// A tabulated force-deflection law F(δ), piecewise linear between the
/// table points, through (0, 0).
///
/// Beyond the last point it extrapolates with the slope of the last
/// segment (the table's own stiffness trend; state it when results depend
/// on it). Typical source: the FEM `fig9.csv` of the Fig. 9 study, with
/// columns `force_N` and `deflection_fem_m`.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedLaw {
    /// Deflections, m, strictly increasing, starting at 0.
    deflection_m: Vec<f64>,
    /// Forces, N, strictly increasing, starting at 0.
    force_n: Vec<f64>,
    /// Cumulative energy at each point, J.
    energy_j: Vec<f64>,
}

impl TabulatedLaw {
    /// Builds the law from (force N, deflection m) pairs, in any order. The
    /// point (0, 0) is added if absent. Forces and deflections must be finite
    /// and ≥ 0, and deflection must strictly increase with force.
    pub fn from_pairs(pairs: &[(f64, f64)], source_name: &str) -> Result<Self> {
        let err = |reason: String| ContactLawError::Table {
            source_name: source_name.to_string(),
            reason,
        };
        let mut pts: Vec<(f64, f64)> = Vec::with_capacity(pairs.len() + 1);
        for (i, &(f, d)) in pairs.iter().enumerate() {
            if !(f.is_finite() && d.is_finite() && f >= 0.0 && d >= 0.0) {
                return Err(err(format!(
                    "row {}: force {f:e} N and deflection {d:e} m must be finite and >= 0",
                    i + 1
                )));
            }
            pts.push((f, d));
        }
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        if pts.first().is_none_or(|p| p.0 > 0.0) {
            pts.insert(0, (0.0, 0.0));
        }
        if pts[0].1 != 0.0 {
            return Err(err(format!(
                "the zero-force row has deflection {:e} m; it must be 0",
                pts[0].1
            )));
        }
        if pts.len() < 2 {
            return Err(err("needs at least one row with a positive force".into()));
        }
        for w in pts.windows(2) {
            if !(w[1].0 > w[0].0 && w[1].1 > w[0].1) {
                return Err(err(format!(
                    "deflection must strictly increase with force; rows (F = {:e} N, d = {:e} m) and \
                     (F = {:e} N, d = {:e} m) violate it",
                    w[0].0, w[0].1, w[1].0, w[1].1
                )));
            }
        }
        let force_n: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let deflection_m: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let mut energy_j = vec![0.0; pts.len()];
        for i in 1..pts.len() {
            energy_j[i] = energy_j[i - 1]
                + 0.5 * (force_n[i] + force_n[i - 1]) * (deflection_m[i] - deflection_m[i - 1]);
        }
        Ok(Self {
            deflection_m,
            force_n,
            energy_j,
        })
    }

    /// Reads a CSV with a header containing the columns `force_N` (N) and
    /// `deflection_fem_m` (m); other columns are ignored.
    pub fn from_csv(path: &Path) -> Result<Self> {
        Self::from_csv_columns(path, "force_N", "deflection_fem_m")
    }

    /// Reads a CSV using the named force (N) and deflection (m) columns.
    pub fn from_csv_columns(
        path: &Path,
        force_column: &str,
        deflection_column: &str,
    ) -> Result<Self> {
        let name = path.display().to_string();
        let err = |reason: String| ContactLawError::Table {
            source_name: name.clone(),
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(|e| err(format!("cannot open: {e}")))?;
        let headers = reader
            .headers()
            .map_err(|e| err(format!("cannot read the header: {e}")))?
            .clone();
        let find = |col: &str| {
            headers.iter().position(|h| h == col).ok_or_else(|| {
                err(format!(
                    "missing column `{col}` (found: {})",
                    headers.iter().collect::<Vec<_>>().join(", ")
                ))
            })
        };
        let fi = find(force_column)?;
        let di = find(deflection_column)?;
        let mut pairs = Vec::new();
        for (row, rec) in reader.records().enumerate() {
            let rec = rec.map_err(|e| err(format!("row {}: {e}", row + 1)))?;
            let parse = |i: usize, col: &str| -> Result<f64> {
                let s = rec.get(i).unwrap_or("");
                s.parse::<f64>().map_err(|_| {
                    err(format!(
                        "row {}: `{s}` in column `{col}` is not a number",
                        row + 1
                    ))
                })
            };
            pairs.push((parse(fi, force_column)?, parse(di, deflection_column)?));
        }
        Self::from_pairs(&pairs, &name)
    }

    /// Table deflections, m (first is 0).
    pub fn deflections_m(&self) -> &[f64] {
        &self.deflection_m
    }
    /// Table forces, N (first is 0).
    pub fn forces_n(&self) -> &[f64] {
        &self.force_n
    }

    fn segment(&self, deflection_m: f64) -> usize {
        // Index i of the segment [d_i, d_{i+1}] containing the deflection,
        // the last segment for extrapolation.
        let n = self.deflection_m.len();
        match self
            .deflection_m
            .binary_search_by(|d| d.total_cmp(&deflection_m))
        {
            Ok(i) => i.min(n - 2),
            Err(i) => i.saturating_sub(1).min(n - 2),
        }
    }

    /// F(δ), N, for δ in m (0 for δ ≤ 0).
    pub fn force(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        let i = self.segment(deflection_m);
        let (d0, d1) = (self.deflection_m[i], self.deflection_m[i + 1]);
        let (f0, f1) = (self.force_n[i], self.force_n[i + 1]);
        f0 + (f1 - f0) * (deflection_m - d0) / (d1 - d0)
    }

    /// Tangent dF/dδ, N/m: the slope of the segment containing δ (the
    /// law is piecewise linear; at a node, the segment above it).
    pub fn tangent(&self, deflection_m: f64) -> f64 {
        let i = self.segment(deflection_m.max(0.0));
        let (d0, d1) = (self.deflection_m[i], self.deflection_m[i + 1]);
        (self.force_n[i + 1] - self.force_n[i]) / (d1 - d0)
    }

    /// Stored energy ∫₀^δ F dδ', J (exact for the piecewise-linear law).
    pub fn energy(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        let i = self.segment(deflection_m);
        let f = self.force(deflection_m);
        self.energy_j[i] + 0.5 * (self.force_n[i] + f) * (deflection_m - self.deflection_m[i])
    }

    /// Inverse δ(F), m, for a force in N (linear extrapolation beyond the
    /// table, like [`Self::force`]).
    pub fn deflection(&self, force_n: f64) -> f64 {
        if force_n <= 0.0 {
            return 0.0;
        }
        let n = self.force_n.len();
        let i = match self.force_n.binary_search_by(|f| f.total_cmp(&force_n)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i.saturating_sub(1).min(n - 2),
        };
        let (d0, d1) = (self.deflection_m[i], self.deflection_m[i + 1]);
        let (f0, f1) = (self.force_n[i], self.force_n[i + 1]);
        d0 + (d1 - d0) * (force_n - f0) / (f1 - f0)
    }

    /// Secant stiffness F/δ(F) at a reference force (N), N/m.
    pub fn secant_stiffness(&self, force_n: f64) -> Result<f64> {
        check_positive("reference force (N)", force_n)?;
        Ok(force_n / self.deflection(force_n))
    }
}

/// A contact force law F(δ) for the dynamic latch model: the contact force
/// between the mass and one latch as a function of the contact deformation
/// δ (m), with no tensile force (F = 0 for δ ≤ 0).
#[derive(Debug, Clone, PartialEq)]
pub enum ContactLaw {
    /// F = k_c δ, k_c in N/m (the paper's choice, 5.57e5 N/m).
    Linear {
        /// Contact stiffness k_c, N/m.
        stiffness_n_per_m: f64,
    },
    /// Eq. (3) inverted.
    PuttockThwaite(PuttockThwaite),
    /// A tabulated F(δ), e.g. the FEM result.
    Tabulated(TabulatedLaw),
}

impl ContactLaw {
    /// The paper's linear law with k_c = 5.57e5 N/m.
    pub fn paper_linear() -> Self {
        Self::Linear {
            stiffness_n_per_m: PAPER_CONTACT_STIFFNESS_N_PER_M,
        }
    }

    /// A linear law with stiffness in N/m (> 0).
    pub fn linear(stiffness_n_per_m: f64) -> Result<Self> {
        check_positive("contact stiffness k_c (N/m)", stiffness_n_per_m)?;
        Ok(Self::Linear { stiffness_n_per_m })
    }

    /// Short name for reports: `linear`, `pt` or `table`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Linear { .. } => "linear",
            Self::PuttockThwaite(_) => "pt",
            Self::Tabulated(_) => "table",
        }
    }

    /// Contact force, N, at deformation δ (m); 0 for δ ≤ 0 (no tension).
    pub fn force(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        match self {
            Self::Linear { stiffness_n_per_m } => stiffness_n_per_m * deflection_m,
            Self::PuttockThwaite(pt) => {
                // First guess from the small-force secant: a few Newton steps.
                pt.force_saturating(deflection_m, Some(pt.secant_hint_n_per_m * deflection_m))
            }
            Self::Tabulated(t) => t.force(deflection_m),
        }
    }

    /// Stored energy ∫₀^δ F dδ', J; 0 for δ ≤ 0.
    pub fn energy(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        match self {
            Self::Linear { stiffness_n_per_m } => {
                0.5 * stiffness_n_per_m * deflection_m * deflection_m
            }
            Self::PuttockThwaite(pt) => pt.energy_saturating(deflection_m),
            Self::Tabulated(t) => t.energy(deflection_m),
        }
    }

    /// Tangent stiffness dF/dδ, N/m, at deformation δ (m); 0 for δ ≤ 0
    /// and, for Eq. (3), on its saturated branch beyond δ*.
    pub fn tangent(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        match self {
            Self::Linear { stiffness_n_per_m } => *stiffness_n_per_m,
            Self::PuttockThwaite(pt) => {
                // Beyond the maximum deflection δ* the saturated force is
                // constant (slope 0); at δ* the compliance ln(·) vanishes and
                // round-off could return ±∞ or a negative slope.
                if deflection_m >= pt.max_deflection_m() {
                    return 0.0;
                }
                let f = self.force(deflection_m);
                match pt.tangent_stiffness(f) {
                    Ok(k) if k.is_finite() && k >= 0.0 => k,
                    _ => 0.0,
                }
            }
            Self::Tabulated(t) => t.tangent(deflection_m),
        }
    }

    /// Secant stiffness through (0, 0) at a reference force (N), N/m.
    pub fn secant_stiffness(&self, force_n: f64) -> Result<f64> {
        match self {
            Self::Linear { stiffness_n_per_m } => {
                check_positive("reference force (N)", force_n)?;
                Ok(*stiffness_n_per_m)
            }
            Self::PuttockThwaite(pt) => pt.secant_stiffness(force_n),
            Self::Tabulated(t) => t.secant_stiffness(force_n),
        }
    }
}
