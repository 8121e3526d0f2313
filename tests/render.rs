//! Screenshot regression tests of the renderer on the software adapter, part 1: the scanned
//! objects. Each scene is also checked against independent facts: texture colours at the UV a
//! CPU ray cast finds under the documented shading, the silhouette from the camera matrix,
//! alpha blending of planes, superquadric wires where they project. Goldens and the tolerance
//! policy: `common/snapshot.rs`, `docs/rendering.md`.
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
use nalgebra::{Matrix4, Point3, Vector3};
use semgrasp_render::{AMBIENT, BACKGROUND, Camera, RenderScene, Renderer, View};
use semgrasp_view::{Assets, PickTarget, Show, compose, frame};

#[test]
fn textured_mug_shows_its_texture_under_the_headlight_and_its_projected_silhouette() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let p = prepare(ycb("ycb_025_mug"));
    let v = view(&p, Show::none());
    let assets = Assets::default();
    let camera = frame(&v, &assets, View::Iso, W as f32 / H as f32);
    let scene = compose(&v, &assets);
    let img = shoot(&ctx, &mut r, &scene, &camera);
    assert_snapshot("mug_textured", &img);

    // Silhouette: the pick pass's object pixels against the CPU coverage of the projected mesh.
    let id = ids(&ctx, &mut r, &scene, &camera);
    let cover = coverage(&p.mesh, &Matrix4::identity(), &camera, W, H);
    let covered = cover.iter().filter(|&&c| c).count();
    let mismatched = (0..id.len()).filter(|&k| (id[k] == PickTarget::Object.id()) != cover[k]).count();
    assert!(covered > 8000, "the mug covers {covered} pixels");
    assert!(mismatched * 200 <= covered, "{mismatched} of {covered} silhouette pixels disagree");
    // And the colour image has background exactly where nothing is covered.
    let bg = to_srgb8(BACKGROUND);
    let stray = (0..id.len())
        .filter(|&k| !cover[k] && level_diff(rgb(&img, k as u32 % W, k as u32 / W), bg) > 2)
        .filter(|&k| {
            // Antialiased edge pixels next to covered ones are blends.
            let (x, y) = ((k as u32 % W) as i64, (k as u32 / W) as i64);
            !(-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (xx, yy) = (x + dx, y + dy);
                    xx >= 0
                        && yy >= 0
                        && xx < W as i64
                        && yy < H as i64
                        && cover[(yy * W as i64 + xx) as usize]
                })
            })
        })
        .count();
    assert_eq!(stray, 0, "pixels drawn outside the silhouette");

    check_texture(&p, &camera, &img, 10, 12);
}

/// At pixels on the object, a CPU ray cast through the pixel centre finds the triangle and
/// its texture coordinate; where 90 % of the texels over the pixel's footprint (from the
/// texture coordinates one pixel over) are within `smooth` levels of their mean, the pixel is the texture's mean
/// there times the headlight shading `AMBIENT + (1 − AMBIENT)·|n·l|` (n: the interpolated
/// vertex normal), within `tolerance` levels, for 90 % of the samples.
fn check_texture(p: &Prepared, camera: &Camera, img: &RgbaImage, smooth: u8, tolerance: u8) {
    let tex = &p.model.texture.as_ref().unwrap().image;
    let (tw, th) = (f64::from(tex.width()), f64::from(tex.height()));
    let m = &p.model.mesh;
    let uv_at = |x: f32, y: f32| {
        let (o, d) = camera.ray([x, y], W, H);
        let (o, d) = (o.cast::<f64>(), d.cast::<f64>());
        ray_mesh_bary(o, d, m).map(|(dist, t, [b1, b2])| {
            let w = [1.0 - b1 - b2, b1, b2];
            let uv = (0..3).fold([0f64; 2], |a, k| {
                [a[0] + w[k] * f64::from(m.uvs[3 * t + k][0]), a[1] + w[k] * f64::from(m.uvs[3 * t + k][1])]
            });
            let n = (0..3)
                .fold(Vector3::zeros(), |a, k| a + Vector3::from(m.normals[3 * t + k]).cast::<f64>() * w[k]);
            (uv, n.normalize(), -d, dist)
        })
    };
    let (mut checked, mut good) = (0, 0);
    for y in (2..H - 2).step_by(5) {
        for x in (2..W - 2).step_by(5) {
            let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
            let Some((uv, n, to_eye, _)) = uv_at(cx, cy) else { continue };
            let (Some(ux), Some(uy)) = (uv_at(cx + 1.0, cy), uv_at(cx, cy + 1.0)) else { continue };
            let rho = [ux.0, uy.0]
                .iter()
                .map(|q| ((q[0] - uv[0]) * tw).abs().max(((q[1] - uv[1]) * th).abs()))
                .fold(0.0, f64::max);
            // A texture seam between the neighbours (a footprint far beyond the 30 texels per pixel
            // the densest print here has): no footprint to speak of.
            if rho > 64.0 {
                continue;
            }
            let r = rho.ceil().max(1.0) as i64;
            let (tx, ty) = ((uv[0].rem_euclid(1.0) * tw) as i64, ((1.0 - uv[1]).rem_euclid(1.0) * th) as i64);
            let mut sum = [0f32; 3];
            let mut texels = Vec::new();
            for dy in -r..=r {
                for dx in -r..=r {
                    let q = tex.get_pixel(
                        (tx + dx).rem_euclid(tw as i64) as u32,
                        (ty + dy).rem_euclid(th as i64) as u32,
                    );
                    let l = to_linear([q[0], q[1], q[2]]);
                    texels.push([q[0], q[1], q[2]]);
                    (0..3).for_each(|k| sum[k] += l[k]);
                }
            }
            let mean = sum.map(|s| s / texels.len() as f32);
            let mean8 = to_srgb8(mean);
            let mut dev: Vec<u8> = texels.iter().map(|t| level_diff(*t, mean8)).collect();
            dev.sort_unstable();
            if dev[dev.len() * 9 / 10] > smooth {
                continue;
            }
            let shade = AMBIENT + (1.0 - AMBIENT) * n.dot(&to_eye).abs() as f32;
            let expected = to_srgb8(mean.map(|v| v * shade));
            checked += 1;
            if level_diff(rgb(img, x, y), expected) <= tolerance {
                good += 1;
            }
        }
    }
    assert!(checked >= 20, "only {checked} smooth texture samples");
    assert!(good * 10 >= checked * 9, "{good} of {checked} texture samples match their texel colour");
}

