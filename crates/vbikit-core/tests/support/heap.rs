//! A global allocator that counts the live heap bytes of each thread and their high-water
//! mark, for the tests that memory stays flat in run length. Other threads (a thread pool
//! shutting down after another test) do not disturb the measuring thread's count. A test
//! file installs it with
//! `#[global_allocator] static GLOBAL: support::heap::Counting = support::heap::Counting;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

pub struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let _ = LIVE.try_with(|live| {
                live.set(live.get() + l.size() as isize);
                let _ = PEAK.try_with(|peak| peak.set(peak.get().max(live.get())));
            });
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        let _ = LIVE.try_with(|live| live.set(live.get() - l.size() as isize));
    }
}

/// Runs `f` on this thread and returns its value with the peak of this thread's live heap
/// bytes during it, above those live when it started (the value `f` returns is still alive at
/// the end, so it counts).
pub fn peak_above_start<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let r = f();
    let peak = PEAK.with(Cell::get) - base;
    (r, peak.max(0) as usize)
}
