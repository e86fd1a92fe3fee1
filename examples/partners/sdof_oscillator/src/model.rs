//! The oscillator itself: m x'' + c x' + k x = F with F held constant over a step (zero-order
//! hold), advanced by the exact closed-form solution, so any step size is exact up to
//! rounding. SI units: kg, Hz, m, m/s, N.

use std::f64::consts::PI;

/// Physical parameters of the pile mode (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Modal mass m [kg].
    pub mass: f64,
    /// Undamped natural frequency f_n [Hz].
    pub natural_frequency: f64,
    /// Damping ratio ζ [-] (0 undamped, < 1 underdamped, 1 critical, > 1 overdamped).
    pub damping_ratio: f64,
}

impl Params {
    /// Checks m > 0, f_n > 0, ζ ≥ 0, all finite.
    pub fn validate(&self) -> Result<(), String> {
        let ok = |v: f64| v.is_finite();
        if !(ok(self.mass) && self.mass > 0.0) {
            return Err(format!(
                "modal_mass = {} kg: must be finite and > 0",
                self.mass
            ));
        }
        if !(ok(self.natural_frequency) && self.natural_frequency > 0.0) {
            return Err(format!(
                "natural_frequency = {} Hz: must be finite and > 0",
                self.natural_frequency
            ));
        }
        if !(ok(self.damping_ratio) && self.damping_ratio >= 0.0) {
            return Err(format!(
                "damping_ratio = {}: must be finite and >= 0",
                self.damping_ratio
            ));
        }
        Ok(())
    }

