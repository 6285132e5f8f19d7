//! The result of the preprocess: the mesh and the diffuse radiosity at every
//! element and vertex. It is view-independent; the postprocess renders any
//! number of views from it without seeing solver internals.

use std::time::Instant;

use crate::color::Rgb;
use crate::error::{Error, Result};
use crate::hemicube::decode_mirror_chain;

/// Most element-to-patch pairs a mesh may have (each stored factor takes 8
/// bytes, twice during the solve): about 16 GB in the worst case.
pub const MAX_FORM_FACTORS: f64 = 1e9;
use crate::mesh::Mesh;
use crate::progress::Progress;
use crate::radiosity::raycast::daylight::element_direct_light;
use crate::radiosity::raycast::{self, RaycastReport};
use crate::radiosity::{solve_progressive, FormFactorStats, FormFactors, SolveReport, System};
use crate::scene::Scene;
use crate::settings::{Method, Settings, AUTO_HEMICUBE_PAIRS};

/// How the preprocess went: sizes, timings and numerical symptoms.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct PreprocessReport {
    pub n_surfaces: usize,
    pub n_patches: usize,
    pub n_elements: usize,
    pub n_vertices: usize,
    pub hemicube_resolution: u32,
    pub form_factors: FormFactorStats,
    pub n_form_factors: usize,
    /// Factors stored for paths through mirror and filter windows.
    pub n_window_factors: usize,
    pub solve: SolveReport,
    pub seconds_mesh: f64,
    pub seconds_form_factors: f64,
    pub seconds_solve: f64,
    /// Adaptive subdivision passes that split elements.
    pub refinement_passes: u32,
    /// Which preprocess ran: `hemicube` or `raycast`.
    #[serde(default)]
    pub method: String,
    /// The ray-cast preprocess's figures (when it ran).
    #[serde(default)]
    pub raycast: Option<RaycastReport>,
}

/// The diffuse solution of a scene: view-independent, it can be saved
/// ([`Solution::save`]) and rendered from any number of views.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Solution {
    mesh: Mesh,
    element_radiosity: Vec<Rgb>,
    vertex_radiosity: Vec<Rgb>,
    report: PreprocessReport,
}

/// The first line of a saved solution.
const SOLUTION_MAGIC: &str = "twopass-solution 1";

