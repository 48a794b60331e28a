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
    files: Arc<MemoryFiles>,
}

/// How many descriptions' files are kept (the most recently opened).
pub const KEPT: usize = 4;

thread_local! {
    /// The most recently opened first.
    static OPENED: RefCell<Vec<Opened>> = const { RefCell::new(Vec::new()) };
}

/// Starts the files opened with the description `text` named `source` (the name the
/// scene's `hand.urdf` / `hand.mjcf` gives): [`add`] adds to them. Files opened before
/// with the same description are replaced; of the others, the last [`KEPT`]` - 1` stay.
pub fn open(source: &str, text: &str) {
    OPENED.with(|o| {
        let mut kept = o.borrow_mut();
        kept.retain(|d| !(d.source == source && d.text == text));
        kept.insert(0, Opened { source: source.into(), text: text.into(), files: Arc::default() });
        kept.truncate(KEPT);
    });
}

/// Adds a file opened with the description [`open`] started last, by its path relative
/// to the description's directory (or its bare name); ignored when none was started.
pub fn add(path: &str, bytes: impl Into<Vec<u8>>) {
    OPENED.with(|o| {
        if let Some(opened) = o.borrow_mut().first_mut() {
            Arc::make_mut(&mut opened.files).insert(path, bytes);
        }
    });
}

/// Forgets every opened file.
pub fn clear() {
    OPENED.with(|o| o.borrow_mut().clear());
}

/// The files opened with the description `text` named `source`, if they are kept.
pub fn files_for(source: &str, text: &str) -> Option<Arc<MemoryFiles>> {
    OPENED.with(|o| o.borrow().iter().find(|d| d.source == source && d.text == text).map(|d| d.files.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::files::FileSource;

    #[test]
    fn the_files_belong_to_one_description_by_name_and_text() {
        clear();
        assert!(files_for("a.urdf", "<robot/>").is_none());
        add("ignored.stl", b"x".to_vec());
        open("a.urdf", "<robot/>");
        add("meshes/tip.stl", b"solid".to_vec());
        let files = files_for("a.urdf", "<robot/>").expect("the files of a.urdf");
        assert!(files.exists("meshes/tip.stl") && files.exists("tip.stl"));
        assert!(!files.exists("ignored.stl"), "a file added before any description is not kept");
        assert!(files_for("a.urdf", "<robot name='other'/>").is_none(), "another text");
        assert!(files_for("b.urdf", "<robot/>").is_none(), "another name");
        open("b.urdf", "<robot/>");
        assert!(!files_for("b.urdf", "<robot/>").unwrap().exists("tip.stl"));
        assert!(files_for("a.urdf", "<robot/>").unwrap().exists("tip.stl"), "kept beside the newer one");
        for k in 0..KEPT - 1 {
            open(&format!("c{k}.urdf"), "<robot/>");
        }
        assert!(files_for("a.urdf", "<robot/>").is_none(), "the oldest goes");
        assert!(files_for("b.urdf", "<robot/>").is_some());
        open("b.urdf", "<robot/>");
        assert_eq!(OPENED.with(|o| o.borrow().len()), KEPT, "opened again: replaced, not added");
        clear();
        assert!(files_for("b.urdf", "<robot/>").is_none());
    }
}
