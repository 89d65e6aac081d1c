//! Whether the allocator advises its large blocks for huge pages: always,
//! except on a virtual machine whose balloon reports free pages to its
//! host, where the first blocks of a process, as many bytes as the kernel
//! holds free in blocks too small to be reported, go on 4 KiB pages.
//!
//! With free page reporting (virtio-balloon feature bit 5,
//! `VIRTIO_BALLOON_F_REPORTING`), the guest hands its free blocks of
//! `page_reporting_order` (9 here: 2 MiB) and larger to the host, which
//! takes their memory back. A huge-page fault needs such a block, so it
//! meets memory the host must back again while the kernel zeroes it; a
//! 4 KiB fault takes the smaller free blocks first, which are never
//! reported and so stay backed. Once those are used, 4 KiB faults meet
//! reported memory too, and huge pages are again the faster (fewer
//! faults; memory the process freed a moment before is backed until it
//! is reported). Measured on the 2-core AMD VM (2026-12-24 20:50-21:51
//! UTC, reporting on, `page_reporting_order` 9, 3.3 GB free in blocks
//! below order 9 per `/proc/buddyinfo`):
//!
//! - a probe in C writing 2 GiB of fresh memory, 8 s after the last
//!   process freed its memory: 0.27-0.34 GB/s on one thread with huge
//!   pages (97.6% of its samples in the kernel's `clear_page_erms`),
//!   1.75-1.93 GB/s with 4 KiB pages (3.6%); 8 GiB with 4 KiB pages,
//!   more than the small blocks hold: 0.34 GB/s, and 0.69 against 0.61
//!   GB/s for huge pages on two threads;
//! - the command line with no advice at all, in interleaved runs 5-10 s
//!   apart against the same build advising every block, answers
//!   identical: the bench's first factorisation of the 200k-equation box
//!   0.73× (medians; 9.3-11.2 s against 13.7-15.2 s, 5 pairs; system
//!   time 1.4-1.8 s against 8.7-9.4 s), `fig9`'s levels 0.79× (5 pairs),
//!   `fig9 --tolerance 1e-3` 0.80× (4 pairs), the whole `latchfem run`
//!   of the default scene 0.77× (3 pairs), all ratios of medians; but
//!   `latchfem verify`, whose large configurations outgrow the small
//!   blocks, took 16.0 min against 12.0, its factorisations a median
//!   1.19× and its assemblies of more than 0.5 s 1.95× the time of the
//!   run before (other hours, so partly the host);
//! - this rule (`auto`) against advising every block (`advise`) and no
//!   advice (`never`), 3 interleaved rounds at 21:45-21:51 UTC, each run
//!   5 s after the one before: the bench's first factorisation of the box
//!   6.6-7.7 s (44-54% of the FMA peak) against 10.3-12.1 s (31-36%) and
//!   6.5-9.4 s, its system time 1.0-1.6 s against 6.3-7.4 s; `fig9
//!   --tolerance 1e-3` 3.7-4.0 s against 4.0-6.4 s and 3.5-4.3 s; but
//!   `fig9` 0.93-1.42 s against 0.65-0.95 s and 0.91-1.28 s: run 5 s
//!   after a bench had freed gigabytes, it met backed 2 MiB blocks, which
//!   huge pages use best (the cold runs above went the other way).
//!
//! Without reporting every large block is advised (its measurement:
//! `super`). `LATCHFEM_HUGE_PAGES` (`auto`, `advise`, `never`) overrides
//! the choice.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::OnceLock;

/// The environment variable that overrides the choice.
pub const ENV: &str = "LATCHFEM_HUGE_PAGES";

/// Whether large blocks are advised now. Before [`configure`] runs (and
/// in test binaries, which do not call it) they are.
static ADVISED: AtomicBool = AtomicBool::new(true);

/// Bytes of fresh large blocks still to be made on 4 KiB pages before
/// the advice applies ([`configure`] sets it; 0 before).
static BUDGET: AtomicUsize = AtomicUsize::new(0);

/// The choice [`configure`] made.
static CHOICE: OnceLock<Choice> = OnceLock::new();

/// How the huge-page advice is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    /// Advise, except for the first [`Choice::small_first`] bytes of
    /// large blocks when a balloon of this machine reports free pages.
    Auto,
    /// Always advise.
    Advise,
    /// Never advise (4 KiB pages).
    Never,
}

/// A value of [`ENV`] that is not one of its words.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("environment variable {ENV}={value:?}: expected auto, advise or never")]
pub struct SettingError {
    /// The value given.
    pub value: String,
}

