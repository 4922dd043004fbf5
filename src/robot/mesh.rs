//! Collision meshes of a URDF: where a `<mesh filename>` points (relative to the URDF,
//! `package://` through a search path, `file://`), reading it (STL or OBJ, by mesh-loader) and
//! taking its convex hull (parry3d), the shape every later stage collides.

use super::RobotError;
use nalgebra::Point3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where the meshes of a URDF are looked for.
///
/// A relative `filename` is relative to the URDF's directory; `file:///a/b.stl` is `/a/b.stl`;
/// `package://pkg/rest` is `DIR/pkg/rest` for the first `DIR` that has it, searching the
/// user's directories first (`package_path`, in order), then every ancestor of the URDF's
/// directory (so an unpacked ROS-style package tree works as it is).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshPaths {
    /// The URDF's directory (`None` for URDF text read from elsewhere: relative paths are then
    /// relative to the working directory).
    pub urdf_dir: Option<PathBuf>,
    /// Directories holding packages, searched before the URDF's ancestors.
    pub package_path: Vec<PathBuf>,
}

impl MeshPaths {
    /// The search for a URDF file at `urdf`, with the user's package directories.
    pub fn for_file(urdf: &Path, package_path: &[PathBuf]) -> Self {
        Self {
            urdf_dir: urdf.parent().map(Path::to_path_buf),
            package_path: package_path.to_vec(),
        }
    }

    /// The file a URDF `filename` names, or why none is found.
    pub fn resolve(&self, filename: &str) -> Result<PathBuf, String> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
            let ancestors = self
                .urdf_dir
                .iter()
                .flat_map(|d| d.ancestors())
                .map(Path::to_path_buf);
            let searched: Vec<PathBuf> =
                self.package_path.iter().cloned().chain(ancestors).collect();
            return searched
                .iter()
                .map(|d| d.join(package).join(inner))
                .find(|p| p.is_file())
                .ok_or_else(|| {
                    format!(
                        "mesh `{filename}` not found: no `{package}/{inner}` under the package \
                         path ({}) nor under the URDF's directories; give the directory that \
                         holds `{package}` with --package-path or [robot] package_path",
                        list(&self.package_path)
                    )
                });
        }
        let path = match filename.strip_prefix("file://") {
            Some(abs) => PathBuf::from(abs),
            None => match &self.urdf_dir {
                Some(d) if Path::new(filename).is_relative() => d.join(filename),
                _ => PathBuf::from(filename),
            },
        };
        if path.is_file() {
            Ok(path)
        } else {
            Err(format!("mesh file {} not found", path.display()))
        }
    }
}

fn list(dirs: &[PathBuf]) -> String {
    if dirs.is_empty() {
        return "empty".into();
    }
    dirs.iter()
        .map(|d| d.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A mesh's convex hull, in its link frame's units (m) after the URDF's `scale`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexHull {
    /// The hull's vertices.
    pub vertices: Arc<[Point3<f64>]>,
    /// Its triangles, outward-facing, as indices into `vertices`.
    pub triangles: Arc<[[u32; 3]]>,
    /// The mesh file it was taken from.
    pub source: Arc<Path>,
}

/// Reads an STL or OBJ file (mesh-loader), scales its vertices and takes their convex hull
/// (parry3d): the collision shape the URDF's `<mesh>` stands for. A hull without volume (a
/// flat or empty mesh) is an error.
pub fn load_convex_hull(path: &Path, scale: [f64; 3]) -> Result<ConvexHull, String> {
    let lower = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(lower.as_deref(), Some("stl" | "obj" | "dae")) {
        return Err(format!(
            "mesh {}: only STL, OBJ and COLLADA (.dae) collision meshes are read (convert it, or \
             give the link a box, cylinder or sphere)",
            path.display()
        ));
    }
    let scene = mesh_loader::Loader::default()
        .load(path)
        .map_err(|e| format!("mesh {}: {e}", path.display()))?;
    let points: Vec<parry3d_f64::math::Vector> = scene
        .meshes
        .iter()
        .flat_map(|m| &m.vertices)
        .map(|v| {
            parry3d_f64::math::Vector::new(
                f64::from(v[0]) * scale[0],
                f64::from(v[1]) * scale[1],
                f64::from(v[2]) * scale[2],
            )
        })
        .collect();
    let flat = || {
        format!(
            "mesh {}: its convex hull has no volume ({} vertices)",
            path.display(),
            points.len()
        )
    };
    if points.len() < 4 {
        return Err(flat());
    }
    let (vertices, triangles) =
        parry3d_f64::transformation::try_convex_hull(&points).map_err(|_| flat())?;
    if parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&vertices).is_none() {
        return Err(flat());
    }
    Ok(ConvexHull {
        vertices: vertices
            .iter()
            .map(|v| Point3::new(v.x, v.y, v.z))
            .collect(),
        triangles: triangles.into(),
        source: path.into(),
    })
}

