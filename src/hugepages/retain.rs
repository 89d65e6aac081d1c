//! Large blocks mapped by the allocator itself and kept, once freed, for
//! the next block of about their size.
//!
//! A factor of the 200k-equation box is 2.5 GB. Freed to the kernel, its
//! pages go back to the host on a VM with free page reporting, and the
//! next factor of the process pays their first touch again: on the 2-core
//! AMD host (2026-12-24, `getrusage` around each factorisation of
//! `latchfem bench`) 3.2-4.0 s of system time in each factorisation of the
//! box, about a sixth of its CPU time, for 1,500 huge-page faults; with
//! the blocks kept, 0.04-0.05 s. Blocks of at least [`RETAIN_MIN`] bytes
//! are therefore mapped here (`mmap`, in whole huge pages, advised for
//! them) and kept when freed, up to [`SLOTS`] blocks and a quarter of the
//! machine's memory (the smallest given back first):
//!
//! - a request reuses the smallest kept block that holds it with at most
//!   a quarter to spare, and gives the spare tail back to the kernel;
//! - a request of at least [`BIG`] bytes that no kept block fits grows the
//!   largest smaller one (`mremap`: its pages move, the new tail is fresh)
//!   and gives every other kept block back first. So a large block (a
//!   factor) never takes memory from the system while blocks are kept,
//!   and the memory check before a factorisation counts the kept bytes as
//!   available ([`retained_bytes`], registered with
//!   `fem::memory::set_reusable`);
//! - a smaller request that no kept block fits maps fresh memory after
//!   giving back kept blocks, smallest first, until the kept and used
//!   blocks of this module with it are within their largest use so far
//!   (growth by `realloc` likewise). Keeping blocks therefore never raises
//!   the process's peak of these blocks above what it used at once, which
//!   the campaign's memory prediction counts on.
//!
//! A reused block asked for zeroed is cleared by a write (the warm
//! memory's rate, tens of GB/s); fresh and grown pages come zeroed from
//! the kernel.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::HUGE_PAGE;

/// Blocks at least this large (bytes) are mapped and kept here.
pub const RETAIN_MIN: usize = 64 << 20;

/// Requests at least this large (bytes) that no kept block fits grow the
/// largest smaller one and give the other kept blocks back.
pub const BIG: usize = 256 << 20;

/// Most blocks kept at once.
pub const SLOTS: usize = 16;

/// The kept blocks: (address, mapped length), lengths whole huge pages;
/// and the bytes of this module's blocks in use, with their largest total
/// so far.
struct Kept {
    blocks: [(usize, usize); SLOTS],
    n: usize,
    bytes: usize,
    live: usize,
    high: usize,
}

impl Kept {
    fn remove(&mut self, k: usize) -> (usize, usize) {
        let b = self.blocks[k];
        self.n -= 1;
        self.blocks[k] = self.blocks[self.n];
        self.bytes -= b.1;
        b
    }
}

static KEPT: Mutex<Kept> = Mutex::new(Kept {
    blocks: [(0, 0); SLOTS],
    n: 0,
    bytes: 0,
    live: 0,
    high: 0,
});

/// Most bytes kept: a quarter of the machine's memory (0 until read).
static CAP: AtomicUsize = AtomicUsize::new(0);

fn cap() -> usize {
    let c = CAP.load(Ordering::Relaxed);
    if c != 0 {
        return c;
    }
    // SAFETY: sysconf reads a system constant and allocates nothing.
    let (pages, size) = unsafe {
        (
            libc::sysconf(libc::_SC_PHYS_PAGES),
            libc::sysconf(libc::_SC_PAGESIZE),
        )
    };
    let c = if pages > 0 && size > 0 {
        (pages as usize).saturating_mul(size as usize) / 4
    } else {
        1 // unknown: keep nothing
    };
    CAP.store(c, Ordering::Relaxed);
    c
}

fn lock() -> std::sync::MutexGuard<'static, Kept> {
    KEPT.lock().unwrap_or_else(|p| p.into_inner())
}

/// The mapped length of a block of `size` bytes: whole huge pages.
pub(super) fn mapped_len(size: usize) -> usize {
    size.next_multiple_of(HUGE_PAGE)
}

/// Whether a block of this layout is mapped here.
pub(super) fn is_kept_kind(size: usize, align: usize) -> bool {
    size >= RETAIN_MIN && align <= page_size()
}

fn page_size() -> usize {
    4096
}

