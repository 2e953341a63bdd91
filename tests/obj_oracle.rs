//! tobj as a differential oracle of our OBJ reader: every OBJ model and
//! every corpus OBJ that tobj loads must give the same triangles (tobj's
//! polygons through our triangulation), with the same positions (bit for
//! bit after recentring to f32), normals, colours, group and material names.
//!
//! tobj is only a dev-dependency: the plugin reads OBJ itself
//! (src/io/obj.rs) because through tobj the bunny's parse cost 101 M wasmi
//! fuel.

use std::io::BufReader;
use std::path::{Path, PathBuf};

use maquette::geometry::{Mesh, MeshBuilder};
use maquette::io::triangulate::triangulate;
use maquette::io::{load, ModelFormat};

/// Files tobj reads differently on purpose, and why.
const DIFFERENT: &[(&str, &str)] = &[(
    "tinyobjloader__cube-vertex-w-component.obj",
    "tobj divides x y z by w; w is a curve weight, ignored here",
)];

fn files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared");
    let mut files = Vec::new();
    for dir in ["models", "corpus/obj"] {
        let entries = std::fs::read_dir(root.join(dir)).unwrap_or_else(|e| panic!("{dir}: {e}"));
        for e in entries.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "obj") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// What tobj makes of the file, as a mesh built the way ours is, and per
/// triangle the group and material names tobj knows.
struct Oracle {
    mesh: Mesh,
    groups: Vec<String>,
    materials: Vec<Option<String>>,
    /// Unit file normals per triangle corner, when every vertex has one.
    normals: Option<Vec<[[f32; 3]; 3]>>,
}

fn oracle(path: &Path, bytes: &[u8]) -> Option<Oracle> {
    let dir = path.parent().expect("a directory");
    // tobj reads an `l` polyline of three or more points as a face; it is a
    // line, which we skip: tobj gets the file without them.
    let text: Vec<u8> = bytes
        .split(|&c| c == b'\n')
        .map(|l| if l.starts_with(b"l ") { &b""[..] } else { l })
        .collect::<Vec<_>>()
        .join(&b'\n');
    let bytes = &text[..];
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) = tobj::load_obj_buf(&mut BufReader::new(bytes), &options, |p| {
        let file = std::fs::File::open(dir.join(p)).map_err(|_| tobj::LoadError::OpenFileFailed)?;
        tobj::load_mtl_buf(&mut BufReader::new(file))
    })
    .ok()?;
    let materials = materials.unwrap_or_default();
    let mut b = MeshBuilder::default();
    let (mut groups, mut mats) = (Vec::new(), Vec::new());
    let mut file_normals: Vec<[f64; 3]> = Vec::new();
    let mut colors: Vec<[f32; 3]> = Vec::new();
    let mut all_normals = true;
    let mut all_colors = true;
    for model in &models {
        let m = &model.mesh;
        let base = b.positions.len() as u32;
        let nv = m.positions.len() / 3;
        b.positions
            .extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        all_normals &= m.normals.len() == 3 * nv;
        file_normals.extend(m.normals.chunks_exact(3).map(|n| [n[0], n[1], n[2]]));
        all_colors &= m.vertex_color.len() == 3 * nv;
        let channel = |c: f64| {
            if c.is_nan() {
                0.0
            } else {
                c.clamp(0.0, 1.0) as f32
            }
        };
        colors.extend(
            m.vertex_color
                .chunks_exact(3)
                .map(|c| [channel(c[0]), channel(c[1]), channel(c[2])]),
        );
        let arities: Vec<usize> = if m.face_arities.is_empty() {
            vec![3; m.indices.len() / 3]
        } else {
            m.face_arities.iter().map(|&n| n as usize).collect()
        };
        let mut at = 0;
        for n in arities {
            let mut poly: Vec<u32> = m.indices[at..at + n].iter().map(|&i| base + i).collect();
            at += n;
            // Repeated corners are one corner, as in our reader.
            poly.dedup();
            while poly.len() > 1 && poly.first() == poly.last() {
                poly.pop();
            }
            if poly.len() < 3 {
                continue;
            }
            let finite = |&i: &u32| b.positions[i as usize].iter().all(|c| c.is_finite());
            if !poly.iter().all(finite) {
                b.skipped_faces += 1;
                continue;
            }
            let added = if let [p0, p1, p2] = poly[..] {
                b.indices.push([p0, p1, p2]);
                1
            } else {
                triangulate(&poly, &b.positions, &mut b.indices)
            };
            for _ in 0..added {
                groups.push(model.name.clone());
                mats.push(m.material_id.map(|id| materials[id].name.clone()));
            }
        }
    }
    let unit = |n: &[f64; 3]| {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        (len > 0.0 && len.is_finite()).then(|| n.map(|c| (c / len) as f32))
    };
    let normals = if all_normals && !file_normals.is_empty() {
        let units: Option<Vec<[f32; 3]>> = file_normals.iter().map(unit).collect();
        units.map(|u| b.indices.iter().map(|t| t.map(|i| u[i as usize])).collect())
    } else {
        None
    };
    if all_colors && !colors.is_empty() {
        b.vertex_colors = colors;
    }
    Some(Oracle {
        mesh: b.finish(),
        groups,
        materials: mats,
        normals,
    })
}

