//! The command line's memory allocator: the system allocator, with every
//! large block advised for transparent huge pages (2 MiB).
//!
//! A certified `fig9` run touches about 0.9 GB of fresh memory (factors,
//! stiffness blocks, the kept forward columns W), and with 4 KiB pages
//! that is about 230,000 page faults: a fifth of the process's CPU time in
//! a profile (`perf record` of `latchfem fig9`, 2026-12-24). Linux maps a
//! huge page per fault in a region advised with `MADV_HUGEPAGE` when
//! `/sys/kernel/mm/transparent_hugepage/enabled` is `madvise` or
//! `always`. Measured on the 2-core AMD host (2026-12-24 02:17-02:40 UTC,
//! 16 interleaved pairs of `latchfem fig9` against the same commit without
//! this allocator): 56,000-64,000 page faults instead of 230,000, and the
//! levels' time 0.89× (median; 0.78-1.09, faster in 15 of the 16 pairs;
//! 1.53 s against 1.73 s), with the same fig9.csv to the last bit. With
//! THP set to `never` the advice is ignored and nothing changes.
//!
//! Only the whole 2 MiB pages inside a block of at least [`LARGE`] bytes
//! are advised, so no memory outside the block changes its advice; the
//! cost is that a huge page is resident as a whole once any byte of it is
//! touched: a block filled from its start holds at most one partly used
//! huge page (2 MiB) more than with 4 KiB pages, a block touched sparsely
//! more.
//!
//! On a virtual machine whose balloon reports free pages to its host the
//! first blocks of a process are not advised ([`advice`]): there a
//! huge-page fault meets memory the host took back, while 4 KiB faults
//! take the small free blocks the host still backs, measured up to 5×
//! faster while they last.

use std::alloc::{GlobalAlloc, Layout, System};

pub mod advice;
pub mod retain;

pub use retain::{release_all as release_retained, retained_bytes};

/// Blocks at least this large (bytes) are advised.
pub const LARGE: usize = 4 << 20;

/// A transparent huge page, bytes.
pub(crate) const HUGE_PAGE: usize = 2 << 20;

/// [`System`], with blocks of at least [`LARGE`] bytes advised for
/// transparent huge pages.
#[derive(Copy, Clone, Debug, Default)]
pub struct HugePages;

/// Advises the whole huge pages inside the fresh block `[p, p + size)`,
/// as [`advice::take`] says.
fn advise(p: *mut u8, size: usize) {
    if p.is_null() || size < LARGE || !advice::take(size) {
        return;
    }
    let start = (p as usize).next_multiple_of(HUGE_PAGE);
    let end = (p as usize + size) / HUGE_PAGE * HUGE_PAGE;
    if end > start {
        #[cfg(target_os = "linux")]
        // SAFETY: the range lies inside a block this allocator just
        // returned; the advice changes how its pages are backed, never
        // their contents, and a refusal (EINVAL where THP is absent) is
        // harmless.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

// SAFETY: a block of at least `retain::RETAIN_MIN` bytes (page-aligned
// or less) comes from `retain`, every other from `System`; the layout
// passed back on dealloc and realloc is the one the block was made with,
// so each block returns to the allocator that made it, and a realloc
// across the threshold copies between them. The advice neither moves nor
// changes a block.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if retain::is_kept_kind(layout.size(), layout.align()) {
            return unsafe { retain::alloc(layout.size(), false) };
        }
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if retain::is_kept_kind(layout.size(), layout.align()) {
            return unsafe { retain::alloc(layout.size(), true) };
        }
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if retain::is_kept_kind(layout.size(), layout.align()) {
            return unsafe { retain::dealloc(ptr, layout.size()) };
        }
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let align = layout.align();
        let (was, will) = (
            retain::is_kept_kind(layout.size(), align),
            retain::is_kept_kind(new_size, align),
        );
        if was && will {
            return unsafe { retain::realloc(ptr, layout.size(), new_size) };
        }
        if !was && !will {
            let p = unsafe { System.realloc(ptr, layout, new_size) };
            advise(p, new_size);
            return p;
        }
        // Across the threshold: a new block from the other allocator.
        let Ok(new) = Layout::from_size_align(new_size, align) else {
            return std::ptr::null_mut();
        };
        let q = unsafe { self.alloc(new) };
        if !q.is_null() {
            unsafe {
                std::ptr::copy_nonoverlapping(ptr, q, layout.size().min(new_size));
                self.dealloc(ptr, layout);
            }
        }
        q
    }
}

