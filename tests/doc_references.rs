//! Every "§" section reference in the repository resolves to a numbered heading of a document in
//! the repository (issue 17).
//!
//! Scanned: `src/`, `tests/`, `examples/`, `benches/` (`.rs` and `.md` files, recursively),
//! `docs/*.md`, `README.md` and `CHANGELOG.md`. A reference is a section sign followed by a
//! number such as `6.2` or `10` (a range such as `6.2–6.5` checks both ends); a section
//! sign followed by anything else (a placeholder like "§n") is not a reference. A heading is a
//! markdown line of one or more `#`, a space and a number (`## 10. Title`, `### 6.2 Title`),
//! outside fenced code blocks. The document a reference points to is decided by the word just
//! before it (comment markers `//`, `///`, `//!` at line starts are ignored):
//!
//! 1. `name.md` (optionally a path such as `docs/validation.md`, in backticks or not): that file,
//!    at that path from the repository root or in `docs/`; it must exist in the repository
//!    (no `..`), e.g. "benchmarks.md §8", "docs/validation.md §10".
//! 2. `formulation` (any case): `docs/formulation.md`, e.g. "formulation §6.2".
//! 3. A reference that follows another one through a separator only (`,`, `and`, `or`, `to`, a
//!    dash, `/`, `&`) inherits that one's document: "formulation §6.6, §6.7 and §8".
//! 4. Otherwise the reference is *bare*: in Rust files it means the formulation
//!    (`docs/formulation.md`); in `docs/*.md` it means a section of the same document; in any
//!    other markdown file (README, CHANGELOG, `tests/**/*.md`) a bare reference is an error:
//!    name the document.
//!
//! Always errors: a reference after the name of a document that is not in the repository
//! (`validation-targets`, `peers`, `design`, `rust-ecosystem`, `ldpm-formulation`, with or
//! without `.md`), and after "issue N" or "Part I"/"Part II" (sections of an issue or a paper
//! cannot be resolved here: write "issue 14, item 4" or "Part II Section 3").
//!
//! The test also fails when it finds suspiciously few references (the scan itself broke) or when
//! docs/formulation.md lacks any of its sections 0–11, and `the_checker_can_fail` feeds it
//! bad references to prove that it reports them.

use std::collections::{HashMap, HashSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The section sign, spelled as an escape so that this file's own test inputs are not scanned
/// as references.
const SECTION: char = '\u{a7}';

/// Documents that live outside the repository (the project's shared notes).
const EXTERNAL: [&str; 5] = [
    "validation-targets",
    "peers",
    "design",
    "rust-ecosystem",
    "ldpm-formulation",
];

/// Separators through which a reference inherits the document of the previous one.
const SEPARATORS: [&str; 9] = [",", "and", "or", "to", "–", "-", "—", "/", "&"];

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    /// A Rust source: a bare reference is the formulation.
    Rust,
    /// A document in `docs/`: a bare reference is the same document.
    Docs,
    /// Any other markdown file: bare references are not allowed.
    OtherMarkdown,
}

fn kind_of(rel: &str) -> Kind {
    if rel.ends_with(".rs") {
        Kind::Rust
    } else if rel.starts_with("docs/") && !rel["docs/".len()..].contains('/') {
        Kind::Docs
    } else {
        Kind::OtherMarkdown
    }
}

/// Parses `\d+(\.\d+)*` at the start of `s`; returns the number and its length in bytes.
fn parse_number(s: &str) -> Option<(String, usize)> {
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    if i == 0 {
        return None;
    }
    while i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
        i += 1;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
    }
    Some((s[..i].to_string(), i))
}

/// Numbers of the markdown headings of `text` (outside fenced code blocks).
fn headings(text: &str) -> HashSet<String> {
    let mut out = HashSet::new();
    let mut fence = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with("```") || t.starts_with("~~~") {
            fence = !fence;
            continue;
        }
        if fence || !line.starts_with('#') {
            continue;
        }
        let rest = line.trim_start_matches('#');
        if !rest.starts_with(char::is_whitespace) {
            continue;
        }
        let rest = rest.trim_start();
        if let Some((num, len)) = parse_number(rest) {
            let after = rest[len..].strip_prefix('.').unwrap_or(&rest[len..]);
            if after.is_empty() || after.starts_with(char::is_whitespace) {
                out.insert(num);
            }
        }
    }
    out
}

/// Rust sources with the comment markers at line starts removed (line breaks kept), so that a
/// reference wrapped onto the next comment line still sees the word before it.
fn strip_comment_markers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix("//") {
            let rest = rest
                .strip_prefix('/')
                .or_else(|| rest.strip_prefix('!'))
                .unwrap_or(rest);
            out.push_str(rest);
        } else {
            out.push_str(line);
        }
    }
    out
}

/// The repository's documents, read once, plus (for the self-test) virtual files.
struct Docs {
    root: PathBuf,
    extra: HashMap<PathBuf, String>,
    cache: HashMap<PathBuf, HashSet<String>>,
}

impl Docs {
    fn new(root: PathBuf) -> Self {
        Self {
            root,
            extra: HashMap::new(),
            cache: HashMap::new(),
        }
    }