impl std::str::FromStr for Setting {
    type Err = SettingError;
    fn from_str(s: &str) -> Result<Self, SettingError> {
        match s.trim() {
            "auto" => Ok(Setting::Auto),
            "advise" => Ok(Setting::Advise),
            "never" => Ok(Setting::Never),
            _ => Err(SettingError {
                value: s.to_string(),
            }),
        }
    }
}

/// The advice chosen, and from what.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    /// Large blocks are advised for huge pages (after the first
    /// `small_first` bytes).
    pub advised: bool,
    /// Bytes of the first large blocks left on 4 KiB pages: the kernel's
    /// free memory in blocks below the reporting order when the choice was
    /// made; 0 without reporting or with a set [`Setting`].
    pub small_first: u64,
    /// The setting ([`ENV`], or `Auto` when unset).
    pub setting: Setting,
    /// Whether a balloon of this machine reports free pages; `None` when
    /// `/sys/bus/virtio/devices` cannot be read.
    pub reporting: Option<bool>,
}

impl Choice {
    /// One line for a report.
    pub fn describe(&self) -> String {
        let gb = self.small_first as f64 / 1e9;
        match (self.setting, self.reporting) {
            (Setting::Auto, Some(true)) => format!(
                "this VM's balloon reports free pages to its host, so the first {gb:.1} GB of large blocks (the free memory in blocks too small to be reported) go on 4 KiB pages, the rest on huge pages (src/hugepages/advice.rs)"
            ),
            (Setting::Auto, _) => {
                "large blocks advised for huge pages (no balloon of this machine reports free pages)".into()
            }
            (_, _) if self.advised => "large blocks advised for huge pages (LATCHFEM_HUGE_PAGES)".into(),
            (_, _) => "large blocks on 4 KiB pages (LATCHFEM_HUGE_PAGES)".into(),
        }
    }
}

/// Whether a virtio device (its sysfs `device` and `features` files) is
/// a balloon that reports free pages: device id 5, feature bit 5 (the
/// `features` file lists the bits from bit 0, one character each).
pub fn reports_free_pages(device: &str, features: &str) -> bool {
    device.trim() == "0x0005" && features.trim().as_bytes().get(5) == Some(&b'1')
}

/// Whether a balloon of this machine reports free pages to its host.
pub fn free_page_reporting() -> Option<bool> {
    let dir = std::fs::read_dir("/sys/bus/virtio/devices").ok()?;
    let found = dir.flatten().any(|d| {
        let read = |f: &str| std::fs::read_to_string(d.path().join(f)).unwrap_or_default();
        reports_free_pages(&read("device"), &read("features"))
    });
    Some(found)
}

/// Free memory in blocks below `order` (4 KiB pages), bytes, summed over
/// the zones of a `/proc/buddyinfo` text (one line per zone: `Node 0,
/// zone Normal` and the free blocks of order 0, 1, ...).
pub fn small_free_bytes(buddyinfo: &str, order: usize) -> u64 {
    buddyinfo
        .lines()
        .flat_map(|l| {
            let counts = l.split_whitespace().skip(4);
            counts
                .take(order)
                .enumerate()
                .map(|(o, c)| c.parse::<u64>().unwrap_or(0) * (4096 << o))
        })
        .sum()
}

/// The kernel's free memory in blocks too small to be reported, bytes.
fn small_free_now() -> u64 {
    let order =
        std::fs::read_to_string("/sys/module/page_reporting/parameters/page_reporting_order")
            .ok()
            .and_then(|s| s.trim().parse().ok())
            .unwrap_or(9);
    std::fs::read_to_string("/proc/buddyinfo").map_or(0, |b| small_free_bytes(&b, order))
}

/// The choice for `setting` on a machine with `reporting` and
/// `small_free` bytes free in blocks too small to be reported:
/// (advised, bytes first on 4 KiB pages).
pub fn decide(setting: Setting, reporting: Option<bool>, small_free: u64) -> (bool, u64) {
    match setting {
        Setting::Auto if reporting == Some(true) => (true, small_free),
        Setting::Auto | Setting::Advise => (true, 0),
        Setting::Never => (false, 0),
    }
}

/// Reads [`ENV`] and the machine, sets the advice and records the
/// choice. Call once, before the work's large blocks are made.
pub fn configure() -> Result<Choice, SettingError> {
    let setting = match std::env::var(ENV) {
        Ok(v) => v.parse()?,
        Err(std::env::VarError::NotPresent) => Setting::Auto,
        Err(std::env::VarError::NotUnicode(v)) => {
            return Err(SettingError {
                value: v.to_string_lossy().into_owned(),
            })
        }
    };
    let reporting = free_page_reporting();
    let small = if reporting == Some(true) {
        small_free_now()
    } else {
        0
    };
    let (advised, small_first) = decide(setting, reporting, small);
    let choice = Choice {
        advised,
        small_first,
        setting,
        reporting,
    };
    set_advised(advised);
    BUDGET.store(small_first as usize, Ordering::Relaxed);
    let _ = CHOICE.set(choice);
    Ok(choice)
}

