//! Epsilon (Q1): the hull-free method against qhull on thousands of random grasps and on
//! near-degenerate sets whose values come from scipy's qhull; analytic and invariance checks.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::qhull_ref::epsilon_qhull;
use common::{Rng, random_grasp};
use nalgebra::{Point3, Rotation3, Vector3};
use semgrasp_core::grasp::analysis::{Contact, ContactModel, WrenchSpace, epsilon, hull_volume};

fn space(mu: f64, edges: usize) -> WrenchSpace {
    WrenchSpace {
        center_of_mass: Point3::origin(),
        torque_radius: 0.05,
        friction: mu,
        cone_edges: edges,
        model: ContactModel::Point,
        torsional_friction: 0.005,
    }
}

fn agree(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 + 1e-7 * a.abs().max(b.abs())
}

#[test]
fn fast_epsilon_matches_qhull_on_random_grasps() {
    let mut rng = Rng(20261213);
    let mut positive = 0;
    for trial in 0..2500 {
        let k = 3 + trial % 5;
        let mu = 0.2 + 0.8 * rng.next();
        let s = space(mu, if trial % 3 == 0 { 4 } else { 8 });
        let w = s.wrenches(&random_grasp(&mut rng, k));
        let fast = epsilon(&w).unwrap().epsilon;
        let reference = epsilon_qhull(&w);
        assert!(agree(fast, reference), "trial {trial}: fast {fast} vs qhull {reference}");
        positive += usize::from(reference > 0.0);
    }
    // The generator makes both force-closure and non-closure grasps.
    assert!(positive > 500 && positive < 2300, "{positive} force-closure grasps of 2500");
}

#[derive(serde::Deserialize)]
struct RefCase {
    name: String,
    mu: f64,
    edges: usize,
    torque_radius: f64,
    center_of_mass: [f64; 3],
    contacts: Vec<[[f64; 3]; 2]>,
    epsilon: f64,
}

#[test]
fn near_degenerate_sets_match_scipy_qhull() {
    // tests/data/q1_reference.json: scripts/q1_reference.py (numpy + scipy.spatial.ConvexHull).
    let cases: Vec<RefCase> = serde_json::from_str(include_str!("data/q1_reference.json")).unwrap();
    assert!(cases.len() >= 30);
    for c in &cases {
        let s = WrenchSpace {
            center_of_mass: Point3::from(c.center_of_mass),
            torque_radius: c.torque_radius,
            friction: c.mu,
            cone_edges: c.edges,
            model: ContactModel::Point,
            torsional_friction: 0.0,
        };
        let contacts: Vec<Contact> =
            c.contacts.iter().map(|pn| Contact::new(pn[0], pn[1], "c").unwrap()).collect();
        let w = s.wrenches(&contacts);
        let fast = epsilon(&w).unwrap().epsilon;
        assert!(agree(fast, c.epsilon), "{}: fast {fast} vs scipy {}", c.name, c.epsilon);
        assert!(agree(epsilon_qhull(&w), c.epsilon), "{}: qhull crate vs scipy", c.name);
    }
}

#[test]
fn rank_deficient_and_one_sided_grasps_have_zero_epsilon() {
    let s = space(0.5, 8);
    // Two antipodal point contacts: rank < 6 (no torque about their line).
    let two = [
        Contact::new([0.04, 0.0, 0.0], [-1.0, 0.0, 0.0], "a").unwrap(),
        Contact::new([-0.04, 0.0, 0.0], [1.0, 0.0, 0.0], "b").unwrap(),
    ];
    assert_eq!(epsilon(&s.wrenches(&two)).unwrap().epsilon, 0.0);
    // Normals all in the xy plane, frictionless: nothing resists z.
    let fl = WrenchSpace { model: ContactModel::Frictionless, ..s };
    let ring: Vec<Contact> = (0..6)
        .map(|i| {
            let a = i as f64 * std::f64::consts::PI / 3.0;
            Contact::new(
                [0.04 * a.cos(), 0.04 * a.sin(), 0.01 * (i % 2) as f64],
                [-a.cos(), -a.sin(), 0.0],
                "r",
            )
            .unwrap()
        })
        .collect();
    assert_eq!(epsilon(&fl.wrenches(&ring)).unwrap().epsilon, 0.0);
    // All contacts push towards +x: nothing resists +x.
    let mut rng = Rng(7);
    let one_sided: Vec<Contact> = (0..6)
        .map(|_| {
            let p = rng.unit() * 0.04;
            Contact::new([p.x, p.y, p.z], [1.0, 0.05 * rng.next(), -0.05 * rng.next()], "o").unwrap()
        })
        .collect();
    assert_eq!(epsilon(&WrenchSpace { friction: 0.1, ..s }.wrenches(&one_sided)).unwrap().epsilon, 0.0);
}

