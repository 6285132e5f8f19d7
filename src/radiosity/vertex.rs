//! Vertex radiosities: what the display interpolates, made from the
//! element radiosities the solvers compute. Each vertex takes the
//! area-weighted average of the unburied elements about it, extrapolated
//! across quads at surface boundaries, filled from its neighbours where only
//! buried elements use it, and pinned to its coarse edge at T-vertices.
//!
//! Its own file because both preprocesses and adaptive refinement use it:
//! the ray-cast receivers fill their unreached vertices the same way
//! ([`fill_from_neighbours`]).

use crate::base::color::Rgb;
use crate::mesh::Mesh;

/// Sets each T-vertex to the mean of its coarse edge's ends, coarse to fine.
pub(crate) fn pin_hanging(mesh: &Mesh, values: &mut [Option<[f64; 3]>]) {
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
pub(crate) fn vertex_radiosity(mesh: &Mesh, element: &[Rgb], buried: &[bool]) -> Vec<Rgb> {
    vertex_values(mesh, element, buried, true)
}

/// [`vertex_radiosity`] without the clamp at 0 of the boundary
/// extrapolation: linear in the element values, so the vertex values of a
/// sum of solutions are the sum of theirs (daylight coefficients: one
/// solution per sky patch, each lighting part of a surface, would each
/// clamp where their sum does not). May be negative at a boundary vertex.
pub(crate) fn vertex_radiosity_linear(mesh: &Mesh, element: &[Rgb], buried: &[bool]) -> Vec<Rgb> {
    vertex_values_clamped(mesh, element, buried, true, false)
}

/// Vertex values, with or without the boundary extrapolation.
pub(super) fn vertex_values(
    mesh: &Mesh,
    element: &[Rgb],
    buried: &[bool],
    extrapolate: bool,
) -> Vec<Rgb> {
    vertex_values_clamped(mesh, element, buried, extrapolate, true)
}

/// Vertex values; `clamp`: the boundary extrapolation is clamped at 0.
fn vertex_values_clamped(
    mesh: &Mesh,
    element: &[Rgb],
    buried: &[bool],
    extrapolate: bool,
    clamp: bool,
) -> Vec<Rgb> {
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
                let x = 2.0 * element[e][c] as f64 - o[c];
                ext_sum[v][c] += if clamp { x.max(0.0) } else { x } * el.area;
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
