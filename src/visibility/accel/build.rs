//! Building the hierarchy: the binned SAH build of a binary tree (Wald
//! 2007) and its collapse into the 4-wide [`Bvh`] that traversal walks (the
//! layout is described in the parent module). Its own file because the
//! build and the queries share only the node layout.

use super::*;

#[derive(Clone, Copy)]
struct Bounds {
    lo: Vec3,
    hi: Vec3,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };
    fn grow(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    fn join(&mut self, b: &Bounds) {
        self.lo = self.lo.min(b.lo);
        self.hi = self.hi.max(b.hi);
    }
    fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

impl Bvh {
    /// Builds the hierarchy over `triangles`, each reported by its `ids`
    /// entry when hit.
    pub fn build(triangles: &[[Vec3; 3]], ids: &[u32]) -> Bvh {
        assert_eq!(triangles.len(), ids.len());
        assert!(
            triangles.len() < (INDEX_MASK as usize),
            "too many triangles"
        );
        let mut items: Vec<(Bounds, Vec3, usize)> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut b = Bounds::EMPTY;
                t.iter().for_each(|&p| b.grow(p));
                (b, (t[0] + t[1] + t[2]) / 3.0, i)
            })
            .collect();
        let mut bin = Vec::with_capacity(2 * items.len().max(1));
        bin.push(Node {
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            start: 0,
            count: 0,
        });
        let n = items.len();
        if n == 0 {
            return Bvh {
                nodes: Vec::new(),
                leaves: Vec::new(),
                stack_need: 0,
            };
        }
        build_node(&mut bin, 0, &mut items, 0, n);
        let tris: Vec<Tri> = items
            .iter()
            .map(|&(_, _, i)| {
                let t = triangles[i];
                Tri {
                    v0: t[0],
                    e1: t[1] - t[0],
                    e2: t[2] - t[0],
                    id: ids[i],
                }
            })
            .collect();
        let mut c = Collapse {
            bin: &bin,
            tris: &tris,
            nodes: Vec::with_capacity(bin.len() / 2 + 1),
            leaves: Vec::with_capacity(bin.len() / 2 + 1),
            depth: 0,
        };
        if bin[0].count > 0 {
            // A single leaf: a root with one child.
            let leaf = c.leaf(&bin[0]);
            let mut root = Node4::EMPTY;
            root.set(0, &bin[0], leaf);
            c.nodes.push(root);
            c.depth = 1;
        } else {
            c.inner(0, 1);
        }
        Bvh {
            stack_need: 3 * c.depth + 1,
            nodes: c.nodes,
            leaves: c.leaves,
        }
    }
}

impl Node4 {
    const EMPTY: Node4 = Node4 {
        b: [
            Vec4::INFINITY,
            Vec4::INFINITY,
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::NEG_INFINITY,
        ],
        child: [EMPTY; 4],
    };

    fn set(&mut self, k: usize, n: &Node, child: u32) {
        for a in 0..3 {
            self.b[a][k] = n.lo[a];
            self.b[a + 3][k] = n.hi[a];
        }
        self.child[k] = child;
    }
}

/// Collapses the binary tree into the 4-wide one.
struct Collapse<'a> {
    bin: &'a [Node],
    tris: &'a [Tri],
    nodes: Vec<Node4>,
    leaves: Vec<Tri4>,
    /// Deepest 4-wide node level so far.
    depth: usize,
}

