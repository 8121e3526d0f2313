//! Screenshot regression tests of the renderer on the software adapter, part 2: primitives in
//! both roles, the SAH's preshapes, a grasp with contacts and cones, picking, and the GPU cache.
//! Independent checks: role colours and pick IDs, fingertips from forward kinematics, contact
//! and cone blending, picks against a CPU ray cast. Goldens and the tolerance policy:
//! `common/snapshot.rs`, `docs/rendering.md`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::render::*;
use common::snapshot::assert_snapshot;
use image::RgbaImage;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::semantics::LoadOptions;
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_render::{AMBIENT, BACKGROUND, Camera, RenderScene, Renderer, Target, View};
use semgrasp_view::{
    Assets, GraspView, HandMeshes, PickTarget, Show, add_primitives, compose, frame, palette,
};
use std::sync::Arc;

fn all_primitives() -> Vec<Annotation> {
    let shapes = [
        PrimitiveShape::Box { half_extents: [0.02, 0.015, 0.025] },
        PrimitiveShape::Sphere { radius: 0.022 },
        PrimitiveShape::Cylinder { radius: 0.018, half_height: 0.025 },
        PrimitiveShape::Cone { radius: 0.022, half_height: 0.025 },
        PrimitiveShape::Capsule { radius: 0.015, half_height: 0.015 },
    ];
    let tilt = UnitQuaternion::from_euler_angles(25f64.to_radians(), 0.0, 0.0)
        * UnitQuaternion::from_euler_angles(0.0, 0.0, 45f64.to_radians());
    let mut out = Vec::new();
    for (row, role) in [Role::Obstacle, Role::MustTouch].into_iter().enumerate() {
        for (col, shape) in shapes.iter().enumerate() {
            out.push(Annotation {
                name: format!("{col}{row}"),
                shape: shape.clone(),
                pose: Isometry3::from_parts(
                    Translation3::new(col as f64 * 0.07, 0.0, row as f64 * 0.08),
                    tilt,
                ),
                role,
                tag: "part".into(),
            });
        }
    }
    out
}

#[test]
fn every_primitive_shape_in_both_roles_has_its_role_colour_and_pick_id() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let assets = Assets::default();
    let annotations = all_primitives();
    let mut scene = RenderScene::default();
    add_primitives(&mut scene, &assets, &annotations, None);
    let (lo, hi) = scene.bounds().unwrap();
    let camera = Camera::framing(lo, hi, View::Front, W as f32 / H as f32);
    let img = shoot(&ctx, &mut r, &scene, &camera);
    assert_snapshot("primitives_roles", &img);
    let centres: Vec<[u32; 2]> = annotations
        .iter()
        .map(|a| {
            let (px, _) = camera.project(&a.pose.translation.vector.cast::<f32>().into(), W, H).unwrap();
            [px[0] as u32, px[1] as u32]
        })
        .collect();
    let mut target = Target::new(&ctx, W, H).unwrap();
    let picks = r.pick(&ctx, &scene, &camera, &mut target, &centres).unwrap();
    for (i, a) in annotations.iter().enumerate() {
        assert_eq!(
            picks[i].map(|p| PickTarget::from_id(p.id)),
            Some(Some(PickTarget::Primitive(i))),
            "{}",
            a.name
        );
        let (own, other) = match a.role {
            Role::Obstacle => (palette::obstacle(), palette::must_touch()),
            Role::MustTouch => (palette::must_touch(), palette::obstacle()),
        };
        let px = rgb(&img, centres[i][0], centres[i][1]);
        let (shade, err) = fit_lit_over(px, own, BACKGROUND, AMBIENT);
        let (_, err_other) = fit_lit_over(px, other, BACKGROUND, AMBIENT);
        assert!(err <= 3, "{}: {px:?} is not its role colour lit by {shade} (off {err})", a.name);
        assert!(err_other >= 15, "{}: {px:?} also fits the other role (off {err_other})", a.name);
    }
}

