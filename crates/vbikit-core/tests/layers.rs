//! The core's modules form layers: the graph of which top-level module uses which (read from
//! the sources, test modules and comments left out) has no cycle, and the foundations
//! (`linalg`, `contact`, `error`) use nothing else of ours (`error` only the interrupt
//! marker it reports).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// Identifiers following `prefix` in `code` (`crate::structure::fe` gives `structure`).
fn names_after(code: &str, prefix: &str) -> Vec<String> {
    code.match_indices(prefix)
        .map(|(i, _)| code[i + prefix.len()..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect())
        .filter(|s: &String| !s.is_empty())
        .collect()
}

/// Module dependency graph of `crates/vbikit-core/src`, top-level modules only.
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![];
    rust_files(&src, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
        if parts == ["lib"] {
            continue;
        }
        let module = parts[0].clone();
        let text = std::fs::read_to_string(&f).unwrap();
        let text = text.split("#[cfg(test)]\nmod tests").next().unwrap();
        let code: String = text.lines().filter(|l| !l.trim_start().starts_with("//")).map(|l| l.split(" // ").next().unwrap()).collect::<Vec<_>>().join("\n");
        let mut deps: Vec<String> = names_after(&code, "crate::");
        // `super::x` of a top-level file or a `mod.rs`, `super::super::x` of a file one level down.
        let up = if parts.len() == 1 || parts[1] == "mod" { "super::" } else { "super::super::" };
        deps.extend(names_after(&code, up));
        let entry = g.entry(module.clone()).or_default();
        entry.extend(deps.into_iter().filter(|d| *d != module && d.chars().next().is_some_and(|c| c.is_ascii_lowercase())));
    }
    let modules: BTreeSet<String> = g.keys().cloned().collect();
    for deps in g.values_mut() {
        deps.retain(|d| modules.contains(d));
    }
    g
}

/// A cycle in `g`, if any (depth-first search).
fn find_cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(n: &str, g: &BTreeMap<String, BTreeSet<String>>, state: &mut BTreeMap<String, u8>, path: &mut Vec<String>) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        path.push(n.to_string());
        for d in g.get(n).into_iter().flatten() {
            match state.get(d.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = path.iter().position(|p| p == d).unwrap();
                    let mut c = path[start..].to_vec();
                    c.push(d.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(d, g, state, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, g, &mut state, &mut vec![]) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn the_core_modules_have_no_import_cycle() {
    let g = graph();
    assert!(g.len() > 10, "the graph must see the modules: {g:?}");
    assert!(g["structure"].contains("linalg"), "the reader must see real dependencies: {:?}", g["structure"]);
    if let Some(c) = find_cycle(&g) {
        panic!("import cycle: {}\n{g:#?}", c.join(" -> "));
    }
}

#[test]
fn the_foundations_use_nothing_above_them() {
    let g = graph();
    assert!(g["linalg"].is_empty(), "linalg uses {:?}", g["linalg"]);
    assert!(g["contact"].is_empty(), "contact uses {:?}", g["contact"]);
    for m in ["structure", "vehicle", "integrate"] {
        for banned in ["coupling", "simulate", "record", "ensemble"] {
            assert!(!g[m].contains(banned), "{m} uses {banned}");
        }
    }
}