/// Pixels covered by exactly one of the quads (CPU ray casts) and not by the object: there the
/// image must be the quad's colour blended over the background.
fn check_plane_pixels(
    img: &RgbaImage,
    camera: &Camera,
    quads: &[(Matrix4<f32>, [f32; 4])],
    object: &[bool],
) -> usize {
    let inverses: Vec<Matrix4<f32>> = quads.iter().map(|q| q.0.try_inverse().unwrap()).collect();
    let mut checked = 0;
    for y in (4..H - 4).step_by(3) {
        for x in (4..W - 4).step_by(3) {
            // Off the object and its antialiased edge.
            if (y - 2..=y + 2).any(|yy| (x - 2..=x + 2).any(|xx| object[(yy * W + xx) as usize])) {
                continue;
            }
            let (o, d) = camera.ray([x as f32 + 0.5, y as f32 + 0.5], W, H);
            // Where the ray meets each quad's plane in front of the eye, in the quad's frame.
            let local: Vec<Option<[f32; 2]>> = inverses
                .iter()
                .map(|inv| {
                    let (lo, ld) = (inv.transform_point(&o), inv.transform_vector(&d));
                    let t = -lo.z / ld.z;
                    (ld.z.abs() >= 1e-9 && t > 0.0).then(|| [lo.x + ld.x * t, lo.y + ld.y * t])
                })
                .collect();
            // Inside, away from the quad's border, where antialiasing blends.
            let hits: Vec<usize> = (0..quads.len())
                .filter(|&i| local[i].is_some_and(|q| q[0].abs() < 0.97 && q[1].abs() < 0.97))
                .collect();
            let near_border = local.iter().flatten().any(|q| (q[0].abs().max(q[1].abs()) - 1.0).abs() < 0.03);
            if hits.len() != 1 || near_border {
                continue;
            }
            let expected = to_srgb8(over(quads[hits[0]].1, BACKGROUND));
            let got = rgb(img, x, y);
            assert!(level_diff(got, expected) <= 2, "pixel ({x}, {y}) is {got:?}, plane blend {expected:?}");
            checked += 1;
        }
    }
    checked
}

fn plane_quads(scene: &RenderScene) -> Vec<(Matrix4<f32>, [f32; 4])> {
    scene
        .instances
        .iter()
        .filter(|i| {
            matches!(
                PickTarget::from_id(i.pick),
                Some(PickTarget::StablePlane(_) | PickTarget::MiddlePlane(_))
            )
        })
        .map(|i| (i.transform, i.colour))
        .collect()
}

