//! The ordered hand-off of finished bands to a streaming render's row sink.
//!
//! Rows go to the sink in order, from the render's workers themselves: the worker that
//! finishes the next band in order writes it, and any after it that wait (there is no
//! thread of the sink's own, so `threads` is every thread a render uses). A worker that
//! finishes a band while another writes leaves it waiting and goes back to rendering: the
//! writer takes it before it stops writing. Every decision is made under one lock, so no
//! band is left unwritten; the sink has a lock of its own, held only by the one writer, so
//! the lock the others take is held for no longer than a map's insert or remove. Only
//! where the writer has fallen `most_waiting` bands behind (a slow disk) do the workers
//! that finish more wait for it, so that a slow sink holds no more than that.

use crate::{OnUnwind, RowSink, film::Band};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};

/// Which bands wait and who writes.
struct Order<'f> {
    waiting: BTreeMap<u32, Band<'f>>,
    next_y: u32,
    writing: bool,
    failed: bool,
}

/// The sink and its first error.
struct Writer<'w, 's> {
    sink: &'w mut RowSink<'s>,
    error: Option<std::io::Error>,
}

/// Hands finished bands (from any worker, in any order) to a sink in order of their rows.
pub(crate) struct Handoff<'w, 's, 'f> {
    order: Mutex<Order<'f>>,
    writer: Mutex<Writer<'w, 's>>,
    room: Condvar,
    most_waiting: usize,
    /// Set when the writing ends for good (the sink failed or panicked): the render stops.
    stop: &'w AtomicBool,
}

impl<'w, 's, 'f> Handoff<'w, 's, 'f> {
    /// A hand-off to `sink` that lets at most `most_waiting` bands wait for the writer,
    /// and sets `stop` if the sink fails or panics.
    pub(crate) fn new(
        sink: &'w mut RowSink<'s>,
        most_waiting: usize,
        stop: &'w AtomicBool,
    ) -> Self {
        Handoff {
            order: Mutex::new(Order {
                waiting: BTreeMap::new(),
                next_y: 0,
                writing: false,
                failed: false,
            }),
            writer: Mutex::new(Writer { sink, error: None }),
            room: Condvar::new(),
            most_waiting,
            stop,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Order<'f>> {
        self.order.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Ends the writing for good: the render stops, nothing more reaches the sink, and the
    /// workers waiting for room are woken.
    fn give_up(&self) {
        self.stop.store(true, Ordering::Relaxed);
        let mut o = self.lock();
        o.failed = true;
        o.writing = false;
        o.waiting.clear();
        self.room.notify_all();
    }

    /// Takes the finished band `b` from a worker: leaves it waiting while another worker
    /// writes (waiting for room first if `most_waiting` bands already wait), or writes it
    /// and every band after it that is waiting, in order. Once `stopped` says so, nothing
    /// more is written.
    pub(crate) fn deliver(&self, b: Band<'f>, stopped: &dyn Fn() -> bool) {
        let mut o = self.lock();
        while !o.failed && o.writing && o.waiting.len() >= self.most_waiting {
            o = self.room.wait(o).unwrap_or_else(|e| e.into_inner());
        }
        if o.failed {
            return;
        }
        o.waiting.insert(b.y, b);
        if o.writing {
            return;
        }
        o.writing = true;
        loop {
            let next_y = o.next_y;
            // A cancelled render writes no more (its file is removed anyway).
            let next = (!stopped()).then(|| o.waiting.remove(&next_y)).flatten();
            self.room.notify_all();
            let Some(b) = next else {
                o.writing = false;
                return;
            };
            o.next_y += b.len() as u32;
            drop(o);
            let unwinding = OnUnwind(|| self.give_up());
            let mut w = self.writer.lock().unwrap_or_else(|e| e.into_inner());
            let written = b.colors().try_for_each(&mut *w.sink);
            drop(b);
            if let Err(e) = written {
                w.error = Some(e);
                drop(w);
                self.give_up();
                return;
            }
            drop(w);
            drop(unwinding);
            o = self.lock();
        }
    }

    /// The sink's error, if it failed.
    pub(crate) fn into_error(self) -> Option<std::io::Error> {
        self.writer
            .into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bands delivered from several threads in a scrambled order reach the sink as rows in
    /// order, each once; a failing sink stops the writing and says so.
    #[test]
    fn bands_reach_the_sink_in_row_order_from_any_thread() {
        let (width, height) = (3u32, 40u32);
        let mut bands = Band::owned(width, height, |_| 4);
        for b in &mut bands {
            let y0 = b.y;
            b.with_rows(|rows| {
                for (i, r) in rows.iter_mut().enumerate() {
                    let v = marcher_core::PixelValue {
                        color: glam::Vec3::splat((y0 + i as u32) as f32),
                        ..Default::default()
                    };
                    r.set_run(0, &[v; 3]);
                }
            });
        }
        // Scrambled: bottom to top, two swapped, dealt to three threads in turn.
        let mut order: Vec<Band<'_>> = bands.into_iter().rev().collect();
        order.swap(0, 3);
        let mut seen = Vec::new();
        let mut sink = |row: &[[f32; 3]]| {
            seen.push(row[0][0]);
            Ok(())
        };
        let stop = AtomicBool::new(false);
        let handoff = Handoff::new(&mut sink, 2, &stop);
        let parts: Vec<Vec<Band<'_>>> = {
            let mut parts = vec![Vec::new(), Vec::new(), Vec::new()];
            for (i, b) in order.into_iter().enumerate() {
                parts[i % 3].push(b);
            }
            parts
        };
        std::thread::scope(|s| {
            for part in parts {
                let h = &handoff;
                s.spawn(move || {
                    for b in part {
                        h.deliver(b, &|| false);
                    }
                });
            }
        });
        assert!(handoff.into_error().is_none());
        assert_eq!(seen, (0..height).map(|y| y as f32).collect::<Vec<_>>());

        let mut failing = |_: &[[f32; 3]]| Err(std::io::Error::other("disk full"));
        let stop = AtomicBool::new(false);
        let handoff = Handoff::new(&mut failing, 2, &stop);
        for mut b in Band::owned(width, 8, |_| 4) {
            b.with_rows(|_| ());
            handoff.deliver(b, &|| false);
        }
        assert!(
            stop.load(Ordering::Relaxed),
            "a failing sink does not stop the render"
        );
        assert_eq!(handoff.into_error().unwrap().to_string(), "disk full");
    }
}
