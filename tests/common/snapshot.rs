//! Golden-image comparison for the screenshot tests, with one tolerance policy.
//!
//! Goldens live in `tests/snapshots/NAME.png` and come from the software adapter (lavapipe), the
//! one CI has. A pixel *differs* when any sRGB channel is more than [`CHANNEL_TOLERANCE`] levels
//! away from the golden; a comparison fails when more than [`PIXEL_FRACTION`] of the pixels
//! differ. Why these numbers:
//! - 8 levels (3 %): llvmpipe compiles its shaders for the host's vector width and may fuse
//!   multiply-adds differently on another CPU, which moves interpolated colours and texture
//!   filtering weights by a level or two; 8 leaves room for that and is still far below any
//!   change of a colour we choose (palette colours differ by 40+ levels).
//! - 0.5 % of the pixels: a sub-pixel shift in coverage rounding changes whole edge pixels by
//!   up to the edge's contrast; a 320×240 image has roughly 1000–3000 silhouette and line pixels,
//!   so a cap of 384 tolerates stray edge pixels but not a shifted or missing draw, which moves
//!   most of them.
//!
//! On failure `NAME.new.png` (what was rendered) and `NAME.diff.png` (differing pixels in red
//! over a faded golden) are written next to the golden (both git-ignored). With
//! `UPDATE_SNAPSHOTS=1` the golden is rewritten instead.

use image::RgbaImage;
use std::path::PathBuf;

/// Levels per sRGB channel a pixel may be off.
pub const CHANNEL_TOLERANCE: u8 = 8;
/// Fraction of pixels that may differ.
pub const PIXEL_FRACTION: f64 = 0.005;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("snapshots")
}

/// Pixels that differ, and the largest channel difference.
pub fn compare(a: &RgbaImage, b: &RgbaImage) -> (usize, u8, RgbaImage) {
    let mut diff = RgbaImage::new(a.width(), a.height());
    let mut count = 0;
    let mut worst = 0u8;
    for (x, y, pa) in a.enumerate_pixels() {
        let pb = b.get_pixel(x, y);
        let d = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
        worst = worst.max(d);
        let out = if d > CHANNEL_TOLERANCE {
            count += 1;
            image::Rgba([255, 0, 0, 255])
        } else {
            let g = (u16::from(pb[0]) + u16::from(pb[1]) + u16::from(pb[2])) / 3;
            let g = (128 + g / 2) as u8;
            image::Rgba([g, g, g, 255])
        };
        diff.put_pixel(x, y, out);
    }
    (count, worst, diff)
}

/// Compares `image` with the golden `name`, or rewrites it under `UPDATE_SNAPSHOTS=1`.
pub fn assert_snapshot(name: &str, image: &RgbaImage) {
    let golden_path = dir().join(format!("{name}.png"));
    let new_path = dir().join(format!("{name}.new.png"));
    let diff_path = dir().join(format!("{name}.diff.png"));
    if std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(dir()).unwrap();
        image.save(&golden_path).unwrap();
        let _ = std::fs::remove_file(&new_path);
        let _ = std::fs::remove_file(&diff_path);
        return;
    }
    let golden = match image::open(&golden_path) {
        Ok(g) => g.to_rgba8(),
        Err(e) => {
            image.save(&new_path).unwrap();
            panic!(
                "golden {} cannot be read ({e}); wrote {} — run with UPDATE_SNAPSHOTS=1 to accept it",
                golden_path.display(),
                new_path.display()
            );
        }
    };
    if golden.dimensions() != image.dimensions() {
        image.save(&new_path).unwrap();
        panic!(
            "{name}: rendered {:?}, golden {:?}; wrote {}",
            image.dimensions(),
            golden.dimensions(),
            new_path.display()
        );
    }
    let (count, worst, diff) = compare(image, &golden);
    let cap = (PIXEL_FRACTION * f64::from(image.width() * image.height())) as usize;
    if count > cap {
        image.save(&new_path).unwrap();
        diff.save(&diff_path).unwrap();
        panic!(
            "{name}: {count} pixels differ by more than {CHANNEL_TOLERANCE} levels (cap {cap}, worst {worst}); \
             wrote {} and {}",
            new_path.display(),
            diff_path.display()
        );
    }
    let _ = std::fs::remove_file(&new_path);
    let _ = std::fs::remove_file(&diff_path);
}
