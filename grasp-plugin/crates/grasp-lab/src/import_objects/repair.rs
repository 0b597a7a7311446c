//! Simple repairs that make real-world meshes closed solids: welding near-duplicate vertices,
//! dropping duplicate triangles, making the winding consistent and outward per connected shell,
//! and closing small holes with a fan. Anything else is left to the caller to reject.

use std::collections::{BTreeMap, HashMap, HashSet, VecDeque};

use nalgebra::Point3;

use grasp_core::io::mesh::TriangleMesh;

/// Merges vertices closer than about `tolerance` (snapped to a grid of that pitch) and drops
/// the triangles that become degenerate.
pub fn weld_within(mesh: &TriangleMesh, tolerance: f64) -> TriangleMesh {
    let mut map: HashMap<[i64; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let remap: Vec<u32> = mesh
        .vertices
        .iter()
        .map(|v| {
            let key = [v.x, v.y, v.z].map(|c| (c / tolerance).round() as i64);
            *map.entry(key).or_insert_with(|| {
                vertices.push(*v);
                (vertices.len() - 1) as u32
            })
        })
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| remap[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    TriangleMesh {
        vertices,
        triangles,
    }
}

/// Removes triangles over the same three vertices as an earlier one (either winding); returns
/// how many were removed.
pub fn drop_duplicate_triangles(mesh: &mut TriangleMesh) -> usize {
    let mut seen = HashSet::new();
    let before = mesh.triangles.len();
    mesh.triangles.retain(|t| {
        let mut key = *t;
        key.sort_unstable();
        seen.insert(key)
    });
    before - mesh.triangles.len()
}

fn undirected(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// Makes neighbouring triangles traverse shared edges in opposite directions (breadth first
/// over each connected shell, across edges with exactly two triangles), then flips every shell
/// whose signed volume is negative. Returns how many triangles were flipped.
pub fn orient_consistently(mesh: &mut TriangleMesh) -> usize {
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            by_edge
                .entry(undirected(t[k], t[(k + 1) % 3]))
                .or_default()
                .push(i);
        }
    }
    let n = mesh.triangles.len();
    let mut shell = vec![usize::MAX; n];
    let mut flipped = 0;
    let mut shells = 0;
    for start in 0..n {
        if shell[start] != usize::MAX {
            continue;
        }
        shell[start] = shells;
        let mut queue = VecDeque::from([start]);
        while let Some(i) = queue.pop_front() {
            let t = mesh.triangles[i];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let Some(users) = by_edge.get(&undirected(a, b)) else {
                    continue;
                };
                if users.len() != 2 {
                    continue;
                }
                let j = if users[0] == i { users[1] } else { users[0] };
                if shell[j] != usize::MAX {
                    continue;
                }
                shell[j] = shells;
                let u = mesh.triangles[j];
                let same_direction = (0..3).any(|m| u[m] == a && u[(m + 1) % 3] == b);
                if same_direction {
                    mesh.triangles[j].swap(1, 2);
                    flipped += 1;
                }
                queue.push_back(j);
            }
        }
        shells += 1;
    }
    let mut volume = vec![0.0; shells];
    for (i, t) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = t.map(|k| mesh.vertices[k as usize].coords);
        volume[shell[i]] += a.dot(&b.cross(&c)) / 6.0;
    }
    for (i, t) in mesh.triangles.iter_mut().enumerate() {
        if volume[shell[i]] < 0.0 {
            t.swap(1, 2);
            flipped += 1;
        }
    }
    flipped
}

/// Closes every hole bounded by a simple loop of at most `max_edges` boundary edges with a fan
/// around the loop's centroid (a new vertex), wound to match the surrounding triangles. Returns
/// the number of holes closed; holes whose boundary is not a set of simple loops are left.
pub fn fill_small_holes(mesh: &mut TriangleMesh, max_edges: usize) -> usize {
    let mut directed: HashSet<(u32, u32)> = HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    // Boundary edges a→b (no b→a); a hole is walked along their reverses.
    let mut next: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) {
            next.entry(b).or_default().push(a);
        }
    }
    if next.values().any(|v| v.len() != 1) {
        return 0; // a vertex on two holes (or a non-manifold boundary): not a simple case
    }
    let mut visited = HashSet::new();
    let mut closed = 0;
    let starts: Vec<u32> = next.keys().copied().collect();
    for start in starts {
        if visited.contains(&start) {
            continue;
        }
        let mut loop_vertices = vec![start];
        visited.insert(start);
        let mut current = start;
        let simple = loop {
            let Some(&to) = next.get(&current).and_then(|v| v.first()) else {
                break false;
            };
            if to == start {
                break true;
            }
            if !visited.insert(to) || loop_vertices.len() > max_edges {
                break false;
            }
            loop_vertices.push(to);
            current = to;
        };
        if !simple || loop_vertices.len() < 3 || loop_vertices.len() > max_edges {
            continue;
        }
        let centroid = loop_vertices
            .iter()
            .map(|&k| mesh.vertices[k as usize].coords)
            .sum::<nalgebra::Vector3<f64>>()
            / loop_vertices.len() as f64;
        let c = mesh.vertices.len() as u32;
        mesh.vertices.push(Point3::from(centroid));
        for k in 0..loop_vertices.len() {
            let a = loop_vertices[k];
            let b = loop_vertices[(k + 1) % loop_vertices.len()];
            mesh.triangles.push([a, b, c]);
        }
        closed += 1;
    }
    closed
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::io::mesh::box_mesh;
    use nalgebra::Vector3;

    #[test]
    fn a_box_with_flipped_faces_and_a_missing_pair_is_repaired() {
        let mut m = box_mesh(Vector3::new(1.0, 1.0, 1.0));
        m.triangles[3].swap(1, 2);
        m.triangles[7].swap(1, 2);
        // Remove the top face (two triangles): a square hole.
        m.triangles.truncate(10);
        orient_consistently(&mut m);
        assert_eq!(fill_small_holes(&mut m, 8), 1);
        orient_consistently(&mut m);
        assert!(m.is_watertight(), "{:?}", m.watertight_defect());
        assert!((m.signed_volume() - 8.0).abs() < 1e-12);
    }

    #[test]
    fn an_inside_out_box_is_turned_outward_and_near_duplicates_weld() {
        let mut m = box_mesh(Vector3::new(1.0, 1.0, 1.0));
        m.flip_orientation();
        m.vertices.push(m.vertices[0] + Vector3::repeat(1e-9));
        m.triangles[0][0] = 8;
        let mut w = weld_within(&m, 1e-6);
        assert_eq!(w.vertices.len(), 8);
        let mut reversed = w.triangles[1];
        reversed.swap(0, 1);
        w.triangles.push(reversed);
        assert_eq!(drop_duplicate_triangles(&mut w), 1);
        orient_consistently(&mut w);
        assert!(w.is_watertight());
        assert!(w.signed_volume() > 0.0);
    }
}
