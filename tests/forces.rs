//! Optimal contact forces: analytic pinches, infeasibility as a status, soft contacts, the
//! hull-free force-closure test against epsilon, and (with `lmi`) SOCP = LMI optima.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::{Rng, random_grasp};
use nalgebra::{Point3, Vector3, Vector6};
use semgrasp_core::grasp::analysis::forces::{
    ConeForm, ForceProblem, ForceStatus, Objective, closure_margin, solve,
};
use semgrasp_core::grasp::analysis::{Contact, ContactModel, WrenchSpace, epsilon};

const G: f64 = 9.81;

fn weight(m: f64) -> Vector6<f64> {
    Vector6::new(0.0, 0.0, -m * G, 0.0, 0.0, 0.0)
}

fn problem(contacts: &[Contact], mu: f64, ext: Vector6<f64>, obj: Objective) -> ForceProblem<'_> {
    ForceProblem {
        contacts,
        center_of_mass: Point3::origin(),
        friction: mu,
        model: ContactModel::Point,
        torsional_friction: 0.005,
        external: ext,
        min_normal_force: 0.0,
        max_normal_force: 100.0,
        torque_rows: Vec::new(),
        objective: obj,
    }
}

fn residual(p: &ForceProblem, forces: &[[f64; 3]], torsion: &[f64]) -> f64 {
    let mut w = p.external;
    for (i, (c, f)) in p.contacts.iter().zip(forces).enumerate() {
        let f = Vector3::from(*f);
        let mut t = (c.point - p.center_of_mass).cross(&f);
        if let Some(m) = torsion.get(i) {
            t += c.normal.into_inner() * *m;
        }
        w += Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z);
    }
    w.norm()
}

#[test]
fn antipodal_pinch_needs_mg_over_two_mu() {
    let (m, mu) = (0.4, 0.5);
    let c = [
        Contact::new([0.03, 0.0, 0.0], [-1.0, 0.0, 0.0], "a").unwrap(),
        Contact::new([-0.03, 0.0, 0.0], [1.0, 0.0, 0.0], "b").unwrap(),
    ];
    let p = problem(&c, mu, weight(m), Objective::MinTotalNormal);
    let s = solve(&p, ConeForm::SecondOrder);
    assert_eq!(s.status, ForceStatus::Solved);
    let want = m * G / (2.0 * mu);
    for l in &s.local {
        assert!((l[0] - want).abs() < 1e-6 * want, "f_n {} vs {want}", l[0]);
    }
    assert!(residual(&p, &s.forces, &[]) < 1e-6);
    // Each finger carries half the weight upwards.
    for f in &s.forces {
        assert!((f[2] - m * G / 2.0).abs() < 1e-6);
    }
}

#[test]
fn three_symmetric_contacts_on_a_sphere_share_the_weight() {
    let (m, mu, r) = (0.3, 0.8, 0.04);
    let c: Vec<Contact> = (0..3)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            Contact::new([r * a.cos(), r * a.sin(), 0.0], [-a.cos(), -a.sin(), 0.0], "s").unwrap()
        })
        .collect();
    for obj in [Objective::MinTotalNormal, Objective::MinMaxNormal] {
        let s = solve(&problem(&c, mu, weight(m), obj), ConeForm::SecondOrder);
        assert_eq!(s.status, ForceStatus::Solved);
        for l in &s.local {
            assert!((l[0] - m * G / (3.0 * mu)).abs() < 1e-5, "{obj:?}: {}", l[0]);
        }
    }
}

