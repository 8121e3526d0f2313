//! A URDF without a sidecar: planning values derived from its kinematics, checked against the
//! curated sidecars of the same hands (closing directions), the URDF's effort limits
//! (stiffness) and joint limits (preshapes), and a plan that reaches force closure; `hand init`
//! writes that sidecar, loads it back, and never overwrites a file unasked.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

#[path = "common/cli.rs"]
mod cli;
use semgrasp_core::grasp::hand::{Hand, builtin};
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};

fn bare(rel: &str) -> Hand {
    let path = semgrasp_testdata::require(&format!("hands/{rel}"));
    builtin::load(path.to_str().unwrap(), &Default::default()).unwrap()
}

/// Every DOF the curated sidecar closes, the derived hand closes the same way.
fn closes_like(derived: &Hand, curated: &Hand) {
    for c in &curated.dofs {
        let d = &derived.dofs[derived.dof_index(&c.name).unwrap()];
        if c.closing_velocity != 0.0 {
            assert_eq!(d.closing_velocity.signum(), c.closing_velocity.signum(), "{}", c.name);
        }
    }
}

#[test]
fn a_bare_allegro_urdf_closes_like_its_sidecar_and_plans_force_closure() {
    let hand = bare("allegro_hand_dexurdf/allegro_hand_right.urdf");
    let curated = builtin::load("allegro_right", &Default::default()).unwrap();
    assert!(hand.sidecar.is_none() && !hand.derived.is_empty());
    assert_eq!(hand.fingers.len(), 4);
    assert_eq!(hand.links[hand.palm_link].name, "base_link");
    closes_like(&hand, &curated);
    for spread in ["joint_0.0", "joint_4.0", "joint_8.0"] {
        assert_eq!(hand.dofs[hand.dof_index(spread).unwrap()].closing_velocity, 0.0, "{spread}");
    }
    let open = hand.preshape("open").unwrap();
    let closed = hand.preshape("closed").unwrap();
    for (k, d) in hand.dofs.iter().enumerate() {
        // Stiffness: the URDF's effort limit at 0.5 rad.
        assert!((d.stiffness - d.effort.unwrap() / 0.5).abs() < 1e-12, "{}", d.name);
        let v = d.closing_velocity;
        if v > 0.0 {
            assert_eq!((open.dofs[k], closed.dofs[k]), (d.lower, d.upper), "{}", d.name);
        } else if v < 0.0 {
            assert_eq!((open.dofs[k], closed.dofs[k]), (d.upper, d.lower), "{}", d.name);
        } else {
            assert_eq!(open.dofs[k], closed.dofs[k], "{}", d.name);
        }
    }
    let path = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let model =
        ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    let object = PlanObject::new("can", &model, &DecomposeOptions::default()).unwrap();
    let hands = [PlanHand::new(hand).unwrap()];
    let options = PlanOptions { candidates: 300, seed: 3, ..Default::default() };
    let problem = Problem { object: &object, hands: &hands, annotations: &[], options };
    let r = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    assert!(r.force_closure >= 10, "{} force closure: {:?}", r.force_closure, r.stats.rejections);
}

#[test]
fn a_bare_franka_urdf_closes_its_prismatic_pair_inwards() {
    let hand = bare("franka_hand/franka_hand.urdf");
    let curated = builtin::load("franka_hand", &Default::default()).unwrap();
    closes_like(&hand, &curated);
    assert_eq!(hand.fingers.len(), 2);
    assert!((hand.dofs[0].closing_velocity + 0.05).abs() < 1e-12);
}

#[test]
fn hand_init_writes_a_sidecar_that_loads_and_never_overwrites() {
    let urdf = semgrasp_testdata::require("hands/allegro_hand_dexurdf/allegro_hand_right.urdf");
    let dir = std::env::temp_dir().join(format!("semgrasp-hand-init-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("allegro.json");
    let args = ["hand", "init", urdf.to_str().unwrap(), "--out", out.to_str().unwrap()];
    let (code, stdout, err) = cli::run(&args);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("4 fingers") && stdout.contains("closing joint_1.0: +1"), "{stdout}");
    let written = std::fs::read_to_string(&out).unwrap();
    let from_file = builtin::load(out.to_str().unwrap(), &Default::default()).unwrap();
    let direct = builtin::load(urdf.to_str().unwrap(), &Default::default()).unwrap();
    for (a, b) in from_file.dofs.iter().zip(&direct.dofs) {
        assert_eq!((a.closing_velocity, a.stiffness), (b.closing_velocity, b.stiffness), "{}", a.name);
    }
    assert_eq!(from_file.preshapes.len(), direct.preshapes.len());
    // A second run refuses and leaves the file as it was.
    let (code, _, err) = cli::run(&args);
    assert_eq!(code, 1);
    assert!(err.contains("already exists") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), written);
    let (code, shown, err) = cli::run(&["hand", "show", urdf.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(shown.contains("derived from the kinematics"), "{shown}");
    std::fs::remove_dir_all(&dir).unwrap();
}
