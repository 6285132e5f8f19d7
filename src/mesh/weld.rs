//! Welding: vertices that coincide (to a millionth of the scene's
//! diagonal) on polygons of the same material and nearly the same shading
//! normal are one vertex, so the displayed radiosity interpolates smoothly
//! across the polygons of one surface while creases and material edges keep
//! a vertex per side.
//!
//! Its own file because the mesh keeps its [`Welder`] after the build:
//! adaptive refinement (`subdivide`) finds and adds vertices through it.

use std::collections::HashMap;

use crate::base::math::Vec3;
use crate::mesh::Mesh;
use crate::scene::MaterialId;

/// Vertices are shared between polygons of the same material facing the same
/// way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) struct WeldClass {
    material: u32,
    normal: [i32; 3],
}

impl WeldClass {
    pub(super) fn new(material: MaterialId, n: Vec3) -> WeldClass {
        let q = |v: f32| (v * 1000.0).round() as i32;
        WeldClass {
            material: material.0,
            normal: [q(n.x), q(n.y), q(n.z)],
        }
    }
}

#[derive(Debug, Clone)]
pub(super) struct Welder {
    step: f32,
    map: HashMap<(WeldClass, [i64; 3]), u32>,
}

impl Welder {
    pub(super) fn empty() -> Welder {
        Welder::new(1.0)
    }

    pub(super) fn new(diagonal: f32) -> Welder {
        Welder {
            step: (diagonal * 1e-6).max(f32::MIN_POSITIVE),
            map: HashMap::new(),
        }
    }

    fn key(&self, p: Vec3, class: WeldClass) -> (WeldClass, [i64; 3]) {
        let q = |v: f32| (v / self.step).round() as i64;
        (class, [q(p.x), q(p.y), q(p.z)])
    }

    /// The vertex already at `p`, if any.
    pub(super) fn find(&self, p: Vec3, class: WeldClass) -> Option<u32> {
        self.map.get(&self.key(p, class)).copied()
    }

    pub(super) fn vertex(&mut self, positions: &mut Vec<Vec3>, p: Vec3, class: WeldClass) -> u32 {
        let key = self.key(p, class);
        *self.map.entry(key).or_insert_with(|| {
            positions.push(p);
            positions.len() as u32 - 1
        })
    }
}

impl Mesh {
    /// The vertex at `p` with shading normal `n`, shared with any earlier
    /// one of the same material and (nearly) the same normal there.
    pub(super) fn vertex(&mut self, w: &mut Welder, p: Vec3, n: Vec3, material: MaterialId) -> u32 {
        let before = self.positions.len();
        let id = w.vertex(&mut self.positions, p, WeldClass::new(material, n));
        if self.positions.len() > before {
            self.normals.push(n);
        }
        id
    }
}