/// Whether a fresh large block of `size` bytes is to be advised: not
/// while the 4 KiB budget of [`configure`] lasts (the block takes its
/// share of it), nor when the advice is off. `retain`'s grown blocks
/// count only their fresh tail; a block of the system allocator counts in
/// full even where it reuses memory the process touched before, so the
/// budget runs out early rather than late (the old rule: every block
/// advised).
pub fn take(size: usize) -> bool {
    if !advised() {
        return false;
    }
    let mut left = BUDGET.load(Ordering::Relaxed);
    while left > 0 {
        match BUDGET.compare_exchange_weak(
            left,
            left.saturating_sub(size),
            Ordering::Relaxed,
            Ordering::Relaxed,
        ) {
            Ok(_) => return false,
            Err(now) => left = now,
        }
    }
    true
}

/// The choice of [`configure`], if it ran.
pub fn choice() -> Option<Choice> {
    CHOICE.get().copied()
}

/// Whether large blocks are advised now.
pub fn advised() -> bool {
    ADVISED.load(Ordering::Relaxed)
}

/// Sets whether large blocks made from now on are advised.
pub fn set_advised(on: bool) {
    ADVISED.store(on, Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The feature string of this project's AMD VM's balloon (reporting
    /// on) and of the same bits with bit 5 cleared; other devices with
    /// bit 5 set are not balloons.
    #[test]
    fn reporting_is_read_from_the_balloons_bit_5() {
        let on = "0110010100000000000000000000000010000000";
        let off = "0110000100000000000000000000000010000000";
        assert!(reports_free_pages("0x0005\n", on));
        assert!(!reports_free_pages("0x0005", off));
        assert!(!reports_free_pages("0x0001", on)); // a network device
        assert!(!reports_free_pages("0x0005", "01100")); // too short
        assert!(!reports_free_pages("", ""));
    }

    /// The setting's words, and a wrong one named with the variable.
    #[test]
    fn settings_parse_and_decide() {
        assert_eq!("auto".parse(), Ok(Setting::Auto));
        assert_eq!(" never\n".parse(), Ok(Setting::Never));
        assert_eq!("advise".parse(), Ok(Setting::Advise));
        let e = "yes".parse::<Setting>().unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains(ENV) && msg.contains("\"yes\"") && msg.contains("auto, advise or never"),
            "{msg}"
        );
        assert_eq!(decide(Setting::Auto, Some(true), 7), (true, 7));
        assert_eq!(decide(Setting::Auto, Some(false), 7), (true, 0));
        assert_eq!(decide(Setting::Auto, None, 7), (true, 0));
        assert_eq!(decide(Setting::Advise, Some(true), 7), (true, 0));
        assert_eq!(decide(Setting::Never, None, 7), (false, 0));
    }

    /// Two zones of this VM's `/proc/buddyinfo` at 21:44 UTC, the blocks
    /// below order 9 counted by hand: DMA 1·1024 KiB; DMA32 2·4 + 3·8 +
    /// 4·16 + 3·32 + 5·64 + 3·128 + 2·256 + 1·512 + 1·1024 = 2,944 KiB.
    #[test]
    fn small_free_blocks_are_summed_below_the_order() {
        let b = "Node 0, zone      DMA      0      0      0      0      0      0      0      0      1      1      3\n\
                 Node 0, zone    DMA32      2      3      4      3      5      3      2      1      1      2    753\n";
        assert_eq!(small_free_bytes(b, 9), (1024 + 2944) * 1024);
        // Order 10 takes the DMA zone's and DMA32's order-9 blocks too.
        assert_eq!(
            small_free_bytes(b, 10),
            (2944 + 1024 + 2048 + 2 * 2048) * 1024
        );
        assert_eq!(small_free_bytes("", 9), 0);
    }

    /// The budget goes to the first blocks, and the advice after it.
    #[test]
    fn the_first_blocks_take_the_budget() {
        let _s = crate::hugepages::retain::tests::serial();
        BUDGET.store(10, Ordering::Relaxed);
        let first = [take(4), take(4), take(4), take(4)];
        set_advised(false);
        let off = take(4);
        set_advised(true);
        BUDGET.store(0, Ordering::Relaxed);
        assert_eq!(
            first,
            [false, false, false, true],
            "10 bytes of budget, blocks of 4"
        );
        assert!(!off, "the advice off");
    }
}
