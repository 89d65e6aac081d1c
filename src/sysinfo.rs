//! Facts about the machine and the build that the studies record next to
//! their numbers: peak resident memory, the machine's CPU and memory, the
//! commit and the solver fingerprint embedded at build time (`build.rs`;
//! the binary never calls git), the measured double-precision FMA peak and
//! the UTC time.

use std::time::Instant;

/// The commit the binary was built from (`git rev-parse --short HEAD` at
/// build time, `+dirty` when tracked files differed), or `unknown`.
pub const COMMIT: &str = env!("LATCHFEM_COMMIT");

/// Fingerprint of the code and inputs that decide a solve's numbers
/// (`fem/src`, `src/scene`, `scenes/`, `meshes/halfcyl.geo`; see
/// `build.rs`). Equal fingerprints solve a configuration to equal numbers.
pub const SOLVER_FINGERPRINT: &str = env!("LATCHFEM_SOLVER_FINGERPRINT");

/// Peak resident memory of this process so far, bytes (Linux VmHWM);
/// None where /proc is not available.
pub fn peak_memory_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Resets the peak-RSS counter of this process (Linux: VmHWM), so that
/// [`peak_memory_bytes`] measures from now on.
pub fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// The machine's memory (Linux MemTotal), bytes.
pub fn total_memory_bytes() -> Option<u64> {
    meminfo_kib("MemTotal").map(|k| k * 1024)
}

/// Memory available for new allocations without swapping (Linux
/// MemAvailable), bytes.
pub fn available_memory_bytes() -> Option<u64> {
    meminfo_kib("MemAvailable").map(|k| k * 1024)
}

fn meminfo_kib(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    s.lines()
        .find(|l| l.split(':').next() == Some(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<u64>().ok())
}

/// The machine's memory, GiB.
pub fn total_memory_gib() -> Option<f64> {
    total_memory_bytes().map(|b| b as f64 / (1u64 << 30) as f64)
}

/// "CPU model, N threads, M GiB".
pub fn machine_description() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|x| x.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let mem = total_memory_gib()
        .map(|g| format!("{g:.1} GiB"))
        .unwrap_or_else(|| "unknown memory".into());
    format!(
        "{cpu}, {} threads, {mem}",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    )
}

/// The current UTC time as "YYYY-MM-DD HH:MM UTC".
pub fn utc_now() -> String {
    let t = humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string();
    // "2026-12-18T07:42:09Z"
    format!("{} {} UTC", &t[..10], &t[11..16])
}

/// The first line a program prints of its version (stdout, else stderr:
/// gmsh prints it on stderr), or "unknown".
pub fn tool_version(cmd: &str, args: &[&str]) -> String {
    std::process::Command::new(cmd)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| {
            let out = String::from_utf8_lossy(&o.stdout).trim().to_string();
            if out.is_empty() {
                String::from_utf8_lossy(&o.stderr).trim().to_string()
            } else {
                out
            }
        })
        .unwrap_or_else(|| "unknown".into())
}

/// Write rates of fresh and of reused memory, GB/s.
#[derive(Clone, Copy, Debug)]
pub struct TouchRates {
    /// The first write of a fresh block: every page faults in, is zeroed
    /// by the kernel and, on a virtual machine whose host takes back the
    /// guest's free pages (free page reporting), backed by the host again.
    pub first_gbs: f64,
    /// The second write of the same block: the memory's write rate.
    pub rewrite_gbs: f64,
}

/// Bytes of the block [`touch_rates`] writes: large against the caches,
/// small against the memory of any machine the suite runs on.
pub const TOUCH_BYTES: usize = 256 << 20;

/// Measures [`TouchRates`] on one block of [`TOUCH_BYTES`] (allocated by
/// the process's allocator, so with its huge-page advice, if any): what every
/// fresh factor, matrix and work array of a run costs per byte before its
/// first use. On the 2-core AMD VM (2026-12-24) a probe in C gave 0.55-0.95
/// GB/s for the first write of fresh memory and 18-20 GB/s for the
/// rewrite (6 GB/s for the first write of memory freed a moment before,
/// which the host had not taken back yet).
pub fn touch_rates() -> TouchRates {
    let n = TOUCH_BYTES / std::mem::size_of::<f64>();
    // Fresh memory, not a block the allocator kept for reuse.
    crate::hugepages::release_retained();
    let mut v: Vec<f64> = Vec::with_capacity(n);
    let t = std::time::Instant::now();
    v.resize(n, 1.0);
    let first = t.elapsed().as_secs_f64();
    std::hint::black_box(&mut v);
    let t = std::time::Instant::now();
    v.fill(2.0);
    let again = t.elapsed().as_secs_f64();
    std::hint::black_box(&v);
    let gbs = |s: f64| TOUCH_BYTES as f64 / s.max(f64::MIN_POSITIVE) / 1e9;
    TouchRates {
        first_gbs: gbs(first),
        rewrite_gbs: gbs(again),
    }
}

/// Independent FMA chains of the peak loop. A chain waits for its own
/// last result (4 cycles on Zen 3 and on Sapphire Rapids), so with two FMA
/// units 8 chains are needed to keep both busy; 12 leave a margin and fit
/// the 16 AVX2 registers with the two operands.
const CHAINS: usize = 12;

/// The FMA loop's two rates on one core, GFLOP/s (a fused multiply-add
/// counts as 2 flops).
#[derive(Clone, Copy, Debug)]
pub struct FmaPeak {
    /// [`CHAINS`] independent chains: the throughput peak.
    pub gflops: f64,
    /// One chain: latency-bound, each FMA waits for the one before. The
    /// ratio `gflops / one_chain_gflops` is the number of FMAs in flight
    /// (units × latency, 8 on the machines measured so far); a ratio near
    /// 1 would mean that the compiler merged the chains.
    pub one_chain_gflops: f64,
}