impl Solution {
    /// Runs the whole preprocess: mesh, form factors, solve.
    pub fn compute(
        scene: &Scene,
        settings: &Settings,
        progress: &dyn Progress,
    ) -> Result<Solution> {
        settings.validate()?;
        // Loaders validate where they read the lights; this guards the API.
        scene
            .lights()
            .validate(&crate::error::Location::file("the scene's lights"))?;
        let t0 = Instant::now();
        let mesh = Mesh::build(scene, &settings.mesh)?;
        let seconds_mesh = t0.elapsed().as_secs_f64();
        // Each element stores a factor for every patch it sees: refuse
        // meshes whose worst case would not fit in memory.
        let worst = mesh.elements().len() as f64 * mesh.patches().len() as f64;
        let method = match settings.solver.method {
            Method::Auto if worst <= AUTO_HEMICUBE_PAIRS => Method::Hemicube,
            Method::Auto => Method::Raycast,
            m => m,
        };
        if method == Method::Raycast {
            if settings.mesh.adaptive_passes > 0 {
                return Err(Error::setting(
                    "adaptive_passes",
                    settings.mesh.adaptive_passes,
                    "adaptive subdivision needs the hemi-cube preprocess (--preprocess hemicube); the ray-cast one receives at every vertex",
                ));
            }
            let r = raycast::solve(&mesh, settings, t0, progress);
            let report = PreprocessReport {
                n_surfaces: mesh.surfaces().len(),
                n_patches: r.report.clusters,
                n_elements: mesh.elements().len(),
                n_vertices: mesh.n_vertices(),
                hemicube_resolution: 0,
                form_factors: FormFactorStats::default(),
                n_form_factors: 0,
                n_window_factors: 0,
                solve: r.solve,
                seconds_mesh,
                seconds_form_factors: r.report.seconds_clusters + r.report.seconds_transport,
                seconds_solve: r.report.seconds_solve
                    + r.report.seconds_direct
                    + r.report.seconds_gather,
                refinement_passes: 0,
                method: "raycast".into(),
                raycast: Some(r.report),
            };
            return Ok(Solution {
                mesh,
                element_radiosity: r.element_radiosity,
                vertex_radiosity: r.vertex_radiosity,
                report,
            });
        }
        if worst > MAX_FORM_FACTORS {
            return Err(Error::setting(
                "max_patch_size",
                format!("{:?}", settings.mesh.max_patch_size),
                format!(
                    "{} elements x {} patches could need {:.0} GB of form factors for the hemi-cube preprocess; use --preprocess raycast (memory linear in the scene), or larger patches or elements",
                    mesh.elements().len(),
                    mesh.patches().len(),
                    worst * 16.0 / 1e9
                ),
            ));
        }
        let t1 = Instant::now();
        let mut ff =
            FormFactors::compute(&mesh, &settings.hemicube, settings.solver.mode, progress);
        let mut seconds_form_factors = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let (mut element_radiosity, mut solve) = solve_mesh(&mesh, &ff, settings, progress);
        let mut seconds_solve = t2.elapsed().as_secs_f64();
        // Adaptive subdivision: split where the radiosity varies too much,
        // compute hemi-cubes for the new elements only, solve again.
        let mut mesh = mesh;
        let mut refinements = 0;
        let budget = match settings.mesh.adaptive_max_elements {
            0 => 4 * mesh.elements().len(),
            n => n,
        };
        for _ in 0..settings.mesh.adaptive_passes {
            let buried: Vec<bool> = (0..mesh.elements().len())
                .map(|e| ff.is_buried(e))
                .collect();
            let vertex = vertex_values(&mesh, &element_radiosity, &buried, true);
            let min_size = settings.mesh.adaptive_min_size.unwrap_or_else(|| {
                settings
                    .mesh
                    .max_element_size
                    .unwrap_or(mesh.diagonal() / crate::settings::DEFAULT_ELEMENT_DIVISOR)
                    / 8.0
            });
            let split = marks(
                &mesh,
                &element_radiosity,
                &vertex,
                &buried,
                settings.mesh.adaptive_threshold,
                min_size,
            );
            let n_split = split.iter().filter(|&&b| b).count();
            if n_split == 0 || mesh.elements().len() + 3 * n_split > budget {
                break;
            }
            let (fine, origin) = mesh.refine(&split);
            let t = Instant::now();
            ff = FormFactors::compute_reusing(
                &fine,
                &settings.hemicube,
                settings.solver.mode,
                Some((&ff, &origin)),
                progress,
            );
            seconds_form_factors += t.elapsed().as_secs_f64();
            let t = Instant::now();
            (element_radiosity, solve) = solve_mesh(&fine, &ff, settings, progress);
            seconds_solve += t.elapsed().as_secs_f64();
            mesh = fine;
            refinements += 1;
        }

        let report = PreprocessReport {
            n_surfaces: mesh.surfaces().len(),
            n_patches: mesh.patches().len(),
            n_elements: mesh.elements().len(),
            n_vertices: mesh.n_vertices(),
            hemicube_resolution: settings.hemicube.resolution,
            form_factors: *ff.stats(),
            n_form_factors: ff.n_entries(),
            n_window_factors: (0..mesh.elements().len())
                .map(|e| ff.through_row(e).len())
                .sum(),
            solve,
            seconds_mesh,
            seconds_form_factors,
            seconds_solve,
            refinement_passes: refinements,
            method: "hemicube".into(),
            raycast: None,
        };
        let buried: Vec<bool> = (0..mesh.elements().len())
            .map(|e| ff.is_buried(e))
            .collect();
        Ok(Solution::new(mesh, element_radiosity, &buried, report))
    }

    /// A solution from element radiosities computed elsewhere; `buried`
    /// marks elements left out of the vertex averages (empty: none).
    pub fn new(
        mesh: Mesh,
        element_radiosity: Vec<Rgb>,
        buried: &[bool],
        report: PreprocessReport,
    ) -> Solution {
        let vertex_radiosity = vertex_radiosity(&mesh, &element_radiosity, buried);
        Solution {
            mesh,
            element_radiosity,
            vertex_radiosity,
            report,
        }
    }

    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Writes the solution (mesh, radiosities, report) to `path`,
    /// atomically: a header line, then JSON.
    pub fn save(&self, path: &std::path::Path) -> Result<()> {
        crate::image::atomic_write(path, |f| {
            use std::io::Write;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{SOLUTION_MAGIC}").map_err(|e| Error::io(path, e))?;
            serde_json::to_writer(&mut w, self).map_err(|e| Error::io(path, e.into()))?;
            w.flush().map_err(|e| Error::io(path, e))
        })
    }