#[test]
fn sah_preshapes_put_the_fingertips_where_forward_kinematics_does() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let assets = Assets::default();
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let meshes = HandMeshes::new(&hand, &assets);
    let id = PickTarget::Grasp(0).id();
    let palm = Isometry3::identity();
    // One camera for every preshape, framing the open hand.
    let mut open = RenderScene::default();
    semgrasp_view::add_hand(&mut open, &meshes, &hand, &palm, &hand.preshapes[0].dofs, palette::hand(), id);
    let (lo, hi) = open.bounds().unwrap();
    let pad = Vector3::repeat((hi - lo).norm() * 0.15);
    let camera = Camera::framing(lo - pad, hi + pad, View::Iso, W as f32 / H as f32);
    let mut images: Vec<RgbaImage> = Vec::new();
    assert!(hand.preshapes.len() >= 3);
    for pre in &hand.preshapes {
        let mut s = RenderScene::default();
        semgrasp_view::add_hand(&mut s, &meshes, &hand, &palm, &pre.dofs, palette::hand(), id);
        let img = shoot(&ctx, &mut r, &s, &camera);
        assert_snapshot(&format!("sah_preshape_{}", pre.name), &img);
        let root = palm * hand.palm.inverse();
        let poses = link_poses(&hand, &pre.dofs);
        let id_img = ids(&ctx, &mut r, &s, &camera);
        for f in &hand.fingers {
            let tip = (root * poses[f.tip_link]) * Point3::from(f.tip);
            let (px, _) = camera.project(&tip.cast(), W, H).unwrap();
            let hit = (-3i64..=3).any(|dy| {
                (-3i64..=3).any(|dx| {
                    let (x, y) = (px[0] as i64 + dx, px[1] as i64 + dy);
                    x >= 0
                        && y >= 0
                        && x < W as i64
                        && y < H as i64
                        && id_img[(y * W as i64 + x) as usize] == id
                })
            });
            assert!(hit, "{} fingertip of {} projects to {px:?}, away from the drawn hand", f.name, pre.name);
        }
        images.push(img);
    }
    for a in 0..images.len() {
        for b in a + 1..images.len() {
            let (n, _, _) = common::snapshot::compare(&images[a], &images[b]);
            assert!(n > 500, "preshapes {a} and {b} look the same ({n} pixels differ)");
        }
    }
}

/// The planner's best grasps (up to 5) on the soup can, best first.
fn soup_can_grasps()
-> (Prepared, semgrasp_core::grasp::hand::Hand, Vec<semgrasp_core::grasp::planner::PlannedGrasp>, f64) {
    use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
    use semgrasp_core::grasp::superquadric::DecomposeOptions;
    let model = ycb("ycb_005_tomato_soup_can");
    let object = PlanObject::new("can", &model, &DecomposeOptions::default()).unwrap();
    let hands = vec![PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap()];
    let options = PlanOptions { candidates: 160, max_grasps: 5, ..PlanOptions::default() };
    let result = plan(
        &Problem { object: &object, hands: &hands, annotations: &[], options },
        &CancelToken::new(),
        |_| {},
    )
    .unwrap();
    assert!(!result.grasps.is_empty(), "a force-closure grasp on the soup can");
    let grasps = result.grasps.clone();
    let friction = result.friction.first().copied().unwrap_or(0.5);
    let hand = Arc::unwrap_or_clone(hands.into_iter().next().unwrap().hand);
    (prepare(model), hand, grasps, friction)
}