/// Measured double-precision FMA throughput of one core (AVX-512 or AVX2
/// FMA when available, counting a fused multiply-add as 2 flops), with the
/// one-chain rate that checks it; NaN rates when neither is available.
pub fn fma_peak_one_core() -> FmaPeak {
    FmaPeak {
        gflops: fma_rate(CHAINS),
        one_chain_gflops: fma_rate(1),
    }
}

/// Measured double-precision FMA throughput of `threads` cores running the
/// loop at the same time (the sum of their rates), GFLOP/s: cores that
/// share a power or frequency budget, or hyperthreads of one core, give
/// less than `threads` times [`fma_peak_one_core`].
pub fn fma_peak_gflops(threads: usize) -> f64 {
    let threads = threads.max(1);
    let start = std::sync::Barrier::new(threads);
    std::thread::scope(|sc| {
        let hs: Vec<_> = (0..threads)
            .map(|_| {
                sc.spawn(|| {
                    start.wait();
                    fma_rate(CHAINS)
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap_or(f64::NAN)).sum()
    })
}

/// The FMA loop with `chains` (1 or [`CHAINS`]) independent accumulators
/// on this thread, GFLOP/s; NaN without AVX-512 or AVX2 FMA.
fn fma_rate(chains: usize) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: feature checked above.
            return unsafe {
                if chains == 1 {
                    fma_avx512::<1>()
                } else {
                    fma_avx512::<CHAINS>()
                }
            };
        }
        if std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
        {
            // SAFETY: features checked above.
            return unsafe {
                if chains == 1 {
                    fma_avx2::<1>()
                } else {
                    fma_avx2::<CHAINS>()
                }
            };
        }
    }
    let _ = chains;
    f64::NAN
}

/// Multiply-adds per chain: about 0.1 s for the 12 chains and 0.06 s for
/// the one chain on the machines measured.
const FMA_ITERS: u64 = 50_000_000;

/// Distinct starting values, hidden from the optimiser, so that no two
/// chains can be proven equal; every chain also reaches the result sink.
/// The AVX2 loop before 2026-12-23 stored each chain into the same buffer,
/// so only the last one was live and the compiler dropped the other
/// eleven: it timed one latency-bound chain and counted twelve, which read
/// 1.5x the throughput peak (76.6 against 51.2 GFLOP/s on an AMD EPYC,
/// Zen 3). The AVX-512 loop summed all twelve and was not affected.
fn starts<const N: usize>() -> [f64; N] {
    let mut s = [0.0; N];
    for (k, x) in s.iter_mut().enumerate() {
        *x = 1e-3 * (k + 1) as f64;
    }
    std::hint::black_box(s)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn fma_avx512<const N: usize>() -> f64 {
    use std::arch::x86_64::*;
    let mut acc = starts::<N>().map(|v| _mm512_set1_pd(v));
    let a = _mm512_set1_pd(std::hint::black_box(0.999_999_9));
    let b = _mm512_set1_pd(std::hint::black_box(1e-9));
    let t = Instant::now();
    for _ in 0..FMA_ITERS {
        for x in acc.iter_mut() {
            *x = _mm512_fmadd_pd(*x, a, b);
        }
    }
    let dt = t.elapsed().as_secs_f64();
    let mut sink = 0.0;
    for x in acc {
        sink += _mm512_reduce_add_pd(x);
    }
    std::hint::black_box(sink);
    (FMA_ITERS as f64 * N as f64 * 8.0 * 2.0) / dt / 1e9
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fma_avx2<const N: usize>() -> f64 {
    use std::arch::x86_64::*;
    let mut acc = starts::<N>().map(|v| _mm256_set1_pd(v));
    let a = _mm256_set1_pd(std::hint::black_box(0.999_999_9));
    let b = _mm256_set1_pd(std::hint::black_box(1e-9));
    let t = Instant::now();
    for _ in 0..FMA_ITERS {
        for x in acc.iter_mut() {
            *x = _mm256_fmadd_pd(*x, a, b);
        }
    }
    let dt = t.elapsed().as_secs_f64();
    let mut buf = [0.0; 4];
    let mut sink = 0.0;
    for x in acc {
        _mm256_storeu_pd(buf.as_mut_ptr(), x);
        sink += buf[0];
    }
    std::hint::black_box(sink);
    (FMA_ITERS as f64 * N as f64 * 4.0 * 2.0) / dt / 1e9
}

#[cfg(test)]
mod tests {
    /// The embedded build facts are present: a commit (or "unknown") and a
    /// 16-hex-digit fingerprint.
    #[test]
    fn build_facts_are_embedded() {
        assert!(!super::COMMIT.is_empty());
        assert_eq!(super::SOLVER_FINGERPRINT.len(), 16);
        assert!(super::SOLVER_FINGERPRINT
            .chars()
            .all(|c| c.is_ascii_hexdigit()));
    }

    /// Both write rates come out as numbers (finite, positive): the
    /// bench prints them. Their values are the machine's, so no test
    /// compares them (no wall-clock asserts).
    #[test]
    fn touch_rates_are_measured() {
        let r = super::touch_rates();
        assert!(r.first_gbs.is_finite() && r.first_gbs > 0.0, "{r:?}");
        assert!(r.rewrite_gbs.is_finite() && r.rewrite_gbs > 0.0, "{r:?}");
    }

    /// The UTC time has the report's shape.
    #[test]
    fn utc_time_shape() {
        let t = super::utc_now();
        assert_eq!(t.len(), "2026-12-18 07:42 UTC".len(), "{t}");
        assert!(t.ends_with(" UTC") && &t[4..5] == "-" && &t[13..14] == ":");
    }
}