unsafe fn unmap(addr: usize, len: usize) {
    if len > 0 {
        // SAFETY (caller): [addr, addr + len) is a whole mapping or a
        // page-aligned tail of one that this module mapped and no block
        // uses any more.
        unsafe { libc::munmap(addr as *mut libc::c_void, len) };
    }
}

/// A fresh mapping of `len` bytes (whole huge pages) at a 2 MiB-aligned
/// address, advised for huge pages; null on failure.
unsafe fn map_fresh(len: usize) -> *mut u8 {
    let over = len + HUGE_PAGE;
    // SAFETY: an anonymous private mapping of a new range.
    let p = unsafe {
        libc::mmap(
            std::ptr::null_mut(),
            over,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
            -1,
            0,
        )
    };
    if p == libc::MAP_FAILED {
        return std::ptr::null_mut();
    }
    let a = p as usize;
    let start = a.next_multiple_of(HUGE_PAGE);
    // SAFETY: the head and the tail lie inside the mapping just made.
    unsafe {
        unmap(a, start - a);
        unmap(start + len, a + over - (start + len));
    }
    super::advise(start as *mut u8, len);
    start as *mut u8
}

/// Gives every kept block back to the kernel.
pub fn release_all() {
    let mut out = [(0usize, 0usize); SLOTS];
    let n = {
        let mut k = lock();
        let n = k.n;
        out[..n].copy_from_slice(&k.blocks[..n]);
        k.n = 0;
        k.bytes = 0;
        n
    };
    for &(a, l) in &out[..n] {
        // SAFETY: kept blocks are whole mappings no block uses.
        unsafe { unmap(a, l) };
    }
}

/// Bytes of the blocks kept for reuse: memory the process holds that its
/// next large block reuses or gives back before it takes more.
pub fn retained_bytes() -> u64 {
    lock().bytes as u64
}

/// What [`alloc`] does with a request, decided under the lock.
enum Plan {
    /// Reuse this kept block, giving back its tail past the request.
    Reuse(usize, usize),
    /// Grow this kept block.
    Grow(usize, usize),
    /// Map fresh memory.
    Fresh,
}

/// A block of `size` bytes (at least [`RETAIN_MIN`]), zeroed if asked.
pub(super) unsafe fn alloc(size: usize, zeroed: bool) -> *mut u8 {
    let len = mapped_len(size);
    let mut give_back = [(0usize, 0usize); SLOTS];
    let mut n_back = 0;
    let plan = {
        let mut k = lock();
        let fit = (0..k.n)
            .filter(|&i| {
                let l = k.blocks[i].1;
                l >= len && l - len <= len / 4
            })
            .min_by_key(|&i| k.blocks[i].1);
        let plan = if let Some(i) = fit {
            let (a, l) = k.remove(i);
            Plan::Reuse(a, l)
        } else if len >= BIG {
            // Grow the largest smaller block; give back every other.
            let smaller = (0..k.n)
                .filter(|&i| k.blocks[i].1 < len)
                .max_by_key(|&i| k.blocks[i].1);
            let plan = smaller.map_or(Plan::Fresh, |i| {
                let (a, l) = k.remove(i);
                Plan::Grow(a, l)
            });
            n_back = k.n;
            give_back[..n_back].copy_from_slice(&k.blocks[..n_back]);
            k.n = 0;
            k.bytes = 0;
            plan
        } else {
            // Fresh memory: give back kept blocks, smallest first, until
            // the kept and used blocks with this one are within the
            // largest use so far.
            while k.n > 0 && k.bytes + k.live + len > k.high {
                let i = (0..k.n).min_by_key(|&i| k.blocks[i].1).unwrap_or(0);
                give_back[n_back] = k.remove(i);
                n_back += 1;
            }
            Plan::Fresh
        };
        k.live += len;
        k.high = k.high.max(k.live);
        plan
    };
    for &(a, l) in &give_back[..n_back] {
        // SAFETY: kept blocks are whole mappings no block uses.
        unsafe { unmap(a, l) };
    }
    let p = match plan {
        // SAFETY: the block was kept, so no one else uses it; its tail
        // past `len` is page-aligned (whole huge pages).
        Plan::Reuse(a, l) => unsafe {
            unmap(a + len, l - len);
            if zeroed {
                std::ptr::write_bytes(a as *mut u8, 0, size);
            }
            a as *mut u8
        },
        Plan::Grow(a, l) => {
            // SAFETY: the kept mapping [a, a + l) grows to len bytes,
            // moved if needed; its old pages keep their contents, the
            // new ones are zero.
            let q = unsafe { libc::mremap(a as *mut libc::c_void, l, len, libc::MREMAP_MAYMOVE) };
            if q == libc::MAP_FAILED {
                // SAFETY: the kept block is unused.
                unsafe {
                    unmap(a, l);
                    map_fresh(len)
                }
            } else {
                // Only the new tail is fresh; the old pages keep their
                // mapping's advice.
                super::advise((q as usize + l) as *mut u8, len.saturating_sub(l));
                if zeroed {
                    // SAFETY: the first l bytes are the old block's.
                    unsafe { std::ptr::write_bytes(q as *mut u8, 0, l.min(size)) };
                }
                q as *mut u8
            }
        }
        // SAFETY: a new mapping.
        Plan::Fresh => unsafe { map_fresh(len) },
    };
    if p.is_null() {
        lock().live -= len;
    }
    p
}

