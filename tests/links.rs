//! The repository's links point at files it has.
//!
//! Checked, in every Markdown file and in the doc comments (`///`, `//!`) of every Rust file of
//! the repository (`target/` and hidden directories left out):
//!
//! * relative links, `[text](path)`, `![alt](path)` and `[label]: path`, resolved from the
//!   directory of the file that holds them, as a repository browser does;
//! * plain mentions of the documentation, `docs/NAME.md` or `docs/NAME.md#anchor`, anywhere in a
//!   Markdown, Rust or TOML file, resolved from the repository's root (how code comments and
//!   rustdoc point into `docs/`);
//! * the `#anchor` of a link into a Markdown file, against the anchors its headings get
//!   (lowercased, punctuation dropped, spaces as hyphens, as GitHub and most renderers make them).
//!
//! Links with a scheme (`https://`, `mailto:`) and rustdoc's intra-doc links (`[`Foo`]`,
//! `[x](crate::y)`) are not files and are skipped. Code blocks in Markdown are skipped.
//!
//! A crate README is also that crate's rustdoc (`#![doc = include_str!("../README.md")]`): its
//! links to the rest of the repository are written relative to the README, so that they work in
//! a clone and on a repository browser; in the rendered rustdoc they show where to look.

use std::collections::{BTreeSet, HashMap};
use std::fs;
use std::path::{Component, Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every file of the repository with one of `exts`, skipping `target/` and hidden directories.
fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
    entries.sort_by_key(|e| e.path());
    for entry in entries {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || name == "target" {
            continue;
        }
        if path.is_dir() {
            files(&path, exts, out);
        } else if exts.iter().any(|e| name.ends_with(e)) {
            out.push(path);
        }
    }
}

/// `path` without `.` and `..` components (no file system access, so missing files stay missing).
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The anchor a heading's text gets.
fn slug(heading: &str) -> String {
    // `[text](url)` reads as `text`.
    let mut text = String::new();
    let mut rest = heading;
    while let Some(open) = rest.find('[') {
        text.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        match (after.find("]("), after.find(')')) {
            (Some(close), Some(end)) if close < end => {
                text.push_str(&after[..close]);
                rest = &after[end + 1..];
            }
            _ => {
                text.push('[');
                rest = after;
            }
        }
    }
    text.push_str(rest);
    text.trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The lines of a Markdown file outside fenced code blocks, with their numbers (from 1).
fn prose_lines(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push((i + 1, line));
        }
    }
    out
}

/// The anchors of a Markdown file: its headings' slugs (repeats numbered `-1`, `-2`, ...) and
/// explicit `<a id="...">` / `<a name="...">`.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = BTreeSet::new();
    for (_, line) in prose_lines(text) {
        let trimmed = line.trim_start();
        if trimmed.starts_with('#') {
            let heading = trimmed.trim_start_matches('#');
            if heading.starts_with(' ') || heading.is_empty() {
                let s = slug(heading);
                let n = seen.entry(s.clone()).or_insert(0);
                out.insert(if *n == 0 {
                    s.clone()
                } else {
                    format!("{s}-{n}")
                });
                *n += 1;
            }
        }
        for key in ["<a id=\"", "<a name=\""] {
            let mut rest = line;
            while let Some(i) = rest.find(key) {
                let after = &rest[i + key.len()..];
                if let Some(end) = after.find('"') {
                    out.insert(after[..end].to_string());
                }
                rest = after;
            }
        }
    }
    out
}

/// Link targets of one line: `](target)` and a reference definition `[label]: target`.
fn link_targets(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        let end = after.find(')').unwrap_or(after.len());
        let target = after[..end].split_whitespace().next().unwrap_or("");
        out.push(target.trim_matches(|c| c == '<' || c == '>').to_string());
        rest = &after[end.min(after.len())..];
    }
    let t = line.trim_start();
    if t.starts_with('[') && !t.starts_with("[`") {
        if let Some(i) = t.find("]: ") {
            if let Some(target) = t[i + 3..].split_whitespace().next() {
                out.push(target.to_string());
            }
        }
    }
    out
}

/// Whether a link target names a file of the repository (and not a URL or a rustdoc path).
fn is_file_link(target: &str) -> bool {
    !(target.is_empty()
        || target.contains("://")
        || target.starts_with("mailto:")
        || target.contains("::")
        || target.contains('`')
        || target.contains(' '))
        && (target.starts_with('#')
            || target.contains('/')
            || target.contains(".md")
            || Path::new(target.split('#').next().unwrap_or(""))
                .extension()
                .is_some())
}

