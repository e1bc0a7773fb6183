//! The size and shape of the code, as rust-analyzer's tidy tests hold theirs: no file over
//! [`MAX_FILE_LINES`], no function over [`MAX_FN_LINES`] (outside the derivations listed in
//! [`LONG_FN_ALLOWED`]), the root package's `src/` within [`ROOT_SRC_MAX_LINES`], and no
//! import circle between sibling modules of a crate (`plan` uses `execute` and `execute` uses
//! `plan`, directly or through others). Each bound is checked on the workspace and, on a
//! made-up source, shown to fail.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use proc_macro2::Span;
use syn::visit::Visit;

/// A file that holds more lines than this holds several jobs.
pub const MAX_FILE_LINES: usize = 800;
/// A function longer than this (from `fn` to its closing brace) holds several jobs.
pub const MAX_FN_LINES: usize = 120;
/// The root package's `src/` is the thin command-line layer over the crates.
pub const ROOT_SRC_MAX_LINES: usize = 2000;
/// Derivations that read better whole (the file's path from the repository root, the
/// function): the analytic IK's case analysis and the Cartesian line's branch bookkeeping.
pub const LONG_FN_ALLOWED: [(&str, &str); 2] = [
    ("crates/kinematics/src/ik.rs", "solve_tool0"),
    ("crates/control/src/cartesian.rs", "plan_with_options"),
];

/// Every `.rs` file of the repository, outside `target/` and hidden folders.
pub fn rust_files(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if path.is_dir() {
                if name != "target" && !name.starts_with('.') {
                    stack.push(path);
                }
            } else if name.ends_with(".rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// A function's name and the lines it spans, `fn` to closing brace.
#[derive(Debug, PartialEq)]
pub struct FnSpan {
    pub name: String,
    pub first_line: usize,
    pub lines: usize,
}

#[derive(Default)]
struct Fns(Vec<FnSpan>);

impl Fns {
    fn push(&mut self, name: &syn::Ident, fn_token: Span, close: Span) {
        let first_line = fn_token.start().line;
        self.0.push(FnSpan {
            name: name.to_string(),
            first_line,
            lines: close.end().line + 1 - first_line,
        });
    }
}

impl<'a> Visit<'a> for Fns {
    fn visit_item_fn(&mut self, f: &'a syn::ItemFn) {
        self.push(
            &f.sig.ident,
            f.sig.fn_token.span,
            f.block.brace_token.span.close(),
        );
        syn::visit::visit_item_fn(self, f);
    }
    fn visit_impl_item_fn(&mut self, f: &'a syn::ImplItemFn) {
        self.push(
            &f.sig.ident,
            f.sig.fn_token.span,
            f.block.brace_token.span.close(),
        );
        syn::visit::visit_impl_item_fn(self, f);
    }
    fn visit_trait_item_fn(&mut self, f: &'a syn::TraitItemFn) {
        if let Some(block) = &f.default {
            self.push(
                &f.sig.ident,
                f.sig.fn_token.span,
                block.brace_token.span.close(),
            );
        }
        syn::visit::visit_trait_item_fn(self, f);
    }
}

/// Every function (free, in an impl, a trait's default, nested) of a Rust source.
pub fn functions(source: &str) -> Result<Vec<FnSpan>, syn::Error> {
    let file = syn::parse_file(source)?;
    let mut fns = Fns::default();
    fns.visit_file(&file);
    Ok(fns.0)
}

/// The references one module makes to others, as absolute module paths from its crate's
/// root, with the `use` aliases each module declares (to follow re-exports).
#[derive(Default)]
struct Refs {
    /// The module being visited (inline `mod x { }` pushes onto it).
    module: Vec<String>,
    /// (the module that refers, the absolute path it names).
    refs: Vec<(Vec<String>, Vec<String>)>,
    /// (module, the name a `use` binds) -> the absolute path it stands for.
    aliases: BTreeMap<(Vec<String>, String), Vec<String>>,
}

impl Refs {
    /// `path` as written in the current module, made absolute. A path that starts with a name
    /// is taken as relative (a child module, as 2018 paths are); one that names an external
    /// crate or a local item then lies inside the module itself and makes no edge.
    fn absolute(&self, path: &[String]) -> Option<Vec<String>> {
        let mut out = self.module.clone();
        let mut rest = path;
        match path.first().map(String::as_str) {
            Some("crate") => {
                out.clear();
                rest = &path[1..];
            }
            Some("self") => rest = &path[1..],
            Some("super") => {
                while rest.first().map(String::as_str) == Some("super") {
                    out.pop()?;
                    rest = &rest[1..];
                }
            }
            _ => {}
        }
        out.extend(rest.iter().cloned());
        Some(out)
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => self.bind(prefix, &n.ident, &n.ident),
            syn::UseTree::Rename(r) => self.bind(prefix, &r.ident, &r.rename),
            syn::UseTree::Glob(_) => self.refer(prefix),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t);
                }
            }
        }
    }

    fn bind(&mut self, prefix: &[String], ident: &syn::Ident, name: &syn::Ident) {
        let mut path = prefix.to_vec();
        if ident != "self" {
            path.push(ident.to_string());
        }
        if let Some(abs) = self.absolute(&path) {
            self.aliases
                .insert((self.module.clone(), name.to_string()), abs.clone());
            self.refs.push((self.module.clone(), abs));
        }
    }

    fn refer(&mut self, path: &[String]) {
        if let Some(abs) = self.absolute(path) {
            self.refs.push((self.module.clone(), abs));
        }
    }
}