/// A mesh error as the robot's error: the URDF file, the link and what is wrong.
pub(crate) fn mesh_error(source_name: &str, link: &str, message: String) -> RobotError {
    RobotError::Unsupported {
        source_name: source_name.into(),
        element: "link",
        name: link.into(),
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("imitate-mesh-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A unit cube's 8 corners and a point inside, as OBJ text.
    fn cube_obj() -> String {
        let mut s = String::new();
        for x in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for z in [0.0, 1.0] {
                    s += &format!("v {x} {y} {z}\n");
                }
            }
        }
        // mesh-loader keeps the vertices the faces use: these use every one.
        s += "v 0.5 0.5 0.5\nf 1 2 3\nf 4 5 6\nf 7 8 9\n";
        s
    }

    #[test]
    fn an_obj_cube_with_an_inner_point_hulls_to_its_eight_corners_scaled() {
        let d = temp_dir("obj");
        let p = d.join("cube.obj");
        std::fs::write(&p, cube_obj()).unwrap();
        let h = load_convex_hull(&p, [0.1, 0.2, 0.3]).unwrap();
        assert_eq!(h.vertices.len(), 8);
        // 6 faces of 2 triangles each.
        assert_eq!(h.triangles.len(), 12);
        for v in h.vertices.iter() {
            assert!([0.0, 0.1].contains(&((v.x * 1e9).round() / 1e9)), "{v}");
            assert!([0.0, 0.2].contains(&((v.y * 1e9).round() / 1e9)), "{v}");
            assert!([0.0, 0.3].contains(&((v.z * 1e9).round() / 1e9)), "{v}");
        }
    }

    #[test]
    fn package_paths_resolve_through_the_search_path_then_the_urdf_ancestors() {
        let d = temp_dir("pkg");
        let mesh = d.join("share/my_pkg/meshes/a.stl");
        std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
        std::fs::write(&mesh, b"solid a\nendsolid a\n").unwrap();
        let urdf_dir = d.join("share/my_pkg/urdf");
        std::fs::create_dir_all(&urdf_dir).unwrap();
        let paths = MeshPaths {
            urdf_dir: Some(urdf_dir.clone()),
            package_path: vec![],
        };
        assert_eq!(
            paths.resolve("package://my_pkg/meshes/a.stl").unwrap(),
            mesh
        );
        assert_eq!(
            paths.resolve("../meshes/a.stl").unwrap(),
            urdf_dir.join("../meshes/a.stl")
        );
        let file = format!("file://{}", mesh.display());
        assert_eq!(paths.resolve(&file).unwrap(), mesh);
        let elsewhere = MeshPaths {
            urdf_dir: Some(temp_dir("elsewhere")),
            package_path: vec![d.join("share")],
        };
        assert_eq!(
            elsewhere.resolve("package://my_pkg/meshes/a.stl").unwrap(),
            mesh
        );
        let e = MeshPaths::default()
            .resolve("package://my_pkg/meshes/b.stl")
            .unwrap_err();
        assert!(
            e.contains("package://my_pkg/meshes/b.stl") && e.contains("--package-path"),
            "{e}"
        );
    }

    #[test]
    fn flat_meshes_and_other_formats_are_refused_by_name() {
        let d = temp_dir("flat");
        let p = d.join("flat.obj");
        std::fs::write(&p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n").unwrap();
        let e = load_convex_hull(&p, [1.0; 3]).unwrap_err();
        assert!(e.contains("flat.obj") && e.contains("no volume"), "{e}");
        let ply = d.join("a.ply");
        std::fs::write(&ply, "ply\nformat ascii 1.0\nend_header\n").unwrap();
        let e = load_convex_hull(&ply, [1.0; 3]).unwrap_err();
        assert!(
            e.contains("a.ply") && e.contains("STL, OBJ and COLLADA"),
            "{e}"
        );
    }
}
