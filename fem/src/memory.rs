//! The memory the machine has available, for refusing a factorisation
//! that would not fit instead of being killed by the kernel.

use std::sync::OnceLock;

/// Bytes the process holds for reuse, by the function a program registers
/// with [`set_reusable`].
static REUSABLE: OnceLock<fn() -> u64> = OnceLock::new();

/// Registers `f`, which returns the bytes this process holds but frees or
/// reuses before it takes more memory for a large block (an allocator
/// that keeps freed blocks for reuse): [`available_bytes`] counts them as
/// available. The first registration holds; later ones are ignored.
pub fn set_reusable(f: fn() -> u64) {
    let _ = REUSABLE.set(f);
}

/// Memory available for new allocations without swapping, bytes (Linux
/// MemAvailable, plus the process's reusable bytes of [`set_reusable`]);
/// None where /proc/meminfo cannot be read.
pub fn available_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kib = s
        .lines()
        .find(|l| l.split(':').next() == Some("MemAvailable"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<u64>().ok())?;
    let reusable = REUSABLE.get().map_or(0, |f| f());
    Some(kib * 1024 + reusable)
}