impl<'a> Visit<'a> for Refs {
    fn visit_item_mod(&mut self, m: &'a syn::ItemMod) {
        self.module.push(m.ident.to_string());
        syn::visit::visit_item_mod(self, m);
        self.module.pop();
    }
    fn visit_item_use(&mut self, u: &'a syn::ItemUse) {
        self.use_tree(&mut Vec::new(), &u.tree);
    }
    fn visit_path(&mut self, p: &'a syn::Path) {
        let segments: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        self.refer(&segments);
        syn::visit::visit_path(self, p);
    }
}

/// A crate's modules as sources: the module path of each (`[]` for the root, `["plan",
/// "shapes"]` for `plan/shapes.rs`) and its text.
pub type Modules = BTreeMap<Vec<String>, String>;

/// The modules of the library crate whose `lib.rs` is in `src` (binaries are crates of their
/// own and are left out).
pub fn crate_modules(src: &Path) -> Modules {
    let mut out = Modules::new();
    for file in rust_files(src) {
        let rel = file.strip_prefix(src).unwrap_or(&file);
        let mut parts: Vec<String> = rel
            .iter()
            .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
            .collect();
        if parts.first().is_some_and(|p| p == "bin" || p == "main") {
            continue;
        }
        if parts
            .last()
            .is_some_and(|p| p == "mod" || (p == "lib" && parts.len() == 1))
        {
            parts.pop();
        }
        out.insert(parts, std::fs::read_to_string(&file).unwrap_or_default());
    }
    out
}

/// The import circles between sibling modules of one crate: each as the modules in order,
/// `plan -> execute -> plan`. A module's use of its ancestors' items, or of its own
/// descendants, is not a circle; a path through a `use` re-export is followed to the module
/// that defines it.
pub fn import_circles(modules: &Modules) -> Result<Vec<String>, syn::Error> {
    let mut refs = Refs::default();
    for (path, text) in modules {
        let file = syn::parse_file(text)?;
        refs.module = path.clone();
        refs.visit_file(&file);
    }
    // Known modules: files, and inline modules seen as prefixes of a visited module.
    let mut known: BTreeSet<Vec<String>> = modules.keys().cloned().collect();
    for (from, _) in &refs.refs {
        for k in 0..=from.len() {
            known.insert(from[..k].to_vec());
        }
    }
    let resolve = |path: &[String]| -> Vec<String> {
        let mut path = path.to_vec();
        for _ in 0..8 {
            let Some(k) = (0..path.len())
                .rev()
                .find(|&k| known.contains(&path[..k]) && !known.contains(&path[..=k]))
            else {
                break;
            };
            match refs.aliases.get(&(path[..k].to_vec(), path[k].clone())) {
                Some(target) if target.as_slice() != &path[..=k] => {
                    let mut next = target.clone();
                    next.extend(path[k + 1..].iter().cloned());
                    path = next;
                }
                _ => break,
            }
        }
        path
    };
    // Sibling edges, grouped by their parent module.
    let mut edges: BTreeMap<Vec<String>, BTreeSet<(String, String)>> = BTreeMap::new();
    for (from, to) in &refs.refs {
        let to = resolve(to);
        let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
        if common < from.len() && common < to.len() && known.contains(&to[..=common]) {
            edges
                .entry(from[..common].to_vec())
                .or_default()
                .insert((from[common].clone(), to[common].clone()));
        }
    }
    let mut circles = Vec::new();
    for (parent, edges) in edges {
        for cycle in cycles(&edges) {
            let name = if parent.is_empty() {
                String::new()
            } else {
                format!("{}::", parent.join("::"))
            };
            circles.push(format!("{name}{{{}}}", cycle.join(" -> ")));
        }
    }
    Ok(circles)
}

