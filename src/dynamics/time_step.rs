//! The automatic time step.
//!
//! The stiffest contact a body can meet is face–face with its largest face, against the
//! stiffest material present: k = 2 E* β √(A/π) (physics eq. 25). The explicit scheme is
//! stable for dt < 2/ω = √2 √(m/k) for a pair (ω² = k/m*, m* = m/2); a floe in a dense field
//! has several contacts at once and the Hertz laws stiffen with overlap, so the automatic step
//! is [`SAFETY`] √(m/k) with the smallest m/k over the dynamic bodies: about 1/14 of the pair's
//! critical step, which resolves a face–face contact with about 20 steps (enough for the
//! restitution to be met within 1 %).

/// Fraction of √(m/k) taken as the automatic step.
pub const SAFETY: f64 = 0.1;

/// Critical step √2 √(m/k) of a pair (mass m, stiffness k), s.
pub fn critical_step(mass: f64, stiffness: f64) -> f64 {
    std::f64::consts::SQRT_2 * (mass / stiffness).sqrt()
}

/// Automatic step for a body of mass m against stiffness k, s.
pub fn automatic_step(mass: f64, stiffness: f64) -> f64 {
    SAFETY * (mass / stiffness).sqrt()
}

/// Largest fraction of the thinnest contact zone (floe plus structure dilation radius) that
/// a structure may move in one step (0.2: a contact then builds up over at least five steps).
pub const TUNNELLING_FRACTION: f64 = 0.2;
