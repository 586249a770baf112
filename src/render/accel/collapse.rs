//! Leaf collapse of a binary BVH by the surface area heuristic, in one
//! post-order pass that also lays the nodes out anew.
//!
//! PLOC builds a tree of one-triangle leaves. An inner node `n` whose two
//! children are leaves (after their own collapse) with `N_L + N_R ≤ N_max`
//! triangles becomes one leaf when that is no dearer under the SAH, with
//! the cost of a triangle test 1 and of a node visit `c_t`:
//!
//! `A(n)·(N_L + N_R − c_t) ≤ A(L)·N_L + A(R)·N_R`
//!
//! (a leaf costs `A(n)·(N_L + N_R)`, the inner node `A(n)·c_t + A(L)·N_L +
//! A(R)·N_R`; `A` is half the surface area). This is the rule of obvhs'
//! `leaf_collapser` (after madmann91/bvh's `leaf_collapser.hpp`), so the tree
//! is the same; obvhs walks up from every leaf with atomic counters and then
//! compacts in further passes over all nodes, which took 40 % of the 871k
//! dragon's build here. One depth-first pass decides each node when both
//! children are done and writes each kept pair of children as it is
//! decided: a subtree's nodes end up contiguous, its children pairs before
//! its own. Subtrees below the top levels are walked in parallel.
//!
//! The walk keeps its own stacks, so a deep tree cannot overflow the
//! thread's stack.

use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use rayon::prelude::*;
use std::collections::HashMap;

/// Subtrees collapsed in parallel: enough for the threads to share the
/// work evenly, few enough that the top of the tree is nothing.
const PARALLEL_SUBTREES: usize = 32;

/// `bvh` with its leaves collapsed to at most `max_prims` triangles where
/// the SAH, at node cost `traversal_cost`, says so. Leaves of the result
/// index its own `primitive_indices`; the root stays at node 0. The
/// subtrees below the top levels are collapsed in parallel and put
/// together in a fixed order, so the result does not depend on the threads.
pub(super) fn collapse(bvh: Bvh2, max_prims: u32, traversal_cost: f32) -> Bvh2 {
    let nodes = &bvh.nodes;
    if nodes.is_empty() || nodes[0].is_leaf() {
        return bvh;
    }
    let rule = Rule {
        max_prims,
        traversal_cost,
    };
    let mut frontier = vec![0u32];
    while frontier.len() < PARALLEL_SUBTREES && frontier.iter().any(|&i| !nodes[i as usize].is_leaf()) {
        frontier = frontier
            .iter()
            .flat_map(|&i| {
                let n = &nodes[i as usize];
                if n.is_leaf() {
                    vec![i]
                } else {
                    vec![n.first_index, n.first_index + 1]
                }
            })
            .collect();
    }
    let mut parts: HashMap<u32, Part> = frontier
        .par_iter()
        .map(|&i| {
            let mut part = Part::default();
            walk(&bvh, i, rule, &mut part, |_, _| false);
            (i, part)
        })
        .collect();
    let mut whole = Part {
        nodes: Vec::with_capacity(parts.values().map(|p| p.nodes.len()).sum::<usize>() + 64),
        prims: Vec::with_capacity(bvh.primitive_indices.len()),
        ..Part::default()
    };
    whole.nodes.push(Bvh2Node::default()); // the root's place
    walk(&bvh, 0, rule, &mut whole, |i, whole| match parts.remove(&i) {
        Some(part) => {
            whole.graft(part);
            true
        }
        None => false,
    });
    let Some(mut root) = whole.done.pop() else {
        unreachable!("the walk leaves the root done");
    };
    if root.prim_count > 0 {
        // The whole tree became one leaf.
        whole.nodes.truncate(1);
        place(&mut root, &whole.pending, &mut whole.prims);
    }
    whole.nodes[0] = root;
    Bvh2 {
        nodes: whole.nodes,
        primitive_indices: whole.prims,
        max_depth: bvh.max_depth,
        ..Bvh2::default()
    }
}

/// The collapse rule's parameters.
#[derive(Clone, Copy)]
struct Rule {
    max_prims: u32,
    traversal_cost: f32,
}

/// A collapsed (part of a) tree: its written nodes and triangles, and the
/// finished subtrees whose parents are not. A finished leaf (prim_count > 0)
/// has its triangles waiting at the top of `pending`, in order; a finished
/// inner node's children are written.
#[derive(Default)]
struct Part {
    nodes: Vec<Bvh2Node>,
    prims: Vec<u32>,
    done: Vec<Bvh2Node>,
    pending: Vec<u32>,
}

impl Part {
    /// Append `part` (one finished subtree) as the next finished subtree.
    fn graft(&mut self, mut part: Part) {
        let (node_base, prim_base) = (self.nodes.len() as u32, self.prims.len() as u32);
        for n in &mut part.nodes {
            n.first_index += if n.is_leaf() { prim_base } else { node_base };
        }
        self.nodes.append(&mut part.nodes);
        self.prims.append(&mut part.prims);
        for mut root in part.done {
            if root.prim_count == 0 {
                root.first_index += node_base;
            }
            self.done.push(root);
        }
        self.pending.append(&mut part.pending);
    }
}

