//! The BVH and the rasteriser agree on primary visibility: rays through the
//! pixel centres of the Cornell camera hit the element the item buffer shows
//! there, at all but a handful of pixels (rays exactly on shared element
//! edges, where the two break ties differently): measured 3 of 15252
//! (bound: 0.2 %).

mod common;

use common::{cornell_scene, data};
use twopass::base::math::Vec3;
use twopass::scene::settings::MeshSettings;
use twopass::visibility::accel::Bvh;
use twopass::visibility::raster::{draw_polygon, ItemBuffer, Window, NO_ITEM};
use twopass::{Camera, Mesh};

#[test]
fn ray_casting_and_rasterising_see_the_same_elements() {
    let mesh = Mesh::build(&cornell_scene(), &MeshSettings::default()).unwrap();
    let mut camera = Camera::load(&data("cornell").join("camera.json")).unwrap();
    camera.width = 128;
    camera.height = 128;
    let view = camera.view();
    // Triangles of every element, id = element.
    let (tris, ids) = mesh.element_triangles();
    let bvh = Bvh::build(&tris, &ids);
    let window = Window {
        left: -view.half_width,
        right: view.half_width,
        bottom: -view.half_height,
        top: view.half_height,
        near: 1e-3,
        width: camera.width,
        height: camera.height,
    };
    let mut buf = ItemBuffer::new(camera.width, camera.height);
    for e in 0..mesh.elements().len() {
        let (c, n) = mesh.element_corners(e);
        let v: Vec<Vec3> = c[..n].iter().map(|&p| view.to_view(p)).collect();
        draw_polygon(&window, &mut buf, &v, e as u32);
    }
    let (mut agree, mut seen) = (0, 0);
    for y in 0..camera.height {
        for x in 0..camera.width {
            let item = buf.item(x, y);
            let (u, v) = window.pixel_centre(x, y);
            let dir = view.forward + view.right * u + view.up * v;
            let hit = bvh
                .intersect(view.eye, dir, 1e-3, f32::INFINITY)
                .map(|h| h.id);
            if item == NO_ITEM && hit.is_none() {
                continue;
            }
            seen += 1;
            agree += (Some(item) == hit) as usize;
        }
    }
    assert!(seen > 10000, "{seen}");
    let disagree = seen - agree;
    println!("{disagree} of {seen} pixels disagree");
    assert!(
        disagree * 500 <= seen,
        "{disagree} of {seen} pixels disagree"
    );
}

/// Culling to a frustum keeps every triangle that has a point inside it
/// (checked on sample points of each triangle against the planes) and is
/// conservative only by bounds.
#[test]
fn culling_keeps_every_triangle_inside_the_frustum() {
    let mesh = Mesh::build(&cornell_scene(), &MeshSettings::default()).unwrap();
    let (tris, ids) = mesh.element_triangles();
    let seq: Vec<u32> = (0..tris.len() as u32).collect();
    let bvh = Bvh::build(&tris, &seq);
    let eye = Vec3::new(278.0, 273.0, -800.0);
    for (k, target) in [
        [278.0f32, 273.0, 0.0],
        [100.0, 50.0, 500.0],
        [500.0, 500.0, 300.0],
    ]
    .into_iter()
    .enumerate()
    {
        let fwd = (Vec3::from(target) - eye).normalize();
        let right = fwd.cross(Vec3::Y).normalize();
        let up = right.cross(fwd);
        let half = 0.05 + 0.1 * k as f32;
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(a, b)| fwd + right * (a * half) + up * (b * half));
        let mut planes = Vec::new();
        for i in 0..4 {
            let n = corners[i].cross(corners[(i + 1) % 4]);
            let n = if n.dot(fwd) < 0.0 { -n } else { n };
            planes.push(n.extend(-n.dot(eye)));
        }
        let mut kept = Vec::new();
        bvh.cull(&planes, &mut kept);
        kept.sort_unstable();
        let inside = |p: Vec3| planes.iter().all(|pl| pl.truncate().dot(p) + pl.w >= 0.0);
        let mut needed = 0;
        for (i, t) in tris.iter().enumerate() {
            let any_inside = (0..=10).any(|a| {
                (0..=10 - a).any(|b| {
                    let (u, v) = (a as f32 / 10.0, b as f32 / 10.0);
                    inside(t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v)
                })
            });
            if any_inside {
                needed += 1;
                assert!(
                    kept.binary_search(&(i as u32)).is_ok(),
                    "triangle {i} culled"
                );
            }
        }
        assert!(
            needed > 0 && kept.len() < tris.len(),
            "{needed} needed, {} kept",
            kept.len()
        );
        let _ = &ids;
    }
}

/// Rays with zero direction components lying exactly in a node's boundary
/// plane still find their hits (0 * inf must not turn into a miss).
#[test]
fn axis_aligned_rays_in_boundary_planes_hit() {
    // A grid of unit quads in z = 1, split at integer x and y.
    let mut tris = Vec::new();
    for i in -4..4 {
        for j in -4..4 {
            let (x, y) = (i as f32, j as f32);
            let p = |a: f32, b: f32| Vec3::new(x + a, y + b, 1.0);
            tris.push([p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0)]);
            tris.push([p(0.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]);
        }
    }
    let ids: Vec<u32> = (0..tris.len() as u32).collect();
    let bvh = Bvh::build(&tris, &ids);
    for x in [-2.0f32, 0.0, 1.0, 0.5] {
        for dir in [Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.0, 0.6, 0.8), Vec3::Z] {
            let o = Vec3::new(x, 0.0, 0.0);
            let hit = bvh.intersect(o, dir, 0.0, f32::INFINITY);
            assert!(hit.is_some(), "ray from {o} along {dir} missed");
            assert!((hit.unwrap().t - 1.0 / dir.z).abs() < 1e-5);
        }
    }
}