#[test]
fn a_grasp_shows_its_hand_contacts_and_friction_cones() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let assets = Assets::default();
    let (p, hand, grasps, friction) = soup_can_grasps();
    let g = &grasps[0];
    let meshes = HandMeshes::new(&hand, &assets);
    let contacts: Vec<([f64; 3], [f64; 3])> =
        g.contacts.iter().map(|c| (c.point.coords.into(), c.normal.into())).collect();
    assert!(contacts.len() >= 2);
    let show = Show { contacts: true, cones: true, ..Show::none() };
    let mut v = view(&p, show);
    v.friction = friction;
    v.grasps.push(GraspView {
        hand: &hand,
        meshes: &meshes,
        palm_pose: g.palm_pose,
        dofs: &g.dofs,
        contacts: contacts.clone(),
        index: 0,
        selected: false,
    });
    let camera = frame(&v, &assets, View::Iso, W as f32 / H as f32);
    let img = shoot(&ctx, &mut r, &compose(&v, &assets), &camera);
    assert_snapshot("grasp_contacts_cones", &img);

    // Without the hand (it hides most contacts): contact spheres are lit contact colour where
    // they face the camera, and each cone blends its colour over the picture without cones.
    let size = (p.model.mesh.diagonal() as f32 * 0.08).clamp(0.004, 0.02);
    let bare = |contacts: &[([f64; 3], [f64; 3])], cone_of: Option<usize>| {
        let mut s = RenderScene::default();
        semgrasp_view::add_object(&mut s, &p.mesh, p.texture.as_ref());
        semgrasp_view::add_contacts(
            &mut s,
            &assets,
            contacts,
            friction,
            size,
            &Show { contacts: true, ..Show::none() },
        );
        if let Some(k) = cone_of {
            semgrasp_view::add_contacts(
                &mut s,
                &assets,
                &contacts[k..=k],
                friction,
                size,
                &Show { cones: true, ..Show::none() },
            );
        }
        s
    };
    let (lo, hi) = p.model.mesh.bounds().unwrap();
    let camera = Camera::framing(lo.cast(), hi.cast(), View::Iso, W as f32 / H as f32);
    // Every kept grasp's contacts, so that some face the camera over a flat background
    // whichever grasp ranks first.
    let (mut spheres, mut cones) = (0, 0);
    for g in &grasps {
        let contacts: Vec<([f64; 3], [f64; 3])> =
            g.contacts.iter().map(|c| (c.point.coords.into(), c.normal.into())).collect();
        let without = shoot(&ctx, &mut r, &bare(&contacts, None), &camera);
        for (k, (point, normal)) in contacts.iter().enumerate() {
            let c = Point3::from(*point).cast::<f32>();
            let out = -Vector3::from(*normal).cast::<f32>().normalize();
            let to_eye = (camera.eye - c).normalize();
            // Facing the camera, but not so squarely that the normal line covers the sphere.
            if !(0.3..0.9).contains(&out.dot(&to_eye)) {
                continue;
            }
            let (px, _) = camera.project(&c, W, H).unwrap();
            let fits = (-1i64..=1)
                .flat_map(|dy| (-1i64..=1).map(move |dx| (dx, dy)))
                .filter(|(dx, dy)| {
                    let pix = rgb(&without, (px[0] as i64 + dx) as u32, (px[1] as i64 + dy) as u32);
                    fit_lit_over(pix, palette::contact(), [0.0; 3], AMBIENT).1 <= 4
                })
                .count();
            assert!(fits >= 5, "contact at {point:?}: {fits} of 9 pixels have the contact colour");
            spheres += 1;
            // Inside the cone, off its axis (where the normal line runs).
            let side = out.cross(&to_eye).normalize();
            let q = c + out * (size * 0.5) + side * (size * 0.5 * friction as f32 * 0.5);
            let (qx, _) = camera.project(&q, W, H).unwrap();
            let (x, y) = (qx[0] as u32, qx[1] as u32);
            let with = shoot(&ctx, &mut r, &bare(&contacts, Some(k)), &camera);
            // Only where the picture behind is flat: the resolve of mixed-coverage pixels need not
            // be linear, so edges of lines and spheres are no place for a blending check.
            let flat = (y - 1..=y + 1).all(|yy| {
                (x - 1..=x + 1).all(|xx| level_diff(rgb(&without, xx, yy), rgb(&without, x, y)) <= 6)
            });
            if !flat {
                continue;
            }
            let (a, b) = (rgb(&with, x, y), rgb(&without, x, y));
            let (_, err) = fit_lit_over(a, palette::cone(), to_linear(b), AMBIENT);
            assert!(err <= 4, "cone at {point:?}: {a:?} is not the cone blended over {b:?} (off {err})");
            cones += 1;
        }
    }
    assert!(spheres >= 1 && cones >= 1, "{spheres} spheres and {cones} cones checked");
}

