//! The hemi-cube preprocess's linear system from a mesh and its form
//! factors: each element's patch, area, reflectance (textured or not),
//! transmittance to its twin and emission; each patch's shooting area;
//! the attenuation of every path through mirror and filter windows; and the
//! exact first bounce of the sky, suns and point lights. Then it is solved
//! by progressive refinement ([`solve_progressive`]).
//!
//! Its own file because it is where mesh and materials become the solver's
//! flat arrays, run once per adaptive pass, apart from driving the passes.

use std::time::Instant;

use super::decode_mirror_chain;
use super::{solve_progressive, FormFactors, System};
use crate::base::color::Rgb;
use crate::base::progress::Progress;
use crate::mesh::Mesh;
use crate::radiosity::direct_light::{element_direct_light, DirectLight};
use crate::radiosity::direct_split::{emitting_patches, DirectSplit};
use crate::radiosity::report::SolveReport;
use crate::radiosity::vertex::vertex_radiosity;
use crate::scene::settings::Settings;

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

/// The solver's flat arrays made from a mesh and its factors, owned so
/// that one set serves several solves (the sky basis: one per patch).
struct Arrays {
    element_patch: Vec<u32>,
    element_area: Vec<f64>,
    patch_area: Vec<f64>,
    reflectance: Vec<Rgb>,
    transmittance: Vec<Rgb>,
    twin: Vec<u32>,
    emission: Vec<Rgb>,
    chain_attenuation: std::collections::HashMap<u32, Rgb>,
    forward: Vec<Rgb>,
}

impl Arrays {
    fn new(mesh: &Mesh, ff: &FormFactors) -> Arrays {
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
                    decode_mirror_chain(chain, windows.len()).into_iter().fold(
                        Rgb::WHITE,
                        |acc, w| {
                            let m = &mesh.materials()
                                [mesh.surfaces()[windows[w].surface as usize].material.0 as usize];
                            let (reflect, filter) = m.window_weights();
                            acc * if windows[w].reflect { reflect } else { filter }
                        },
                    )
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
        Arrays {
            element_patch,
            element_area,
            patch_area,
            reflectance,
            transmittance,
            twin,
            emission,
            chain_attenuation,
            forward,
        }
    }

    /// The system of these arrays with `emission` and the first bounce
    /// `direct`.
    fn system<'a>(
        &'a self,
        ff: &'a FormFactors,
        emission: &'a [Rgb],
        direct: &'a [DirectLight],
    ) -> System<'a> {
        System {
            element_patch: &self.element_patch,
            element_area: &self.element_area,
            patch_area: &self.patch_area,
            reflectance: &self.reflectance,
            transmittance: &self.transmittance,
            twin: &self.twin,
            emission,
            form_factors: ff,
            chain_attenuation: &self.chain_attenuation,
            forward: &self.forward,
            direct,
        }
    }
}

/// Solves the mesh's system with the given factors: each element's
/// radiosity, the report, and each element's irradiance from the light
/// sources (suns, point lights; empty without any), which
/// [`direct_split`] leaves out with the emitters' direct light.
pub fn solve_mesh(
    mesh: &Mesh,
    ff: &FormFactors,
    settings: &Settings,
    progress: &dyn Progress,
) -> (Vec<Rgb>, SolveReport, Vec<Rgb>) {
    let arrays = Arrays::new(mesh, ff);
    // The exact first bounce of the sky (the hemi-cubes' empty pixels),
    // the suns and the point lights (shadow rays).
    let t = Instant::now();
    let sky = sky_with_windows(mesh, ff, &arrays.chain_attenuation);
    let direct = element_direct_light(mesh, settings, &sky);
    if !direct.is_empty() {
        log::info!(
            "direct light from the sky, suns and point lights: {:.2} s",
            t.elapsed().as_secs_f64()
        );
    }
    let sys = arrays.system(ff, &arrays.emission, &direct);
    let (b, report) = solve_progressive(&sys, &settings.solver, progress);
    (b, report, direct.iter().map(|d| d.sources).collect())
}

