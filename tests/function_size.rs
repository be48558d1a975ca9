//! Functions a reader can hold: no function in `src/` is longer than `LIMIT` lines unless
//! a comment right above it gives its length and the reason (`// 83 lines: ...`), so the
//! reason is written where the reader meets the function and stays true as it changes.
//!
//! No reason holds past `CAP` lines. A function's length runs from its `fn` line to the closing brace at the same
//! indentation (the shape `cargo fmt` gives every item, which CI checks).

use std::fs;
use std::path::Path;

const LIMIT: usize = 80;
/// The longest a function may be even with its reason written above it.
const CAP: usize = 120;

/// One `fn` item: where it starts, its name and its length in lines.
#[derive(Debug)]
struct Function {
    line: usize,
    name: String,
    length: usize,
    /// The length that a `// N lines:` comment just above it states, if any.
    stated: Option<usize>,
}

fn is_fn_line(line: &str) -> Option<String> {
    let mut t = line.trim_start();
    if t.starts_with("//") {
        return None;
    }
    // Attributes on the same line (`#[inline] fn f()`) come off first.
    while t.starts_with("#[") {
        let end = t.find(']')?;
        t = t[end + 1..].trim_start();
    }
    // A visibility scope may hold spaces and paths: `pub(in crate::fmi)`.
    if t.starts_with("pub(") {
        let end = t.find(')')?;
        t = t[end + 1..].trim_start();
    }
    let at = t.find("fn ")?;
    // Only qualifiers may stand before `fn`: pub, const, unsafe, async, extern "ABI".
    let before = &t[..at];
    let qualifiers_only = before.split_whitespace().all(|w| {
        matches!(w, "pub" | "const" | "unsafe" | "async" | "extern")
            || (w.starts_with('"') && w.ends_with('"'))
    });
    if !qualifiers_only {
        return None;
    }
    let rest = &t[at + 3..];
    // A function a macro generates is named by a metavariable (`fn $name(..)`).
    let name: String = rest
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '$')
        .collect();
    (!name.is_empty()).then_some(name)
}

fn indentation(line: &str) -> usize {
    line.len() - line.trim_start().len()
}

/// The stated length of a `// N lines: reason` comment among the lines just above `at`.
fn stated_length(lines: &[&str], at: usize) -> Option<usize> {
    lines[at.saturating_sub(6)..at].iter().rev().find_map(|l| {
        let t = l.trim_start().strip_prefix("//")?.trim_start();
        let (n, rest) = t.split_once(' ')?;
        rest.starts_with("lines:").then(|| n.parse().ok())?
    })
}

fn functions(text: &str) -> Vec<Function> {
    let lines: Vec<&str> = text.lines().collect();
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(name) = is_fn_line(line) else {
            continue;
        };
        let ind = indentation(line);
        // A declaration without a body (a trait item, an extern block) ends in `;`.
        let body_end = lines[i..].iter().position(|l| {
            let t = l.trim();
            (t == "}" || t == "};") && indentation(l) == ind
        });
        let signature_ends_in_semicolon = lines[i..]
            .iter()
            .position(|l| l.trim_end().ends_with(';') || l.trim_end().ends_with('{'))
            .is_some_and(|k| lines[i + k].trim_end().ends_with(';'));
        if signature_ends_in_semicolon {
            continue;
        }
        // A one-line function closes on its own line.
        let length = if line.trim_end().ends_with('}') {
            1
        } else {
            match body_end {
                Some(k) => k + 1,
                None => continue,
            }
        };
        found.push(Function {
            line: i + 1,
            name,
            length,
            stated: stated_length(&lines, i),
        });
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every function over the limit, and every stated length that is not the real one.
fn violations(path: &str, text: &str) -> Vec<String> {
    let mut v = Vec::new();
    for f in functions(text) {
        match f.stated {
            Some(n) if n == f.length && n > CAP => v.push(format!(
                "{path}:{} fn {} has {n} lines: no reason holds past {CAP}",
                f.line, f.name
            )),
            Some(n) if n != f.length => v.push(format!(
                "{path}:{} fn {}: the comment above says {n} lines, it has {}",
                f.line, f.name, f.length
            )),
            None if f.length > LIMIT => v.push(format!(
                "{path}:{} fn {} has {} lines (limit {LIMIT}): shorten it or write \
                 `// {} lines: <why>` right above it",
                f.line, f.name, f.length, f.length
            )),
            _ => {}
        }
    }
    v
}

#[test]
fn no_long_function_without_its_reason() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    files.sort();
    assert!(files.len() > 20, "found only {} files in src/", files.len());
    let mut all = Vec::new();
    let mut counted = 0;
    for path in &files {
        let text = fs::read_to_string(path).expect("a source file is readable");
        counted += functions(&text).len();
        all.extend(violations(&path.display().to_string(), &text));
    }
    assert!(counted > 300, "found only {counted} functions in src/");
    assert!(all.is_empty(), "{}", all.join("\n"));
}

#[test]
fn the_check_finds_a_long_function_and_a_stale_reason() {
    let body = "    let x = 1;\n".repeat(LIMIT);
    let long = format!("pub fn long_one(a: u32) -> u32 {{\n{body}    a\n}}\n");
    let v = violations("synthetic.rs", &long);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(v[0].contains("fn long_one has 83 lines"), "{v:?}");

    let explained = format!("// 83 lines: a table read top to bottom.\n{long}");
    assert!(violations("synthetic.rs", &explained).is_empty());

    let stale = format!("// 70 lines: it was shorter once.\n{long}");
    let v = violations("synthetic.rs", &stale);
    assert!(v[0].contains("says 70 lines, it has 83"), "{v:?}");

    let short = "    fn short(&self) -> u32 {\n        1\n    }\n    fn one_line() {}\n";
    let f = functions(short);
    assert_eq!(f.len(), 2);
    assert_eq!((f[0].length, f[1].length), (3, 1));
    let declared = "    fn declared(&self) -> u32;\n";
    assert!(functions(declared).is_empty());
    let shapes = "pub(in crate::fmi) fn scoped() {}\n#[inline] fn attributed() {}\n\
                  pub unsafe extern \"C-unwind\" fn unwinding() {}\n    fn $name() {}\n";
    let names: Vec<String> = functions(shapes).into_iter().map(|f| f.name).collect();
    assert_eq!(names, ["scoped", "attributed", "unwinding", "$name"]);
    let huge = format!(
        "// 123 lines: a reason.\npub fn huge() {{\n{}}}\n",
        "    let x = 1;\n".repeat(121)
    );
    let v = violations("synthetic.rs", &huge);
    assert!(v[0].contains("no reason holds past 120"), "{v:?}");
}
