//! Which answer a request gets, from its method and raw URL alone: the
//! viewer's own embedded assets, the baked scene, the camera, the settings
//! the page needs, and `/refine`. Paths are matched exactly against this
//! fixed table, never joined onto a folder, so no URL (`/../Cargo.toml`,
//! `/%2e%2e/...`, `/assets/../../etc/passwd`) can name anything else: it is
//! simply not in the table (404).

/// One of the viewer's files, embedded in the binary (works offline).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Asset {
    pub path: &'static str,
    pub content_type: &'static str,
    pub body: &'static [u8],
}

/// The page and its scripts (`src/view/assets/`).
pub const ASSETS: [Asset; 3] = [
    Asset {
        path: "/",
        content_type: "text/html; charset=utf-8",
        body: include_bytes!("assets/index.html"),
    },
    Asset {
        path: "/viewer.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("assets/viewer.js"),
    },
    Asset {
        path: "/glb.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("assets/glb.js"),
    },
];

/// What a request asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Route<'u> {
    Asset(Asset),
    /// `/scene.glb`: the baked mesh.
    Scene,
    /// `/camera`: the start view as camera JSON (what `--camera` reads).
    Camera,
    /// `/config`: exposure and limits the page needs.
    Config,
    /// `/refine?...`: the query string.
    Refine(&'u str),
    NotFound,
    /// Anything but GET.
    MethodNotAllowed,
}

/// Routes a request. A query string is allowed on the page (`/?bench=1`)
/// and on `/refine`; elsewhere it is ignored.
pub fn route<'u>(method: &str, url: &'u str) -> Route<'u> {
    if method != "GET" {
        return Route::MethodNotAllowed;
    }
    let (path, query) = url.split_once('?').unwrap_or((url, ""));
    match path {
        "/scene.glb" => Route::Scene,
        "/camera" => Route::Camera,
        "/config" => Route::Config,
        "/refine" => Route::Refine(query),
        _ => ASSETS
            .iter()
            .find(|a| a.path == path)
            .map_or(Route::NotFound, |a| Route::Asset(*a)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_all_there_is() {
        assert!(matches!(route("GET", "/"), Route::Asset(a) if a.path == "/"));
        assert!(matches!(route("GET", "/?bench=1"), Route::Asset(a) if a.path == "/"));
        for js in ["/viewer.js", "/glb.js"] {
            assert!(
                matches!(route("GET", js), Route::Asset(a) if a.path == js && a.content_type.starts_with("text/javascript"))
            );
        }
        assert_eq!(route("GET", "/scene.glb"), Route::Scene);
        assert_eq!(route("GET", "/camera"), Route::Camera);
        assert_eq!(route("GET", "/refine?a=b"), Route::Refine("a=b"));
        assert_eq!(route("GET", "/refine"), Route::Refine(""));
        for bad in [
            "/../Cargo.toml",
            "/%2e%2e/Cargo.toml",
            "/%2e%2e/%2e%2e/etc/passwd",
            "/assets/../../etc/passwd",
            "/viewer.js/../../Cargo.toml",
            "//etc/passwd",
            "/index.html",
            "/src/view/assets/viewer.js",
            "viewer.js",
            "",
            "/refine/../Cargo.toml",
        ] {
            assert_eq!(route("GET", bad), Route::NotFound, "{bad}");
        }
        for m in ["POST", "PUT", "DELETE", "HEAD", "get"] {
            assert_eq!(route(m, "/"), Route::MethodNotAllowed, "{m}");
        }
    }

    #[test]
    fn the_page_and_script_are_embedded() {
        let page = std::str::from_utf8(ASSETS[0].body).unwrap();
        assert!(page.contains("/viewer.js") && page.contains("/glb.js"));
        let js = std::str::from_utf8(ASSETS[1].body).unwrap();
        let glb = std::str::from_utf8(ASSETS[2].body).unwrap();
        // Nothing is fetched from elsewhere: the page works offline.
        for s in [page, js, glb] {
            assert!(!s.contains("http://") && !s.contains("https://"));
        }
    }
}