#[test]
fn impossible_holds_are_an_infeasible_status() {
    // Frictionless side contacts cannot carry weight.
    let c = [
        Contact::new([0.03, 0.0, 0.0], [-1.0, 0.0, 0.0], "a").unwrap(),
        Contact::new([-0.03, 0.0, 0.0], [1.0, 0.0, 0.0], "b").unwrap(),
    ];
    let mut p = problem(&c, 0.5, weight(0.2), Objective::MinTotalNormal);
    p.model = ContactModel::Frictionless;
    assert_eq!(solve(&p, ConeForm::SecondOrder).status, ForceStatus::Infeasible);
    // Point contacts cannot resist a torque about the line through them; soft ones can.
    let mut ext = weight(0.2);
    ext[3] = 0.002; // N·m about x
    let mut p = problem(&c, 0.5, ext, Objective::MinTotalNormal);
    assert_eq!(solve(&p, ConeForm::SecondOrder).status, ForceStatus::Infeasible);
    p.model = ContactModel::Soft;
    let s = solve(&p, ConeForm::SecondOrder);
    assert_eq!(s.status, ForceStatus::Solved);
    for (l, m) in s.local.iter().zip(&s.torsional_moments) {
        assert!(m.abs() <= p.torsional_friction * l[0] + 1e-9);
    }
    assert!(residual(&p, &s.forces, &s.torsional_moments) < 1e-6);
}

#[test]
fn every_objective_balances_within_the_cones() {
    let mut rng = Rng(3);
    let mut solved = 0;
    for _ in 0..40 {
        let c = random_grasp(&mut rng, 4);
        for obj in
            [Objective::MinTotalNormal, Objective::MinMaxNormal, Objective::MinSquared, Objective::MaxMargin]
        {
            let mut p = problem(&c, 0.7, weight(0.3), obj);
            p.min_normal_force = 0.1;
            let s = solve(&p, ConeForm::SecondOrder);
            if s.status != ForceStatus::Solved {
                assert_eq!(s.status, ForceStatus::Infeasible);
                continue;
            }
            solved += 1;
            assert!(residual(&p, &s.forces, &[]) < 1e-5, "{obj:?}");
            for l in &s.local {
                assert!(
                    l[0] >= 0.1 - 1e-7 && (l[1] * l[1] + l[2] * l[2]).sqrt() <= 0.7 * l[0] + 1e-6,
                    "{obj:?}: {l:?}"
                );
            }
        }
    }
    assert!(solved > 40);
}

#[test]
fn closure_margin_agrees_with_epsilon() {
    let mut rng = Rng(17);
    let (mut fc, mut not) = (0, 0);
    for _ in 0..300 {
        let k = 3 + (rng.next() * 3.0) as usize;
        let c = random_grasp(&mut rng, k);
        let s64 = WrenchSpace {
            center_of_mass: Point3::origin(),
            torque_radius: 0.05,
            friction: 0.5,
            cone_edges: 64,
            model: ContactModel::Point,
            torsional_friction: 0.0,
        };
        let e = epsilon(&s64.wrenches(&c)).unwrap().epsilon;
        let margin = closure_margin(&c, Point3::origin(), 0.5).unwrap();
        // 64-edge cones are inside the exact ones: ε > 0 implies exact force closure.
        if e > 1e-6 {
            assert!(margin > 0.0, "ε {e} but margin {margin}");
            fc += 1;
        }
        // A clear exact margin implies the fine linearisation closes too.
        if margin > 1e-2 {
            assert!(e > 0.0, "margin {margin} but ε {e}");
        }
        if margin < -1e-9 {
            assert_eq!(e, 0.0);
            not += 1;
        }
    }
    assert!(fc > 30 && not > 30, "{fc} closing, {not} not");
}

#[cfg(feature = "lmi")]
#[test]
fn socp_and_lmi_reach_the_same_optimum() {
    let mut rng = Rng(23);
    let mut compared = 0;
    for _ in 0..25 {
        let c = random_grasp(&mut rng, 4);
        for obj in
            [Objective::MinTotalNormal, Objective::MinMaxNormal, Objective::MinSquared, Objective::MaxMargin]
        {
            let p = problem(&c, 0.6, weight(0.25), obj);
            let a = solve(&p, ConeForm::SecondOrder);
            let b = solve(&p, ConeForm::Lmi);
            assert_eq!(a.status, b.status, "{obj:?}");
            if a.status == ForceStatus::Solved {
                compared += 1;
                let tol = 1e-6 * a.objective_value.abs().max(1.0);
                assert!(
                    (a.objective_value - b.objective_value).abs() < tol,
                    "{obj:?}: {} vs {}",
                    a.objective_value,
                    b.objective_value
                );
            }
        }
    }
    assert!(compared > 20);
}
