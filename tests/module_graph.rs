//! No module circle in `src/`: every file under `src/` is read, the module dependency
//! edges are collected from every way of naming a module (`use super::..`, `use
//! crate::..`, `use self::..`, `self::super::..`, a `use` of a child module, and inline
//! paths that start with `super::`, `crate::`, `self::` or a child module's bare name),
//! and the test fails naming the first cycle found. A visibility scope (`pub(in
//! crate::fmi)`) is not a dependency.
//!
//! A node is one file's module (`src/model/exact/mod.rs` is `model::exact`); inline
//! modules count as part of their file (`super::` inside one climbs one level fewer), and
//! `mod tests { .. }` blocks are skipped (a file's own tests may use anything of it).
//! `src/bin/` is left out: each binary is a crate of its own that reaches the library
//! through its public name. Comments, strings and char literals are skipped. A path inside
//! an exported macro (`$crate::..`) would be credited to the module that defines the
//! macro, not the one that uses it, so `src/` may hold no exported macro (checked).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Graph = BTreeMap<String, BTreeSet<String>>;

/// The module path of a file under `src/` ("" for `lib.rs`).
fn module_of(rel: &Path) -> String {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let file = parts.pop().unwrap();
    let stem = file.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts.join("::")
}

fn collect(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let rel = p.strip_prefix(root).unwrap();
        if p.is_dir() {
            if rel != Path::new("bin") {
                collect(&p, root, out);
            }
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push((module_of(rel), std::fs::read_to_string(&p).unwrap()));
        }
    }
}