    /// Reads a solution written by [`save`](Self::save).
    pub fn load(path: &std::path::Path) -> Result<Solution> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let Some(body) = text
            .strip_prefix(SOLUTION_MAGIC)
            .and_then(|t| t.strip_prefix('\n'))
        else {
            return Err(Error::parse(
                crate::error::Location::line(path, 1),
                format!("not a twopass solution (the first line must be `{SOLUTION_MAGIC}`)"),
            ));
        };
        let sol: Solution = serde_json::from_str(body).map_err(|e| {
            Error::parse(
                crate::error::Location::line(path, e.line() + 1),
                format!("solution: {e}"),
            )
        })?;
        let n = sol.mesh.elements().len();
        let consistent = sol.element_radiosity.len() == n
            && sol.vertex_radiosity.len() == sol.mesh.n_vertices()
            && sol.mesh.is_consistent();
        if !consistent {
            return Err(Error::invalid(
                crate::error::Location::file(path),
                "solution: inconsistent sizes or indices",
            ));
        }
        Ok(sol)
    }
    /// Radiosity B (W m^-2) of each element, emission included.
    pub fn element_radiosity(&self) -> &[Rgb] {
        &self.element_radiosity
    }
    /// Radiosity at each mesh vertex: the area-weighted average of the
    /// unburied elements around it, extrapolated at surface boundaries.
    pub fn vertex_radiosity(&self) -> &[Rgb] {
        &self.vertex_radiosity
    }
    pub fn report(&self) -> &PreprocessReport {
        &self.report
    }

    /// Area-weighted mean radiosity of the elements of the surfaces of one
    /// object, by name.
    pub fn object_mean_radiosity(&self, name: &str) -> Option<Rgb> {
        let mesh = &self.mesh;
        let mut sum = [0f64; 3];
        let mut area = 0.0;
        for (e, el) in mesh.elements().iter().enumerate() {
            let s = mesh.surface_of(e);
            if mesh.object_names()[s.object.0 as usize] == name {
                for c in 0..3 {
                    sum[c] += self.element_radiosity[e][c] as f64 * el.area;
                }
                area += el.area;
            }
        }
        (area > 0.0).then(|| {
            Rgb::new(
                (sum[0] / area) as f32,
                (sum[1] / area) as f32,
                (sum[2] / area) as f32,
            )
        })
    }
}

/// The area each patch shoots from: the part of it that is not buried (a
/// wholly buried patch keeps its area; it receives nothing and never shoots).
fn shooting_areas(mesh: &Mesh, ff: &FormFactors) -> Vec<f64> {
    let mut area = vec![0f64; mesh.patches().len()];
    for (e, el) in mesh.elements().iter().enumerate() {
        if !ff.is_buried(e) {
            area[el.patch as usize] += el.area;
        }
    }
    for (a, p) in area.iter_mut().zip(mesh.patches()) {
        if *a <= 0.0 {
            *a = p.area;
        }
    }
    area
}

