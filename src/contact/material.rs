//! Materials and the parameters of a contacting pair.

use serde::{Deserialize, Serialize};

/// Normal contact law (physics §5, eq. 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ContactLaw {
    /// Hertz: point contacts F ∝ δ^{3/2}; line and face contacts are linear in δ.
    #[default]
    Hertz,
    /// Linear springs: every mode's stiffness is its secant stiffness at
    /// [`PairParameters::reference_overlap`].
    Linear,
}

/// What a body is made of, for contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio ν, –.
    pub poisson_ratio: f64,
    /// Coulomb friction coefficient μ against bodies of the same class, –
    /// (ice–ice `mus`; for a structure, ice–structure `mubed`).
    pub friction: f64,
    /// Coefficient of restitution e of a head-on collision, in (0, 1].
    pub restitution: f64,
}

impl Material {
    /// Sea ice as in the scenario defaults (interfaces.md): E = 1 GPa, ν = 0.3, μ = 0.1, e = 0.1.
    pub fn sea_ice() -> Self {
        Self {
            youngs_modulus: 1.0e9,
            poisson_ratio: 0.3,
            friction: 0.1,
            restitution: 0.1,
        }
    }

    /// Steel as in the structure defaults: E = 200 GPa, ν = 0.3, μ = 0.15 against ice.
    pub fn steel() -> Self {
        Self {
            youngs_modulus: 2.0e11,
            poisson_ratio: 0.3,
            friction: 0.15,
            restitution: 0.1,
        }
    }

    /// (1 − ν²)/E, 1/Pa.
    fn compliance(&self) -> f64 {
        (1.0 - self.poisson_ratio * self.poisson_ratio) / self.youngs_modulus
    }
}

/// Parameters of one contacting pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairParameters {
    /// Effective modulus E*, eq. (5): 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂, Pa.
    pub effective_modulus: f64,
    /// Coulomb friction coefficient μ of the pair, –.
    pub friction: f64,
    /// Dimensionless damping η of F_d = η √(S_n m*) δ̇ for the Hertz (κ = 3/2) branch,
    /// found from e by [`damping_for_restitution`].
    pub damping_hertz: f64,
    /// The same for the linear (κ = 1) branch.
    pub damping_linear: f64,
    /// Tangential to normal stiffness ratio r_sn, –. Default 0.8, close to Mindlin's
    /// 2(1 − ν)/(2 − ν) = 0.82 for ν = 0.3 (physics §5 allows 0.5, 0.8, 1.0).
    pub stiffness_ratio: f64,
    /// Normal law.
    pub law: ContactLaw,
    /// Overlap at which the linear law's secant stiffness equals the Hertz law's, m.
    pub reference_overlap: f64,
}

impl PairParameters {
    /// Pair of two materials. `structure_friction`: when one body is a structure its
    /// `friction` (mubed) is the pair's; otherwise the mean of the two. The restitution is the
    /// smaller of the two (the more dissipative body governs).
    pub fn new(
        a: &Material,
        b: &Material,
        one_is_structure: Option<&Material>,
        law: ContactLaw,
        reference_overlap: f64,
    ) -> Self {
        let effective_modulus = 1.0 / (a.compliance() + b.compliance());
        let friction = one_is_structure.map_or(0.5 * (a.friction + b.friction), |s| s.friction);
        let e = a.restitution.min(b.restitution);
        Self {
            effective_modulus,
            friction,
            damping_hertz: damping_for_restitution(e, 1.5),
            damping_linear: damping_for_restitution(e, 1.0),
            stiffness_ratio: 0.8,
            law,
            reference_overlap,
        }
    }
}

/// The damping η ≥ 0 for which a head-on collision under F = K δ^κ + η √(S m*) δ̇
/// (S = dF/dδ = κ K δ^{κ−1}, force clamped at ≥ 0) rebounds with restitution `e`.
///
/// The rebound of this law depends on η and κ only (not on K, m* or the impact speed), so η is
/// found once by regula falsi on the dimensionless collision δ'' = −(δ^κ + η √(κ δ^{κ−1}) δ'),
/// integrated with RK4 at about 1500 steps per contact. This replaces the closed forms
/// (LIGGGHTS/Tsuji 2√(5/6) ln e/√(ln²e + π²) for Hertz) because it also accounts for the clamp
/// F ≥ 0, so the rebound matches e to 0.1 % in every mode.
pub fn damping_for_restitution(e: f64, kappa: f64) -> f64 {
    let e = e.clamp(1e-3, 1.0);
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (mut f_lo, mut f_hi) = (1.0 - e, rebound(hi, kappa) - e);
    while f_hi > 0.0 && hi < 1e3 {
        (lo, f_lo) = (hi, f_hi);
        hi *= 2.0;
        f_hi = rebound(hi, kappa) - e;
    }
    // Illinois regula falsi: rebound(η) is smooth and decreasing.
    let mut side = 0;
    for _ in 0..60 {
        let mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let f_mid = rebound(mid, kappa) - e;
        if f_mid.abs() < 1e-9 || (hi - lo) < 1e-12 {
            return mid;
        }
        if f_mid > 0.0 {
            (lo, f_lo) = (mid, f_mid);
            if side == 1 {
                f_hi *= 0.5;
            }
            side = 1;
        } else {
            (hi, f_hi) = (mid, f_mid);
            if side == -1 {
                f_lo *= 0.5;
            }
            side = -1;
        }
    }
    0.5 * (lo + hi)
}

/// Restitution of the dimensionless collision (unit mass, stiffness and impact speed).
fn rebound(eta: f64, kappa: f64) -> f64 {
    let force = |d: f64, v: f64| {
        if d <= 0.0 {
            return 0.0;
        }
        (d.powf(kappa) + eta * (kappa * d.powf(kappa - 1.0)).sqrt() * v).max(0.0)
    };
    // Undamped contact duration is of order a few time units for unit parameters.
    let dt = 2e-3;
    let (mut d, mut v) = (0.0f64, 1.0f64);
    for _ in 0..50_000 {
        let a1 = -force(d, v);
        let (d2, v2) = (d + 0.5 * dt * v, v + 0.5 * dt * a1);
        let a2 = -force(d2, v2);
        let (d3, v3) = (d + 0.5 * dt * v2, v + 0.5 * dt * a2);
        let a3 = -force(d3, v3);
        let (d4, v4) = (d + dt * v3, v + dt * a3);
        let a4 = -force(d4, v4);
        d += dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        v += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        if d <= 0.0 && v < 0.0 {
            return -v;
        }
    }
    0.0
}