/// One cycle through each strongly connected group of more than one node, as the names in
/// order with the first repeated at the end.
fn cycles(edges: &BTreeSet<(String, String)>) -> Vec<Vec<String>> {
    let next = |n: &str| -> Vec<&String> {
        edges
            .iter()
            .filter(|(a, _)| a == n)
            .map(|(_, b)| b)
            .collect()
    };
    // The path from `from` to `to` by breadth-first search, if any.
    let path = |from: &String, to: &String| -> Option<Vec<String>> {
        let mut came: BTreeMap<&String, &String> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([from]);
        while let Some(n) = queue.pop_front() {
            for m in next(n) {
                if m == to {
                    let mut out = vec![to.clone()];
                    let mut at = n;
                    while at != from {
                        out.push(at.clone());
                        at = came[at];
                    }
                    out.push(from.clone());
                    out.reverse();
                    return Some(out);
                }
                if m != from && !came.contains_key(m) {
                    came.insert(m, n);
                    queue.push_back(m);
                }
            }
        }
        None
    };
    let mut seen: BTreeSet<String> = BTreeSet::new();
    let mut out = Vec::new();
    for (a, _) in edges {
        if seen.contains(a) || a.is_empty() {
            continue;
        }
        if let Some(cycle) = path(a, a) {
            seen.extend(cycle.iter().cloned());
            if cycle.len() > 2 {
                out.push(cycle);
            }
        }
    }
    out
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn relative(path: &Path) -> String {
    path.strip_prefix(repo())
        .unwrap_or(path)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn no_file_holds_more_than_800_lines() {
    let long: Vec<String> = rust_files(repo())
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).ok()?.lines().count();
            (n > MAX_FILE_LINES).then(|| format!("{} ({n} lines)", relative(f)))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over {MAX_FILE_LINES} lines: {long:?}"
    );
}

