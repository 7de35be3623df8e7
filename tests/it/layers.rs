//! The crate's imports point down only: a module uses modules of lower layers (the table below,
//! drawn in `docs/architecture.md`), never one of its own layer or above, and inside a module the
//! files' imports form no cycle. Read from the source text: `crate::x` and `super::x` paths (and
//! `neurogen::x` in `main.rs`, the binary), comments left out. `cargo test --release layers` runs it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Bottom first. A module may import only modules of the layers below its own.
const LAYERS: &[&[&str]] = &[
    &["output", "page"],
    &["error", "rng", "colormap"],
    &["spec"],
    &["sensors", "brain"],
    &["sim"],
    &["task"],
    &["ga"],
    &["scene", "figures"],
    &["log"],
    &["run"],
    &["cli"],
    &["app"],
    &["main"],
];

/// The binary (`main.rs`, which runs the library's `run_program`); the library is every other file.
const PROGRAM: [&str; 1] = ["main"];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// A source file: its path under `src/` split into modules (`["sim", "life"]`; `["sim"]` for
/// `sim/mod.rs`), and its code without comments.
struct Source {
    module: Vec<String>,
    code: String,
}

fn sources() -> Vec<Source> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    files.sort();
    files
        .into_iter()
        .filter_map(|path| {
            let rel = path.strip_prefix(&src).unwrap().with_extension("");
            let mut module: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
            if module.last().is_some_and(|m| m == "mod") {
                module.pop();
            }
            if module == ["lib"] {
                return None;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            // A file's unit tests (at its end, by convention) see the file itself as `super`.
            let text = text.split("#[cfg(test)]\nmod tests").next().unwrap_or_default();
            let code = text
                .lines()
                .map(|l| match l.find("//") {
                    Some(i) => &l[..i],
                    None => l,
                })
                .collect::<Vec<_>>()
                .join("\n");
            Some(Source { module, code })
        })
        .collect()
}

/// What `src/lib.rs` re-exports at the crate's root (`pub use app::run_program;`), each item
/// with its module: `neurogen::run_program` imports `app`.
fn root_reexports() -> BTreeMap<String, String> {
    let lib = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    lib.lines()
        .filter_map(|l| l.trim().strip_prefix("pub use ")?.strip_suffix(';')?.split_once("::"))
        .map(|(module, item)| (item.to_string(), module.to_string()))
        .collect()
}

/// The first path segment after each `prefix` in `code`, with the segments of a `{...}` group.
fn segments_after(code: &str, prefix: &str) -> Vec<String> {
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        // A segment inside a longer path (`std::path::`) is not the module of that name.
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            found.extend(group[..end].split(',').map(|p| ident(p.trim())).filter(|p| !p.is_empty()));
        } else {
            found.push(ident(rest));
        }
    }
    found.retain(|f| !f.is_empty());
    found
}

#[test]
fn layers_only_point_down_and_no_module_imports_in_a_cycle() {
    let sources = sources();
    let root_items = root_reexports();
    let mut wrong = Vec::new();
    // Between top-level modules.
    for s in &sources {
        let own = s.module[0].as_str();
        let Some(own_layer) = layer(own) else {
            wrong.push(format!("src/{}: module `{own}` has no layer in LAYERS", s.module.join("/")));
            continue;
        };
        // `main` is the binary crate: it reaches the library as `neurogen::`.
        let prefixes: &[&str] =
            if PROGRAM.contains(&own) { &["crate::", "neurogen::"] } else { &["crate::"] };
        let targets = prefixes.iter().flat_map(|p| segments_after(&s.code, p));
        for target in targets.map(|t| root_items.get(&t).cloned().unwrap_or(t)) {
            if target == own {
                continue;
            }
            match layer(&target) {
                Some(l) if l < own_layer => {}
                _ => {
                    wrong.push(format!("`{}` imports `{target}`, which is not below it", s.module.join("::")))
                }
            }
        }
    }
    // Between the files of one module: edges to siblings (`super::x`, `crate::m::x`) and to the
    // module's own file for anything else under `super::`. A module's own file only declares and
    // re-exports its files (`mod`, `pub use`, `pub(crate) use`), which are not imports.
    let files: BTreeSet<Vec<String>> = sources.iter().map(|s| s.module.clone()).collect();
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for s in sources.iter().filter(|s| s.module.len() >= 2) {
        let parent = &s.module[..s.module.len() - 1];
        let sibling = |name: &str| [parent, &[name.to_string()]].concat();
        let mut targets: Vec<Vec<String>> = segments_after(&s.code, "super::")
            .iter()
            .map(|n| if files.contains(&sibling(n)) { sibling(n) } else { parent.to_vec() })
            .collect();
        let own_path = format!("crate::{}::", parent.join("::"));
        targets.extend(
            segments_after(&s.code, &own_path).iter().map(|n| sibling(n)).filter(|f| files.contains(f)),
        );
        edges.entry(s.module.clone()).or_default().extend(targets.into_iter().filter(|t| *t != s.module));
    }
    for s in &sources {
        let children: Vec<&Vec<String>> =
            files.iter().filter(|f| f.len() == s.module.len() + 1 && f.starts_with(&s.module)).collect();
        let own_code: String = s
            .code
            .lines()
            .map(str::trim)
            .filter(|l| {
                let exported = l.strip_prefix("pub(crate) ").or_else(|| l.strip_prefix("pub "));
                let declared = exported.unwrap_or(l).starts_with("mod ");
                !(declared || exported.is_some_and(|e| e.starts_with("use ")))
            })
            .collect::<Vec<_>>()
            .join("\n");
        for child in children {
            let name = child.last().unwrap();
            if !segments_after(&own_code, &format!("{name}::")).is_empty() {
                edges.entry(s.module.clone()).or_default().insert(child.clone());
            }
        }
    }
    // A cycle: a file that reaches itself.
    for start in edges.keys() {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<&Vec<String>> = edges[start].iter().collect();
        while let Some(f) = stack.pop() {
            if f == start {
                wrong.push(format!("`{}` imports itself through its siblings", start.join("::")));
                break;
            }
            if seen.insert(f.clone()) {
                stack.extend(edges.get(f).into_iter().flatten());
            }
        }
    }
    assert!(sources.len() > 30, "the sources were found: {}", sources.len());
    assert!(wrong.is_empty(), "imports that do not point down:\n{}", wrong.join("\n"));
}

/// The checker itself sees an upward import, a group and a cycle.
#[test]
fn the_layer_check_reads_imports() {
    assert_eq!(segments_after("use crate::sim::Sim;\nx = crate::ga::rank(p);", "crate::"), ["sim", "ga"]);
    assert_eq!(segments_after("use super::{kill::K, robot::Pose};", "super::"), ["kill", "robot"]);
    assert_eq!(segments_after("not_crate::x", "crate::"), Vec::<String>::new());
    assert!(layer("sim") < layer("ga") && layer("log") < layer("app"));
    assert_eq!(root_reexports().get("run_program").map(String::as_str), Some("app"));
}