/// Solves the mesh's system with the given factors.
pub fn solve_mesh(
    mesh: &Mesh,
    ff: &FormFactors,
    settings: &Settings,
    progress: &dyn Progress,
) -> (Vec<Rgb>, SolveReport) {
    let n = mesh.elements().len();
    let element_patch: Vec<u32> = mesh.elements().iter().map(|e| e.patch).collect();
    let element_area: Vec<f64> = mesh.elements().iter().map(|e| e.area).collect();
    let patch_area = shooting_areas(mesh, ff);
    let mut reflectance = Vec::with_capacity(n);
    let mut transmittance = Vec::with_capacity(n);
    let mut emission = Vec::with_capacity(n);
    let twin: Vec<u32> = mesh.elements().iter().map(|e| e.twin).collect();
    for e in 0..n {
        let m = mesh.material_of(e);
        reflectance.push(mesh.reflectance(e));
        transmittance.push(m.td);
        emission.push(mesh.emitted_radiosity(e));
    }
    // Each path through windows is attenuated by the product of the
    // windows' specular reflectance (mirrors) or transmittance (filters),
    // Fresnel-weighted at normal incidence for dielectrics.
    let windows = ff.windows();
    let mut chain_attenuation = std::collections::HashMap::new();
    for e in 0..n {
        let sky_chains = ff.sky_through_windows(e).iter().map(|x| x.0);
        for chain in ff.through_row(e).iter().map(|x| x.0).chain(sky_chains) {
            chain_attenuation.entry(chain).or_insert_with(|| {
                decode_mirror_chain(chain, windows.len())
                    .into_iter()
                    .fold(Rgb::WHITE, |acc, w| {
                        let m = &mesh.materials()
                            [mesh.surfaces()[windows[w].surface as usize].material.0 as usize];
                        let (reflect, filter) = m.window_weights();
                        acc * if windows[w].reflect { reflect } else { filter }
                    })
            });
        }
    }
    // What a window element passes on specularly is not absorbed there.
    let mut forward = vec![Rgb::BLACK; if windows.is_empty() { 0 } else { n }];
    for w in windows {
        let m = &mesh.materials()[mesh.surfaces()[w.surface as usize].material.0 as usize];
        for p in w.patches.clone() {
            for e in mesh.patches()[p as usize].elements.clone() {
                let (reflect, filter) = m.window_weights();
                forward[e as usize] += if w.reflect { reflect } else { filter };
            }
        }
    }
    // The exact first bounce of the sky (the hemi-cubes' empty pixels),
    // the suns and the point lights (shadow rays).
    let t = Instant::now();
    let sky = sky_with_windows(mesh, ff, &chain_attenuation);
    let direct = element_direct_light(mesh, settings, &sky);
    if !direct.is_empty() {
        log::info!(
            "direct light from the sky, suns and point lights: {:.2} s",
            t.elapsed().as_secs_f64()
        );
    }
    let sys = System {
        element_patch: &element_patch,
        element_area: &element_area,
        patch_area: &patch_area,
        reflectance: &reflectance,
        transmittance: &transmittance,
        twin: &twin,
        emission: &emission,
        form_factors: ff,
        chain_attenuation: &chain_attenuation,
        forward: &forward,
        direct: &direct,
    };
    solve_progressive(&sys, &settings.solver, progress)
}

/// Each element's sky irradiance: what its hemi-cube saw in its empty
/// pixels, plus, for a uniform sky, `pi L` times the factor to the empty
/// pixels beyond each mirror or filter chain, attenuated by the chain (a
/// CIE sky is not looked up beyond windows: that part is left out).
fn sky_with_windows(
    mesh: &Mesh,
    ff: &FormFactors,
    chain_attenuation: &std::collections::HashMap<u32, Rgb>,
) -> Vec<Rgb> {
    let mut sky = ff.sky_irradiance().to_vec();
    let Some(crate::light::Sky {
        model: crate::light::SkyModel::Uniform { radiance },
        ..
    }) = mesh.lights().sky
    else {
        return sky;
    };
    for (e, h) in sky.iter_mut().enumerate() {
        for &(chain, f) in ff.sky_through_windows(e) {
            let att = chain_attenuation.get(&chain).copied().unwrap_or(Rgb::BLACK);
            *h += radiance * att * (std::f32::consts::PI * f);
        }
    }
    sky
}

/// Elements to split: visible, not emitting, larger than `min_size`, and
/// whose own radiosity (gathered at its centre) differs from what the
/// display interpolates there (the mean of its vertices) by more than
/// `threshold`, relative to the element's value or to 5 % of the scene's
/// mean where that is larger. That is the interpolation error itself: a
/// linear gradient, which Gouraud shading reproduces, is left alone;
/// shadow edges and corners, where it is not linear, are refined.
fn marks(
    mesh: &Mesh,
    element: &[Rgb],
    vertex: &[Rgb],
    buried: &[bool],
    threshold: f32,
    min_size: f32,
) -> Vec<bool> {
    let mean = element.iter().map(|v| v.sum() as f64).sum::<f64>() / element.len().max(1) as f64;
    let floor = (0.05 * mean) as f32;
    mesh.elements()
        .iter()
        .enumerate()
        .map(|(e, el)| {
            if buried[e] || mesh.material_of(e).is_emitter() {
                return false;
            }
            let ids = el.vertex_ids();
            let (c, n) = mesh.element_corners(e);
            let longest = (0..n)
                .map(|k| (c[k] - c[(k + 1) % n]).length())
                .fold(0.0, f32::max);
            if longest * 0.5 < min_size {
                return false;
            }
            let interpolated =
                ids.iter().map(|&v| vertex[v as usize].sum()).sum::<f32>() / ids.len() as f32;
            let own = element[e].sum();
            (own - interpolated).abs() > threshold * own.max(floor)
        })
        .collect()
}