/// Plain mentions `docs/NAME.md[#anchor]` that are not the tail of a longer relative path.
fn docs_mentions(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let bytes = line.as_bytes();
    let mut from = 0;
    while let Some(i) = line[from..].find("docs/") {
        let start = from + i;
        from = start + 5;
        if start > 0 && matches!(bytes[start - 1], b'/' | b'.' | b'_' | b'-') {
            continue;
        }
        if start > 0 && bytes[start - 1].is_ascii_alphanumeric() {
            continue;
        }
        let tail: String = line[start..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || matches!(c, '/' | '.' | '-' | '_' | '#'))
            .collect();
        let tail = tail.trim_end_matches(['.', '#']);
        // `docs/NAME.md` is a placeholder in prose, not a file.
        if tail
            .split('#')
            .next()
            .is_some_and(|p| p.ends_with(".md") && !p.contains("NAME"))
        {
            out.push(tail.to_string());
        }
    }
    out
}

struct Checker {
    root: PathBuf,
    anchors: HashMap<PathBuf, BTreeSet<String>>,
    failures: Vec<String>,
}

impl Checker {
    fn check(&mut self, from: &Path, line_no: usize, base: &Path, target: &str) {
        let (path, anchor) = match target.split_once('#') {
            Some((p, a)) => (p, Some(a)),
            None => (target, None),
        };
        let file = if path.is_empty() {
            from.to_path_buf()
        } else {
            normalise(&base.join(path))
        };
        let shown = from.strip_prefix(&self.root).unwrap_or(from).display();
        if !file.exists() {
            self.failures
                .push(format!("{shown}:{line_no}: `{target}`: no such file"));
            return;
        }
        let (Some(anchor), true) = (anchor, file.extension().is_some_and(|e| e == "md")) else {
            return;
        };
        let known = self
            .anchors
            .entry(file.clone())
            .or_insert_with(|| anchors(&fs::read_to_string(&file).unwrap_or_default()));
        if !known.contains(anchor) {
            self.failures.push(format!(
                "{shown}:{line_no}: `{target}`: no heading with anchor `#{anchor}`"
            ));
        }
    }
}

#[test]
fn relative_links_and_docs_mentions_point_at_existing_files() {
    let root = root();
    let mut checker = Checker {
        root: root.clone(),
        anchors: HashMap::new(),
        failures: Vec::new(),
    };
    let mut all = Vec::new();
    files(&root, &[".md", ".rs", ".toml"], &mut all);
    let mut links = 0;
    for file in &all {
        let text = fs::read_to_string(file).unwrap();
        let dir = file.parent().unwrap().to_path_buf();
        let ext = file.extension().and_then(|e| e.to_str()).unwrap_or("");
        let lines: Vec<(usize, &str)> = match ext {
            "md" => prose_lines(&text),
            _ => text.lines().enumerate().map(|(i, l)| (i + 1, l)).collect(),
        };
        for (n, line) in lines {
            let doc_comment = {
                let t = line.trim_start();
                t.starts_with("///") || t.starts_with("//!")
            };
            if ext == "md" || (ext == "rs" && doc_comment) {
                for target in link_targets(line).into_iter().filter(|t| is_file_link(t)) {
                    checker.check(file, n, &dir, &target);
                    links += 1;
                }
            }
            for mention in docs_mentions(line) {
                checker.check(file, n, &root, &mention);
                links += 1;
            }
        }
    }
    assert!(links > 50, "only {links} links found: is the scan broken?");
    assert!(
        checker.failures.is_empty(),
        "{} broken link(s):\n{}",
        checker.failures.len(),
        checker.failures.join("\n")
    );
}

#[test]
fn slugs_follow_the_renderers() {
    assert_eq!(slug(" The `cbf run` command"), "the-cbf-run-command");
    assert_eq!(slug(" `trace.csv`"), "tracecsv");
    assert_eq!(slug(" Priorities: the matrix K"), "priorities-the-matrix-k");
    assert_eq!(slug(" The Panda's data"), "the-pandas-data");
    assert_eq!(slug(" See [the QP](x.md)"), "see-the-qp");
    let a = anchors("# A\n## B\n```\n# not a heading\n```\n## B\n<a id=\"here\"></a>\n");
    let want: BTreeSet<String> = ["a", "b", "b-1", "here"].map(String::from).into();
    assert_eq!(a, want);
}