/// The kernel's transparent-huge-page mode (the bracketed word of
/// `/sys/kernel/mm/transparent_hugepage/enabled`: always, madvise or
/// never), if it can be read.
pub fn thp_mode() -> Option<String> {
    let s = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled").ok()?;
    let a = s.find('[')?;
    let b = s[a..].find(']')?;
    Some(s[a + 1..a + b].to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blocks through the allocator hold what was written, come zeroed
    /// from `alloc_zeroed` and keep their contents through `realloc`, for
    /// sizes below, at and far above the advised threshold, at the
    /// alignments a Vec<f64> and a SIMD buffer ask for.
    #[test]
    fn blocks_behave_as_the_system_allocator_gives_them() {
        let _s = retain::tests::serial();
        let a = HugePages;
        let below = retain::RETAIN_MIN - 8; // grows into a kept-kind block
        for &size in &[64, LARGE - 8, LARGE, 3 * LARGE + 12_345, below] {
            for &align in &[8usize, 64] {
                let l = Layout::from_size_align(size, align).unwrap();
                unsafe {
                    let z = a.alloc_zeroed(l);
                    assert!(!z.is_null() && z as usize % align == 0);
                    let zs = std::slice::from_raw_parts(z, size);
                    assert!(zs.iter().all(|&b| b == 0), "alloc_zeroed of {size}");
                    a.dealloc(z, l);

                    let p = a.alloc(l);
                    assert!(!p.is_null() && p as usize % align == 0);
                    for i in (0..size).step_by(4093) {
                        *p.add(i) = (i % 251) as u8;
                    }
                    let grown = 2 * size + 1;
                    let q = a.realloc(p, l, grown);
                    assert!(!q.is_null());
                    for i in (0..size).step_by(4093) {
                        assert_eq!(
                            *q.add(i),
                            (i % 251) as u8,
                            "realloc of {size} lost byte {i}"
                        );
                    }
                    *q.add(grown - 1) = 7;
                    // Shrunk back: for `below`, from a kept-kind block
                    // to the system's.
                    let gl = Layout::from_size_align(grown, align).unwrap();
                    let r = a.realloc(q, gl, size);
                    assert!(!r.is_null());
                    for i in (0..size).step_by(4093) {
                        assert_eq!(*r.add(i), (i % 251) as u8, "shrink of {size}, byte {i}");
                    }
                    a.dealloc(r, l);
                }
            }
        }
    }

    /// The VmFlags of the mapping holding `addr`, from /proc/self/smaps.
    fn vm_flags(addr: usize) -> Option<String> {
        let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
        let mut inside = false;
        for line in smaps.lines() {
            let head = line.split_whitespace().next().unwrap_or("");
            if let Some((a, b)) = head.split_once('-') {
                if let (Ok(a), Ok(b)) = (usize::from_str_radix(a, 16), usize::from_str_radix(b, 16))
                {
                    inside = a <= addr && addr < b;
                    continue;
                }
            }
            if inside {
                if let Some(f) = line.strip_prefix("VmFlags:") {
                    return Some(f.trim().to_string());
                }
            }
        }
        None
    }

    /// A large block's whole huge pages carry the kernel's huge-page advice
    /// (VmFlags `hg`) when [`advice::advised`], and not otherwise: the
    /// advice is a flag of the mapping, so this holds whether or not the
    /// kernel then finds free huge pages. Where the kernel has no
    /// transparent huge pages (no sysfs file) there is no advice to check.
    #[test]
    #[cfg(target_os = "linux")]
    fn a_large_block_is_advised_for_huge_pages() {
        if thp_mode().is_none() {
            eprintln!("skipped: this kernel has no transparent huge pages");
            return;
        }
        let _s = retain::tests::serial();
        // Below and above the kept blocks' threshold: the system's blocks
        // and retain's own mappings.
        for size in [4 * LARGE, retain::RETAIN_MIN + LARGE] {
            assert!(advised_flag(size, true), "a block of {size} B, advice on");
        }
        // Without the advice, on retain's mapping: always a mapping of its
        // own, whereas the system's block may lie in a heap region that an
        // earlier advice marked.
        let size = retain::RETAIN_MIN + LARGE;
        let off = advised_flag(size, false);
        // A kept-kind block made without the advice and grown with it:
        // only the fresh tail is advised.
        let (head, tail) = grown_flags(size);
        advice::set_advised(true);
        assert!(!off, "a block of {size} B, advice off");
        assert!(
            !head && tail,
            "grown block: head advised {head}, tail advised {tail}"
        );
    }

    /// Whether the first huge page and the last of a block of `size`
    /// bytes made without the advice, then grown to twice its size with
    /// it, carry the flag `hg`.
    fn grown_flags(size: usize) -> (bool, bool) {
        advice::set_advised(false);
        release_retained();
        let l = Layout::from_size_align(size, 8).unwrap();
        unsafe {
            let p = HugePages.alloc(l);
            assert!(!p.is_null());
            advice::set_advised(true);
            let q = HugePages.realloc(p, l, 2 * size);
            assert!(!q.is_null());
            let first = (q as usize).next_multiple_of(HUGE_PAGE);
            let last = (q as usize + 2 * size) / HUGE_PAGE * HUGE_PAGE - HUGE_PAGE;
            let hg = |a: usize| {
                let f = vm_flags(a).expect("the block's mapping is in /proc/self/smaps");
                f.split_whitespace().any(|f| f == "hg")
            };
            let flags = (hg(first), hg(last));
            HugePages.dealloc(q, Layout::from_size_align(2 * size, 8).unwrap());
            release_retained();
            flags
        }
    }

    /// Whether a fresh block of `size` bytes made with the advice `on`
    /// carries the mapping flag `hg`.
    fn advised_flag(size: usize, on: bool) -> bool {
        advice::set_advised(on);
        release_retained(); // a fresh mapping, not a kept one
        let l = Layout::from_size_align(size, 8).unwrap();
        unsafe {
            let p = HugePages.alloc(l);
            assert!(!p.is_null());
            let inner = (p as usize).next_multiple_of(HUGE_PAGE);
            let flags = vm_flags(inner).expect("the block's mapping is in /proc/self/smaps");
            HugePages.dealloc(p, l);
            release_retained();
            flags.split_whitespace().any(|f| f == "hg")
        }
    }

    /// The mode parser reads the bracketed word.
    #[test]
    fn thp_mode_is_one_of_the_kernels_words() {
        if let Some(m) = thp_mode() {
            assert!(["always", "madvise", "never"].contains(&m.as_str()), "{m}");
        }
    }
}