/// Write `prims` as the triangles of `leaf`.
fn place(leaf: &mut Bvh2Node, prims: &[u32], out: &mut Vec<u32>) {
    leaf.first_index = out.len() as u32;
    out.extend_from_slice(prims);
}

/// Collapse the subtree of node `start` into `out`, leaving it finished on
/// `out.done`; `graft(i, out)` may finish node `i` itself (and say so).
fn walk(bvh: &Bvh2, start: u32, rule: Rule, out: &mut Part, mut graft: impl FnMut(u32, &mut Part) -> bool) {
    let nodes = &bvh.nodes;
    // Nodes to visit, marked once their children are done.
    let mut todo: Vec<(u32, bool)> = vec![(start, false)];
    while let Some((i, children_done)) = todo.pop() {
        let node = nodes[i as usize];
        if !children_done && graft(i, out) {
            continue;
        }
        if node.is_leaf() {
            let first = node.first_index as usize;
            out.pending
                .extend_from_slice(&bvh.primitive_indices[first..first + node.prim_count as usize]);
            out.done.push(node);
            continue;
        }
        if !children_done {
            todo.push((i, true));
            todo.push((node.first_index + 1, false));
            todo.push((node.first_index, false));
            continue;
        }
        let (Some(mut right), Some(mut left)) = (out.done.pop(), out.done.pop()) else {
            unreachable!("an inner node's two children are done before it");
        };
        let (l, r) = (left.prim_count, right.prim_count);
        if l > 0 && r > 0 && l + r <= rule.max_prims {
            let merged = node.aabb().half_area() * ((l + r) as f32 - rule.traversal_cost);
            let apart = left.aabb().half_area() * l as f32 + right.aabb().half_area() * r as f32;
            if merged <= apart {
                let mut leaf = node;
                leaf.prim_count = l + r;
                out.done.push(leaf);
                continue;
            }
        }
        let below = out.pending.len() - (l + r) as usize;
        if l > 0 {
            place(&mut left, &out.pending[below..below + l as usize], &mut out.prims);
        }
        if r > 0 {
            place(&mut right, &out.pending[below + l as usize..], &mut out.prims);
        }
        out.pending.truncate(below);
        let mut inner = node;
        inner.first_index = out.nodes.len() as u32;
        out.nodes.push(left);
        out.nodes.push(right);
        out.done.push(inner);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;
    use obvhs::BvhBuildParams;
    use obvhs::bvh2::builder::build_bvh2_from_tris;
    use obvhs::triangle::Triangle;

    /// The same tree as obvhs' collapse: node for node by the boxes (the
    /// layouts differ), and the same triangles in each leaf.
    #[test]
    fn collapses_as_obvhs_does() {
        let mesh = crate::mesh::bundled_bunny();
        let tris: Vec<Triangle> = mesh.triangles().map(|[v0, v1, v2]| Triangle { v0, v1, v2 }).collect();
        let p = BvhBuildParams {
            reinsertion_batch_ratio: 0.0,
            ..BvhBuildParams::very_fast_build()
        };
        let theirs = build_bvh2_from_tris(&tris, p, &mut Default::default());
        let uncollapsed = build_bvh2_from_tris(
            &tris,
            BvhBuildParams {
                max_prims_per_leaf: 1,
                ..p
            },
            &mut Default::default(),
        );
        let ours = collapse(uncollapsed, p.max_prims_per_leaf, p.collapse_traversal_cost);
        assert_eq!(ours.nodes.len(), theirs.nodes.len());
        assert_eq!(ours.primitive_indices.len(), tris.len());
        // Leaves keyed by their box, with their sorted triangles.
        let leaves = |b: &Bvh2| {
            let mut v: Vec<(Vec<u32>, [f32; 6])> = b
                .nodes
                .iter()
                .filter(|n| n.is_leaf())
                .map(|n| {
                    let f = n.first_index as usize;
                    let mut prims = b.primitive_indices[f..f + n.prim_count as usize].to_vec();
                    prims.sort_unstable();
                    let (lo, hi) = (n.aabb().min, n.aabb().max);
                    (prims, [lo.x, lo.y, lo.z, hi.x, hi.y, hi.z])
                })
                .collect();
            v.sort_by(|a, b| a.0.cmp(&b.0));
            v
        };
        let (a, b) = (leaves(&ours), leaves(&theirs));
        assert_eq!(a.len(), b.len());
        assert!(a.iter().any(|(p, _)| p.len() > 1), "some leaves were merged");
        assert_eq!(a, b);
    }

    #[test]
    fn a_tree_of_few_triangles_becomes_one_leaf() {
        let tri = |x: f32| Triangle {
            v0: Vec3A::new(x, 0.0, 0.0),
            v1: Vec3A::new(x + 0.1, 0.0, 0.0),
            v2: Vec3A::new(x, 0.1, 0.0),
        };
        let tris: Vec<Triangle> = (0..3).map(|i| tri(i as f32 * 0.01)).collect();
        let p = BvhBuildParams::fastest_build();
        let bvh = collapse(build_bvh2_from_tris(&tris, p, &mut Default::default()), 8, 3.0);
        assert_eq!(bvh.nodes.len(), 1);
        assert_eq!(bvh.nodes[0].prim_count, 3);
        let mut prims = bvh.primitive_indices.clone();
        prims.sort_unstable();
        assert_eq!(prims, [0, 1, 2]);
    }
}