/// Frees a block of `size` bytes from [`alloc`]: kept if there is room.
pub(super) unsafe fn dealloc(p: *mut u8, size: usize) {
    let len = mapped_len(size);
    let a = p as usize;
    let cap = cap();
    let mut evicted = [(0usize, 0usize); SLOTS];
    let mut n_ev = 0;
    let kept = {
        let mut k = lock();
        k.live -= len;
        if len <= cap {
            // Room: give back the smallest kept blocks first.
            while k.n > 0 && (k.n == SLOTS || k.bytes + len > cap) {
                let i = (0..k.n).min_by_key(|&i| k.blocks[i].1).unwrap_or(0);
                evicted[n_ev] = k.remove(i);
                n_ev += 1;
            }
            let n = k.n;
            k.blocks[n] = (a, len);
            k.n += 1;
            k.bytes += len;
        }
        len <= cap
    };
    for &(ea, el) in &evicted[..n_ev] {
        // SAFETY: evicted blocks were kept, so unused.
        unsafe { unmap(ea, el) };
    }
    if !kept {
        // SAFETY: the caller frees the block: no one uses it.
        unsafe { unmap(a, len) };
    }
}

/// Resizes a block from [`alloc`] to `new_size` bytes (at least
/// [`RETAIN_MIN`]), keeping its contents; null on failure (the old block
/// is then untouched). Growth first gives back kept blocks as a fresh
/// block would.
pub(super) unsafe fn realloc(p: *mut u8, old_size: usize, new_size: usize) -> *mut u8 {
    let (l0, l1) = (mapped_len(old_size), mapped_len(new_size));
    if l0 == l1 {
        return p;
    }
    let mut give_back = [(0usize, 0usize); SLOTS];
    let mut n_back = 0;
    {
        let mut k = lock();
        let live = k.live - l0 + l1;
        while k.n > 0 && k.bytes + live > k.high.max(live) {
            let i = (0..k.n).min_by_key(|&i| k.blocks[i].1).unwrap_or(0);
            give_back[n_back] = k.remove(i);
            n_back += 1;
        }
    }
    for &(a, l) in &give_back[..n_back] {
        // SAFETY: kept blocks are whole mappings no block uses.
        unsafe { unmap(a, l) };
    }
    // SAFETY: [p, p + l0) is a mapping of this module owned by the caller.
    let q = unsafe { libc::mremap(p as *mut libc::c_void, l0, l1, libc::MREMAP_MAYMOVE) };
    if q == libc::MAP_FAILED {
        return std::ptr::null_mut();
    }
    // Only a grown tail is fresh (lengths are whole huge pages).
    super::advise((q as usize + l0) as *mut u8, l1.saturating_sub(l0));
    let mut k = lock();
    k.live = k.live - l0 + l1;
    k.high = k.high.max(k.live);
    q as *mut u8
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The tests share the kept blocks: one at a time (with those of
    /// `hugepages` that allocate kept-kind blocks).
    pub(crate) fn serial() -> std::sync::MutexGuard<'static, ()> {
        static SERIAL: Mutex<()> = Mutex::new(());
        SERIAL.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// A freed block comes back for a request of its size or up to a
    /// quarter less, cleared when asked for zeroed; a request that it
    /// would hold with more to spare gets other memory.
    #[test]
    fn a_freed_block_is_reused_for_a_request_of_about_its_size() {
        let _s = serial();
        release_all();
        let size = 2 * RETAIN_MIN + 12_345; // 130 MiB mapped
        unsafe {
            let p = alloc(size, false);
            assert!(!p.is_null());
            std::ptr::write_bytes(p, 0xab, size);
            dealloc(p, size);
            assert_eq!(retained_bytes(), mapped_len(size) as u64);
            let q = alloc(size, true);
            assert_eq!(q, p, "the kept block is reused");
            let qs = std::slice::from_raw_parts(q, size);
            assert!(qs.iter().all(|&b| b == 0), "a reused zeroed block is clear");
            assert_eq!(retained_bytes(), 0);
            dealloc(q, size);
            // A fifth less still reuses it, and its tail goes back.
            let smaller = mapped_len(size) * 4 / 5; // 104 MiB
            let r = alloc(smaller, false);
            assert_eq!(r, p);
            dealloc(r, smaller);
            assert_eq!(retained_bytes(), mapped_len(smaller) as u64);
            // RETAIN_MIN (64 MiB) in the kept 104 MiB would waste more
            // than a quarter: other memory.
            let t = alloc(RETAIN_MIN, false);
            assert!(!t.is_null());
            assert_ne!(t, p);
            dealloc(t, RETAIN_MIN);
        }
        release_all();
        assert_eq!(retained_bytes(), 0);
    }

    /// A large request that no kept block fits grows the largest smaller
    /// one (zeroed when asked) and gives every other kept block back.
    #[test]
    fn a_large_request_grows_a_kept_block_and_gives_the_rest_back() {
        let _s = serial();
        release_all();
        unsafe {
            let (a, b) = (RETAIN_MIN, 2 * RETAIN_MIN);
            let (pa, pb) = (alloc(a, false), alloc(b, false));
            std::ptr::write_bytes(pb, 0xcd, b);
            dealloc(pa, a);
            dealloc(pb, b);
            assert_eq!(retained_bytes(), (mapped_len(a) + mapped_len(b)) as u64);
            let big = BIG + 3 * HUGE_PAGE;
            let q = alloc(big, true);
            assert!(!q.is_null());
            assert_eq!(retained_bytes(), 0, "the other kept block went back");
            let qs = std::slice::from_raw_parts(q, big);
            assert!(qs.iter().all(|&x| x == 0), "a grown zeroed block is clear");
            dealloc(q, big);
        }
        release_all();
    }

    /// Fresh memory for a smaller request first gives back kept blocks so
    /// that kept and used blocks stay within the largest use so far.
    #[test]
    fn kept_blocks_never_raise_the_peak_of_use() {
        let _s = serial();
        release_all();
        let size = RETAIN_MIN;
        {
            // The largest use from here on (the tests run one at a time).
            let mut k = lock();
            k.high = k.live;
        }
        unsafe {
            let ps: Vec<*mut u8> = (0..3).map(|_| alloc(size, false)).collect();
            for &p in &ps {
                dealloc(p, size);
            }
            let high = lock().high;
            assert_eq!(high, 3 * mapped_len(size));
            // Requests the kept blocks do not fit (twice as large, below
            // BIG): each takes fresh memory and gives kept blocks back.
            let twice = 2 * size + HUGE_PAGE;
            let qs: Vec<*mut u8> = (0..2).map(|_| alloc(twice, false)).collect();
            {
                let k = lock();
                assert!(
                    k.bytes + k.live <= high.max(k.live),
                    "kept {} + used {} above the peak {high}",
                    k.bytes,
                    k.live
                );
            }
            // 2 x 130 MiB used against a peak of 192 MiB: no room for
            // any of the 64 MiB blocks.
            assert_eq!(retained_bytes(), 0);
            for &q in &qs {
                dealloc(q, twice);
            }
        }
        release_all();
    }

    /// realloc keeps the contents when it grows and shrinks a kept-kind
    /// block.
    #[test]
    fn realloc_of_a_large_block_keeps_its_contents() {
        let _s = serial();
        unsafe {
            let size = RETAIN_MIN + 1;
            let p = alloc(size, false);
            for i in (0..size).step_by(4093) {
                *p.add(i) = (i % 251) as u8;
            }
            let grown = 3 * size;
            let q = realloc(p, size, grown);
            assert!(!q.is_null());
            for i in (0..size).step_by(4093) {
                assert_eq!(*q.add(i), (i % 251) as u8, "grown, byte {i}");
            }
            let r = realloc(q, grown, size);
            for i in (0..size).step_by(4093) {
                assert_eq!(*r.add(i), (i % 251) as u8, "shrunk, byte {i}");
            }
            dealloc(r, size);
        }
        release_all();
    }
}
