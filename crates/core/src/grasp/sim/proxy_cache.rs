//! The proxies of a hand's detailed pieces, cached on disk: building them is most of the cost of
//! preparing a detailed hand (Shadow: 1.26 of 1.46 G instructions of `PlanHand::new`), and the
//! same pieces always give the same proxies.
//!
//! In: the pieces' hull vertices (every piece of the hand, in order) and a cache folder. Out:
//! per piece, the proxy's vertices where it gets one (more than [`MIN_VERTICES`] vertices, the
//! tolerance met with a third of them or fewer), else `None`. The file is
//! `proxies-HASH.json` in the folder, HASH over the pieces' vertices (their bits) and the proxy
//! settings; a file that cannot be read or does not fit the pieces is rebuilt and rewritten
//! (through a temporary file renamed into place), one that cannot be written is skipped.
//! JSON floats round-trip exactly, so a cached proxy is bit for bit the one built.

use super::proxy::{MAX_VERTICES, MIN_VERTICES, TOLERANCE, proxy};
use nalgebra::Point3;
use std::path::{Path, PathBuf};

/// Bumped whenever the proxy construction changes what it builds.
const FORMAT: u64 = 1;

/// The proxy of one piece, where it gets one.
pub fn build(points: &[Point3<f64>]) -> Option<Vec<Point3<f64>>> {
    if points.len() <= MIN_VERTICES {
        return None;
    }
    let (pts, _) = proxy(points, TOLERANCE, MAX_VERTICES)?;
    // Worth a second stage only where it cuts the vertices to a third or less.
    (3 * pts.len() <= points.len()).then_some(pts)
}

/// The cache file of `pieces` in `dir`.
pub fn file(pieces: &[&[Point3<f64>]], dir: &Path) -> PathBuf {
    dir.join(file_name(pieces))
}

/// The cache file's name for `pieces` (`proxies-HASH.json`).
pub fn file_name(pieces: &[&[Point3<f64>]]) -> String {
    let mut h = crate::fnv::Fnv::new();
    let mut eat = |x: u64| h.eat(x.to_le_bytes());
    for x in [FORMAT, MIN_VERTICES as u64, MAX_VERTICES as u64, TOLERANCE.to_bits()] {
        eat(x);
    }
    for piece in pieces {
        eat(piece.len() as u64);
        for p in *piece {
            p.coords.iter().for_each(|c| eat(c.to_bits()));
        }
    }
    format!("proxies-{:016x}.json", h.finish())
}

type Raw = Vec<Option<Vec<[f64; 3]>>>;

/// Whether `raw` is a proxy list for `pieces`: one entry per piece, each `None` or at least 4
/// finite vertices, and only for pieces that can have one.
fn fits(raw: &Raw, pieces: &[&[Point3<f64>]]) -> bool {
    raw.len() == pieces.len()
        && raw.iter().zip(pieces).all(|(r, p)| match r {
            None => true,
            Some(v) => p.len() > MIN_VERTICES && v.len() >= 4 && v.iter().flatten().all(|c| c.is_finite()),
        })
}

/// The proxies of `pieces` through the cache folder `dir` (`None`: built, not cached). A hand
/// without a detailed piece (none over [`MIN_VERTICES`]) has none to build and no file.
pub fn proxies(pieces: &[&[Point3<f64>]], dir: Option<&Path>) -> Vec<Option<Vec<Point3<f64>>>> {
    if pieces.iter().all(|p| p.len() <= MIN_VERTICES) {
        return vec![None; pieces.len()];
    }
    let path = dir.map(|d| file(pieces, d));
    if let Some(f) = &path
        && let Ok(text) = std::fs::read_to_string(f)
        && let Ok(raw) = serde_json::from_str::<Raw>(&text)
        && fits(&raw, pieces)
    {
        return raw.into_iter().map(|r| r.map(|v| v.into_iter().map(Point3::from).collect())).collect();
    }
    let built: Vec<Option<Vec<Point3<f64>>>> = pieces.iter().map(|p| build(p)).collect();
    if let Some(f) = &path
        && let Some(text) = to_json(&built)
    {
        crate::grasp::hand::assets::write_cache_file(f, &text);
    }
    built
}

/// The cache file's text for the proxies `built` ([`proxies`]' answer).
pub fn to_json(built: &[Option<Vec<Point3<f64>>>]) -> Option<String> {
    let raw: Raw =
        built.iter().map(|b| b.as_ref().map(|v| v.iter().map(|p| [p.x, p.y, p.z]).collect())).collect();
    serde_json::to_string(&raw).ok()
}

/// The cache file of a hand whose pieces are `pieces`, as (file name, text), its proxies read
/// from or built through the cache folder `dir`; `None` for a hand without a detailed piece.
pub fn entry(pieces: &[&[Point3<f64>]], dir: Option<&Path>) -> Option<(String, String)> {
    if pieces.iter().all(|p| p.len() <= MIN_VERTICES) {
        return None;
    }
    to_json(&proxies(pieces, dir)).map(|text| (file_name(pieces), text))
}

/// The default cache folder: `proxies` under the first of the semgrasp cache folders
/// ([`crate::grasp::hand::assets::cache_roots`]).
pub fn default_dir() -> Option<PathBuf> {
    crate::grasp::hand::assets::cache_roots().into_iter().next().map(|d| d.join("proxies"))
}