    /// Angular natural frequency ω = 2π f_n [rad/s].
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.natural_frequency
    }

    /// Stiffness k = m ω² [N/m].
    pub fn stiffness(&self) -> f64 {
        self.mass * self.omega().powi(2)
    }

    /// Damping coefficient c = 2 ζ m ω [N s/m].
    pub fn damping(&self) -> f64 {
        2.0 * self.damping_ratio * self.mass * self.omega()
    }

    /// Acceleration x'' = (F − c v − k x) / m [m/s²].
    pub fn acceleration(&self, x: f64, v: f64, force: f64) -> f64 {
        let w = self.omega();
        force / self.mass - 2.0 * self.damping_ratio * w * v - w * w * x
    }

    /// The exact state (x [m], v [m/s]) after a step of h [s] from (x, v) under the constant
    /// force F [N]. With u = x − F/k (the distance from the static deflection):
    ///
    /// u(h) = e^{−ζωh} [C u₀ + S (v₀ + ζω u₀)],  v(h) = e^{−ζωh} [C v₀ − S (ζω v₀ + ω² u₀)]
    ///
    /// - underdamped: C = cos ω_d h, S = sin(ω_d h)/ω_d, ω_d = ω√(1−ζ²);
    /// - critically damped: C = 1, S = h;
    /// - overdamped: C = cosh ω* h, S = sinh(ω* h)/ω*, ω* = ω√(ζ²−1), written with the two
    ///   decaying exponentials when ω* h ≥ 1 so that nothing overflows.
    pub fn step(&self, x: f64, v: f64, force: f64, h: f64) -> (f64, f64) {
        let w = self.omega();
        let z = self.damping_ratio;
        let static_x = force / self.stiffness();
        let u0 = x - static_x;
        let decay = z * w * h;
        // (e^{−ζωh} C, e^{−ζωh} S)
        let (ec, es) = if z < 1.0 {
            let wd = w * ((1.0 - z) * (1.0 + z)).sqrt();
            let e = (-decay).exp();
            let (s, c) = (wd * h).sin_cos();
            (e * c, e * s / wd)
        } else if z == 1.0 {
            let e = (-decay).exp();
            (e, e * h)
        } else {
            let root = ((z - 1.0) * (z + 1.0)).sqrt();
            let ws = w * root;
            let y = ws * h;
            if y < 1.0 {
                let e = (-decay).exp();
                (e * y.cosh(), e * y.sinh() / ws)
            } else {
                let slow = (-w * h / (z + root)).exp(); // e^{−(ζω − ω*)h}
                let fast = (-(decay + y)).exp(); // e^{−(ζω + ω*)h}
                (0.5 * (slow + fast), 0.5 * (slow - fast) / ws)
            }
        };
        let u = ec * u0 + es * (v + z * w * u0);
        let v_end = ec * v - es * (z * w * v + w * w * u0);
        (static_x + u, v_end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(z: f64) -> Params {
        Params {
            mass: 1.0e6,
            natural_frequency: 0.33,
            damping_ratio: z,
        }
    }

    /// Steps of h from (x, v) for n steps under F.
    fn run(p: &Params, mut x: f64, mut v: f64, f: f64, h: f64, n: usize) -> (f64, f64) {
        for _ in 0..n {
            (x, v) = p.step(x, v, f, h);
        }
        (x, v)
    }

    #[test]
    fn velocity_is_the_derivative_and_the_ode_holds() {
        // Central differences of x(h) against v(h), and of v(h) against the ODE.
        for z in [0.0, 0.02, 0.7, 1.0, 1.5, 8.0] {
            let p = params(z);
            let (x0, v0, f) = (0.3, -0.2, 2.0e5);
            for t in [0.1, 1.0, 2.9] {
                let d = 1e-5;
                let (xp, vp) = p.step(x0, v0, f, t + d);
                let (xm, vm) = p.step(x0, v0, f, t - d);
                let (x, v) = p.step(x0, v0, f, t);
                let scale = 1.0 + v.abs();
                assert!(
                    ((xp - xm) / (2.0 * d) - v).abs() < 1e-6 * scale,
                    "ζ={z} t={t}"
                );
                let a = p.acceleration(x, v, f);
                assert!(
                    ((vp - vm) / (2.0 * d) - a).abs() < 1e-6 * (1.0 + a.abs()),
                    "ζ={z}"
                );
            }
        }
    }

    #[test]
    fn continuous_across_critical_damping() {
        let s = |z: f64| params(z).step(0.3, -0.2, 1.0e5, 1.7);
        let c = s(1.0);
        for z in [1.0 - 1e-9, 1.0 + 1e-9] {
            let (x, v) = s(z);
            assert!((x - c.0).abs() < 1e-7 && (v - c.1).abs() < 1e-7, "ζ={z}");
        }
    }

    #[test]
    fn one_big_step_equals_many_small_ones() {
        for z in [0.0, 0.02, 1.0, 3.0] {
            let p = params(z);
            let big = p.step(0.1, 0.05, 3.0e5, 10.0);
            let small = run(&p, 0.1, 0.05, 3.0e5, 0.1, 100);
            for (b, s) in [(big.0, small.0), (big.1, small.1)] {
                assert!(
                    (b - s).abs() <= 1e-9 * b.abs().max(1e-3),
                    "ζ={z}: {b} vs {s}"
                );
            }
        }
    }

    #[test]
    fn heavily_overdamped_long_step_is_finite() {
        let p = params(1.0e3);
        let (x, v) = p.step(1.0, 1.0, 0.0, 1.0e4);
        assert!(x.is_finite() && v.is_finite() && x > 0.0);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        for (m, f, z) in [
            (0.0, 1.0, 0.1),
            (-1.0, 1.0, 0.1),
            (1.0, 0.0, 0.1),
            (1.0, 1.0, -0.1),
            (f64::NAN, 1.0, 0.1),
            (1.0, f64::INFINITY, 0.1),
            (1.0, 1.0, f64::NAN),
        ] {
            let p = Params {
                mass: m,
                natural_frequency: f,
                damping_ratio: z,
            };
            assert!(p.validate().is_err(), "{p:?}");
        }
        assert!(params(0.0).validate().is_ok());
    }
}