/// The sky basis: for each of the `n_bins` sky patches the factors were
/// binned by ([`FormFactors::sky_patch_row`]), the element radiosities
/// with that patch at unit radiance (grey, W sr^-1 m^-2) the only light:
/// each element's first bounce `pi F_eb` from its hemi-cube's empty
/// pixels in the patch, no emission, no sun, no other sky, then the same
/// system solved by shooting; patches in parallel, each solve as
/// `settings.solver` says. The radiosity of any sky vector `L_b` is
/// `sum_b L_b B_b` (the system is linear in its first bounce).
pub fn solve_sky_basis(
    mesh: &Mesh,
    ff: &FormFactors,
    settings: &Settings,
    n_bins: usize,
    progress: &dyn Progress,
) -> Vec<(Vec<Rgb>, SolveReport)> {
    use rayon::prelude::*;
    let arrays = Arrays::new(mesh, ff);
    let n = mesh.elements().len();
    let emission = vec![Rgb::BLACK; n];
    let mut by_bin: Vec<Vec<(u32, f32)>> = vec![Vec::new(); n_bins];
    for e in 0..n {
        for &(b, f) in ff.sky_patch_row(e) {
            if let Some(list) = by_bin.get_mut(b as usize) {
                list.push((e as u32, f));
            }
        }
    }
    progress.start("sky patches", n_bins as u64);
    let out = by_bin
        .par_iter()
        .map(|lit| {
            let mut direct = vec![DirectLight::default(); if lit.is_empty() { 0 } else { n }];
            for &(e, f) in lit {
                direct[e as usize].sky = Rgb::splat(std::f32::consts::PI * f);
            }
            let sys = arrays.system(ff, &emission, &direct);
            let solved = solve_progressive(&sys, &settings.solver, &crate::base::progress::Silent);
            progress.advance(1);
            solved
        })
        .collect();
    progress.finish();
    out
}

/// The solution `b` without the direct light (a renderer adds it back
/// per pixel): each element's direct irradiance is what its hemi-cube saw
/// of the emitting patches straight on (`F_ej E_j` over its stored row,
/// not through windows: the first term of its gather, exactly what the
/// solver delivered) plus `sources[e]`, and `rho_e` times it leaves the
/// element's radiosity; vertex values are then made as the solution's
/// are ([`vertex_radiosity`], `buried` left out). Clamped at zero, which
/// only an unconverged solve (an emitter never shot) reaches.
pub(super) fn direct_split(
    mesh: &Mesh,
    ff: &FormFactors,
    b: &[Rgb],
    sources: &[Rgb],
    buried: &[bool],
) -> DirectSplit {
    let emitters = emitting_patches(mesh, |_| true);
    // Only the emitters the renderer samples leave the rest.
    let mut patch_emission = vec![Rgb::BLACK; mesh.patches().len()];
    for &p in &emitters {
        let start = mesh.patches()[p as usize].elements.start as usize;
        patch_emission[p as usize] = mesh.emitted_radiosity(start);
    }
    let rest: Vec<Rgb> = (0..mesh.elements().len())
        .map(|e| {
            let mut h = sources.get(e).copied().unwrap_or(Rgb::BLACK);
            if !emitters.is_empty() {
                for &(j, f) in ff.row(e) {
                    h += patch_emission[j as usize] * f;
                }
            }
            (b[e] - mesh.reflectance(e) * h).map(|x| x.max(0.0))
        })
        .collect();
    DirectSplit {
        emitters,
        vertex_radiosity: vertex_radiosity(mesh, &rest, buried),
    }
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
    let Some(radiance) = mesh.lights().sky.and_then(|s| s.uniform_radiance()) else {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::progress::Silent;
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
        let (with_path, _, _) = solve_mesh(&mesh, &ff, &settings, &Silent);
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
