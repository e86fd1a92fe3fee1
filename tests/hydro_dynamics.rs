//! Floes in water (physics §6): draft, heave period, righting moment, current and wind
//! response, settling at the automatic step. References: Archimedes (draft ρ_i/ρ_w h), the
//! linear heave oscillator T = 2π√((m + m_a)/(ρ_w g A_wp)), the small-angle righting moment
//! ρ_w g V GM θ with GM = KB + I_wp/V − KG (e.g. Faltinsen, Sea Loads, ch. 2), and the closed
//! forms of the quadratic drag law eq. (8).

mod common;

use common::ICE_DENSITY;
use dilateddem::contact::Material;
use dilateddem::dynamics::BodyKind;
use dilateddem::geometry::{box_core, DilatedShape};
use dilateddem::hydro::submerged::{submerged, SubmergedGeometry};
use dilateddem::hydro::{UniformFlow, Water};
use dilateddem::{World, WorldSettings};
use nalgebra::{Point3, UnitQuaternion, Vector3};

const G: f64 = 9.81;

/// One box floe (outer size `size`, dilation `r`, density `density`) in water.
fn floe_world(
    size: [f64; 3],
    r: f64,
    density: f64,
    water: Water,
    time_step: f64,
) -> (World, DilatedShape) {
    let settings = WorldSettings {
        gravity: Vector3::new(0.0, 0.0, -G),
        time_step,
        threads: 1,
        water: Some(water),
        ..WorldSettings::default()
    };
    let mut w = World::new(settings).unwrap();
    let m = w.add_material(Material::sea_ice()).unwrap();
    let (shape, _) = DilatedShape::new(box_core(Vector3::from(size), r).unwrap(), r).unwrap();
    let s = w.add_shape(shape.clone());
    w.add_body(
        s,
        m,
        BodyKind::Dynamic,
        density,
        Point3::origin(),
        UnitQuaternion::identity(),
    )
    .unwrap();
    (w, shape)
}

fn set_height(w: &mut World, z: f64) {
    let b = w.body_mut(0);
    b.position = Point3::new(0.0, 0.0, z);
    b.velocity = Vector3::zeros();
    w.touch();
}