    fn exists(&self, rel: &Path) -> bool {
        self.extra.contains_key(rel) || self.root.join(rel).is_file()
    }

    fn headings(&mut self, rel: &Path) -> &HashSet<String> {
        if !self.cache.contains_key(rel) {
            let text = match self.extra.get(rel) {
                Some(t) => t.clone(),
                None => fs::read_to_string(self.root.join(rel)).unwrap_or_default(),
            };
            self.cache.insert(rel.to_path_buf(), headings(&text));
        }
        &self.cache[rel]
    }

    /// The repository-relative path of a document named `name` (`x.md` or `dir/x.md`).
    fn resolve(&self, name: &str) -> Result<PathBuf, String> {
        if name.contains("..") || name.starts_with('/') {
            return Err(format!("`{name}` is outside the repository"));
        }
        let direct = PathBuf::from(name);
        if self.exists(&direct) {
            return Ok(direct);
        }
        let base = Path::new(name).file_name().unwrap_or_default();
        let in_docs = Path::new("docs").join(base);
        if self.exists(&in_docs) {
            return Ok(in_docs);
        }
        Err(format!(
            "`{name}` is not a file of the repository (nor of docs/)"
        ))
    }
}

/// The word at the end of `text` (after trailing white space and markdown quoting).
fn word_before(text: &str) -> &str {
    let t = text.trim_end().trim_end_matches(['`', '*', '"', '\'']);
    let start = t
        .char_indices()
        .rev()
        .take_while(|&(_, c)| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-'))
        .last()
        .map_or(t.len(), |(i, _)| i);
    &t[start..]
}

/// "issue N" or "Part I/II" just before a reference.
fn names_issue_or_paper(before: &str) -> bool {
    let words: Vec<&str> = before
        .split_whitespace()
        .rev()
        .take(2)
        .map(|w| w.trim_matches(['`', '*', '"', '\'', '(', ',']))
        .collect();
    if words.len() < 2 {
        return false;
    }
    let (last, prev) = (words[0], words[1].to_lowercase());
    (prev == "issue"
        && last
            .trim_start_matches('#')
            .chars()
            .all(|c| c.is_ascii_digit()))
        || (prev == "part" && matches!(last, "I" | "II"))
}

/// Checks the references of one file (`rel` relative to the root). Returns the number of
/// references and the errors, each as "file:line: context: message".
fn check_file(docs: &mut Docs, rel: &str, raw: &str) -> (usize, Vec<String>) {
    let kind = kind_of(rel);
    let text = if kind == Kind::Rust {
        strip_comment_markers(raw)
    } else {
        raw.to_string()
    };
    let formulation = PathBuf::from("docs/formulation.md");
    let mut errors = Vec::new();
    let mut count = 0;
    // End of the previous reference and its document (None after an unresolvable one).
    let mut prev: Option<(usize, Option<PathBuf>)> = None;
    for (pos, _) in text.match_indices(SECTION) {
        if prev.as_ref().is_some_and(|(end, _)| pos < *end) {
            continue; // the second end of a range, already checked
        }
        let after_sign = &text[pos + SECTION.len_utf8()..];
        let offset = usize::from(after_sign.starts_with(' '));
        let Some((first, len)) = parse_number(&after_sign[offset..]) else {
            continue; // a placeholder, not a reference
        };
        let mut end = pos + SECTION.len_utf8() + offset + len;
        let mut numbers = vec![first];
        // A range: "6.2–6.5", "1–§2", "2.1 - 2.4".
        let tail = text[end..].trim_start_matches(' ');
        if let Some(r) = tail.strip_prefix('–').or_else(|| tail.strip_prefix('-')) {
            let r0 = r.trim_start_matches(' ');
            let r1 = r0.strip_prefix(SECTION).unwrap_or(r0);
            if let Some((second, len2)) = parse_number(r1) {
                end = text.len() - r1.len() + len2;
                numbers.push(second);
            }
        }
        count += 1;
        let line = text[..pos].matches('\n').count() + 1;
        let ctx_start = text[..pos]
            .char_indices()
            .rev()
            .nth(40)
            .map_or(0, |(i, _)| i);
        let context = text[ctx_start..end].replace('\n', " ");
        let before = &text[..pos];
        let word = word_before(before);
        let lower = word.to_lowercase();
        let continues = prev.as_ref().and_then(|(prev_end, doc)| {
            let sep = text[*prev_end..pos].trim();
            SEPARATORS.contains(&sep).then(|| doc.clone())
        });
        let doc: Result<PathBuf, String> = if lower.ends_with(".md") {
            let stem = lower
                .rsplit('/')
                .next()
                .unwrap_or(&lower)
                .trim_end_matches(".md");
            if EXTERNAL.contains(&stem) {
                Err(format!("`{word}` is not a document of the repository"))
            } else {
                docs.resolve(word)
            }
        } else if lower == "formulation" {
            Ok(formulation.clone())
        } else if EXTERNAL.contains(&lower.as_str()) {
            Err(format!("`{word}` is not a document of the repository"))
        } else if names_issue_or_paper(before) {
            Err("a section of an issue or a paper cannot be resolved in the repository".into())
        } else if let Some(inherited) = continues {
            inherited.ok_or_else(|| "continues an unresolvable reference".to_string())
        } else {
            match kind {
                Kind::Rust => Ok(formulation.clone()),
                Kind::Docs => Ok(PathBuf::from(rel)),
                Kind::OtherMarkdown => Err(
                    "bare reference outside docs/ and the Rust sources: name the document \
                     (\"formulation\", \"benchmarks.md\", ...)"
                        .into(),
                ),
            }
        };
        match doc {
            Ok(d) => {
                let found = docs.headings(&d);
                for n in &numbers {
                    if !found.contains(n) {
                        errors.push(format!(
                            "{rel}:{line}: `{context}`: no heading numbered {n} in {}",
                            d.display()
                        ));
                    }
                }
                prev = Some((end, Some(d)));
            }
            Err(e) => {
                errors.push(format!("{rel}:{line}: `{context}`: {e}"));
                prev = Some((end, None));
            }
        }
    }
    (count, errors)
}

/// Repository-relative paths of the scanned files, sorted.
fn scanned_files(root: &Path) -> Vec<String> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) {
        let Ok(entries) = fs::read_dir(root.join(dir)) else {
            return;
        };
        for entry in entries.flatten() {
            let rel = dir.join(entry.file_name());
            let path = root.join(&rel);
            if path.is_dir() {
                walk(root, &rel, out);
            } else if matches!(path.extension().and_then(|e| e.to_str()), Some("rs" | "md")) {
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    let mut out = Vec::new();
    for dir in ["src", "tests", "examples", "benches"] {
        walk(root, Path::new(dir), &mut out);
    }
    if let Ok(entries) = fs::read_dir(root.join("docs")) {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.ends_with(".md") && entry.path().is_file() {
                out.push(format!("docs/{name}"));
            }
        }
    }
    for f in ["README.md", "CHANGELOG.md"] {
        if root.join(f).is_file() {
            out.push(f.to_string());
        }
    }
    out.sort();
    out
}

#[test]
fn every_section_reference_resolves() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut docs = Docs::new(root.clone());
    let formulation = docs.headings(Path::new("docs/formulation.md")).clone();
    for n in 0..=11 {
        assert!(
            formulation.contains(&n.to_string()),
            "docs/formulation.md has no section {n}"
        );
    }
    let mut total = 0;
    let mut errors = Vec::new();
    let files = scanned_files(&root);
    assert!(files.len() > 50, "only {} files scanned", files.len());
    for rel in &files {
        let text = fs::read_to_string(root.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let (n, mut e) = check_file(&mut docs, rel, &text);
        total += n;
        errors.append(&mut e);
    }
    assert!(
        total > 300,
        "only {total} section references found: is the scan broken?"
    );
    assert!(
        errors.is_empty(),
        "{} of {total} section references do not resolve:\n{}",
        errors.len(),
        errors.join("\n")
    );
}

#[test]
fn the_checker_can_fail() {
    let s = SECTION;
    let mut docs = Docs::new(PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    docs.extra.insert(
        PathBuf::from("docs/zz_selftest.md"),
        "# Title\n\n## 1. One\n\n```text\n## 2. inside a fence\n```\n### 3.1 Three\n".into(),
    );
    let cases: [(&str, String, usize); 14] = [
        (
            "src/x.rs",
            format!("/// formulation {s}6.2, {s}6.3 and {s}8"),
            0,
        ),
        ("src/x.rs", format!("/// (formulation {s}99.9)"), 1),
        ("src/x.rs", format!("/// bare {s}6.2–6.5 and {s}42"), 1),
        ("src/x.rs", format!("/// range {s}6.2–6.9"), 1),
        ("src/x.rs", format!("/// peers.md {s}5.10"), 1),
        (
            "src/x.rs",
            format!("/// `../shared/docs/peers.md` {s}5.10"),
            1,
        ),
        (
            "src/x.rs",
            format!("/// validation-targets {s}3.1, {s}3.2"),
            2,
        ),
        ("src/x.rs", format!("/// issue 14 {s}4; Part II {s}3"), 2),
        (
            "src/x.rs",
            format!("/// the rig of benchmarks.md\n/// {s}8 and {s}99"),
            1,
        ),
        (
            "docs/zz_selftest.md",
            format!("see {s}1, {s}3.1 and {s}2"),
            1,
        ),
        (
            "docs/zz_selftest.md",
            format!("zz_selftest.md {s}1; formulation {s}6.2"),
            0,
        ),
        ("README.md", format!("bare {s}1"), 1),
        ("README.md", format!("docs/nothere.md {s}1"), 1),
        (
            "README.md",
            format!("placeholders {s}n and {s}x.y; docs/validation.md {s}10"),
            0,
        ),
    ];
    for (rel, text, expected) in cases {
        let (_, errors) = check_file(&mut docs, rel, &text);
        assert_eq!(errors.len(), expected, "{rel}: {text:?} gave {errors:#?}");
    }
}
