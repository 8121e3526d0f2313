//! Wavefront MTL reader: material names, diffuse colours and diffuse texture maps.
//!
//! In: MTL bytes and the MTL's path (texture paths are relative to its folder). Out: materials
//! and warnings; an MTL never fails the load. `map_Kd` options (`-s`, `-o`, `-bm`, ...) are
//! skipped, trailing spaces and backslashes are tolerated.

use crate::semantics::Material;
use std::path::Path;

fn option_args(opt: &str) -> usize {
    match opt {
        "-o" | "-s" | "-t" => 3,
        "-mm" => 2,
        _ => 1, // -blendu -blendv -bm -boost -cc -clamp -imfchan -texres -type
    }
}

/// Parses MTL bytes.
pub fn parse(bytes: &[u8], path: &Path) -> (Vec<Material>, Vec<String>) {
    if bytes.contains(&0) || std::str::from_utf8(bytes).is_err() {
        let warning = format!(
            "{}: not a text material library (binary or not UTF-8); its materials are ignored",
            path.display()
        );
        return (Vec::new(), vec![warning]);
    }
    let text = String::from_utf8_lossy(bytes);
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut mats: Vec<Material> = Vec::new();
    let mut warnings = Vec::new();
    for (ln, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("").trim();
        let mut it = content.split_ascii_whitespace();
        let Some(key) = it.next() else { continue };
        match key {
            "newmtl" => mats.push(Material {
                name: content[key.len()..].trim().to_string(),
                diffuse: [0.8; 3],
                texture: None,
            }),
            "Kd" => {
                let vals: Vec<f32> = it.filter_map(|t| t.parse().ok()).collect();
                match (mats.last_mut(), vals.as_slice()) {
                    (Some(m), [r, g, b, ..]) if [r, g, b].iter().all(|v| v.is_finite()) => {
                        m.diffuse = [*r, *g, *b]
                    }
                    _ => warnings.push(format!("{}:{}: unusable Kd line", path.display(), ln + 1)),
                }
            }
            "map_Kd" => {
                let toks: Vec<&str> = it.collect();
                let mut i = 0;
                while i < toks.len() && toks[i].starts_with('-') && toks.len() - i > 1 {
                    let n = option_args(toks[i]);
                    i += 1;
                    // -o/-s/-t take 1 to 3 numbers.
                    let mut k = 0;
                    while k < n && i < toks.len() - 1 && toks[i].parse::<f64>().is_ok() {
                        i += 1;
                        k += 1;
                    }
                    if k == 0 && n == 1 && i < toks.len() - 1 {
                        i += 1; // a word argument such as `-imfchan r` or `-clamp on`
                    }
                }
                let name = toks[i.min(toks.len())..].join(" ").replace('\\', "/");
                match mats.last_mut() {
                    Some(m) if !name.is_empty() => m.texture = Some(dir.join(name)),
                    _ => warnings.push(format!(
                        "{}:{}: map_Kd without a material or file",
                        path.display(),
                        ln + 1
                    )),
                }
            }
            _ => {}
        }
    }
    (mats, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn map_kd_with_trailing_space_and_options() {
        let src = b"newmtl a\nKd 1 0.5 0\nmap_Kd texture_map.jpg \nnewmtl b\nmap_Kd -s 1 1 1 -bm 0.5 sub\\tex.png\n";
        let (m, w) = parse(src, Path::new("/x/y.mtl"));
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(m[0].texture.as_deref(), Some(Path::new("/x/texture_map.jpg")));
        assert_eq!(m[0].diffuse, [1.0, 0.5, 0.0]);
        assert_eq!(m[1].texture.as_deref(), Some(Path::new("/x/sub/tex.png")));
    }

    /// Issue 23, row 15: binary garbage named as an MTL is reported, not silently empty.
    #[test]
    fn binary_mtl_is_a_warning_naming_the_file() {
        let (m, w) =
            parse(&[0x89, b'P', b'N', b'G', 0, 0, 0xff, 0xfe, b'\n', 0x01], Path::new("/x/junk.mtl"));
        assert!(m.is_empty());
        assert!(
            w.len() == 1 && w[0].contains("/x/junk.mtl") && w[0].contains("not a text material library"),
            "{w:?}"
        );
    }
}