fn compare(name: &str, ours: &Mesh, want: &Oracle) {
    let exp = &want.mesh;
    assert_eq!(
        ours.triangle_count(),
        exp.triangle_count(),
        "{name}: triangles"
    );
    assert_eq!(
        ours.skipped_faces, exp.skipped_faces,
        "{name}: skipped faces"
    );
    assert_eq!(ours.origin, exp.origin, "{name}: origin");
    for (k, (t, e)) in ours.indices.iter().zip(&exp.indices).enumerate() {
        let pos = |m: &Mesh, t: &[u32; 3]| t.map(|i| m.positions[i as usize].map(f32::to_bits));
        assert_eq!(pos(ours, t), pos(exp, e), "{name}: triangle {k}");
        let col = |m: &Mesh, t: &[u32; 3]| {
            m.vertex_colors
                .as_ref()
                .map(|c| t.map(|i| c[i as usize].map(f32::to_bits)))
        };
        assert_eq!(col(ours, t), col(exp, e), "{name}: colours of triangle {k}");
        let normals = ours
            .normals
            .as_ref()
            .map(|n| t.map(|i| n[i as usize].map(f32::to_bits)));
        let want_normals = want
            .normals
            .as_ref()
            .map(|n| n[k].map(|c| c.map(f32::to_bits)));
        assert_eq!(normals, want_normals, "{name}: normals of triangle {k}");
        let group = match &ours.face_groups {
            Some(g) => ours.group_names[g[k] as usize].as_str(),
            None => "default",
        };
        let tobj_group = match want.groups[k].as_str() {
            "unnamed_object" => "default",
            g => g,
        };
        assert_eq!(group, tobj_group, "{name}: group of triangle {k}");
        if let Some(material) = &want.materials[k] {
            let ours_material = ours
                .face_materials
                .as_ref()
                .map(|m| ours.material_names[m[k] as usize].as_str());
            assert_eq!(
                ours_material,
                Some(material.as_str()),
                "{name}: material of triangle {k}"
            );
        }
    }
}

#[test]
fn tobj_reads_what_we_read() {
    let (mut compared, mut refused, mut errors) = (Vec::new(), Vec::new(), Vec::new());
    for path in files() {
        let name = path
            .file_name()
            .expect("a name")
            .to_string_lossy()
            .into_owned();
        if DIFFERENT.iter().any(|(n, _)| *n == name) {
            continue;
        }
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let ours = match load(ModelFormat::Obj, &bytes) {
            Ok(m) => m,
            Err(e) => {
                errors.push(format!("{name}: {e}"));
                continue;
            }
        };
        let Some(want) = oracle(&path, &bytes) else {
            refused.push(name);
            continue;
        };
        if ours.is_point_set() {
            assert_eq!(want.mesh.triangle_count(), 0, "{name}: tobj found faces");
            continue;
        }
        compare(&name, &ours, &want);
        compared.push(name);
    }
    eprintln!("compared with tobj: {compared:?}");
    eprintln!("tobj refuses: {refused:?}");
    eprintln!("we refuse: {errors:?}");
    // The models, the big and the many-featured ones all go through both.
    for must in [
        "bunny.obj",
        "teapot.obj",
        "brain_skull.obj",
        "crankshaft.obj",
        "cube.obj",
        "multi_material.obj",
        "tinyobjloader__cornell_box.obj",
        "open3d__monkey.obj",
    ] {
        assert!(compared.iter().any(|c| c == must), "{must} not compared");
    }
    assert!(
        compared.len() >= 25,
        "only {} files compared",
        compared.len()
    );
}
