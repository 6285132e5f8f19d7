//! The `/refine` query: `eye=x,y,z&target=x,y,z&up=x,y,z&vfov=deg&width=W&height=H`
//! (and an optional `view=N`, the page's view id, echoed back) parsed into a
//! validated [`Camera`], or a message for a 400 answer that names the
//! parameter at fault.

use crate::base::error::Location;
use crate::scene::camera::Camera;

/// Largest refinement side in pixels: one `/refine` at 2048 x 2048 of the
/// Cornell box takes seconds; anything larger is a mistake or an attack.
pub const MAX_REFINE_SIDE: u32 = 2048;

/// A parsed `/refine` request.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineQuery {
    pub camera: Camera,
    /// The page's view id (`view=`), echoed in the `X-View-Id` header so the
    /// page can drop answers for views that are no longer current.
    pub view: Option<u64>,
}

/// Decodes `%XX` escapes and `+` (URLSearchParams writes `,` as `%2C`).
fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'%' => {
                let hex = s
                    .get(i + 1..i + 3)
                    .and_then(|h| u8::from_str_radix(h, 16).ok())
                    .ok_or_else(|| format!("bad percent escape in {s:?}"))?;
                out.push(hex);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).map_err(|_| format!("{s:?} is not UTF-8"))
}

/// A finite number.
fn number(key: &str, s: &str) -> Result<f32, String> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("{key}: {s:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{key}: {s:?} is not a finite number"));
    }
    Ok(v)
}

/// Three finite numbers separated by commas.
fn vec3(key: &str, s: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!(
            "{key}: expected three numbers x,y,z, got {} value(s) in {s:?}",
            parts.len()
        ));
    }
    Ok([
        number(key, parts[0])?,
        number(key, parts[1])?,
        number(key, parts[2])?,
    ])
}

/// An image side in 1..=MAX_REFINE_SIDE.
fn side(key: &str, s: &str) -> Result<u32, String> {
    let v: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("{key}: {s:?} is not a whole number of pixels"))?;
    if v == 0 || v > MAX_REFINE_SIDE {
        return Err(format!(
            "{key}: {v} is outside 1..={MAX_REFINE_SIDE} pixels"
        ));
    }
    Ok(v)
}

/// Parses the query string (the part after `?`). Every parameter but `view`
/// is required, each once; unknown parameters are refused (a typo would
/// otherwise render the wrong view silently).
pub fn parse_refine(query: &str) -> Result<RefineQuery, String> {
    const KEYS: [&str; 7] = ["eye", "target", "up", "vfov", "width", "height", "view"];
    let mut values: [Option<String>; 7] = Default::default();
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair
            .split_once('=')
            .ok_or_else(|| format!("{pair:?} is not key=value"))?;
        let k = percent_decode(k)?;
        let i = KEYS
            .iter()
            .position(|&key| key == k)
            .ok_or_else(|| format!("unknown parameter {k:?} (expected {})", KEYS.join(", ")))?;
        if values[i].is_some() {
            return Err(format!("{k} given twice"));
        }
        values[i] = Some(percent_decode(v)?);
    }
    let get = |i: usize| {
        values[i]
            .as_deref()
            .ok_or_else(|| format!("missing parameter {}", KEYS[i]))
    };
    let vfov = number("vfov", get(3)?)?;
    if !(vfov > 0.0 && vfov < 179.0) {
        return Err(format!("vfov: {vfov} is outside (0, 179) degrees"));
    }
    let camera = Camera {
        eye: vec3("eye", get(0)?)?,
        target: vec3("target", get(1)?)?,
        up: vec3("up", get(2)?)?,
        vfov_deg: vfov,
        width: side("width", get(4)?)?,
        height: side("height", get(5)?)?,
    };
    camera
        .validate(&Location::file("/refine"))
        .map_err(|e| e.to_string())?;
    let view = match values[6].as_deref() {
        None => None,
        Some(s) => Some(
            s.parse::<u64>()
                .map_err(|_| format!("view: {s:?} is not a view id (a whole number)"))?,
        ),
    };
    Ok(RefineQuery { camera, view })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "eye=278,273,-800&target=278,273,0&up=0,1,0&vfov=39.3077&width=64&height=48";

    #[test]
    fn a_good_query_is_the_camera_it_names() {
        let q = parse_refine(GOOD).unwrap();
        assert_eq!(
            q.camera,
            Camera {
                eye: [278.0, 273.0, -800.0],
                target: [278.0, 273.0, 0.0],
                up: [0.0, 1.0, 0.0],
                vfov_deg: 39.3077,
                width: 64,
                height: 48,
            }
        );
        assert_eq!(q.view, None);
        // URLSearchParams's escapes, any order, a view id.
        let q2 = parse_refine(
            "height=48&width=64&view=7&vfov=39.3077&up=0%2C1%2C0&target=278,273,0&eye=278%2C273%2C-800",
        )
        .unwrap();
        assert_eq!(q2.camera, q.camera);
        assert_eq!(q2.view, Some(7));
    }

    #[test]
    fn bad_queries_name_what_is_wrong() {
        let cases = [
            ("eye=a,b,c", "eye"),
            ("eye=1,2", "three numbers"),
            ("eye=1,2,3,4", "three numbers"),
            ("eye=NaN,0,0", "finite"),
            ("eye=inf,0,0", "finite"),
            ("up=0,0,0", "up"),
            ("up=0,0,1", "parallel"),
            ("vfov=0", "vfov"),
            ("vfov=180", "vfov"),
            ("vfov=-5", "vfov"),
            ("width=0", "width"),
            ("width=2049", "width"),
            ("height=99999999999", "height"),
            ("width=1.5", "width"),
            ("target=278,273,-800", "coincide"),
        ];
        for (bad, word) in cases {
            let key = bad.split('=').next().unwrap();
            let q: Vec<String> = GOOD
                .split('&')
                .map(|p| {
                    if p.starts_with(&format!("{key}=")) {
                        bad.to_string()
                    } else {
                        p.to_string()
                    }
                })
                .collect();
            let e = parse_refine(&q.join("&")).unwrap_err();
            assert!(e.contains(word), "{bad}: {e}");
        }
        assert!(parse_refine(&GOOD.replace("&height=48", ""))
            .unwrap_err()
            .contains("missing parameter height"));
        assert!(parse_refine(&format!("{GOOD}&width=3"))
            .unwrap_err()
            .contains("twice"));
        assert!(parse_refine(&format!("{GOOD}&fov=3"))
            .unwrap_err()
            .contains("unknown parameter"));
        assert!(parse_refine(&format!("{GOOD}&view=x")).is_err());
        assert!(parse_refine(&format!("{GOOD}&junk")).is_err());
        assert!(parse_refine("eye=%zz").is_err());
        assert!(parse_refine("").is_err());
        // The largest side is accepted.
        let big = GOOD.replace("width=64", "width=2048");
        assert_eq!(parse_refine(&big).unwrap().camera.width, 2048);
    }
}
