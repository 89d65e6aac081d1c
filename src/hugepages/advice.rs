//! Whether the allocator advises its large blocks for huge pages: by
//! default, unless the machine is a virtual machine whose balloon reports
//! free pages to its host.
//!
//! With free page reporting (virtio-balloon feature bit 5,
//! `VIRTIO_BALLOON_F_REPORTING`), the guest hands its free blocks of
//! `page_reporting_order` (9 here: 2 MiB) and larger to the host, which
//! takes their memory back. A huge-page fault needs such a block, so it
//! meets memory the host must back again while the kernel zeroes it; a
//! 4 KiB fault takes the smaller free blocks first, which are never
//! reported and so stay backed. Measured on the 2-core AMD VM
//! (2026-12-24 20:55-21:40 UTC, reporting on, `page_reporting_order` 9,
//! 3.3 GB free in blocks below order 9 per `/proc/buddyinfo`):
//!
//! - a probe in C writing 2 GiB of fresh memory, 8 s after the last
//!   process freed its memory: 0.27-0.34 GB/s on one thread with huge
//!   pages (97.6% of its samples in the kernel's `clear_page_erms`),
//!   1.75-1.93 GB/s with 4 KiB pages (3.6%); 8 GiB with 4 KiB pages,
//!   more than the small blocks hold: 0.34 GB/s;
//! - the command line without the advice, in interleaved runs 5-10 s
//!   apart against the same build with it, answers identical: the
//!   bench's first factorisation of the 200k-equation box 0.72× (9.3-11.2
//!   s against 13.7-15.2 s, 6 pairs; system time 1.4-1.8 s against
//!   8.7-9.4 s), `fig9`'s levels 0.79× (1.38-1.58 s against 1.59-1.86 s,
//!   5 pairs), `fig9 --tolerance 1e-3` 0.80× (4 pairs), the whole
//!   `latchfem run` of the default scene 0.77× (3 pairs); the
//!   factorisations in kept memory no slower; back-to-back `fig9` runs,
//!   where the memory the run before freed is still backed, alike
//!   (1.22-1.61 s against 1.00-1.89 s, 8 runs each).
//!
//! Without reporting, the advice stands (its measurement: `super`).
//! `LATCHFEM_HUGE_PAGES` (`auto`, `advise`, `never`) overrides the choice.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

/// The environment variable that overrides the choice.
pub const ENV: &str = "LATCHFEM_HUGE_PAGES";

/// Whether large blocks are advised now. Before [`configure`] runs (and
/// in test binaries, which do not call it) they are.
static ADVISED: AtomicBool = AtomicBool::new(true);

/// The choice [`configure`] made.
static CHOICE: OnceLock<Choice> = OnceLock::new();

/// How the huge-page advice is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    /// Advise, unless a balloon of this machine reports free pages.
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
    /// Large blocks are advised for huge pages.
    pub advised: bool,
    /// The setting ([`ENV`], or `Auto` when unset).
    pub setting: Setting,
    /// Whether a balloon of this machine reports free pages; `None` when
    /// `/sys/bus/virtio/devices` cannot be read.
    pub reporting: Option<bool>,
}

impl Choice {
    /// One line for a report.
    pub fn describe(&self) -> String {
        let why = match (self.setting, self.reporting) {
            (Setting::Auto, Some(true)) => "this VM's balloon reports free pages to its host, so huge-page faults meet memory the host took back (src/hugepages/advice.rs)",
            (Setting::Auto, _) => "no balloon of this machine reports free pages",
            (Setting::Advise, _) | (Setting::Never, _) => "set by LATCHFEM_HUGE_PAGES",
        };
        let what = if self.advised {
            "large blocks advised for huge pages"
        } else {
            "large blocks on 4 KiB pages"
        };
        format!("{what}: {why}")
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

/// The advice for `setting` on a machine with `reporting`.
pub fn decide(setting: Setting, reporting: Option<bool>) -> bool {
    match setting {
        Setting::Auto => reporting != Some(true),
        Setting::Advise => true,
        Setting::Never => false,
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
    let choice = Choice {
        advised: decide(setting, reporting),
        setting,
        reporting,
    };
    set_advised(choice.advised);
    let _ = CHOICE.set(choice);
    Ok(choice)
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
        assert!(!decide(Setting::Auto, Some(true)));
        assert!(decide(Setting::Auto, Some(false)));
        assert!(decide(Setting::Auto, None));
        assert!(decide(Setting::Advise, Some(true)));
        assert!(!decide(Setting::Never, None));
    }
}
