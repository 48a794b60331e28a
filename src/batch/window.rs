//! The ordering window: a bounded number of items mapped in parallel on the worker
//! threads and handed on in input order, so that an unbounded input runs in constant
//! memory.

use std::io;

/// Maps `f` over `input` a window at a time: takes up to `window` items, maps them in
/// parallel on `pool`, hands the results to `sink`
/// in input order, and repeats. At most `window` items and results are held at once,
/// whatever the length of `input`. Stops at the first error of the input or of `sink`.
pub fn windowed<T, R, E>(
    mut input: impl Iterator<Item = std::result::Result<T, E>>,
    window: usize,
    pool: &Pool,
    f: impl Fn(T) -> R + Sync + Send,
    mut sink: impl FnMut(R) -> std::result::Result<(), E>,
) -> std::result::Result<(), E>
where
    T: Send,
    R: Send,
{
    let window = window.max(1);
    let mut chunk: Vec<T> = Vec::with_capacity(window);
    loop {
        chunk.clear();
        for item in input.by_ref() {
            chunk.push(item?);
            if chunk.len() == window {
                break;
            }
        }
        if chunk.is_empty() {
            return Ok(());
        }
        let last = chunk.len() < window;
        for r in pool.map(std::mem::take(&mut chunk), &f) {
            sink(r)?;
        }
        if last {
            return Ok(());
        }
        chunk = Vec::with_capacity(window);
    }
}

/// The worker threads of [`windowed`]: a rayon pool of its own (`Default`: rayon's global pool).
/// (On wasm32 the work runs on the calling thread.)
#[derive(Default)]
pub struct Pool {
    #[cfg(not(target_arch = "wasm32"))]
    own: Option<rayon::ThreadPool>,
}

impl Pool {
    /// `jobs` threads (0: every core, or `RAYON_NUM_THREADS`), each with a stack of
    /// [`crate::limits::STACK_BYTES`] (rayon's global pool has the platform's default, 2 MiB,
    /// which a description at the nesting limit comes near in an unoptimised build).
    pub fn new(jobs: usize) -> io::Result<Pool> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let p = rayon::ThreadPoolBuilder::new()
                .num_threads(jobs)
                .stack_size(crate::limits::STACK_BYTES)
                .build()
                .map_err(io::Error::other)?;
            Ok(Pool { own: Some(p) })
        }
        #[cfg(target_arch = "wasm32")]
        {
            let _ = jobs;
            Ok(Pool {})
        }
    }

    /// Its number of threads.
    pub fn threads(&self) -> usize {
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.own.as_ref().map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
        }
        #[cfg(target_arch = "wasm32")]
        {
            1
        }
    }

    /// `f` over `chunk` on the pool, results in order.
    pub fn map<T: Send, R: Send>(&self, chunk: Vec<T>, f: &(impl Fn(T) -> R + Sync + Send)) -> Vec<R> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            use rayon::prelude::*;
            match &self.own {
                Some(p) => p.install(|| chunk.into_par_iter().map(f).collect()),
                None => chunk.into_par_iter().map(f).collect(),
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            chunk.into_iter().map(f).collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn window_bounds_the_items_in_flight_on_an_unbounded_input() {
        let pulled = Cell::new(0usize);
        let written = Cell::new(0usize);
        let max_in_flight = Cell::new(0usize);
        let input = (0usize..).map(|i| {
            pulled.set(pulled.get() + 1);
            max_in_flight.set(max_in_flight.get().max(pulled.get() - written.get()));
            Ok::<usize, String>(i)
        });
        let mut seen = vec![];
        let r = windowed(
            input,
            7,
            &Pool::default(),
            |i| i * 2,
            |x| {
                written.set(written.get() + 1);
                seen.push(x);
                if seen.len() == 1000 {
                    Err("enough".to_string())
                } else {
                    Ok(())
                }
            },
        );
        assert_eq!(r, Err("enough".to_string()));
        assert!(max_in_flight.get() <= 7, "{} items in flight", max_in_flight.get());
        assert!(max_in_flight.get() >= 7, "the window is used whole");
        assert!(pulled.get() <= 1000 + 7);
        assert_eq!(seen, (0..1000).map(|i| i * 2).collect::<Vec<_>>());
    }

    #[test]
    fn window_keeps_order_when_later_items_finish_first() {
        let input = (0..40u64).map(Ok::<u64, ()>);
        let mut out = vec![];
        windowed(
            input,
            16,
            &Pool::new(4).unwrap(),
            |i| {
                std::thread::sleep(std::time::Duration::from_micros((40 - i) * 50));
                i
            },
            |x| {
                out.push(x);
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(out, (0..40).collect::<Vec<_>>());
    }
}