/// The entry of a ray into a box with half extents `h` at `pose` (slab test).
fn ray_box(o: Point3<f64>, d: Vector3<f64>, pose: &Isometry3<f64>, h: [f64; 3]) -> Option<f64> {
    let (lo, ld) = (pose.inverse() * o, pose.inverse_transform_vector(&d));
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for k in 0..3 {
        let (a, b) = ((-h[k] - lo[k]) / ld[k], (h[k] - lo[k]) / ld[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    (t0 <= t1 && t0 > 0.0).then_some(t0)
}

#[test]
fn picking_returns_the_ids_points_and_normals_a_cpu_ray_cast_finds() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let assets = Assets::default();
    let model = semgrasp_core::semantics::default_object::default_model(&LoadOptions::default()).unwrap();
    let p = prepare(model);
    let half = [0.015, 0.015, 0.02];
    let obstacle = Annotation {
        name: "block".into(),
        shape: PrimitiveShape::Box { half_extents: half },
        pose: Isometry3::translation(0.03, -0.04, 0.03),
        role: Role::Obstacle,
        tag: "part".into(),
    };
    let annotations = vec![obstacle.clone()];
    let mut v = view(&p, Show { primitives: true, ..Show::none() });
    v.annotations = &annotations;
    let camera = frame(&v, &assets, View::Iso, W as f32 / H as f32);
    let scene = compose(&v, &assets);
    let img = shoot(&ctx, &mut r, &scene, &camera);
    assert_snapshot("picking_mug_block", &img);
    let pixels: Vec<[u32; 2]> =
        (0..8).flat_map(|j| (0..10).map(move |i| [16 + 32 * i, 15 + 30 * j])).collect();
    let mut target = Target::new(&ctx, W, H).unwrap();
    let picks = r.pick(&ctx, &scene, &camera, &mut target, &pixels).unwrap();
    let expect = |x: f32, y: f32| {
        let (o, d) = camera.ray([x, y], W, H);
        let (o, d) = (o.cast::<f64>(), d.cast::<f64>());
        let mesh = ray_mesh(o, d, &p.model.mesh);
        let block = ray_box(o, d, &obstacle.pose, half);
        match (mesh, block) {
            (Some((tm, t)), b) if b.is_none_or(|tb| tm < tb) => {
                Some((PickTarget::Object, o + d * tm, Some(t)))
            }
            (_, Some(tb)) => Some((PickTarget::Primitive(0), o + d * tb, None)),
            _ => None,
        }
    };
    let (mut objects, mut blocks, mut empty) = (0, 0, 0);
    for (px, pick) in pixels.iter().zip(&picks) {
        let (x, y) = (px[0] as f32 + 0.5, px[1] as f32 + 0.5);
        let want = expect(x, y);
        // Skip pixels whose neighbourhood changes target: edges are a coin toss.
        let stable = [(-1.5, 0.0), (1.5, 0.0), (0.0, -1.5), (0.0, 1.5)]
            .iter()
            .all(|(dx, dy)| expect(x + dx, y + dy).map(|w| w.0) == want.map(|w| w.0));
        if !stable {
            continue;
        }
        match (want, pick) {
            (None, None) => empty += 1,
            (Some((target, point, tri)), Some(got)) => {
                assert_eq!(PickTarget::from_id(got.id), Some(target), "pixel {px:?}");
                let err = (Vector3::from(got.point).cast::<f64>() - point.coords).norm();
                assert!(
                    err < 5e-4,
                    "pixel {px:?}: picked point {:?} is {err} m from the ray hit {point}",
                    got.point
                );
                let n = Vector3::from(got.normal).cast::<f64>();
                let want_n = match tri {
                    Some(t) => p.model.mesh.area_vector(t).normalize(),
                    None => {
                        let local = obstacle.pose.inverse() * point;
                        let k = (0..3)
                            .max_by(|&a, &b| {
                                (local[a].abs() / half[a]).total_cmp(&(local[b].abs() / half[b]))
                            })
                            .unwrap();
                        let mut e = Vector3::zeros();
                        e[k] = local[k].signum();
                        obstacle.pose.rotation * e
                    }
                };
                assert!(n.dot(&want_n) > 2f64.to_radians().cos(), "pixel {px:?}: normal {n} vs {want_n}");
                if target == PickTarget::Object { objects += 1 } else { blocks += 1 }
            }
            (w, g) => panic!("pixel {px:?}: expected {:?}, picked {g:?}", w.map(|w| w.0)),
        }
    }
    assert!(
        objects >= 10 && blocks >= 2 && empty >= 10,
        "{objects} object, {blocks} block, {empty} empty pixels checked"
    );
}

#[test]
fn gpu_copies_are_cached_while_the_draw_list_holds_them_and_freed_after() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let assets = Assets::default();
    let mut s = RenderScene::default();
    add_primitives(&mut s, &assets, &all_primitives(), None);
    let camera =
        Camera::framing(Point3::new(-0.1, -0.1, -0.1), Point3::new(0.4, 0.1, 0.2), View::Front, 4.0 / 3.0);
    let first = shoot(&ctx, &mut r, &s, &camera);
    // Box, sphere, cylinder and cone are shared unit meshes; each capsule is its own.
    assert_eq!(r.cached(), (6, 0));
    let second = shoot(&ctx, &mut r, &s, &camera);
    assert_eq!(r.cached(), (6, 0));
    assert_eq!(common::snapshot::compare(&first, &second).0, 0, "the same scene renders the same image");
    drop(s);
    drop(assets);
    let empty = shoot(&ctx, &mut r, &RenderScene::default(), &camera);
    assert_eq!(r.cached(), (0, 0));
    assert!(empty.pixels().all(|p| level_diff([p[0], p[1], p[2]], to_srgb8(BACKGROUND)) == 0));
}
