//! Resuming a batch: the ids an earlier output already has, read from its complete lines
//! and kept as 128-bit hashes so that a long output costs 16 bytes per record.

use serde_json::Value;
use std::collections::HashSet;
use std::hash::{Hash, Hasher};
use std::io::{self, BufRead, Read};

/// Longest line of a resumed output: far above any record (the report of the largest
/// scene the limits allow is a few MB), so that a file that is not an output, or one
/// ending in a run of bytes without a newline, is refused instead of read whole.
pub const MAX_RECORD_BYTES: usize = 256 << 20;

/// The ids already written to an output, kept as 128-bit hashes of their JSON text
/// (16 bytes each; the string `"5"` and the number `5` are different ids).
#[derive(Debug, Default, Clone)]
pub struct ResumeSet {
    ids: HashSet<u128>,
}

fn id_hash(id: &Value) -> u128 {
    let text = id.to_string();
    let half = |salt: u8| {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        salt.hash(&mut h);
        text.hash(&mut h);
        h.finish()
    };
    (u128::from(half(0x5a)) << 64) | u128::from(half(0xa5))
}

impl ResumeSet {
    /// Reads the records of an earlier output. Returns the set and the byte length of its
    /// complete lines: a last line without its newline (an interrupted write) is not
    /// counted, and the caller truncates the file there before appending. A complete line
    /// that is not a record with an id is an error naming its line.
    pub fn read(mut r: impl BufRead) -> io::Result<(ResumeSet, u64)> {
        let mut set = ResumeSet::default();
        let mut buf = Vec::new();
        let mut complete = 0u64;
        let mut n = 0usize;
        loop {
            buf.clear();
            let len = (&mut r).take(MAX_RECORD_BYTES as u64 + 1).read_until(b'\n', &mut buf)?;
            if len > MAX_RECORD_BYTES {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!("resume file line {}: over {MAX_RECORD_BYTES} bytes, not a batch record", n + 1),
                ));
            }
            if len == 0 || buf.last() != Some(&b'\n') {
                break;
            }
            n += 1;
            complete += len as u64;
            let text = String::from_utf8_lossy(&buf);
            if text.trim().is_empty() {
                continue;
            }
            let id = serde_json::from_str::<Value>(&text).ok().and_then(|v| v.get("id").cloned());
            match id {
                Some(id) => set.insert(&id),
                None => {
                    return Err(io::Error::new(
                        io::ErrorKind::InvalidData,
                        format!("resume file line {n}: not a batch record with an id"),
                    ))
                }
            }
        }
        Ok((set, complete))
    }
    pub fn insert(&mut self, id: &Value) {
        self.ids.insert(id_hash(id));
    }
    pub fn contains(&self, id: &Value) -> bool {
        self.ids.contains(&id_hash(id))
    }
    pub fn len(&self) -> usize {
        self.ids.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn resume_set_reads_complete_lines_only() {
        let text = "{\"id\":1,\"report\":{}}\n{\"id\":\"b\",\"error\":{}}\n{\"id\":3,\"rep";
        let (set, len) = ResumeSet::read(text.as_bytes()).unwrap();
        assert_eq!(set.len(), 2);
        assert!(set.contains(&json!(1)) && set.contains(&json!("b")));
        assert!(!set.contains(&json!("1")) && !set.contains(&json!(3)));
        assert_eq!(len as usize, text.rfind('\n').unwrap() + 1);
        assert!(ResumeSet::read("[1]\n".as_bytes()).is_err());
    }

    /// A file ending in a run of bytes without a newline longer than any record (a sparse
    /// file, `/dev/zero`) is refused after `MAX_RECORD_BYTES`, not read into memory whole.
    #[test]
    fn a_line_longer_than_any_record_is_refused() {
        let head = "{\"id\":1,\"report\":{}}\n";
        let endless = head.as_bytes().chain(std::io::repeat(0));
        let e = ResumeSet::read(std::io::BufReader::new(endless)).unwrap_err();
        assert!(e.to_string().contains("resume file line 2: over"), "{e}");
    }
}
