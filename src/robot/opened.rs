//! The files opened with a robot description, for the scenes that carry that description
//! inline (the page: a URDF or MJCF the user opened together with its mesh and include
//! files, or a folder holding them).
//!
//! A scene carries an opened description as its text (`hand.text`), never its meshes: the
//! text travels in share links, the meshes do not. Every parse of such a scene (each edit
//! re-parses the scene) imports the text again; here it finds the files that were opened
//! with it, so an opened hand keeps its collision meshes and MJCF includes from edit to
//! edit, as a bundled hand keeps its embedded ones. The files are kept per thread (the
//! page's engine runs in one) for the last [`KEPT`] descriptions opened (a description that
//! fails to load does not take the files of the scene the page keeps), and are used only
//! by a scene whose description has the same source name and the same text: a share
//! link's scene opened elsewhere finds none, and its view says the meshes did not travel.

use super::files::MemoryFiles;
use std::cell::RefCell;
use std::sync::Arc;

struct Opened {
    source: String,
    text: String,
    /// The description's directory among the opened files' paths (`""`: they are bare
    /// names).
    base_dir: String,
    files: Arc<MemoryFiles>,
    bytes: usize,
}

/// The bytes of all the kept files together: a file beyond it is refused (the import then
/// names it as missing), since the page's memory never shrinks.
pub const MAX_KEPT_BYTES: usize = 256 << 20;

/// How many descriptions' files are kept (the most recently opened).
pub const KEPT: usize = 4;

thread_local! {
    /// The most recently opened first.
    static OPENED: RefCell<Vec<Opened>> = const { RefCell::new(Vec::new()) };
}

/// Starts the files opened with the description `text` named `source` (the name the
/// scene's `hand.urdf` / `hand.mjcf` gives), which is at `base_dir` among the files'
/// paths: [`add`] adds to them. Files opened before with the same description are
/// replaced; of the others, the last [`KEPT`]` - 1` stay.
pub fn open(source: &str, text: &str, base_dir: &str) {
    OPENED.with(|o| {
        let mut kept = o.borrow_mut();
        kept.retain(|d| !(d.source == source && d.text == text));
        let opened = Opened {
            source: source.into(),
            text: text.into(),
            base_dir: base_dir.trim_end_matches('/').into(),
            files: Arc::default(),
            bytes: 0,
        };
        kept.insert(0, opened);
        kept.truncate(KEPT);
    });
}

/// Adds a file opened with the description [`open`] started last, by its path among the
/// opened files (the folder's, or its bare name); ignored when none was started. Older
/// descriptions' files make room first; beyond [`MAX_KEPT_BYTES`] the file is refused.
pub fn add(path: &str, bytes: impl Into<Vec<u8>>) -> Result<(), String> {
    let bytes = bytes.into();
    OPENED.with(|o| {
        let mut kept = o.borrow_mut();
        let total = |k: &[Opened]| k.iter().map(|d| d.bytes).sum::<usize>();
        while kept.len() > 1 && total(&kept) + bytes.len() > MAX_KEPT_BYTES {
            kept.pop();
        }
        if total(&kept) + bytes.len() > MAX_KEPT_BYTES {
            return Err(format!(
                "{path}: the files opened with the hand would exceed {} MiB; it is left out",
                MAX_KEPT_BYTES >> 20
            ));
        }
        if let Some(opened) = kept.first_mut() {
            opened.bytes += bytes.len();
            Arc::make_mut(&mut opened.files).insert(path, bytes);
        }
        Ok(())
    })
}

/// Forgets every opened file.
pub fn clear() {
    OPENED.with(|o| o.borrow_mut().clear());
}

/// The files opened with the description `text` named `source`, if they are kept, and
/// the description's directory among their paths.
pub fn files_for(source: &str, text: &str) -> Option<(Arc<MemoryFiles>, String)> {
    OPENED.with(|o| {
        let kept = o.borrow();
        kept.iter().find(|d| d.source == source && d.text == text).map(|d| (d.files.clone(), d.base_dir.clone()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::files::FileSource;

    #[test]
    fn the_files_belong_to_one_description_by_name_and_text() {
        clear();
        assert!(files_for("a.urdf", "<robot/>").is_none());
        add("ignored.stl", b"x".to_vec()).unwrap();
        open("a.urdf", "<robot/>", "hand/urdf/");
        add("hand/meshes/tip.stl", b"solid".to_vec()).unwrap();
        let (files, dir) = files_for("a.urdf", "<robot/>").expect("the files of a.urdf");
        assert_eq!(dir, "hand/urdf");
        assert!(files.exists("hand/meshes/tip.stl") && files.exists("tip.stl"));
        assert!(!files.exists("ignored.stl"), "a file added before any description is not kept");
        assert!(files_for("a.urdf", "<robot name='other'/>").is_none(), "another text");
        assert!(files_for("b.urdf", "<robot/>").is_none(), "another name");
        open("b.urdf", "<robot/>", "");
        assert!(!files_for("b.urdf", "<robot/>").unwrap().0.exists("tip.stl"));
        assert!(files_for("a.urdf", "<robot/>").unwrap().0.exists("tip.stl"), "kept beside the newer one");
        for k in 0..KEPT - 1 {
            open(&format!("c{k}.urdf"), "<robot/>", "");
        }
        assert!(files_for("a.urdf", "<robot/>").is_none(), "the oldest goes");
        assert!(files_for("b.urdf", "<robot/>").is_some());
        open("b.urdf", "<robot/>", "");
        assert_eq!(OPENED.with(|o| o.borrow().len()), KEPT, "opened again: replaced, not added");
        // Beyond the bytes kept, the older descriptions' files go first, then a file is refused.
        add("big.stl", vec![0u8; MAX_KEPT_BYTES - 10]).unwrap();
        open("d.urdf", "<robot/>", "");
        add("more.stl", vec![0u8; 11]).unwrap();
        assert_eq!(OPENED.with(|o| o.borrow().len()), 1, "the older descriptions made room");
        assert!(files_for("b.urdf", "<robot/>").is_none());
        let e = add("huge.stl", vec![0u8; MAX_KEPT_BYTES]).unwrap_err();
        assert!(e.contains("huge.stl") && e.contains("MiB"), "{e}");
        assert!(files_for("d.urdf", "<robot/>").unwrap().0.exists("more.stl"), "what was kept stays");
        clear();
        assert!(files_for("b.urdf", "<robot/>").is_none());
    }
}