/// Centroid height where gravity and buoyancy balance (bisection on the world's own force).
fn equilibrium_height(w: &mut World, half_height: f64) -> f64 {
    let (mut lo, mut hi) = (-half_height, half_height);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        set_height(w, mid);
        w.evaluate_forces();
        if w.bodies()[0].force.z > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn draft_of_a_level_floe_at_rest_is_the_density_ratio_times_the_thickness() {
    for density in [880.0, 920.0] {
        for h in [0.3, 1.0] {
            for ratio in [0.0, 0.05, 0.1] {
                let r = ratio * h;
                let (mut w, _) = floe_world([4.0, 4.0, h], r, density, Water::default(), 0.0);
                let z = equilibrium_height(&mut w, h / 2.0);
                let draft = h / 2.0 - z;
                let expected = density / 1025.0 * h;
                // 0.5 %: the tolerance; the rounded rim shifts the draft by
                // (1 − 2ρ_i/ρ_w) ΔV_rim/A ≈ 0.2 % at r = 0.1 h for this 4 m floe.
                assert!(
                    ((draft - expected) / expected).abs() < 0.005,
                    "ρ={density} h={h} r={r}: draft {draft}, expected {expected}"
                );
            }
        }
    }
}

#[test]
fn small_heave_oscillation_has_the_linear_period() {
    let (a, h, r) = (10.0, 1.0, 0.05);
    let water = Water {
        drag_coefficient: 0.0,
        ..Water::default()
    };
    let (mut w, shape) = floe_world([a, a, h], r, ICE_DENSITY, water.clone(), 0.0);
    let z_eq = equilibrium_height(&mut w, h / 2.0);
    set_height(&mut w, z_eq - 0.02);
    let dt = w.time_step();
    let mut crossings = Vec::new();
    let mut previous = -0.02;
    while w.time() < 8.0 {
        w.step().unwrap();
        let offset = w.bodies()[0].position.z - z_eq;
        if previous < 0.0 && offset >= 0.0 {
            crossings.push(w.time() - dt * offset / (offset - previous));
        }
        previous = offset;
    }
    assert!(crossings.len() >= 3, "{crossings:?}");
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let mass = ICE_DENSITY * shape.volume;
    let displaced = mass / water.density;
    let added = water.added_mass_coefficient * water.density * displaced;
    // Waterplane: the rounded square's section through the vertical sides.
    let core = a - 2.0 * r;
    let waterplane = core * core + 4.0 * core * r + std::f64::consts::PI * r * r;
    let expected =
        2.0 * std::f64::consts::PI * ((mass + added) / (water.density * G * waterplane)).sqrt();
    eprintln!("heave period {period:.4} s, linear theory {expected:.4} s");
    assert!(
        ((period - expected) / expected).abs() < 0.05,
        "period {period}, expected {expected}"
    );
}

#[test]
fn small_angle_roll_moment_is_rho_g_v_gm() {
    let (a, h, r) = (4.0, 1.0, 0.02);
    let (mut w, shape) = floe_world([a, a, h], r, ICE_DENSITY, Water::default(), 0.0);
    let z_eq = equilibrium_height(&mut w, h / 2.0);
    let theta: f64 = 0.02;
    {
        let b = w.body_mut(0);
        b.position = Point3::new(0.0, 0.0, z_eq);
        b.orientation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), theta);
    }
    w.evaluate_forces();
    let moment = w.bodies()[0].torque.x;
    let volume = ICE_DENSITY * shape.volume / 1025.0;
    let draft = h / 2.0 - z_eq;
    let gm = draft / 2.0 + a * a / (12.0 * draft) - h / 2.0;
    let expected = -1025.0 * G * volume * gm * theta.sin();
    eprintln!("roll moment {moment:.2} N·m, ρgV·GM·sinθ {expected:.2} N·m");
    assert!(
        ((moment - expected) / expected).abs() < 0.05,
        "moment {moment}, expected {expected}"
    );
}

#[test]
fn a_tilted_floe_rights_itself() {
    let (mut w, _) = floe_world([4.0, 4.0, 1.0], 0.05, ICE_DENSITY, Water::default(), 0.0);
    let z_eq = equilibrium_height(&mut w, 0.5);
    let initial: f64 = 0.2;
    {
        let b = w.body_mut(0);
        b.position = Point3::new(0.0, 0.0, z_eq);
        b.orientation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), initial);
    }
    let tilt = |w: &World| {
        (w.bodies()[0].orientation * Vector3::z())
            .z
            .clamp(-1.0, 1.0)
            .acos()
    };
    let mut largest: f64 = 0.0;
    while w.time() < 30.0 {
        w.step().unwrap();
        largest = largest.max(tilt(&w));
    }
    let last = tilt(&w);
    assert!(largest <= initial * 1.01, "tilt grew to {largest}");
    assert!(
        last < 0.25 * initial,
        "tilt {last} rad after 30 s (from {initial})"
    );
}

/// Wetted and exposed areas of the floe at rest.
fn areas(shape: &DilatedShape, z: f64) -> (f64, f64, f64) {
    let s = submerged(
        &SubmergedGeometry::new(shape),
        &Point3::new(0.0, 0.0, z),
        &UnitQuaternion::identity(),
    );
    (s.volume, s.wetted_area, s.exposed_top_area)
}

