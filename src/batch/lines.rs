//! Reading the input line by line without holding more than the longest allowed line:
//! a longer line is consumed and reported by its length, blank lines are skipped.

use std::io::{self, BufRead};

/// One input line: its 1-based number and its text, or its length when it exceeded the
/// limit (the line is then skipped without being held).
#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    Text(usize, String),
    TooLong(usize, usize),
}

/// Lines of a reader, each at most `max` bytes held (a longer line is consumed and given
/// as [`Line::TooLong`]). Blank lines are skipped (but counted). `bytes` is the number of
/// bytes read so far (for progress).
pub struct Lines<R: BufRead> {
    reader: R,
    max: usize,
    line: usize,
    pub bytes: u64,
}

impl<R: BufRead> Lines<R> {
    pub fn new(reader: R, max: usize) -> Self {
        Lines { reader, max, line: 0, bytes: 0 }
    }

    /// The next non-blank line, `None` at the end.
    pub fn next_line(&mut self) -> io::Result<Option<Line>> {
        loop {
            let mut buf = Vec::new();
            let mut total = 0usize;
            let mut eof = true;
            loop {
                let chunk = self.reader.fill_buf()?;
                if chunk.is_empty() {
                    break;
                }
                eof = false;
                let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
                    Some(i) => (i + 1, true),
                    None => (chunk.len(), false),
                };
                let body = if done { take - 1 } else { take };
                if total + body <= self.max {
                    buf.extend_from_slice(&chunk[..body]);
                }
                total += body;
                self.reader.consume(take);
                self.bytes += take as u64;
                if done {
                    break;
                }
            }
            if eof {
                return Ok(None);
            }
            self.line += 1;
            if total > self.max {
                return Ok(Some(Line::TooLong(self.line, total)));
            }
            let text = String::from_utf8_lossy(&buf);
            if text.trim().is_empty() {
                continue;
            }
            return Ok(Some(Line::Text(self.line, text.into_owned())));
        }
    }
}

impl<R: BufRead> Iterator for Lines<R> {
    type Item = io::Result<Line>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_line().transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_skip_blank_count_them_and_cap_long_ones() {
        let text = "a\n\n  \nbbbbbbbbbb\nc";
        let lines: Vec<Line> = Lines::new(text.as_bytes(), 5).map(|l| l.unwrap()).collect();
        assert_eq!(lines, vec![Line::Text(1, "a".into()), Line::TooLong(4, 10), Line::Text(5, "c".into())]);
    }
}