/// The code with comments, string and char literals blanked out (kept as spaces, so
/// braces inside them do not count).
fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if c[i] == 'r' && matches!(c.get(i + 1), Some('"') | Some('#')) && raw_start(&c, i) {
            let mut j = i + 1;
            let mut hashes = 0;
            while c[j] == '#' {
                hashes += 1;
                j += 1;
            }
            j += 1;
            loop {
                if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                    i = j + 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
        } else if c[i] == '"' {
            i += 1;
            while c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' && c.get(i + 1) == Some(&'\\') {
            i += 2;
            while c[i] != '\'' {
                i += 1;
            }
            i += 1;
            out.push_str("' '");
        } else if c[i] == '\'' && c.get(i + 2) == Some(&'\'') {
            i += 3;
            out.push_str("' '");
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// Whether an `r` at `i` opens a raw string (not the end of an identifier).
fn raw_start(c: &[char], i: usize) -> bool {
    let prev_ident = i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_');
    if prev_ident {
        return false;
    }
    let mut j = i + 1;
    while c.get(j) == Some(&'#') {
        j += 1;
    }
    c.get(j) == Some(&'"')
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The paths a use tree names, e.g. `super::{a, b::{C, d}}` gives `super::a`,
/// `super::b::C`, `super::b::d`.
fn expand_use(tree: &str) -> Vec<String> {
    // `x as y` keeps `x`: drop each `as` and the name after it.
    let mut kept = String::new();
    let mut words = tree.split_whitespace();
    while let Some(w) = words.next() {
        if w == "as" {
            let alias = words.next().unwrap_or("");
            kept.push_str(alias.trim_start_matches(is_ident));
        } else {
            kept.push_str(w);
        }
    }
    let tree = kept;
    let mut out = Vec::new();
    expand_into("", &tree, &mut out);
    out
}

fn expand_into(prefix: &str, tree: &str, out: &mut Vec<String>) {
    match tree.find('{') {
        None => out.push(format!("{prefix}{tree}")),
        Some(open) => {
            let head = &tree[..open];
            let inner = &tree[open + 1..tree.rfind('}').unwrap()];
            let mut depth = 0;
            let mut start = 0;
            let mut items = Vec::new();
            for (k, ch) in inner.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        items.push(&inner[start..k]);
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            items.push(&inner[start..]);
            for item in items.into_iter().filter(|s| !s.is_empty()) {
                expand_into(&format!("{prefix}{head}"), item, out);
            }
        }
    }
}

/// The file module a path names, from a file module `here` with inline-module depth
/// `inline` (a `super::` inside an inline module first leaves that module).
fn resolve(
    path: &str,
    here: &str,
    inline: usize,
    modules: &BTreeSet<String>,
    is_use: bool,
) -> Option<String> {
    let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
    let mut at: Vec<&str> = here.split("::").filter(|s| !s.is_empty()).collect();
    let mut k = 0;
    match segs.first().copied() {
        Some("crate") => {
            at.clear();
            k = 1;
        }
        Some("super") => {
            let mut ups = 0usize;
            while segs.get(k) == Some(&"super") {
                ups += 1;
                k += 1;
            }
            let leave = ups.saturating_sub(inline);
            if leave > at.len() {
                return None;
            }
            at.truncate(at.len() - leave);
        }
        // `self::` names the module itself; `self::super::` leaves it as `super::` does.
        Some("self") if segs.get(1) == Some(&"super") => {
            return resolve(&segs[1..].join("::"), here, inline, modules, is_use);
        }
        Some("self") => k = 1,
        Some(first) if is_use => {
            let child = join(&at, first);
            if !modules.contains(&child) {
                return None;
            }
        }
        _ => return None,
    }
    while let Some(s) = segs.get(k) {
        let next = join(&at, s);
        if !modules.contains(&next) {
            break;
        }
        at.push(s);
        k += 1;
    }
    Some(at.join("::"))
}

/// The code just before position `i`, without the spaces between, up to 8 characters.
fn code_before(c: &[char], i: usize) -> String {
    let before: String = c[i.saturating_sub(16)..i].iter().collect();
    let t: String = before.split_whitespace().collect();
    t.chars()
        .rev()
        .take(8)
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect()
}

fn join(at: &[&str], s: &str) -> String {
    if at.is_empty() {
        s.to_string()
    } else {
        format!("{}::{s}", at.join("::"))
    }
}

/// The edges out of one file's module.
fn edges_of(here: &str, src: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let code = strip(src);
    let c: Vec<char> = code.chars().collect();
    let mut out = BTreeSet::new();
    let mut add = |path: &str, inline: usize, is_use: bool| {
        if let Some(to) = resolve(path, here, inline, modules, is_use) {
            if to != here {
                out.insert(to);
            }
        }
    };
    // Modules imported by name (`use crate::fmi;`, `use super::data::{self, X}`): a
    // path through one (`fmi::data::FsmState`) names the module it reaches, not only the
    // imported one.
    let mut imported: std::collections::BTreeMap<String, String> = Default::default();
    // The brace depth at which each open inline module began.
    let mut inline_mods: Vec<usize> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < c.len() {
        let word_start = (i == 0 || !is_ident(c[i - 1])) && is_ident(c[i]);
        if word_start {
            let mut j = i;
            while j < c.len() && is_ident(c[j]) {
                j += 1;
            }
            let word: String = c[i..j].iter().collect();
            if word == "mod" {
                let rest: String = c[j..].iter().take(200).collect();
                let name: String = rest
                    .trim_start()
                    .chars()
                    .take_while(|&ch| is_ident(ch))
                    .collect();
                let after = rest.trim_start()[name.len()..].trim_start();
                if after.starts_with('{') {
                    let open = j + rest.find('{').unwrap();
                    if name == "tests" {
                        i = skip_block(&c, open);
                        continue;
                    }
                    inline_mods.push(depth);
                    depth += 1;
                    i = open + 1;
                    continue;
                }
            }
            if word == "use" {
                let end = j + c[j..].iter().position(|&ch| ch == ';').unwrap();
                let tree: String = c[j..end].iter().collect();
                for p in expand_use(&tree) {
                    add(&p, inline_mods.len(), true);
                    let p = p.strip_suffix("::self").unwrap_or(&p);
                    let name = p.rsplit("::").next().unwrap_or("").to_string();
                    if let Some(to) = resolve(p, here, inline_mods.len(), modules, true) {
                        if to.rsplit("::").next() == Some(name.as_str()) {
                            imported.insert(name, to);
                        }
                    }
                }
                i = end + 1;
                continue;
            }
            // A path in code: from the crate, a parent, the module itself, or a child
            // module named by its bare name (`terrain::Material` in `model`). A
            // visibility `pub(in crate::fmi)` names a scope, not a dependency.
            let child = join(&here.split("::").collect::<Vec<_>>(), &word);
            let starts_path = matches!(word.as_str(), "super" | "crate" | "self")
                || (inline_mods.is_empty() && !here.is_empty() && modules.contains(&child))
                || (here.is_empty() && modules.contains(&word));
            let visibility_scope = code_before(&c, i).ends_with("(in");
            if let Some(module) = imported.get(&word) {
                if c.get(j) == Some(&':') && c.get(j + 1) == Some(&':') {
                    let mut e = j;
                    while e < c.len() && (is_ident(c[e]) || c[e] == ':') {
                        e += 1;
                    }
                    let rest: String = c[j..e].iter().collect();
                    add(&format!("crate::{module}{rest}"), 0, false);
                    i = e;
                    continue;
                }
            }
            if starts_path && c.get(j) == Some(&':') && c.get(j + 1) == Some(&':') {
                let mut e = j;
                while e < c.len() && (is_ident(c[e]) || c[e] == ':') {
                    e += 1;
                }
                if !visibility_scope {
                    let path: String = c[i..e].iter().collect();
                    let bare_child = !matches!(word.as_str(), "super" | "crate" | "self");
                    add(&path, inline_mods.len(), bare_child);
                }
                i = e;
                continue;
            }
            i = j;
            continue;
        }
        match c[i] {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if inline_mods.last() == Some(&depth) {
                    inline_mods.pop();
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The index just past the block whose `{` is at `open`.
fn skip_block(c: &[char], open: usize) -> usize {
    let mut depth = 0;
    for (k, &ch) in c.iter().enumerate().skip(open) {
        match ch {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            _ => {}
        }
    }
    c.len()
}

fn graph_of_src() -> Graph {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    collect(&root, &root, &mut files);
    let modules: BTreeSet<String> = files.iter().map(|(m, _)| m.clone()).collect();
    files
        .iter()
        .map(|(m, src)| (m.clone(), edges_of(m, src, &modules)))
        .collect()
}

/// A cycle of the graph as its nodes, first node repeated at the end, or None.
fn find_cycle(g: &Graph) -> Option<Vec<String>> {
    // 0: not seen, 1: on the current path, 2: done.
    let mut mark: BTreeMap<&str, u8> = BTreeMap::new();
    let mut path: Vec<&str> = Vec::new();
    fn visit<'a>(
        n: &'a str,
        g: &'a Graph,
        mark: &mut BTreeMap<&'a str, u8>,
        path: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        mark.insert(n, 1);
        path.push(n);
        for to in g.get(n).into_iter().flatten() {
            match mark.get(to.as_str()).copied().unwrap_or(0) {
                1 => {
                    let from = path.iter().position(|&p| p == to).unwrap();
                    let mut cycle: Vec<String> =
                        path[from..].iter().map(|s| s.to_string()).collect();
                    cycle.push(to.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(to, g, mark, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        mark.insert(n, 2);
        None
    }
    for n in g.keys() {
        if mark.get(n.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, g, &mut mark, &mut path) {
                return Some(c);
            }
        }
    }
    None
}

/// The groups of modules that reach each other (strongly connected, more than one).
fn circles(g: &Graph) -> Vec<Vec<String>> {
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.to_string()];
        while let Some(n) = todo.pop() {
            for to in g.get(&n).into_iter().flatten() {
                if seen.insert(to.clone()) {
                    todo.push(to.clone());
                }
            }
        }
        seen
    };
    let reaches: BTreeMap<&String, BTreeSet<String>> = g.keys().map(|n| (n, reach(n))).collect();
    let mut groups: BTreeSet<Vec<String>> = BTreeSet::new();
    for (n, r) in &reaches {
        let group: Vec<String> = r
            .iter()
            .filter(|m| reaches.get(m).is_some_and(|back| back.contains(*n)))
            .map(|m| name(m).to_string())
            .collect();
        if group.len() > 1 {
            groups.insert(group);
        }
    }
    groups.into_iter().collect()
}

fn name(m: &str) -> &str {
    if m.is_empty() { "crate" } else { m }
}

#[test]
fn no_module_circle_in_src() {
    let g = graph_of_src();
    if let Some(cycle) = find_cycle(&g) {
        let names: Vec<&str> = cycle.iter().map(|m| name(m)).collect();
        panic!(
            "module cycle in src/: {}; every circle (mutually reachable modules): {:?}",
            names.join(" -> "),
            circles(&g)
        );
    }
}

#[test]
fn the_graph_holds_the_known_edges() {
    let g = graph_of_src();
    let has = |from: &str, to: &str| g.get(from).is_some_and(|s| s.contains(to));
    assert!(has("fmi::ffi3", "fmi::ffi"), "{g:?}");
    assert!(has("fmi::instance3", "fmi::instance"), "{g:?}");
    assert!(has("fmi::data", "model"), "{g:?}");
    assert!(
        has("model", "model::state"),
        "a re-export is an edge: {g:?}"
    );
}

#[test]
fn a_cycle_is_found_and_named() {
    let modules: BTreeSet<String> = ["", "a", "a::b", "a::c", "d"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let b = "use super::c::Thing;\nfn f() {}";
    let c = "// use super::d; is a comment\nfn g() { let s = \"crate::d::x\"; super::b::f() }";
    let mut g: Graph = BTreeMap::new();
    g.insert("a::b".into(), edges_of("a::b", b, &modules));
    g.insert("a::c".into(), edges_of("a::c", c, &modules));
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a::b".into(), "a::c".into(), "a::b".into()])
    );
    // Without the back edge there is none; tests and inline modules are read as such.
    let c2 = "mod tests { use super::super::b::f; }\nmod inner { use super::super::super::d; }";
    g.insert("a::c".into(), edges_of("a::c", c2, &modules));
    assert_eq!(g["a::c"], BTreeSet::from(["d".to_string()]));
    assert_eq!(find_cycle(&g), None);
    let grouped = "use crate::{a::{b::X, c}, d as e};";
    assert_eq!(
        edges_of("", grouped, &modules),
        BTreeSet::from(["a::b".to_string(), "a::c".into(), "d".into()])
    );
}

#[test]
fn every_way_of_naming_a_module_is_an_edge() {
    let modules: BTreeSet<String> = ["", "a", "a::b", "a::c", "a::c::k"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    // `self::super::` climbs as `super::` does.
    let b = "use self::super::c::Thing;";
    assert_eq!(
        edges_of("a::b", b, &modules),
        BTreeSet::from(["a::c".to_string()])
    );
    // A parent naming its child inline by its bare name, or with `self::`.
    let a = "fn f(m: &c::k::Item) {}\nfn g() { self::b::h() }";
    assert_eq!(
        edges_of("a", a, &modules),
        BTreeSet::from(["a::b".to_string(), "a::c::k".into()])
    );
    // A visibility scope is not a dependency; a local name that is no module is none.
    let c = "pub(in crate::a) fn f() {}\nfn g() { fmt::Debug; }";
    assert!(edges_of("a::c", c, &modules).is_empty());
    // A path through a module imported by name reaches the module it names (a review
    // finding: `use crate::fmi;` then `fmi::data::X` showed only the edge to `fmi`).
    let b = "use crate::a::c;\nfn f() { c::k::thing() }";
    assert_eq!(
        edges_of("a::b", b, &modules),
        BTreeSet::from(["a::c".to_string(), "a::c::k".into()])
    );
    let b = "use super::c::{self, Other};\nfn f() -> c::k::T { todo() }";
    assert_eq!(
        edges_of("a::b", b, &modules),
        BTreeSet::from(["a::c".to_string(), "a::c::k".into()])
    );
}

/// A `$crate::` path in an exported macro is written in one module and used in another,
/// which this reading of the text cannot see; no such macro may exist in `src/`.
#[test]
fn no_exported_macro_hides_an_edge() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    collect(&root, &root, &mut files);
    assert!(!files.is_empty());
    for (module, text) in &files {
        assert!(
            !text.contains("macro_export") && !text.contains("$crate"),
            "{}: an exported macro or a $crate path (the module graph cannot follow it)",
            name(module)
        );
    }
}