#[test]
fn a_floe_in_a_current_reaches_the_current_speed_with_the_drag_time_constant() {
    let u = 0.5;
    let water = Water {
        current: UniformFlow::Constant([u, 0.0]),
        ..Water::default()
    };
    let (mut w, shape) = floe_world([4.0, 4.0, 1.0], 0.05, ICE_DENSITY, water.clone(), 0.005);
    let z_eq = equilibrium_height(&mut w, 0.5);
    set_height(&mut w, z_eq);
    let (volume, wetted, _) = areas(&shape, z_eq);
    let inertia =
        ICE_DENSITY * shape.volume + water.added_mass_coefficient * water.density * volume;
    // m dv/dt = ½ C_d ρ_w A (u − v)² ⇒ u − v = u / (1 + t/τ), τ = m / (½ C_d ρ_w A u).
    let tau = inertia / (0.5 * water.drag_coefficient * water.density * wetted * u);
    for factor in [1.0, 3.0, 10.0, 50.0] {
        while w.time() < factor * tau {
            w.step().unwrap();
        }
        let v = w.bodies()[0].velocity.x;
        let expected = u - u / (1.0 + w.time() / tau);
        assert!(
            (v - expected).abs() <= 0.02 * expected,
            "t = {:.1} s: v = {v}, expected {expected}",
            w.time()
        );
    }
    let v = w.bodies()[0].velocity.x;
    assert!((v - u).abs() <= 0.02 * u, "final speed {v}, current {u}");
}

#[test]
fn wind_alone_drives_a_floe_to_the_air_water_drag_balance() {
    let wind = 20.0;
    let water = Water {
        wind: UniformFlow::Constant([wind, 0.0]),
        ..Water::default()
    };
    let (mut w, shape) = floe_world([4.0, 4.0, 1.0], 0.05, ICE_DENSITY, water.clone(), 0.01);
    let z_eq = equilibrium_height(&mut w, 0.5);
    set_height(&mut w, z_eq);
    let (_, wetted, top) = areas(&shape, z_eq);
    // ρ_a C_a A_top (v_a − v)² = ½ C_d ρ_w A_sub v².
    let ratio = (0.5 * water.drag_coefficient * water.density * wetted
        / (water.air_density * water.air_drag_coefficient * top))
        .sqrt();
    let expected = wind / (1.0 + ratio);
    while w.time() < 1500.0 {
        w.step().unwrap();
    }
    let v = w.bodies()[0].velocity.x;
    eprintln!("wind-driven speed {v:.5} m/s, balance {expected:.5} m/s");
    assert!(
        (v - expected).abs() <= 0.05 * expected,
        "speed {v}, expected {expected}"
    );
}

#[test]
fn a_floe_released_above_its_rest_height_settles_at_the_automatic_step() {
    // It falls 0.2 m onto the water and heaves about its rest height; only the quadratic drag
    // of eq. (8) damps the heave (no wave radiation), so the amplitude decays like 1/t. The
    // checks: no blow-up at the automatic step, the swing shrinks, and it oscillates about
    // the rest height.
    let (mut w, _) = floe_world([3.0, 2.0, 0.5], 0.05, ICE_DENSITY, Water::default(), 0.0);
    let z_eq = equilibrium_height(&mut w, 0.25);
    set_height(&mut w, z_eq + 0.2);
    let (mut early, mut late, mut late_sum, mut late_count) = (0.0f64, 0.0f64, 0.0, 0u32);
    while w.time() < 60.0 {
        w.step().expect("no blow-up");
        let offset = w.bodies()[0].position.z - z_eq;
        if w.time() > 1.0 && w.time() < 10.0 {
            early = early.max(offset.abs());
        }
        if w.time() > 40.0 {
            late = late.max(offset.abs());
            late_sum += offset;
            late_count += 1;
        }
    }
    eprintln!("heave amplitude after the drop: {early:.4} m (1–10 s), {late:.4} m (40–60 s)");
    assert!(
        late < 0.5 * early && late < 0.05,
        "swing {early} m early, {late} m late"
    );
    let mean = late_sum / f64::from(late_count);
    assert!(mean.abs() < 0.005, "mean offset from rest {mean} m");
}
