//! The BVH and the rasteriser agree on primary visibility: rays through the
//! pixel centres of the Cornell camera hit the element the item buffer shows
//! there, at all but a handful of pixels (rays exactly on shared element
//! edges, where the two break ties differently): measured 3 of 15252
//! (bound: 0.2 %).

mod common;

use common::{cornell_scene, data};
use twopass::accel::Bvh;
use twopass::math::Vec3;
use twopass::raster::{draw_polygon, ItemBuffer, Window, NO_ITEM};
use twopass::settings::MeshSettings;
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
