//! Batch processing of JSON Lines: one job per input line, one record per output line, in
//! input order. The logic behind `syngrasp batch` and the Python package's `batch`.
//!
//! **Input lines** (blank lines are skipped but counted):
//! - a scene (`{"version": 1, "hand": ..}`): analysed, `id` = the 1-based line number;
//! - `{"id": ID, "scene": SCENE}`: analysed;
//! - `{"id": ID, "plan": {"scene": SCENE, "pregrasps": N, "quality": "gii", "seed": S,
//!   "offset": "toolbox"|"none", "step": RAD}}`: the grasp planner (every key but `scene`
//!   optional, defaults as `syngrasp plan`);
//! - `{"id": ID, "close": SCENE}` or `{"id": ID, "close": {"scene": SCENE, "step": RAD,
//!   "synergy": BOOL}}`: closing the hand on the scene's solid (as `syngrasp close`).
//!
//! `ID` is a string or a number; without `id` the line number is the id.
//!
//! **Output records**: `{"id": ID, "report": REPORT}` (analysis), `{"id": ID, "plan": PLAN}`,
//! `{"id": ID, "scene": SCENE}` (closing), or `{"id": ID, "error": {"line": N, "field":
//! PATH|null, "kind": "field"|"parse"|"numerical", "message": TEXT}}`. An error names the
//! field by its JSON path within the line (`scene.contacts[3].link`, `plan.pregrasps`).
//! [`KeyPath`]s keep only some keys of the result (`wrench_space.epsilon_l1`); a key the
//! result lacks is `null`.
//!
//! **Memory**: [`windowed`] holds at most `window` lines and their results at a time
//! (read a window, map it in parallel, write it in order, repeat), so an unbounded input
//! runs in constant memory; [`ResumeSet`] keeps 16 bytes per id already written.
//!
//! **Layout**: `lines` reads the input a line at a time ([`Lines`]), `parse` makes each
//! line a [`Record`] and its [`Job`], `execute` runs a record to its output line, `keys`
//! keeps some keys of a result (and chooses the analysis options that compute only those),
//! `resume` holds the ids an earlier output already has ([`ResumeSet`]), and `window` maps
//! a window of lines on the worker threads ([`windowed`], [`Pool`]); this module holds
//! [`run`], the loop that joins them, and the re-exports of the public items.

mod execute;
mod keys;
mod lines;
mod parse;
mod resume;
mod window;

pub use execute::{error_value, output, output_line, output_value, run_job, run_job_keeping, Output};
pub use keys::{filter_keys, options_for_keys, parse_keys, wrench_space_shown, KeyPath, WrenchSpaceShown};
pub use lines::{Line, Lines};
pub use parse::{parse_line, record_from_value, Job, Record};
pub use resume::ResumeSet;
pub use window::{windowed, Pool};

use crate::error::Error;
use serde_json::json;
use std::io::{self, BufRead, Write};

/// Longest input line (bytes): one scene document plus its record's wrapping.
pub const MAX_LINE_BYTES: usize = crate::limits::MAX_SCENE_BYTES + 4096;

/// Default lines in flight per worker thread.
pub const WINDOW_PER_THREAD: usize = 32;

/// Most lines in flight ([`BatchOptions::window`]): each may be [`MAX_LINE_BYTES`] long, so
/// the window bounds the batch's memory.
pub const MAX_WINDOW: usize = 4096;

/// Settings of [`run`].
#[derive(Debug, Clone, Default)]
pub struct BatchOptions {
    /// Keep only these keys of each result (`None` = all).
    pub keys: Option<Vec<KeyPath>>,
    /// Lines in flight (`0` = [`WINDOW_PER_THREAD`] per worker thread; at most [`MAX_WINDOW`]).
    pub window: usize,
    /// Ids to skip (already written).
    pub skip: ResumeSet,
    /// Worker threads (`0` = every core).
    pub jobs: usize,
}

/// Counts of a batch run so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Progress {
    /// Records written.
    pub written: u64,
    /// Of which errors.
    pub errors: u64,
    /// Lines skipped as already written.
    pub skipped: u64,
    /// Input bytes read.
    pub bytes: u64,
}

/// Reads JSON Lines from `input`, writes one record per line to `out` in input order,
/// each record whole and flushed as its window completes. `progress` is called after
/// every window. Returns the final counts.
pub fn run(
    input: impl BufRead,
    out: &mut impl Write,
    opts: &BatchOptions,
    progress: &mut dyn FnMut(&Progress),
) -> io::Result<Progress> {
    let pool = Pool::new(opts.jobs)?;
    let window = if opts.window > 0 { opts.window } else { WINDOW_PER_THREAD * pool.threads() }.min(MAX_WINDOW);
    let mut lines = Lines::new(input, MAX_LINE_BYTES);
    let mut p = Progress::default();
    let keys = opts.keys.as_deref();
    let skip = &opts.skip;
    let mut in_window = 0usize;
    let bytes = std::cell::Cell::new(0u64);
    // The iterator reads lines; `bytes` is copied out after each line for the progress.
    let input = std::iter::from_fn(|| {
        let r = lines.next_line().transpose();
        bytes.set(lines.bytes);
        r
    });
    let result = windowed(
        input,
        window,
        &pool,
        |line| {
            let rec = match line {
                Line::Text(n, text) => parse_line(&text, n),
                Line::TooLong(n, len) => Record {
                    id: json!(n),
                    line: n,
                    job: Err(Error::parse(format!("line is {len} bytes, at most {MAX_LINE_BYTES} allowed"))),
                    scene_path: "",
                },
            };
            if !skip.is_empty() && skip.contains(&rec.id) {
                return None;
            }
            Some(output(&rec, keys))
        },
        |r| {
            match r {
                Some((mut text, err)) => {
                    text.push('\n');
                    out.write_all(text.as_bytes())?;
                    p.written += 1;
                    p.errors += u64::from(err);
                }
                None => p.skipped += 1,
            }
            in_window += 1;
            if in_window == window {
                in_window = 0;
                out.flush()?;
                p.bytes = bytes.get();
                progress(&p);
            }
            Ok(())
        },
    );
    out.flush()?;
    p.bytes = bytes.get();
    progress(&p);
    result.map(|_| p)
}