#[test]
fn epsilon_is_invariant_to_rigid_motions_and_scale() {
    let mut rng = Rng(99);
    let mut checked = 0;
    for _ in 0..60 {
        let contacts = random_grasp(&mut rng, 4);
        let s = space(0.6, 8);
        let e0 = epsilon(&s.wrenches(&contacts)).unwrap().epsilon;
        if e0 == 0.0 {
            continue;
        }
        checked += 1;
        let rot = Rotation3::from_euler_angles(0.4, -1.1, 2.3);
        let t = Vector3::new(0.3, -0.2, 1.5);
        for scale in [1.0, 3.5] {
            let moved: Vec<Contact> = contacts
                .iter()
                .map(|c| {
                    let p = rot * (c.point.coords * scale) + t;
                    let n = rot * c.normal.into_inner();
                    Contact::new([p.x, p.y, p.z], [n.x, n.y, n.z], "m").unwrap()
                })
                .collect();
            let s2 = WrenchSpace { center_of_mass: Point3::from(t), torque_radius: 0.05 * scale, ..s };
            // Rigid motions rotate the wrench set (an orthogonal map); scaling positions with ρ
            // leaves it unchanged. Only the cone discretisation, fixed to each contact's tangent
            // basis, differs under rotation: compare the 64-edge cones (near-exact) loosely
            // and the 8-edge ones for scale exactly.
            if scale == 1.0 {
                let s64 = WrenchSpace { cone_edges: 64, ..s };
                let a = epsilon(&s64.wrenches(&contacts)).unwrap().epsilon;
                let b = epsilon(&WrenchSpace { cone_edges: 64, ..s2 }.wrenches(&moved)).unwrap().epsilon;
                assert!((a - b).abs() < 0.01 * a, "rotation: {a} vs {b}");
            } else {
                let unrotated: Vec<Contact> = contacts
                    .iter()
                    .map(|c| {
                        let p = c.point.coords * scale + t;
                        Contact::new([p.x, p.y, p.z], c.normal.into_inner().into(), "u").unwrap()
                    })
                    .collect();
                let e2 = epsilon(&s2.wrenches(&unrotated)).unwrap().epsilon;
                assert!(agree(e2, e0), "scale: {e2} vs {e0}");
            }
        }
    }
    assert!(checked > 10);
}

#[test]
fn exact_cone_upper_bound_brackets_fine_discretisations() {
    let mut rng = Rng(5);
    let mut ratios = Vec::new();
    for _ in 0..200 {
        let contacts = random_grasp(&mut rng, 4);
        let s8 = space(0.5, 8);
        let q8 = epsilon(&s8.wrenches(&contacts)).unwrap();
        if q8.epsilon == 0.0 {
            continue;
        }
        let upper =
            q8.facet_normals.iter().map(|u| s8.exact_support(&contacts, u)).fold(f64::INFINITY, f64::min);
        let e64 = epsilon(&space(0.5, 64).wrenches(&contacts)).unwrap().epsilon;
        // Linearised ⊆ exact: ε(8) ≤ ε(64) ≤ ε_exact ≤ upper.
        assert!(q8.epsilon <= e64 + 1e-12 && e64 <= upper + 1e-9, "{} {e64} {upper}", q8.epsilon);
        ratios.push(q8.epsilon / upper);
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    // 8 edges underestimate by about 20 % on average (issue #5); allow a wide band.
    assert!(ratios.len() > 50 && (0.6..0.98).contains(&mean), "mean ε8/upper = {mean} over {}", ratios.len());
}

/// Contacts on the six faces of a 5 cm cube: `n` spread over ±1 cm of each face, or (with
/// `spread` 1e-9) all within a nanometre of the face centres.
fn cube_contacts(n: usize, spread: f64, rng: &mut Rng) -> Vec<Contact> {
    (0..n)
        .map(|i| {
            let (axis, sign) = (i % 3, if (i / 3) % 2 == 0 { 1.0 } else { -1.0 });
            let mut p = [0.0; 3];
            for v in p.iter_mut() {
                *v = spread * (2.0 * rng.next() - 1.0);
            }
            p[axis] = 0.025 * sign;
            let mut normal = [0.0; 3];
            normal[axis] = -sign;
            Contact::new(p, normal, "c").unwrap()
        })
        .collect()
}

/// Issue 23, row 7: 100 and 300 contacts spread over a cube's faces put whole groups of
/// wrenches on common hyperplanes, and 10,000 near-duplicates make slivers; both used to fail
/// "numerically degenerate". Now epsilon agrees with qhull on the spread sets (and grows with
/// more contacts), and the near-duplicates give the epsilon of the six face-centre contacts
/// they collapse to.
#[test]
fn many_contacts_on_cube_faces_and_near_duplicates() {
    let mut rng = Rng(23);
    let s = space(0.5, 8);
    let contacts = cube_contacts(300, 0.01, &mut rng);
    // 100 against qhull (its full hull of 2400 wrenches takes 20 s, so not at 300).
    let w100 = s.wrenches(&contacts[..100]);
    let e100 = epsilon(&w100).unwrap_or_else(|e| panic!("100 contacts: {e}")).epsilon;
    let reference = epsilon_qhull(&w100);
    assert!(reference > 0.0 && agree(e100, reference), "100 contacts: fast {e100} vs qhull {reference}");
    assert!(hull_volume(&w100).unwrap() > 0.0);
    // 300: a superset's hull contains the subset's, so epsilon cannot drop.
    let e300 = epsilon(&s.wrenches(&contacts)).unwrap_or_else(|e| panic!("300 contacts: {e}")).epsilon;
    assert!(e300 >= e100 - 1e-9, "300 contacts {e300} < their first 100's {e100}");
    let centres = s.wrenches(&cube_contacts(6, 0.0, &mut rng));
    let want = epsilon(&centres).unwrap().epsilon;
    let w = s.wrenches(&cube_contacts(10_000, 1e-9, &mut rng));
    let got = epsilon(&w).unwrap_or_else(|e| panic!("near-duplicates: {e}")).epsilon;
    assert!(want > 0.1 && (got - want).abs() < 1e-5, "near-duplicates {got} vs face centres {want}");
}