#[test]
fn cracker_box_stable_planes_leave_the_box_visible_and_its_table_blends_under_it() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let p = prepare(ycb("ycb_003_cracker_box"));
    let mut v = view(&p, Show { stable_planes: true, ..Show::none() });
    v.stable_plane = Some(0);
    let assets = Assets::default();
    let camera = frame(&v, &assets, View::Iso, W as f32 / H as f32);
    let scene = compose(&v, &assets);
    let img = shoot(&ctx, &mut r, &scene, &camera);
    assert_snapshot("cracker_box_stable_planes", &img);
    // The plane stood on is a table (the shared quad); every other plane a contact patch.
    let planes: Vec<_> = scene
        .instances
        .iter()
        .filter(|i| matches!(PickTarget::from_id(i.pick), Some(PickTarget::StablePlane(_))))
        .collect();
    assert_eq!(planes.len(), p.model.properties.stable_planes.len());
    let tables: Vec<(Matrix4<f32>, [f32; 4])> = planes
        .iter()
        .filter(|i| std::sync::Arc::ptr_eq(&i.mesh, &assets.quad))
        .map(|i| (i.transform, i.colour))
        .collect();
    assert_eq!(tables.len(), 1);
    assert_eq!(planes[0].pick, PickTarget::StablePlane(0).id());
    let object = coverage(&p.mesh, &Matrix4::identity(), &camera, W, H);
    let checked = check_plane_pixels(&img, &camera, &tables, &object);
    assert!(checked > 100, "{checked} table pixels checked");
    // The box stays visible: nine in ten of its pixels are as they are without the planes (the
    // planes drawn as large quads through the faces fogged all of them).
    let bare = compose(&view(&p, Show::none()), &assets);
    let plain = shoot(&ctx, &mut r, &bare, &camera);
    let (mut on, mut same) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            if object[(y * W + x) as usize] {
                on += 1;
                same += usize::from(level_diff(rgb(&img, x, y), rgb(&plain, x, y)) <= 8);
            }
        }
    }
    assert!(same * 10 >= on * 9, "only {same} of the box's {on} pixels are unchanged by the planes");
    // The box's print has large flat colours: a strict texture check on it without the planes.
    check_texture(&p, &camera, &plain, 8, 10);
}

#[test]
fn mustard_bottle_middle_planes_blend_over_the_background() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let p = prepare(ycb("ycb_006_mustard_bottle"));
    let v = view(&p, Show { middle_planes: true, ..Show::none() });
    let assets = Assets::default();
    let camera = frame(&v, &assets, View::Iso, W as f32 / H as f32);
    let scene = compose(&v, &assets);
    let img = shoot(&ctx, &mut r, &scene, &camera);
    assert_snapshot("mustard_middle_planes", &img);
    let quads = plane_quads(&scene);
    assert_eq!(quads.len(), 3);
    // Each plane passes through the bounding box's centre with its axis as normal.
    let obb = &p.model.properties.obb;
    for (i, (m, _)) in quads.iter().enumerate() {
        let n = m.transform_vector(&Vector3::z()).normalize();
        assert!(n.dot(&obb.axes[i].cast()).abs() > 0.9999);
        assert!((m.transform_point(&Point3::origin()) - obb.center.cast()).norm() < 1e-6);
    }
    let object = coverage(&p.mesh, &Matrix4::identity(), &camera, W, H);
    let checked = check_plane_pixels(&img, &camera, &quads, &object);
    assert!(checked > 100, "{checked} single-plane pixels checked");
}

#[test]
fn superquadric_wireframes_lie_on_their_projected_surfaces() {
    let Some(ctx) = context() else { return };
    let mut r = Renderer::new(&ctx);
    let assets = Assets::default();
    let p = prepare(ycb("ycb_006_mustard_bottle"));
    let d = semgrasp_core::grasp::superquadric::decompose_mesh(&p.model.mesh, &Default::default()).unwrap();
    let parts: Vec<_> = d.parts.iter().map(|part| part.sq.clone()).collect();
    let mut v = view(&p, Show { superquadrics: true, ..Show::none() });
    v.superquadrics = &parts;
    let camera = frame(&v, &assets, View::Front, W as f32 / H as f32);
    let scene = compose(&v, &assets);
    let img = shoot(&ctx, &mut r, &scene, &camera);
    assert_snapshot("superquadrics_overlay", &img);
    let plain = shoot(&ctx, &mut r, &compose(&view(&p, Show::none()), &assets), &camera);
    // Projected wire samples every ~half pixel.
    let mut samples: Vec<[f32; 2]> = Vec::new();
    for l in &scene.lines {
        let (Some((a, _)), Some((b, _))) =
            (camera.project(&l.a.into(), W, H), camera.project(&l.b.into(), W, H))
        else {
            continue;
        };
        let n = (((b[0] - a[0]).hypot(b[1] - a[1])) * 2.0).ceil().max(1.0) as usize;
        samples.extend((0..=n).map(|k| {
            let t = k as f32 / n as f32;
            [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
        }));
    }
    let mut changed = 0;
    let mut far = 0;
    for y in 0..H {
        for x in 0..W {
            if level_diff(rgb(&img, x, y), rgb(&plain, x, y)) <= 8 {
                continue;
            }
            changed += 1;
            let c = [x as f32 + 0.5, y as f32 + 0.5];
            if !samples.iter().any(|s| (s[0] - c[0]).hypot(s[1] - c[1]) <= 1.5) {
                far += 1;
            }
        }
    }
    assert!(changed > 300, "only {changed} wire pixels");
    assert!(far * 100 <= changed, "{far} of {changed} changed pixels are off every projected wire");
}