#[test]
fn no_function_holds_more_than_120_lines() {
    let mut long = Vec::new();
    for f in rust_files(repo()) {
        let text = std::fs::read_to_string(&f).expect("readable source");
        let rel = relative(&f);
        let fns = functions(&text).unwrap_or_else(|e| panic!("{rel}: {e}"));
        for func in fns {
            let allowed = LONG_FN_ALLOWED.contains(&(rel.as_str(), func.name.as_str()));
            if func.lines > MAX_FN_LINES && !allowed {
                long.push(format!(
                    "{rel}:{} {} ({} lines)",
                    func.first_line, func.name, func.lines
                ));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FN_LINES} lines: {long:?}"
    );
}

/// The lines of `source` that put an `ignore` attribute on a test (`#[ignore]`,
/// `#[ignore = "..."]`, or `ignore` inside `cfg_attr`), 1-based. Comments and string
/// literals are not attributes: only code lines are read.
pub fn ignore_attributes(source: &str) -> Vec<usize> {
    source
        .lines()
        .enumerate()
        .filter(|(_, line)| {
            let code = line.trim_start();
            code.starts_with("#[") && {
                let inner = code
                    .trim_start_matches("#[")
                    .trim_start_matches("cfg_attr(");
                inner.starts_with("ignore") || code.contains(", ignore")
            }
        })
        .map(|(i, _)| i + 1)
        .collect()
}

/// No test is skipped: a test that is kept but never runs is one that cannot fail. An open
/// problem is written down (docs, the note), not parked as an ignored test.
#[test]
fn no_test_is_ignored() {
    let mut found = Vec::new();
    for f in rust_files(repo()) {
        let text = std::fs::read_to_string(&f).expect("readable source");
        for line in ignore_attributes(&text) {
            found.push(format!("{}:{line}", relative(&f)));
        }
    }
    assert!(found.is_empty(), "ignored tests: {found:?}");
}

#[test]
fn the_allowed_long_functions_still_exist() {
    for (file, name) in LONG_FN_ALLOWED {
        let text = std::fs::read_to_string(repo().join(file)).expect("allowed file");
        let fns = functions(&text).expect("parses");
        assert!(
            fns.iter().any(|f| f.name == name),
            "{file} no longer has `{name}`: drop it from LONG_FN_ALLOWED"
        );
    }
}

#[test]
fn the_root_package_stays_thin() {
    let total: usize = rust_files(&repo().join("src"))
        .iter()
        .map(|f| std::fs::read_to_string(f).map_or(0, |t| t.lines().count()))
        .sum();
    assert!(
        total <= ROOT_SRC_MAX_LINES,
        "the root package's src/ holds {total} lines, over {ROOT_SRC_MAX_LINES}: \
         move what is not command-line plumbing into the crate that owns it"
    );
}

#[test]
fn no_crate_has_an_import_circle() {
    let mut dirs = vec![repo().join("src")];
    let mut members: Vec<PathBuf> = std::fs::read_dir(repo().join("crates"))
        .expect("crates/")
        .filter_map(|e| e.ok().map(|e| e.path().join("src")))
        .filter(|p| p.is_dir())
        .collect();
    members.sort();
    dirs.extend(members);
    let mut found = Vec::new();
    for src in dirs {
        let circles = import_circles(&crate_modules(&src))
            .unwrap_or_else(|e| panic!("{}: {e}", relative(&src)));
        found.extend(
            circles
                .into_iter()
                .map(|c| format!("{}: {c}", relative(&src))),
        );
    }
    assert!(found.is_empty(), "import circles: {found:?}");
}

fn modules(files: &[(&str, &str)]) -> Modules {
    files
        .iter()
        .map(|(path, text)| {
            let path = path
                .split("::")
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            (path, text.to_string())
        })
        .collect()
}

/// The checks can fail: a long function, a two-module circle, one through a re-export and a
/// third module, and one in a folder module's children are caught; a child's use of its
/// parent's items and a parent's use of its children are not circles.
#[test]
fn the_tidy_checks_catch_a_violation() {
    let ignored = [
        "#[test]",
        "#[ignore]",
        "fn a() {}",
        "#[test]",
        "    #[ignore = \"open\"]",
        "fn b() {}",
        "#[cfg_attr(miri, ignore)]",
        "fn c() {}",
        "// #[ignore] in a comment",
        "fn d() {}",
    ]
    .join("\n");
    assert_eq!(ignore_attributes(&ignored), [2, 5, 7]);

    let body = "    let x = 1;\n".repeat(MAX_FN_LINES);
    let fns =
        functions(&format!("impl A {{\n    fn long() {{\n{body}    }}\n}}\n")).expect("parses");
    assert_eq!(fns[0].name, "long");
    assert_eq!(fns[0].lines, MAX_FN_LINES + 2);

    let two = modules(&[
        ("", "mod plan; mod execute;"),
        ("plan", "use crate::execute::base_table;"),
        ("execute", "fn f(p: &crate::plan::TaskPlan) {}"),
    ]);
    assert_eq!(
        import_circles(&two).expect("parses"),
        ["{execute -> plan -> execute}"]
    );
    let through = modules(&[
        (
            "",
            "mod plan; mod report; mod watch; pub use plan::TaskPlan;",
        ),
        ("plan", "use super::watch::Watch;"),
        ("watch", "use crate::report::Report;"),
        ("report", "use crate::TaskPlan;"),
    ]);
    assert_eq!(
        import_circles(&through).expect("parses"),
        ["{plan -> watch -> report -> plan}"]
    );
    let nested = modules(&[
        ("", "mod cell;"),
        ("cell", "mod gripper; mod robot; pub struct Cell;"),
        ("cell::gripper", "use super::robot::Links; use super::Cell;"),
        ("cell::robot", "use crate::cell::gripper::Pads;"),
    ]);
    assert_eq!(
        import_circles(&nested).expect("parses"),
        ["cell::{gripper -> robot -> gripper}"]
    );
    let tree = modules(&[
        ("", "mod plan; use plan::shapes::Shape; pub struct Task;"),
        (
            "plan",
            "mod shapes; use crate::Task; use self::shapes::Shape;",
        ),
        ("plan::shapes", "use super::super::Task; use super::*;"),
    ]);
    assert!(import_circles(&tree).expect("parses").is_empty());
}
