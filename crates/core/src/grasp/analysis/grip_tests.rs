//! Grip forces on a box pinched by two prismatic pads, against closed forms.

use super::resisted::cone_step;
use super::*;
use nalgebra::Unit;

const A: f64 = 0.03; // half width along x (the pads' faces)
const C: f64 = 0.02; // the two contacts of a pad at z = ±C
const MU: f64 = 0.5;
const MASS: f64 = 0.4;
const G: f64 = 9.81;

/// Two contacts per pad, the left pad (DOF 0) at x = −A pushing +x, the right (DOF 1) at +A.
fn pinch(effort: Option<f64>) -> (Vec<Contact>, GripHand) {
    let mut contacts = Vec::new();
    let mut jacobians = Vec::new();
    for (x, n, dof) in [(-A, 1.0, 0), (A, -1.0, 1)] {
        for z in [-C, C] {
            contacts.push(Contact {
                point: Point3::new(x, 0.0, z),
                normal: Unit::new_normalize(Vector3::new(n, 0.0, 0.0)),
            });
            let mut j = DMatrix::zeros(3, 2);
            j[(0, dof)] = n;
            jacobians.push(j);
        }
    }
    let hand = GripHand {
        jacobians,
        stiffness: vec![1000.0; 2],
        effort: vec![effort; 2],
        gravity_torque: vec![0.0; 2],
    };
    (contacts, hand)
}

fn problem<'a>(contacts: &'a [Contact], hand: &'a GripHand, options: GripOptions) -> GripProblem<'a> {
    GripProblem {
        contacts,
        center_of_mass: Point3::origin(),
        friction: MU,
        weight: Vector3::new(0.0, 0.0, -MASS * G),
        hand,
        options,
    }
}

fn weight_balanced(g: &Grip) {
    let total: Vector3<f64> = g.forces.iter().map(|f| Vector3::from(*f)).sum();
    assert!((total - Vector3::new(0.0, 0.0, MASS * G)).norm() < 1e-6, "forces sum to {total}");
}

/// No disturbance: each pad needs μ(1 − margin)·N = m g / 2, so Σ f_n = m g / (μ (1 − margin)).
#[test]
fn least_squeeze_without_disturbance_meets_the_narrowed_cones() {
    let (contacts, hand) = pinch(None);
    let opts =
        GripOptions { disturbance: 0.0, cone_margin: 0.2, contact_compliance: 1e-5, torque_margin: 0.0 };
    let g = grip(&problem(&contacts, &hand, opts)).unwrap();
    weight_balanced(&g);
    let normal: f64 = g.forces.iter().map(|f| f[0].abs()).sum();
    let expect = MASS * G / (MU * 0.8);
    // The least-force term is weighted far below the planned fraction: solved to 0.2 %.
    assert!((normal - expect).abs() < 2e-3 * expect, "Σ f_n = {normal}, closed form {expect}");
    // The object settles between the two pads: each presses half, whatever the split of the
    // two commands (which sum to about the total: the pads' springs are far softer than the
    // contacts).
    let sum = g.torques[0] + g.torques[1];
    assert!((sum - expect).abs() < 1e-2 * expect, "τ = {:?}", g.torques);
    let left: f64 = g.forces[..2].iter().map(|f| f[0]).sum();
    assert!((left - expect / 2.0).abs() < 2e-3 * expect, "left pad {left} N");
}

/// With the disturbance, the commanded forces resist it in every direction, and the resisted
/// force is the closed form: a push u·s splits evenly over the four contacts (equal stiffness),
/// so contact i keeps friction while μ(N_i − s u_x/4) ≥ T_i + s u_z/4; the worst direction gives
/// s = 4 min_i(μ N_i − T_i) / √(1 + μ²).
#[test]
fn resisted_disturbance_matches_the_even_split_closed_form() {
    let (contacts, hand) = pinch(None);
    let d = MASS * G;
    let opts = GripOptions { disturbance: d, cone_margin: 0.2, contact_compliance: 1e-5, torque_margin: 0.0 };
    let g = grip(&problem(&contacts, &hand, opts)).unwrap();
    weight_balanced(&g);
    assert!((g.planned - 1.0).abs() < 1e-4, "planned {}", g.planned);
    let slack = g
        .forces
        .iter()
        .map(|f| MU * f[0].abs() - (f[1] * f[1] + f[2] * f[2]).sqrt())
        .fold(f64::INFINITY, f64::min);
    let expect = 4.0 * slack / (1.0 + MU * MU).sqrt();
    assert!(
        (g.resisted_force - expect).abs() < 0.01 * expect,
        "resisted {} N, closed form {expect} N",
        g.resisted_force
    );
    assert!(g.resisted_force >= d * 0.99, "resists {} N < D = {d} N", g.resisted_force);
    // Planned for the weight removed too: the pads still squeeze more than without it.
    let none = grip(&problem(&contacts, &hand, GripOptions { disturbance: 0.0, ..opts })).unwrap();
    let squeeze = |g: &Grip| g.torques[0] + g.torques[1];
    assert!(squeeze(&g) > 1.5 * squeeze(&none), "{:?} vs {:?}", g.torques, none.torques);
}