/// Sets each T-vertex to the mean of its coarse edge's ends, coarse to fine.
fn pin_hanging(mesh: &Mesh, values: &mut [Option<[f64; 3]>]) {
    for &(m, a, b) in mesh.hanging_vertices() {
        if let (Some(va), Some(vb)) = (values[a as usize], values[b as usize]) {
            values[m as usize] = Some([
                0.5 * (va[0] + vb[0]),
                0.5 * (va[1] + vb[1]),
                0.5 * (va[2] + vb[2]),
            ]);
        }
    }
}

/// Vertex radiosity: the area-weighted average of the (unburied) elements
/// sharing the vertex. On a surface's boundary that average is the value half
/// an element inside, so there it is extrapolated linearly across each quad
/// element, from its opposite interior vertex: v = 2 B_e - V_opposite
/// (clamped at 0), which removes the O(h) bias at concave corners. Vertices
/// that only buried elements share take the mean of their valid neighbours.
fn vertex_radiosity(mesh: &Mesh, element: &[Rgb], buried: &[bool]) -> Vec<Rgb> {
    vertex_values(mesh, element, buried, true)
}

/// Vertex values, with or without the boundary extrapolation.
fn vertex_values(mesh: &Mesh, element: &[Rgb], buried: &[bool], extrapolate: bool) -> Vec<Rgb> {
    let n = mesh.n_vertices();
    let is_buried = |e: usize| buried.get(e).copied().unwrap_or(false);
    let mut sum = vec![[0f64; 3]; n];
    let mut weight = vec![0f64; n];
    // Boundary vertices: on an edge that only one element uses.
    let mut edge_use: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
    for (e, el) in mesh.elements().iter().enumerate() {
        let ids = el.vertex_ids();
        for k in 0..ids.len() {
            let (a, b) = (ids[k], ids[(k + 1) % ids.len()]);
            *edge_use.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
        if is_buried(e) {
            continue;
        }
        for &v in ids {
            for c in 0..3 {
                sum[v as usize][c] += element[e][c] as f64 * el.area;
            }
            weight[v as usize] += el.area;
        }
    }
    // Edges along T-vertices are interior: the coarse edge and its halves.
    for &(m, a, b) in mesh.hanging_vertices() {
        for (x, y) in [(a, b), (a, m), (m, b)] {
            *edge_use.entry((x.min(y), x.max(y))).or_insert(0) += 1;
        }
    }
    let mut boundary = vec![false; n];
    for (&(a, b), &count) in &edge_use {
        if count == 1 {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
        }
    }
    let mut avg: Vec<Option<[f64; 3]>> = sum
        .iter()
        .zip(&weight)
        .map(|(s, &w)| (w > 0.0).then(|| [s[0] / w, s[1] / w, s[2] / w]))
        .collect();
    // A T-vertex's own average sees only the finer side: pin it to its
    // coarse edge before anything extrapolates from it.
    pin_hanging(mesh, &mut avg);
    // Extrapolate boundary vertices from quads whose opposite vertex is interior.
    let mut ext_sum = vec![[0f64; 3]; n];
    let mut ext_w = vec![0f64; n];
    for (e, el) in mesh.elements().iter().enumerate() {
        if !extrapolate || is_buried(e) || el.n_vertices() != 4 {
            continue;
        }
        for k in 0..4 {
            let v = el.vertices[k] as usize;
            let opp = el.vertices[(k + 2) % 4] as usize;
            if !boundary[v] || boundary[opp] {
                continue;
            }
            let Some(o) = avg[opp] else { continue };
            for c in 0..3 {
                ext_sum[v][c] += (2.0 * element[e][c] as f64 - o[c]).max(0.0) * el.area;
            }
            ext_w[v] += el.area;
        }
    }
    let mut out: Vec<Option<[f64; 3]>> = (0..n)
        .map(|v| {
            if boundary[v] && ext_w[v] > 0.0 {
                let w = ext_w[v];
                Some([ext_sum[v][0] / w, ext_sum[v][1] / w, ext_sum[v][2] / w])
            } else {
                avg[v]
            }
        })
        .collect();
    // Vertices of buried elements only: fill from valid neighbours.
    fill_from_neighbours(mesh, &mut out);
    // Pin T-vertices to their coarse edge, coarse to fine: no seams.
    pin_hanging(mesh, &mut out);
    out.into_iter()
        .map(|v| {
            let v = v.unwrap_or([0.0; 3]);
            Rgb::new(v[0] as f32, v[1] as f32, v[2] as f32)
        })
        .collect()
}

/// Gives every vertex without a value (`None`: only buried elements use
/// it) the mean of the valued vertices of the elements it belongs to,
/// spreading inwards for up to 8 rings; vertices still out of reach stay
/// `None`.
pub(crate) fn fill_from_neighbours(mesh: &Mesh, values: &mut [Option<[f64; 3]>]) {
    let n = values.len();
    for _ in 0..8 {
        let missing: Vec<usize> = (0..n).filter(|&v| values[v].is_none()).collect();
        if missing.is_empty() {
            break;
        }
        let mut fill = vec![([0f64; 3], 0u32); n];
        for el in mesh.elements() {
            let ids = el.vertex_ids();
            for &a in ids {
                if values[a as usize].is_some() {
                    continue;
                }
                for &b in ids {
                    if let Some(vb) = values[b as usize] {
                        let f = &mut fill[a as usize];
                        for c in 0..3 {
                            f.0[c] += vb[c];
                        }
                        f.1 += 1;
                    }
                }
            }
        }
        for v in missing {
            let (s, k) = fill[v];
            if k > 0 {
                values[v] = Some([s[0] / k as f64, s[1] / k as f64, s[2] / k as f64]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use crate::scene::file;

    #[test]
    fn zero_transmittance_is_bitwise_the_opaque_solver() {
        let text = r#"
[materials.wall]
kd = 0.6
[materials.lamp]
kd = 0.5
emission = 1.0
[materials.sheet]
kd = 0.3
two_sided = true
[[objects]]
box = { min = [0, 0, 0], max = [2, 1, 1], inward = true }
material = "wall"
[[objects]]
quad = { corner = [0.2, 0.001, 0.2], u = [0, 0, 0.6], v = [0.6, 0, 0] }
material = "lamp"
[[objects]]
polygon = [[1, 0.2, 0.2], [1, 0.8, 0.2], [1, 0.8, 0.8], [1, 0.2, 0.8]]
material = "sheet"
"#;
        let f = file::parse(text, std::path::Path::new("t.toml")).unwrap();
        let mut settings = Settings::default();
        settings.mesh.max_element_size = Some(0.15);
        let mesh = Mesh::build(&f.scene, &settings.mesh).unwrap();
        let ff = FormFactors::compute(&mesh, &settings.hemicube, settings.solver.mode, &Silent);
        let (with_path, _) = solve_mesh(&mesh, &ff, &settings, &Silent);
        // The same system without any transmission data.
        let n = mesh.elements().len();
        let element_patch: Vec<u32> = mesh.elements().iter().map(|e| e.patch).collect();
        let element_area: Vec<f64> = mesh.elements().iter().map(|e| e.area).collect();
        let patch_area = shooting_areas(&mesh, &ff);
        let reflectance: Vec<Rgb> = (0..n).map(|e| mesh.reflectance(e)).collect();
        let emission: Vec<Rgb> = (0..n).map(|e| mesh.emitted_radiosity(e)).collect();
        let sys = System {
            element_patch: &element_patch,
            element_area: &element_area,
            patch_area: &patch_area,
            reflectance: &reflectance,
            transmittance: &[],
            twin: &[],
            emission: &emission,
            form_factors: &ff,
            chain_attenuation: &Default::default(),
            forward: &[],
            direct: &[],
        };
        let (opaque, _) = solve_progressive(&sys, &settings.solver, &Silent);
        assert!(mesh
            .elements()
            .iter()
            .any(|e| e.twin != crate::mesh::NO_TWIN));
        assert_eq!(with_path, opaque);
    }
}
