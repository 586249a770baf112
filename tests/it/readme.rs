//! The README holds to the code: every default its key table states is the
//! code's default, and its recipes run as written.

use crate::common::{repo, stderr};
use flyby::scene::{Override, Scene};
use std::path::Path;
use std::process::Command;

fn readme() -> String {
    std::fs::read_to_string(repo().join("README.md")).unwrap()
}

/// The cell's one TOML literal, when the cell is exactly `` `literal` ``.
fn literal(cell: &str) -> Option<&str> {
    let inner = cell.strip_prefix('`')?.strip_suffix('`')?;
    (!inner.contains('`')).then_some(inner)
}

/// The key table's rows with a plain default: (dotted key, TOML literal).
/// Rows under `[[…]]` headings (arrays of tables) are left out, since a
/// key there needs a table to sit in; so are defaults given in words.
fn stated_defaults(text: &str) -> Vec<(String, String)> {
    let mut section: Option<String> = None;
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("| ")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        if cells.len() < 2 {
            continue;
        }
        if let Some(heading) = cells[0].strip_prefix("**`[").and_then(|h| h.strip_suffix("]`**")) {
            section = (!heading.starts_with('[')).then(|| heading.to_string());
            continue;
        }
        let Some(section) = &section else { continue };
        let keys: Vec<&str> = cells[0].split(", ").collect();
        let values: Vec<&str> = cells[1].split(", `").collect();
        if keys.len() > 1 && keys.len() != values.len() {
            continue;
        }
        for (i, key) in keys.iter().enumerate() {
            let value = if keys.len() > 1 {
                if i == 0 {
                    values[0].to_string()
                } else {
                    format!("`{}", values[i])
                }
            } else {
                cells[1].to_string()
            };
            if let (Some(key), Some(value)) = (literal(key), literal(&value)) {
                rows.push((format!("{section}.{key}"), value.to_string()));
            }
        }
    }
    rows
}

#[test]
fn every_default_the_readme_states_is_the_codes() {
    let rows = stated_defaults(&readme());
    // The table's plain rows: if the parse missed them, this test would pass on nothing.
    for key in [
        "mesh.up",
        "camera.fov_y_deg",
        "camera.orbit.fit",
        "render.samples",
        "render.background",
        "output.pattern",
    ] {
        assert!(
            rows.iter().any(|(k, _)| k == key),
            "the README's key table has no plain row for {key}: {rows:?}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    // A tetrahedron: the defaults do not depend on the mesh, and it loads at once.
    std::fs::write(
        dir.path().join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, "[mesh]\npath = \"m.obj\"\n[camera.orbit]\n").unwrap();
    let plain = format!("{:?}", strip_text(Scene::load(&file).unwrap().0));
    let with = |rows: &[(String, String)]| {
        let overrides: Vec<Override> = rows
            .iter()
            .map(|(key, value)| Override::parse(&format!("{key}={value}"), "README").unwrap())
            .collect();
        let (scene, _) = Scene::load_with(&file, &overrides).unwrap_or_else(|e| panic!("README: {rows:?}: {e}"));
        format!("{:?}", strip_text(scene))
    };
    // All at once; one by one only to name the culprit.
    if with(&rows) != plain {
        for row in &rows {
            assert_eq!(
                with(std::slice::from_ref(row)),
                plain,
                "the README says {} defaults to {}, but setting it changes the scene",
                row.0,
                row.1
            );
        }
    }
}

/// The scene without its text (which the override edits by design).
fn strip_text(mut scene: Scene) -> Scene {
    scene.text.clear();
    scene
}

/// The commands of the README's `<!-- recipe: NAME -->` block.
fn recipe(text: &str, name: &str) -> Vec<String> {
    let marker = format!("<!-- recipe: {name} -->");
    let start = text.find(&marker).unwrap_or_else(|| panic!("README has no {marker}"));
    let block = &text[start..];
    let body = &block[block.find("```sh\n").unwrap() + 6..];
    let body = &body[..body.find("```").unwrap()];
    body.lines()
        .map(|l| l.split(" #").next().unwrap().trim().to_string())
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect()
}

/// Run a recipe's commands in a folder laid out like a clone (its `scenes/`),
/// with `flyby` the binary under test. Renders get a small frame range and
/// size (appended, so they override the recipe's) to keep the test short.
fn run_recipe(name: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(repo().join("scenes"), dir.path().join("scenes")).unwrap();
    for line in recipe(&readme(), name) {
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(words[0], "flyby", "recipe {name}: {line}");
        let mut args: Vec<&str> = words[1..].to_vec();
        if args[0] == "render" {
            args.extend([
                "--frames",
                "0..3",
                "--width",
                "96",
                "--height",
                "54",
                "--samples",
                "2",
                "-q",
            ]);
        }
        let out = Command::new(env!("CARGO_BIN_EXE_flyby"))
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(out.status.success(), "recipe {name}: `{line}` failed: {}", stderr(&out));
    }
    dir
}

fn frames(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "png"))
        .count()
}

#[test]
fn the_turntable_recipe_runs() {
    let dir = run_recipe("turntable");
    assert_eq!(frames(&dir.path().join("out/turntable")), 3);
}

#[test]
fn the_flyby_recipe_runs() {
    let dir = run_recipe("flyby");
    let out = dir.path().join("out/flyby");
    // Three frames, the GIF and the contact sheet; the report page.
    assert_eq!(frames(&out), 4);
    assert!(out.join("preview.gif").is_file());
    assert!(out.join("report.html").is_file());
}

#[test]
fn the_dataset_recipe_runs() {
    let dir = run_recipe("dataset");
    let data = dir.path().join("data");
    assert_eq!(frames(&data.join("images")), 3);
    assert_eq!(frames(&data.join("images/depth")), 3);
    assert_eq!(frames(&data.join("images/masks")), 3);
    for file in [
        "transforms.json",
        "sparse/0/cameras.txt",
        "sparse/0/images.txt",
        "sparse/0/points3D.txt",
    ] {
        assert!(data.join(file).is_file(), "{file}");
    }
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(data.join("transforms.json")).unwrap()).unwrap();
    assert_eq!(doc["frames"][0]["depth_file_path"], "images/depth/dragon_0000.png");
}