/// Each pad must press m g / (2 μ) at least: an effort limit below that drops the grasp; one
/// just above keeps it, with the disturbance planned only in part.
#[test]
fn torque_limit_below_the_weight_drops_the_grasp() {
    let need = MASS * G / (2.0 * MU);
    let opts =
        GripOptions { disturbance: MASS * G, cone_margin: 0.2, contact_compliance: 1e-5, torque_margin: 0.0 };
    let (contacts, hand) = pinch(Some(0.95 * need));
    assert_eq!(grip(&problem(&contacts, &hand, opts)).unwrap_err(), GripError::TorqueLimit);
    let (contacts, hand) = pinch(Some(1.1 * need));
    let g = grip(&problem(&contacts, &hand, opts)).unwrap();
    weight_balanced(&g);
    assert!(g.torques.iter().all(|t| t.abs() <= 1.1 * need + 1e-6), "{:?}", g.torques);
    assert!(g.planned < 0.5, "planned {}", g.planned);
}

/// A wedge: the pads' faces tilted by α (tan α = 0.35) so that the squeeze pushes the box down.
/// Carrying the weight inside the narrowed cones (μ' = 0.8 μ = 0.4) then takes
/// Σ f_n ≥ m g / (μ' cos α − sin α) ≈ 21 |w|, over the squeeze cap's 6 |w| / μ = 12 |w|: the grip
/// lifts the cap rather than dropping to the plain cones (regression: the Robotiq's light
/// objects, rejected as `torque_limit`, from a cap their geometry could not meet).
#[test]
fn a_wedge_that_needs_more_squeeze_than_the_cap_keeps_the_narrowed_cones() {
    let alpha = 0.35f64.atan();
    let (mut contacts, hand) = pinch(None);
    for c in &mut contacts {
        let side = c.normal.x.signum();
        c.normal = Unit::new_normalize(Vector3::new(side * alpha.cos(), 0.0, -alpha.sin()));
    }
    let opts =
        GripOptions { disturbance: 0.0, cone_margin: 0.2, contact_compliance: 1e-5, torque_margin: 0.0 };
    let g = grip(&problem(&contacts, &hand, opts)).unwrap();
    weight_balanced(&g);
    let narrowed = MU * 0.8;
    let mut total = 0.0;
    for (c, f) in contacts.iter().zip(&g.forces) {
        let f = Vector3::from(*f);
        let n = f.dot(&c.normal);
        let t = (f - c.normal.into_inner() * n).norm();
        assert!(t <= narrowed * n * (1.0 + 1e-4) + 1e-9, "tangential {t} N over μ' × {n} N");
        total += n;
    }
    let least = MASS * G / (narrowed * alpha.cos() - alpha.sin());
    assert!(total >= least * (1.0 - 1e-4), "Σ f_n = {total} N < {least} N");
    assert!(least > solve::SQUEEZE * MASS * G / MU, "the cap must bind for this test to mean anything");
}

/// The first cone crossing along a line, against bisection.
#[test]
fn cone_step_matches_bisection() {
    let cases = [
        ([1.0, 0.2, -0.1], [-0.3, 0.4, 0.2]),
        ([2.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([1.0, 0.4, 0.0], [1.0, 0.0, 0.1]),
    ];
    for (x, b) in cases {
        let inside = |s: f64| {
            let n = x[0] + s * b[0];
            let t = ((x[1] + s * b[1]).powi(2) + (x[2] + s * b[2]).powi(2)).sqrt();
            n >= 0.0 && t <= MU * n
        };
        let s = cone_step(MU, x, b);
        let (mut lo, mut hi) = (0.0, 1e3);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if inside(m) { lo = m } else { hi = m }
        }
        let expect = if inside(1e3) { f64::INFINITY } else { lo };
        assert!((s - expect).abs() < 1e-9 || s == expect, "{x:?} {b:?}: {s} vs {expect}");
    }
}
