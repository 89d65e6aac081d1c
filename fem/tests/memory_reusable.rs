//! `fem::memory::available_bytes` counts the bytes a registered function
//! says the process holds for reuse (the command line's allocator keeps
//! freed blocks). A test binary of its own: the registration is
//! process-wide and would change every other memory check.

/// Far above any machine's MemAvailable and its drift between two reads.
const HELD: u64 = 1 << 50;

#[test]
fn registered_reusable_bytes_count_as_available_and_the_first_registration_holds() {
    let Some(before) = fem::memory::available_bytes() else {
        panic!("/proc/meminfo has no MemAvailable: the memory check cannot run here");
    };
    fem::memory::set_reusable(|| HELD);
    fem::memory::set_reusable(|| 0); // ignored: the first one holds
    let after = fem::memory::available_bytes().expect("read a moment ago");
    assert!(after >= HELD, "the held bytes are not counted: {after}");
    // MemAvailable itself moves between the reads with what other
    // processes do: by megabytes to a few gigabytes, not by 16 GiB.
    let drift = (after - HELD).abs_diff(before);
    assert!(
        drift < 16 << 30,
        "MemAvailable moved by {drift} B between two reads"
    );
}