impl Collapse<'_> {
    fn leaf(&mut self, n: &Node) -> u32 {
        let zero = [Vec4::ZERO; 3];
        let mut p = Tri4 {
            v0: zero,
            e1: zero,
            e2: zero,
            id: [0; 4],
        };
        let tris = &self.tris[n.start as usize..(n.start + n.count) as usize];
        debug_assert!(!tris.is_empty() && tris.len() <= LEAF_SIZE);
        for (l, t) in tris.iter().enumerate() {
            for a in 0..3 {
                p.v0[a][l] = t.v0[a];
                p.e1[a][l] = t.e1[a];
                p.e2[a][l] = t.e2[a];
            }
            p.id[l] = t.id;
        }
        self.leaves.push(p);
        LEAF | ((tris.len() as u32 - 1) << COUNT_SHIFT) | (self.leaves.len() as u32 - 1)
    }

    /// The 4-wide node for the binary inner node `b` at `level`: its index.
    fn inner(&mut self, b: usize, level: usize) -> u32 {
        self.depth = self.depth.max(level);
        let bin = self.bin;
        let area = |i: usize| {
            let n = &bin[i];
            Bounds { lo: n.lo, hi: n.hi }.area()
        };
        let first = bin[b].start as usize;
        let mut kids = vec![first, first + 1];
        while kids.len() < 4 {
            // Open the inner child of largest area.
            let open = (0..kids.len())
                .filter(|&k| bin[kids[k]].count == 0)
                .max_by(|&x, &y| area(kids[x]).total_cmp(&area(kids[y])));
            let Some(k) = open else { break };
            let c = bin[kids[k]].start as usize;
            kids[k] = c;
            kids.insert(k + 1, c + 1);
        }
        let index = self.nodes.len();
        self.nodes.push(Node4::EMPTY);
        for (k, &c) in kids.iter().enumerate() {
            let r = if bin[c].count > 0 {
                self.leaf(&bin[c])
            } else {
                self.inner(c, level + 1)
            };
            self.nodes[index].set(k, &bin[c], r);
        }
        index as u32
    }
}

fn build_node(
    nodes: &mut Vec<Node>,
    index: usize,
    items: &mut [(Bounds, Vec3, usize)],
    start: usize,
    end: usize,
) {
    let mut bounds = Bounds::EMPTY;
    let mut centres = Bounds::EMPTY;
    for it in &items[start..end] {
        bounds.join(&it.0);
        centres.grow(it.1);
    }
    nodes[index].lo = bounds.lo;
    nodes[index].hi = bounds.hi;
    let count = end - start;
    let leaf = |nodes: &mut Vec<Node>| {
        nodes[index].start = start as u32;
        nodes[index].count = count as u32;
    };
    if count <= LEAF_SIZE {
        return leaf(nodes);
    }
    // Binned SAH over each axis of the centres' box.
    let extent = centres.hi - centres.lo;
    let bin_of = |axis: usize, c: Vec3| {
        (((c[axis] - centres.lo[axis]) / extent[axis] * BINS as f32) as usize).min(BINS - 1)
    };
    // (cost, axis, split)
    let mut best = (f32::INFINITY, 0usize, 0usize);
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let mut bins = [(Bounds::EMPTY, 0usize); BINS];
        for it in &items[start..end] {
            let b = &mut bins[bin_of(axis, it.1)];
            b.0.join(&it.0);
            b.1 += 1;
        }
        // Sweep from the right, then from the left.
        let mut right = [0f32; BINS];
        let (mut r, mut nr) = (Bounds::EMPTY, 0usize);
        for k in (1..BINS).rev() {
            r.join(&bins[k].0);
            nr += bins[k].1;
            right[k] = r.area() * nr as f32;
        }
        let (mut l, mut nl) = (Bounds::EMPTY, 0usize);
        for k in 1..BINS {
            l.join(&bins[k - 1].0);
            nl += bins[k - 1].1;
            if nl == 0 || nl == count {
                continue;
            }
            let cost = l.area() * nl as f32 + right[k];
            if cost < best.0 {
                best = (cost, axis, k);
            }
        }
    }
    if best.2 == 0 {
        // Coincident centres: halve (leaves hold one packet).
        return split(nodes, index, items, start, start + count / 2, end);
    }
    let (_, axis, at) = best;
    // Partition by bin.
    let slice = &mut items[start..end];
    let mut i = 0;
    let mut j = slice.len();
    while i < j {
        if bin_of(axis, slice[i].1) < at {
            i += 1;
        } else {
            j -= 1;
            slice.swap(i, j);
        }
    }
    split(nodes, index, items, start, start + i, end);
}

/// Makes `index` an inner node over `start..mid` and `mid..end`.
fn split(
    nodes: &mut Vec<Node>,
    index: usize,
    items: &mut [(Bounds, Vec3, usize)],
    start: usize,
    mid: usize,
    end: usize,
) {
    let left = nodes.len();
    let placeholder = Node {
        lo: Vec3::ZERO,
        hi: Vec3::ZERO,
        start: 0,
        count: 0,
    };
    nodes.push(placeholder);
    nodes.push(placeholder);
    nodes[index].start = left as u32;
    nodes[index].count = 0;
    build_node(nodes, left, items, start, mid);
    build_node(nodes, left + 1, items, mid, end);
}
