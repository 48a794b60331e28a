//! MJCF `<include file="...">`: the included file is an MJCF document whose `<mujoco>`
//! children replace the `<include>` element, as MuJoCo's parser splices it, wherever it
//! is. The file name is relative to the directory of the main model file, and for a
//! nested include, where no such file is, to the directory of the file that includes it
//! (MuJoCo's rule); it is read through the importer's
//! [`FileSource`]. A chain of includes deeper than [`limits::MAX_MJCF_NESTING`], a file
//! that includes itself (directly or not), a missing file and a spliced text over
//! [`limits::MAX_DESCRIPTION_BYTES`] are errors naming the `<include>` (file, line and
//! column) and the file.
//!
//! The spliced text keeps a map back to the files, so every later message names the
//! file, line and column where the element really is ([`Spliced::position`]).

use crate::limits;
use crate::robot::files::{join, FileSource};

type R<T> = std::result::Result<T, String>;

/// Files of one description, its includes counted.
const MAX_FILES: usize = 256;

/// A run of the spliced text copied from one file.
#[derive(Debug, Clone)]
struct Segment {
    /// Start in the spliced text.
    at: usize,
    len: usize,
    /// Index into `files`.
    file: usize,
    /// Start in that file's text.
    from: usize,
}

/// The main document with its includes spliced in, and where each part came from.
#[derive(Debug, Clone)]
pub struct Spliced {
    pub text: String,
    /// `(name for messages, text)` of every file read, the main one first.
    files: Vec<(String, String)>,
    segments: Vec<Segment>,
}

impl Spliced {
    /// `file:line:column` of a byte offset of the spliced text.
    pub fn position(&self, offset: usize) -> String {
        let seg = self.segments.iter().rev().find(|s| s.at <= offset);
        let (file, pos) = match seg {
            Some(s) => (s.file, s.from + (offset - s.at).min(s.len)),
            None => (0, offset),
        };
        let (name, text) = &self.files[file.min(self.files.len() - 1)];
        let before = &text[..pos.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map(|l| l.chars().count()).unwrap_or(0) + 1;
        format!("{name}:{line}:{col}")
    }

    /// Whether anything was included (else the text is the main file's).
    pub fn included(&self) -> bool {
        self.files.len() > 1
    }
}

/// Splices every `<include>` of `text` (the main file, named `file` in messages, in the
/// directory `base_dir`).
pub fn splice(text: &str, file: &str, base_dir: &str, files: Option<&dyn FileSource>) -> R<Spliced> {
    let mut out =
        Spliced { text: String::with_capacity(text.len()), files: vec![(file.into(), text.into())], segments: vec![] };
    let mut stack = vec![String::new()];
    expand(0, &mut out, &mut stack, base_dir, files)?;
    Ok(out)
}

/// Appends file `idx`'s content (the whole text for the main file, the `<mujoco>`
/// children for an included one) to `out`, includes expanded.
fn expand(
    idx: usize,
    out: &mut Spliced,
    stack: &mut Vec<String>,
    base_dir: &str,
    files: Option<&dyn FileSource>,
) -> R<()> {
    let (name, text) = out.files[idx].clone();
    let doc = crate::robot::parse_xml(&text, &name)?;
    let root = doc.root_element();
    let pos = |n: roxmltree::Node| crate::robot::position(&doc, n, &name);
    let (start, end) = if idx == 0 {
        (0, text.len())
    } else {
        if root.tag_name().name() != "mujoco" {
            return Err(format!(
                "{}: the root element of an included file is <{}>, it must be <mujoco>",
                pos(root),
                root.tag_name().name()
            ));
        }
        match (root.first_child(), root.last_child()) {
            (Some(a), Some(b)) => (a.range().start, b.range().end),
            _ => (0, 0),
        }
    };
    let includes: Vec<roxmltree::Node> = root
        .descendants()
        .filter(|n| n.has_tag_name("include"))
        .filter(|n| n.range().start >= start && n.range().end <= end)
        .collect();
    let mut cursor = start;
    let copy = |out: &mut Spliced, from: usize, to: usize| -> R<()> {
        if to <= from {
            return Ok(());
        }
        if out.text.len() + (to - from) > limits::MAX_DESCRIPTION_BYTES {
            return Err(format!(
                "{name}: the description with its included files is over {} bytes, the most allowed",
                limits::MAX_DESCRIPTION_BYTES
            ));
        }
        out.segments.push(Segment { at: out.text.len(), len: to - from, file: idx, from });
        out.text.push_str(&text[from..to]);
        Ok(())
    };
    for inc in includes {
        let r = inc.range();
        if r.start < cursor {
            // Inside an include already replaced (an include has no children in MJCF).
            continue;
        }
        copy(out, cursor, r.start)?;
        cursor = r.end;
        let what = format!("{}: <include>", pos(inc));
        let f = inc.attribute("file").ok_or_else(|| format!("{what} has no file attribute"))?;
        // MuJoCo's rule: the main file's directory, else (a nested include) the directory
        // of the file that includes it.
        let mut path = join(base_dir, f);
        if idx > 0 {
            if let Some(src) = files.filter(|s| !s.exists_at(&path)) {
                let here = name.rsplit_once('/').map_or("", |(dir, _)| dir);
                let beside = join(here, f);
                if src.exists_at(&beside) {
                    path = beside;
                }
            }
        }
        if stack.len() > limits::MAX_MJCF_NESTING {
            return Err(format!("{what} '{f}': includes nested more than {} deep", limits::MAX_MJCF_NESTING));
        }
        if stack.contains(&path) {
            return Err(format!("{what} '{f}': the file includes itself (through '{}')", stack[1..].join("' -> '")));
        }
        let src = files.ok_or_else(|| {
            format!("{what} '{f}': no included file can be read here (give the description as one file)")
        })?;
        let bytes =
            src.read(&path, limits::MAX_DESCRIPTION_BYTES).map_err(|e| format!("{what} '{f}' ('{path}'): {e}"))?;
        let t = String::from_utf8(bytes).map_err(|_| format!("{what} '{f}' ('{path}'): not UTF-8 text"))?;
        if out.files.len() >= MAX_FILES {
            return Err(format!("{what} '{f}': more than {MAX_FILES} included files"));
        }
        out.files.push((path.clone(), t));
        let child = out.files.len() - 1;
        stack.push(path);
        expand(child, out, stack, base_dir, files)?;
        stack.pop();
    }
    copy(out, cursor, end)
}
